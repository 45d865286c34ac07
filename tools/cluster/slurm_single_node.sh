#!/bin/bash
# tools/cluster/slurm_single_node.sh: a single-node Slurm on this machine (Debian's slurm-wlm
# and munge), and tools/cluster/eval_array.sbatch run on it for real on copies of the shipped
# recording datasets/recordings/yaw_reveal: 4 sequences, 2 shards, merged, and the merge
# checked against one unsharded local `samfov eval`.
#
#   sudo tools/cluster/slurm_single_node.sh            # install, start, run the demo, check
#   tools/cluster/slurm_single_node.sh --start-only    # only install and start the daemons
#   tools/cluster/slurm_single_node.sh --stop          # shut slurmctld, slurmd and munged down
#
# Needs root (apt-get, /etc/slurm, /var/spool/slurm*, the daemons). Safe to run twice: a daemon
# that already runs is kept (restarted only when the slurm.conf written here changed); the demo
# folder is made anew. Without systemd (this VM's PID 1 is not systemd) the daemons are started
# directly; they write pid files under /run/munge and /run/slurm and logs under /var/log/slurm.
# It will not overwrite an /etc/slurm/slurm.conf that it did not write (FORCE=1 does).
#
# Variables:
#   SAMFOV   samfov binary (default: build/bin/samfov of this checkout)
#   WORK     demo folder, made anew (default /tmp/samfov-slurm-demo)
#   SHARDS   array tasks (default 2);  CPUS: cpus per task = --jobs (default 1)
#   FORCE    1: overwrite a foreign /etc/slurm/slurm.conf
# Exit: 0 when both submission paths (submit_eval.sh, and sbatch of eval_array.sbatch with its
# self-submitted merge) ran and their merged summary.json equals the unsharded run's (without
# "timing"); 1 otherwise.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
SAMFOV=${SAMFOV:-$repo/build/bin/samfov}
WORK=${WORK:-/tmp/samfov-slurm-demo}
SHARDS=${SHARDS:-2}
CPUS=${CPUS:-1}
CONF=/etc/slurm/slurm.conf
MARKER="# written by samfov tools/cluster/slurm_single_node.sh"
MUNGE_PID=/run/munge/munged.pid
CTLD_PID=/run/slurm/slurmctld.pid
SLURMD_PID=/run/slurm/slurmd.pid
LOGDIR=/var/log/slurm

say() { printf '\n==> %s\n' "$*"; }
die() { printf 'slurm_single_node.sh: error: %s\n' "$*" >&2; exit 1; }

