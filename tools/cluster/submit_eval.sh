#!/bin/bash
# tools/cluster/submit_eval.sh: submit a `samfov eval` campaign to Slurm: the array job of
# tools/cluster/eval_array.sbatch (one task per shard) and the merge job after it
# (--dependency=afterany:<array job>). Prints both job ids; with --wait, waits for the merge
# and exits with its exit code.
#
#   tools/cluster/submit_eval.sh [--wait] [DATASET_OR_GLOB...]
#
#   SHARDS=8 CPUS=4 OUT=/scratch/campaign SAMFOV=build/bin/samfov \
#     tools/cluster/submit_eval.sh '/data/recordings/*'
#   SHARDS=8 OUT=/scratch/campaign DATASETS_FILE=datasets.txt tools/cluster/submit_eval.sh --wait
#
# Variables:
#   OUT            output folder (required): OUT/shard-I, OUT/merged, OUT/logs/*.log,
#                  OUT/datasets.txt (the resolved list every shard reads)
#   SHARDS         array tasks = shards (default 4)
#   CPUS           --cpus-per-task of each shard, also its `samfov eval --jobs` (default 1)
#   SAMFOV         samfov binary (default: build/bin/samfov of this checkout, else PATH)
#   DATASETS_FILE  one dataset folder per line (used when no DATASET argument is given)
#   DATASETS_GLOB  a glob of dataset folders (used when neither arguments nor DATASETS_FILE)
#   EVAL_ARGS      more `samfov eval` options for the shards (e.g. "--fov-every 5")
#   EVAL_PLOT      1 (default) plots in the merge, 0 --no-plot
#   EVAL_MERGE_PARTIAL  1: merge the finished shards even if one failed (default 0: fail)
#   SBATCH_ARGS    more sbatch options for both jobs (e.g. "--partition=cpu --time=02:00:00");
#                  sbatch's own SBATCH_* environment variables work too
# Relative paths (arguments, DATASETS_FILE lines) are taken from the current directory and made
# absolute here, so the jobs see the same files from any node
# (OUT and the datasets must be on a filesystem every node mounts).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
wait_flag=0
args=()
for a in "$@"; do
  case "$a" in
    --wait) wait_flag=1 ;;
    -h|--help) sed -n '2,/^set -e/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) args+=("$a") ;;
  esac
done

: "${OUT:?set OUT=/path/to/output}"
SHARDS=${SHARDS:-4}
CPUS=${CPUS:-1}
if [ -z "${SAMFOV:-}" ]; then
  if [ -x "$repo/build/bin/samfov" ]; then SAMFOV=$repo/build/bin/samfov
  else SAMFOV=$(command -v samfov || true); fi
fi
if [ -z "$SAMFOV" ] || [ ! -x "$SAMFOV" ]; then
  echo "submit_eval.sh: samfov not found: set SAMFOV" >&2
  exit 1
fi
case "$SHARDS" in ''|*[!0-9]*|0) echo "submit_eval.sh: SHARDS must be >= 1" >&2; exit 1 ;; esac
command -v sbatch >/dev/null || { echo "submit_eval.sh: sbatch not found (no Slurm here?)" >&2; exit 1; }

abspath() { case "$1" in /*) printf '%s\n' "$1" ;; *) printf '%s\n' "$PWD/$1" ;; esac; }
SAMFOV=$(abspath "$SAMFOV")
OUT=$(abspath "${OUT%/}")
mkdir -p "$OUT/logs"

# Resolve the dataset list once, so every shard reads the very same list.
list="$OUT/datasets.txt"
: > "$list"
add() {
  local p=$1 m found=0
  if [ -d "$p" ]; then abspath "$p" >> "$list"; return; fi
  for m in $p; do [ -d "$m" ] && { abspath "$m" >> "$list"; found=1; }; done
  [ "$found" = 1 ] || echo "submit_eval.sh: warning: '$p' matches no folder" >&2
}
if [ ${#args[@]} -gt 0 ]; then
  for a in "${args[@]}"; do add "$a"; done
elif [ -n "${DATASETS_FILE:-}" ]; then
  while IFS= read -r line || [ -n "$line" ]; do
    line=${line%%#*}
    line=$(printf '%s' "$line" | sed 's/^[[:space:]]*//; s/[[:space:]]*$//')
    [ -n "$line" ] || continue
    # A listed folder is kept even if it is missing: samfov eval names it as skipped.
    abspath "$line" >> "$list"
  done < "$DATASETS_FILE"
elif [ -n "${DATASETS_GLOB:-}" ]; then
  add "$DATASETS_GLOB"
else
  echo "submit_eval.sh: no datasets: give folders/globs, DATASETS_FILE or DATASETS_GLOB" >&2
  exit 1
fi
n=$(wc -l < "$list")
[ "$n" -gt 0 ] || { echo "submit_eval.sh: the dataset list is empty" >&2; exit 1; }
[ "$SHARDS" -le "$n" ] || echo "submit_eval.sh: note: $SHARDS shards for $n datasets: some shards get none" >&2

rm -f "$OUT/merged/exit_code"  # --wait reads the new one
export SAMFOV EVAL_OUT="$OUT" EVAL_DATASETS_FILE="$list" EVAL_AUTO_MERGE=0
export EVAL_ARGS="${EVAL_ARGS:-}" EVAL_PLOT="${EVAL_PLOT:-1}" EVAL_MERGE_PARTIAL="${EVAL_MERGE_PARTIAL:-0}"
unset EVAL_DATASETS_GLOB EVAL_MODE EVAL_SHARDS
# shellcheck disable=SC2086
array_id=$(sbatch --parsable --array="1-$SHARDS" --cpus-per-task="$CPUS" \
  --chdir="$OUT" --output="$OUT/logs/shard-%a.log" --export=ALL ${SBATCH_ARGS:-} \
  "$here/eval_array.sbatch")
array_id=${array_id%%;*}
# shellcheck disable=SC2086
merge_id=$(EVAL_MODE=merge EVAL_SHARDS=$SHARDS sbatch --parsable --job-name=samfov-eval-merge \
  --dependency="afterany:$array_id" --chdir="$OUT" --output="$OUT/logs/merge.log" \
  --export=ALL ${SBATCH_ARGS:-} "$here/eval_array.sbatch")
merge_id=${merge_id%%;*}
echo "submitted: array job $array_id ($SHARDS shards x $CPUS cpus, $n datasets in $list)," \
     "merge job $merge_id (afterany:$array_id)"
echo "logs: $OUT/logs/shard-<I>.log, $OUT/logs/merge.log; result: $OUT/merged/report.md"
echo "$array_id" > "$OUT/array_job_id"
echo "$merge_id" > "$OUT/merge_job_id"

if [ "$wait_flag" = 1 ]; then
  # squeue until neither job is known any more (works without accounting/sacct).
  while squeue -h -j "$array_id,$merge_id" 2>/dev/null | grep -q .; do sleep 2; done
  rc=$(cat "$OUT/merged/exit_code" 2>/dev/null || echo 1)
  [ "$rc" = 3 ] && rc=0
  echo "merge job $merge_id finished: exit $rc"
  exit "$rc"
fi
