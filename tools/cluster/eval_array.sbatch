#!/bin/bash
# tools/cluster/eval_array.sbatch: `samfov eval` fanned out as a Slurm array job, one shard per
# array task, merged at the end by one more job (`samfov eval merge`).
#
# Easiest: tools/cluster/submit_eval.sh (submits the array and the merge, prints both job ids).
# By hand (the array's first task then submits the merge job itself, afterany on the array):
#
#   EVAL_OUT=/scratch/campaign EVAL_DATASETS_FILE=datasets.txt SAMFOV=/opt/samfov/bin/samfov \
#     sbatch --array=1-8 --cpus-per-task=4 tools/cluster/eval_array.sbatch
#   EVAL_OUT=/scratch/c2 sbatch --array=1-8 tools/cluster/eval_array.sbatch '/data/recordings/*'
#
# Which datasets (the first that is set wins; every task must see the same list, since
# `samfov eval --shard I/N` takes every N-th of the *sorted* list starting at the I-th, and a
# sequence's name depends on the whole list):
#   arguments             dataset folders or globs (quote globs so they expand in the job)
#   EVAL_DATASETS_FILE    a file with one dataset folder per line ('#' comments, blank lines ok)
#   EVAL_DATASETS_GLOB    a glob, e.g. '/data/recordings/*' (only folders are kept)
# Relative paths are taken from the job's working directory: where sbatch was run, or --chdir.
#
# Variables (export them before sbatch; sbatch passes the environment by default):
#   SAMFOV              samfov binary (default: `samfov` on PATH)
#   EVAL_OUT            output folder (required); shard I writes EVAL_OUT/shard-I, the merge
#                       EVAL_OUT/merged; each shard's exit code goes to EVAL_OUT/shard-I/exit_code
#   EVAL_JOBS           --jobs of each shard (default: SLURM_CPUS_PER_TASK, else 1);
#                       ask for the cpus with `sbatch --cpus-per-task=C`
#   EVAL_ARGS           more `samfov eval` options for the shards, e.g. "--fov-every 5 --scene s.yaml"
#   EVAL_PLOT           1 (default): the merge draws the plots (needs matplotlib); 0: --no-plot.
#                       Shards never plot.
#   EVAL_AUTO_MERGE     1 (default): the array's first task submits the merge job with
#                       --dependency=afterany:<array job>; 0: don't (submit_eval.sh does it)
#   EVAL_MERGE_PARTIAL  0 (default): the merge fails if a shard failed or is missing;
#                       1: merge the shards that finished and name the others in the log
#   EVAL_MODE           shard (default) or merge; the merge job is this script with EVAL_MODE=merge
#   EVAL_SHARDS         in merge mode: how many shards to expect (set by whoever submits it)
#   EVAL_MERGE_SBATCH   extra sbatch options for the auto-submitted merge job
#
# Shards: the shard index is SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1 and the count
# SLURM_ARRAY_TASK_COUNT, so --array=1-8 and --array=0-7 both give shards 1/8..8/8 (a stepped
# array such as 1-8:2 is refused). `%` throttling (--array=1-64%16) is fine.
#
# Exit codes: samfov eval exits 3 when it skipped something (a missing image, an unreadable
# dataset; named in summary.json): the shard's results are complete and mergeable, so the task
# logs a note and exits 0. Exit 1 (bad input) and anything else fail the task. The merge
# depends on the array with afterany, so it runs even when a task failed, and then fails itself
# unless EVAL_MERGE_PARTIAL=1. The merge's own exit 3 (something skipped somewhere) is mapped
# to 0 the same way.
#
#SBATCH --job-name=samfov-eval
#SBATCH --cpus-per-task=1
#SBATCH --ntasks=1
#SBATCH --nodes=1

set -uo pipefail

log() { printf '[%s] %s\n' "$(date -u +%H:%M:%S)" "$*"; }
die() { log "error: $*" >&2; exit 1; }

SAMFOV=${SAMFOV:-$(command -v samfov || true)}
if [ -z "$SAMFOV" ] || [ ! -x "$SAMFOV" ]; then
  die "samfov binary not found: set SAMFOV=/path/to/samfov"
fi
[ -n "${EVAL_OUT:-}" ] || die "EVAL_OUT (the output folder) is not set"
OUT=${EVAL_OUT%/}
MODE=${EVAL_MODE:-shard}