# alive PIDFILE NAME: the pid in PIDFILE runs and is NAME (not a recycled pid).
alive() {
  local pid
  pid=$(cat "$1" 2>/dev/null) || return 1
  [ -n "$pid" ] && [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$2" ]
}

# running PID NAME: the process PID still runs and is NAME (daemons remove their pid files
# before they are gone, so the stop waits on the pid itself).
running() { [ -n "$1" ] && [ "$(cat "/proc/$1/comm" 2>/dev/null)" = "$2" ]; }

# wait_gone PID NAME [SIGNAL]: optionally signal that one process, wait up to 20 s for it to end.
wait_gone() {
  running "$1" "$2" || return 0
  [ -n "${3:-}" ] && kill "-$3" "$1" 2>/dev/null
  for _ in $(seq 1 40); do running "$1" "$2" || return 0; sleep 0.5; done
  echo "  $2 ($1) still runs after 20 s" >&2
  return 1
}

# stop_slurm: scontrol shutdown (slurmctld and every slurmd), SIGTERM what is left.
stop_slurm() {
  local ctld="" slurmd=""
  alive "$CTLD_PID" slurmctld && ctld=$(cat "$CTLD_PID")
  alive "$SLURMD_PID" slurmd && slurmd=$(cat "$SLURMD_PID")
  [ -n "$ctld" ] && scontrol shutdown >/dev/null 2>&1
  wait_gone "$slurmd" slurmd || wait_gone "$slurmd" slurmd TERM
  wait_gone "$ctld" slurmctld || wait_gone "$ctld" slurmctld TERM
}

stop_all() {
  say "stopping Slurm and munge"
  local munge=""
  alive "$MUNGE_PID" munged && munge=$(cat "$MUNGE_PID")
  stop_slurm
  wait_gone "$munge" munged TERM
  local name
  for name in slurmd slurmctld munged; do
    if pgrep -x "$name" >/dev/null; then echo "  $name: still running (pid $(pgrep -x "$name" | xargs))"
    else echo "  $name: stopped"; fi
  done
}

install_packages() {
  if command -v slurmctld >/dev/null && command -v slurmd >/dev/null &&
     command -v sbatch >/dev/null && command -v munged >/dev/null; then
    echo "  installed: slurm-wlm $(dpkg-query -W -f='${Version}' slurm-wlm 2>/dev/null)," \
         "munge $(dpkg-query -W -f='${Version}' munge 2>/dev/null)"
    return
  fi
  say "apt-get install -y slurm-wlm munge"
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y -q slurm-wlm munge >/dev/null ||
    { apt-get update -q >/dev/null && apt-get install -y -q slurm-wlm munge >/dev/null; } ||
    die "apt-get install slurm-wlm munge failed"
}

write_conf() {
  local cpus mem tmp
  cpus=$(nproc)
  mem=$(slurmd -C 2>/dev/null | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')
  mem=${mem:-$(awk '/MemTotal/ {print int($2/1024)}' /proc/meminfo)}
  mem=$((mem > 1024 ? mem - 512 : mem))  # a margin, or slurmd's own count drains the node
  tmp=$(mktemp)
  cat > "$tmp" <<EOF
$MARKER
# A single-node cluster on localhost for the samfov eval array job; see tools/cluster/README.md.
ClusterName=samfov
SlurmctldHost=localhost
SlurmUser=slurm
AuthType=auth/munge
CredType=cred/munge
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=$CTLD_PID
SlurmdPidFile=$SLURMD_PID
SlurmctldLogFile=$LOGDIR/slurmctld.log
SlurmdLogFile=$LOGDIR/slurmd.log
# No cgroups and no systemd here: track processes through /proc, bind no tasks.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
# No slurmdbd: job records go to a text file (sacct needs slurmdbd; use scontrol/squeue).
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/filetxt
JobCompLoc=$LOGDIR/jobcomp.log
# A node that was down comes back by itself when its slurmd registers.
ReturnToService=2
SlurmctldTimeout=60
SlurmdTimeout=60
InactiveLimit=0
MinJobAge=600
KillWait=10
Waittime=0
NodeName=localhost NodeHostname=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
  if [ -f "$CONF" ] && ! grep -qxF "$MARKER" "$CONF" && [ "${FORCE:-0}" != 1 ]; then
    rm -f "$tmp"
    die "$CONF exists and was not written by this script; move it away or set FORCE=1"
  fi
  if [ -f "$CONF" ] && cmp -s "$tmp" "$CONF"; then
    rm -f "$tmp"
    echo "  $CONF unchanged (NodeName=localhost CPUs=$cpus RealMemory=$mem)"
    return 1
  fi
  mkdir -p /etc/slurm
  install -m 0644 "$tmp" "$CONF"
  rm -f "$tmp"
  echo "  wrote $CONF (NodeName=localhost CPUs=$cpus RealMemory=$mem)"
  return 0
}

start_all() {
  install_packages
  say "munge"
  mkdir -p /etc/munge /run/munge /var/lib/munge /var/log/munge
  chown munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge
  chmod 0700 /etc/munge /var/log/munge
  chmod 0755 /run/munge
  if [ ! -s /etc/munge/munge.key ]; then
    if command -v mungekey >/dev/null; then mungekey --create --keyfile=/etc/munge/munge.key
    else dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none; fi
    echo "  created /etc/munge/munge.key"
  fi
  chown munge:munge /etc/munge/munge.key
  chmod 0400 /etc/munge/munge.key
  if alive "$MUNGE_PID" munged; then
    echo "  munged runs (pid $(cat "$MUNGE_PID"))"
  else
    runuser -u munge -- /usr/sbin/munged
    sleep 0.5
    alive "$MUNGE_PID" munged || die "munged did not start (see /var/log/munge/munged.log)"
    echo "  started munged (pid $(cat "$MUNGE_PID"))"
  fi
  munge -n | unmunge >/dev/null || die "munge credential round trip failed"
  echo "  munge -n | unmunge: ok"

  say "slurm.conf"
  local changed=0
  write_conf && changed=1
  mkdir -p /var/spool/slurmctld /var/spool/slurmd /run/slurm "$LOGDIR"
  chown slurm:slurm /var/spool/slurmctld "$LOGDIR" /run/slurm
  chmod 0755 /var/spool/slurmctld /var/spool/slurmd "$LOGDIR"
  if [ "$changed" = 1 ] && { alive "$CTLD_PID" slurmctld || alive "$SLURMD_PID" slurmd; }; then
    echo "  the configuration changed: restarting slurmctld and slurmd"
    stop_slurm
  fi

  say "slurmctld and slurmd"
  if alive "$CTLD_PID" slurmctld; then
    echo "  slurmctld runs (pid $(cat "$CTLD_PID"))"
  else
    slurmctld || die "slurmctld did not start (see $LOGDIR/slurmctld.log)"
    for _ in $(seq 1 20); do alive "$CTLD_PID" slurmctld && break; sleep 0.5; done
    alive "$CTLD_PID" slurmctld || die "slurmctld exited (tail $LOGDIR/slurmctld.log: $(tail -3 "$LOGDIR/slurmctld.log" 2>/dev/null))"
    echo "  started slurmctld (pid $(cat "$CTLD_PID"))"
  fi
  if alive "$SLURMD_PID" slurmd; then
    echo "  slurmd runs (pid $(cat "$SLURMD_PID"))"
  else
    # This machine's hostname is not "localhost": name the node explicitly.
    slurmd -N localhost || die "slurmd did not start (see $LOGDIR/slurmd.log)"
    for _ in $(seq 1 20); do alive "$SLURMD_PID" slurmd && break; sleep 0.5; done
    alive "$SLURMD_PID" slurmd || die "slurmd exited (tail $LOGDIR/slurmd.log: $(tail -3 "$LOGDIR/slurmd.log" 2>/dev/null))"
    echo "  started slurmd (pid $(cat "$SLURMD_PID"))"
  fi

  say "waiting for the node to be idle"
  local state=""
  for i in $(seq 1 60); do
    state=$(sinfo -h -n localhost -o '%t' 2>/dev/null | head -1 || true)
    case "$state" in
      idle|mix|alloc) break ;;
      down*|drain*|drng*|fail*)
        if [ "$i" = 5 ]; then scontrol update NodeName=localhost State=RESUME 2>/dev/null || true; fi ;;
    esac
    sleep 1
  done
  sinfo
  case "$state" in idle|mix|alloc) ;; *) die "node localhost is '$state', not idle (see $LOGDIR/slurmd.log, scontrol show node localhost)" ;; esac
}

# subset SRC DST AWK_CONDITION [DROP]: a copy of the recording with the camera frames whose
# 1-based row number r satisfies the condition; DROP=1 also deletes the PNG of the first kept
# cam0 row, still listed in data.csv (samfov eval reports it as skipped and exits 3).
subset() {
  local src=$1 dst=$2 cond=$3 drop=${4:-0} cam
  mkdir -p "$dst"
  cp -r "$src/groundtruth" "$src/joints" "$dst/"
  for cam in "$src"/cam*; do
    cam=$(basename "$cam")
    mkdir -p "$dst/$cam/data"
    cp "$src/$cam/sensor.yaml" "$dst/$cam/"
    awk -v n="$(($(grep -vc '^#' "$src/$cam/data.csv")))" \
      "NR == 1 && /^#/ {print; next} {r++; if ($cond) print}" "$src/$cam/data.csv" > "$dst/$cam/data.csv"
    grep -v '^#' "$dst/$cam/data.csv" | cut -d, -f2 | tr -d '\r' |
      while read -r f; do cp "$src/$cam/data/$f" "$dst/$cam/data/"; done
  done
  if [ "$drop" = 1 ]; then
    rm -f "$dst/cam0/data/$(grep -v '^#' "$dst/cam0/data.csv" | head -1 | cut -d, -f2 | tr -d '\r')"
  fi
  echo "  $(basename "$dst"): $(cat "$dst"/cam*/data.csv | grep -vc '^#') camera frames listed, $(find "$dst" -name '*.png' | wc -l) images"
}