merge() {
  local shards=${EVAL_SHARDS:-}
  local dirs=() missing=() failed=() skipped=()
  if [ -z "$shards" ]; then  # no count given: every shard-* folder
    for d in "$OUT"/shard-*; do [ -d "$d" ] && dirs+=("$d"); done
    [ ${#dirs[@]} -gt 0 ] || die "no $OUT/shard-* folder to merge"
    shards=${#dirs[@]}
    dirs=()
  fi
  for i in $(seq 1 "$shards"); do
    local d="$OUT/shard-$i" rc
    rc=$(cat "$d/exit_code" 2>/dev/null || echo missing)
    case "$rc" in
      0) dirs+=("$d") ;;
      3) dirs+=("$d"); skipped+=("$i") ;;
      missing) missing+=("$i") ;;
      *) failed+=("$i(exit $rc)") ;;
    esac
  done
  log "merge: $shards shards: ${#dirs[@]} finished (those with skipped items:" \
      "${skipped[*]:-none}), failed: ${failed[*]:-none}, missing: ${missing[*]:-none}"
  if [ ${#failed[@]} -gt 0 ] || [ ${#missing[@]} -gt 0 ]; then
    [ "${EVAL_MERGE_PARTIAL:-0}" = 1 ] || die "not merging: a shard failed or did not run (EVAL_MERGE_PARTIAL=1 merges the rest)"
    log "warning: EVAL_MERGE_PARTIAL=1: merging only the finished shards; the summary lacks the others"
  fi
  [ ${#dirs[@]} -gt 0 ] || die "nothing to merge"
  local plot=()
  [ "${EVAL_PLOT:-1}" = 1 ] || plot=(--no-plot)
  rm -rf "$OUT/merged"
  log "+ $SAMFOV eval merge ${dirs[*]} --out $OUT/merged ${plot[*]}"
  "$SAMFOV" eval merge "${dirs[@]}" --out "$OUT/merged" "${plot[@]}"
  local rc=$?
  echo "$rc" > "$OUT/merged/exit_code" 2>/dev/null || true
  if [ "$rc" = 3 ]; then
    log "note: samfov eval merge exited 3: some items were skipped (see $OUT/merged/summary.json" \
        "\"skipped\"); the merge is complete, exiting 0"
    rc=0
  fi
  [ "$rc" = 0 ] && log "merged: $OUT/merged/summary.json and report.md"
  exit "$rc"
}

[ "$MODE" = merge ] && merge
[ "$MODE" = shard ] || die "EVAL_MODE must be shard or merge, got '$MODE'"

# ---- one shard -------------------------------------------------------------------------------
[ -n "${SLURM_ARRAY_TASK_ID:-}" ] || die "not an array task: submit with sbatch --array=1-N"
MIN=${SLURM_ARRAY_TASK_MIN:-1}
MAX=${SLURM_ARRAY_TASK_MAX:-$SLURM_ARRAY_TASK_ID}
COUNT=${SLURM_ARRAY_TASK_COUNT:-$((MAX - MIN + 1))}
[ "$COUNT" = $((MAX - MIN + 1)) ] ||
  die "array $MIN-$MAX has $COUNT tasks: use a contiguous --array=1-N (no step, no list)"
I=$((SLURM_ARRAY_TASK_ID - MIN + 1))
N=$COUNT

# The datasets.
datasets=()
add_pattern() {  # a folder or a glob; only folders are kept
  local p=$1 m
  if [ -d "$p" ]; then datasets+=("$p"); return; fi
  local found=0
  for m in $p; do [ -d "$m" ] && { datasets+=("$m"); found=1; }; done
  [ "$found" = 1 ] || log "warning: '$p' matches no folder"
}
if [ $# -gt 0 ]; then
  for a in "$@"; do add_pattern "$a"; done
elif [ -n "${EVAL_DATASETS_FILE:-}" ]; then
  [ -r "$EVAL_DATASETS_FILE" ] || die "EVAL_DATASETS_FILE=$EVAL_DATASETS_FILE is not readable"
  while IFS= read -r line || [ -n "$line" ]; do
    line=${line%%#*}
    line=$(printf '%s' "$line" | sed 's/^[[:space:]]*//; s/[[:space:]]*$//')
    [ -n "$line" ] && datasets+=("$line")  # kept even if missing: samfov names it as skipped
  done < "$EVAL_DATASETS_FILE"
elif [ -n "${EVAL_DATASETS_GLOB:-}" ]; then
  add_pattern "$EVAL_DATASETS_GLOB"
else
  die "no datasets: give folders/globs as arguments, EVAL_DATASETS_FILE or EVAL_DATASETS_GLOB"
fi
[ ${#datasets[@]} -gt 0 ] || die "the dataset list is empty"

# The first task submits the merge job (afterany: it runs whatever the tasks' exit codes).
if [ "${EVAL_AUTO_MERGE:-1}" = 1 ] && [ "$SLURM_ARRAY_TASK_ID" = "$MIN" ]; then
  # shellcheck disable=SC2086
  merge_id=$(EVAL_MODE=merge EVAL_SHARDS=$N sbatch --parsable --export=ALL \
    --job-name=samfov-eval-merge --dependency=afterany:"$SLURM_ARRAY_JOB_ID" \
    --output="$OUT/merge-%j.log" ${EVAL_MERGE_SBATCH:-} "$0") ||
    die "could not submit the merge job"
  log "submitted the merge job $merge_id (afterany:$SLURM_ARRAY_JOB_ID), log $OUT/merge-$merge_id.log"
fi

JOBS=${EVAL_JOBS:-${SLURM_CPUS_PER_TASK:-1}}
SHARD_OUT="$OUT/shard-$I"
rm -rf "$SHARD_OUT"  # a stale shard from an earlier campaign would mix into the merge
# sequences/ too: a shard that gets no dataset (more shards than datasets) writes no sequence
# folder, and the merge wants one in every output.
mkdir -p "$SHARD_OUT/sequences" || die "cannot create $SHARD_OUT"
log "shard $I/$N (array job ${SLURM_ARRAY_JOB_ID:-?} task $SLURM_ARRAY_TASK_ID) on $(hostname)," \
    "${#datasets[@]} datasets in the list, --jobs $JOBS, out $SHARD_OUT"
# shellcheck disable=SC2086
set -- "$SAMFOV" eval "${datasets[@]}" --out "$SHARD_OUT" --shard "$I/$N" --jobs "$JOBS" \
  --no-plot ${EVAL_ARGS:-}
log "+ $*"
"$@"
rc=$?
echo "$rc" > "$SHARD_OUT/exit_code"
case "$rc" in
  0) log "shard $I/$N done" ;;
  3) log "note: samfov eval exited 3: this shard skipped some items (listed in" \
         "$SHARD_OUT/summary.json \"skipped\"); its results are complete, exiting 0"
     rc=0 ;;
  *) log "error: samfov eval exited $rc: shard $I/$N failed" ;;
esac
exit "$rc"