# job_table ID...: the jobs' records from jobcomp/filetxt (accounting without slurmdbd), one
# line per job or array task.
job_table() {
  local id
  printf '  %-6s %-9s %-18s %-10s %-8s %s\n' JobId Array Name State ExitCode NodeList
  for id in "$@"; do
    grep -E "(^| )(JobId|ArrayJobId)=$id " "$LOGDIR/jobcomp.log" 2>/dev/null |
      awk '{ delete f; for (i = 1; i <= NF; ++i) { k = $i; sub(/=.*/, "", k); v = $i;
                 sub(/^[^=]*=/, "", v); f[k] = v }
             a = ("ArrayJobId" in f) ? f["ArrayJobId"] "_" f["ArrayTaskId"] : "-";
             printf "  %-6s %-9s %-18s %-10s %-8s %s\n", f["JobId"], a, f["Name"], f["JobState"],
                    f["ExitCode"], f["NodeList"] }' | sort -V -k2,2
  done
}

# same_results A B: summary.json without "timing", report.md without its Timing section and the
# per-sequence files (timing columns dropped) of two eval outputs are identical.
same_results() {
  python3 - "$1" "$2" <<'EOF'
import csv, io, json, os, sys
a, b = sys.argv[1], sys.argv[2]
def strip(x):
    if isinstance(x, dict): return {k: strip(v) for k, v in x.items() if k != "timing"}
    if isinstance(x, list): return [strip(v) for v in x]
    return x
def summary(d): return strip(json.load(open(os.path.join(d, "summary.json"))))
def report(d): return open(os.path.join(d, "report.md")).read().split("\n## Timing")[0]
def seqfile(d, s, f):
    p = os.path.join(d, "sequences", s, f)
    if f.endswith(".json"): return strip(json.load(open(p)))
    rows = list(csv.reader(open(p)))
    keep = [i for i, h in enumerate(rows[0]) if not h.endswith("[ms]")]
    return [[r[i] for i in keep if i < len(r)] for r in rows]
bad = []
if summary(a) != summary(b): bad.append("summary.json")
if report(a) != report(b): bad.append("report.md")
sa, sb = sorted(os.listdir(os.path.join(a, "sequences"))), sorted(os.listdir(os.path.join(b, "sequences")))
if sa != sb: bad.append("sequence folders %s vs %s" % (sa, sb))
else:
    for s in sa:
        for f in ("frames.csv", "tags.csv", "features.csv", "sequence.json"):
            if seqfile(a, s, f) != seqfile(b, s, f): bad.append(s + "/" + f)
n = len(json.load(open(os.path.join(a, "summary.json")))["sequences"])
if bad:
    print("  DIFFERENT: " + ", ".join(bad)); sys.exit(1)
print("  identical: summary.json without \"timing\", report.md without its Timing section, "
      "and %d sequences' frames/tags/features.csv (timing columns dropped) and sequence.json" % n)
EOF
}

demo() {
  [ -x "$SAMFOV" ] || die "samfov binary not found at $SAMFOV (set SAMFOV)"
  local src=$repo/datasets/recordings/yaw_reveal
  [ -d "$src" ] || die "$src is missing"
  say "demo datasets in $WORK/datasets (copies of datasets/recordings/yaw_reveal)"
  rm -rf "$WORK"
  mkdir -p "$WORK/datasets"
  subset "$src" "$WORK/datasets/yaw_full" "1"
  subset "$src" "$WORK/datasets/yaw_first6" "r <= 6"
  subset "$src" "$WORK/datasets/yaw_last7" "r > n - 7"
  subset "$src" "$WORK/datasets/yaw_odd_missing" "r % 2 == 1" 1
  find "$WORK/datasets" -mindepth 1 -maxdepth 1 -type d | sort > "$WORK/datasets.txt"

  # 1. The wrapper: array + merge (afterany), dataset list from a file, waited for.
  say "submit_eval.sh --wait (SHARDS=$SHARDS CPUS=$CPUS, DATASETS_FILE=$WORK/datasets.txt)"
  local rc=0
  OUT=$WORK/out SHARDS=$SHARDS CPUS=$CPUS SAMFOV=$SAMFOV DATASETS_FILE=$WORK/datasets.txt \
    EVAL_PLOT=0 timeout 600 "$here/submit_eval.sh" --wait || rc=$?
  echo "  submit_eval.sh exit code: $rc"
  local array_id merge_id
  array_id=$(cat "$WORK/out/array_job_id")
  merge_id=$(cat "$WORK/out/merge_job_id")
  sleep 1
  job_table "$array_id" "$merge_id"
  local i
  for i in $(seq 1 "$SHARDS"); do
    say "shard log $WORK/out/logs/shard-$i.log"
    cat "$WORK/out/logs/shard-$i.log"
  done
  say "merge log $WORK/out/logs/merge.log"
  cat "$WORK/out/logs/merge.log"

  # 2. The sbatch script alone, a glob argument; its first task submits the merge itself.
  say "sbatch --wait --array=1-$SHARDS eval_array.sbatch '$WORK/datasets/*' (self-submitted merge)"
  mkdir -p "$WORK/out-direct"
  local rc2=0 direct_id merge2_id=""
  direct_id=$(cd "$WORK/out-direct" && EVAL_OUT=$WORK/out-direct SAMFOV=$SAMFOV EVAL_PLOT=0 \
    timeout 600 sbatch --parsable --wait --array="1-$SHARDS" --cpus-per-task="$CPUS" \
    --output="$WORK/out-direct/slurm-%A_%a.out" "$here/eval_array.sbatch" "$WORK/datasets/*") || rc2=$?
  direct_id=${direct_id%%;*}
  echo "  array job $direct_id: sbatch --wait exit code $rc2"
  merge2_id=$(sed -n 's/.*submitted the merge job \([0-9]*\).*/\1/p' "$WORK"/out-direct/slurm-*_1.out | head -1)
  if [ -n "$merge2_id" ]; then
    for _ in $(seq 1 300); do squeue -h -j "$merge2_id" 2>/dev/null | grep -q . || break; sleep 1; done
  fi
  sleep 1
  job_table "$direct_id" ${merge2_id:+"$merge2_id"}
  say "merge log $WORK/out-direct/merge-$merge2_id.log"
  cat "$WORK/out-direct/merge-$merge2_id.log" 2>/dev/null || echo "  (no merge log)"

  say "merged report: campaign table ($WORK/out/merged/report.md)"
  [ -f "$WORK/out/merged/report.md" ] || die "no merged report"
  sed -n '/^## Campaign/,/^## Sequences/p' "$WORK/out/merged/report.md" | grep '^|'
  echo
  sed -n '/^## Skipped/,/^## Timing/p' "$WORK/out/merged/report.md" | sed '$d'

  say "unsharded local run: samfov eval (4 datasets) --out $WORK/local --no-plot --jobs 2"
  local rc3=0
  mapfile -t all < "$WORK/datasets.txt"
  "$SAMFOV" eval "${all[@]}" --out "$WORK/local" --no-plot --jobs 2 --quiet || rc3=$?
  echo "  samfov eval exit code: $rc3 (3: something skipped, as planted)"

  say "merged (submit_eval.sh) vs unsharded"
  local ok=0
  same_results "$WORK/out/merged" "$WORK/local" || ok=1
  say "merged (sbatch eval_array.sbatch alone) vs unsharded"
  same_results "$WORK/out-direct/merged" "$WORK/local" || ok=1
  if command -v jq >/dev/null; then
    say "jq: summary.json without .timing"
    if diff <(jq -S 'del(.timing)' "$WORK/out/merged/summary.json") \
            <(jq -S 'del(.timing)' "$WORK/local/summary.json") >/dev/null; then
      echo "  jq -S 'del(.timing)': merged == unsharded ($(jq '.sequences | length' "$WORK/local/summary.json") sequences, $(jq '[.sequences[].frames_evaluated] | add' "$WORK/local/summary.json") frames, skipped: $(jq -c '.skipped_by_reason' "$WORK/local/summary.json"))"
    else
      echo "  jq -S 'del(.timing)': DIFFERENT"; ok=1
    fi
  fi
  [ "$rc" = 0 ] && [ "$rc2" = 0 ] || ok=1
  say "result: $([ "$ok" = 0 ] && echo "OK: sharded on Slurm and merged == unsharded" || echo FAILED)"
  echo "  (the daemons keep running; stop them with $0 --stop)"
  return "$ok"
}

[ "$(id -u)" = 0 ] || die "run as root (apt-get, /etc/slurm, the daemons)"
case "${1:-}" in
  --stop) stop_all ;;
  --start-only) start_all ;;
  "") start_all; demo ;;
  -h|--help) sed -n '2,/^set -e/p' "$0" | sed '$d; s/^# \{0,1\}//' ;;
  *) die "unknown option '$1' (--stop, --start-only, --help)" ;;
esac
