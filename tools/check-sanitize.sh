#!/usr/bin/env bash
# tools/check-sanitize.sh [--thread] [-- CTEST_ARGS...]
#
# Default (ASan + UBSan): configures and builds samfov with -DSAMFOV_SANITIZE=ON (gcc,
# RelWithDebInfo at -O1 -g1 for symbolised reports) and runs the whole ctest suite under it.
# --thread (ThreadSanitizer): builds with -DSAMFOV_SANITIZE_THREAD=ON only what the threaded code
# needs (the CLI and the tests of the detector's threads, eval's --jobs and decode-ahead, the
# operator's server and the teleop loop's camera thread) and runs those tests, then
# `samfov detect --threads 4` and `samfov eval --jobs 2` directly.
#
# Every sanitizer report is written to <build>/sanitizer-logs/ (log_path), so that a report from a
# CLI child process whose stderr a test captures, or whose exit code a test expects to be
# non-zero, is not lost; the script lists every report and fails if there is one or if a test
# failed. Timeouts of the build's tests are multiplied by SAMFOV_SANITIZE_TIMEOUT_FACTOR (default
# 4): sanitized code runs 2-5x slower, and nothing is skipped for being slow.
#
# Environment: SAMFOV_SANITIZE_BUILD (build folder; default build-asan or build-tsan next to the
# source tree's build/), SAMFOV_SANITIZE_JOBS (build and ctest jobs, default 2),
# SAMFOV_SANITIZE_TIMEOUT_FACTOR (default 4), SAMFOV_SANITIZE_NO_BUILD=1 (test what is built),
# SAMFOV_SANITIZE_TARGETS="t1 t2 ..." (build only these targets; then select their tests with
# ctest arguments, e.g. -- -E '_NOT_BUILT$|^install_consumer$').
# Extra arguments after `--` go to ctest (e.g. -L unit, -R Eval).
# Exit 0: clean; 1: a test failed or a sanitizer reported something.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
mode=address
ctest_extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --thread) mode=thread ;;
    --) shift; ctest_extra=("$@"); break ;;
    -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;;
    *) echo "check-sanitize.sh: unknown argument '$1' (see --help)" >&2; exit 1 ;;
  esac
  shift
done
jobs="${SAMFOV_SANITIZE_JOBS:-2}"
factor="${SAMFOV_SANITIZE_TIMEOUT_FACTOR:-4}"
supp="$root/tools/sanitizers"
if [ "$mode" = address ]; then
  build="${SAMFOV_SANITIZE_BUILD:-$root/build-asan}"
  cmake_opts=(-DSAMFOV_SANITIZE=ON -DSAMFOV_SANITIZE_THREAD=OFF)
  build_targets=()  # everything
else
  build="${SAMFOV_SANITIZE_BUILD:-$root/build-tsan}"
  cmake_opts=(-DSAMFOV_SANITIZE_THREAD=ON -DSAMFOV_SANITIZE=OFF)
  build_targets=(--target samfov test_eval test_perception_apriltag test_perception_cli
    test_operator_server test_teleop_realtime)
fi
if [ -n "${SAMFOV_SANITIZE_TARGETS:-}" ]; then
  read -r -a targets <<<"$SAMFOV_SANITIZE_TARGETS"
  build_targets=(--target "${targets[@]}")
fi
logs="$build/sanitizer-logs"

# ---- build -------------------------------------------------------------------------------------
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
t0=$(date +%s)
if [ "${SAMFOV_SANITIZE_NO_BUILD:-0}" != 1 ]; then
  # -O1 -g1: file:line in the reports, at less compile time than -O2 -g (the machine is small).
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${launcher[@]}" \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" "${cmake_opts[@]}" >/dev/null
  cmake --build "$build" -j"$jobs" "${build_targets[@]}"
fi
t1=$(date +%s)

# ---- timeouts: every TIMEOUT of the generated ctest files times $factor (once per generation) ----
marker="# check-sanitize.sh: timeouts scaled"
find "$build" \( -name CTestTestfile.cmake -o -name '*_tests.cmake' \) -print0 |
  while IFS= read -r -d '' f; do
    grep -qF "$marker" "$f" && continue
    perl -0pi -e "s/\\bTIMEOUT (\"?)(\\d+)(\"?)/'TIMEOUT '.\$1.(\$2*$factor).\$3/ge" "$f"
    printf '%s x%s\n' "$marker" "$factor" >>"$f"
  done

# ---- sanitizer options ---------------------------------------------------------------------------
rm -rf "$logs"
mkdir -p "$logs"
common="print_stacktrace=1:halt_on_error=1"
export UBSAN_OPTIONS="$common:report_error_type=1:log_path=$logs/ubsan"
if [ "$mode" = address ]; then
  # exitcode 86: a report is never mistaken for the exit 1 that bad-input tests expect.
  export ASAN_OPTIONS="$common:detect_leaks=1:exitcode=86:check_initialization_order=1:strict_init_order=1:detect_stack_use_after_return=0:log_path=$logs/asan"
  export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0:exitcode=86"
  export UBSAN_OPTIONS="$UBSAN_OPTIONS:exitcode=86"
else
  # halt_on_error=0: collect every race of a run (exit code 66 at the end if there was one).
  export TSAN_OPTIONS="halt_on_error=0:second_deadlock_stack=1:history_size=4:exitcode=66:suppressions=$supp/tsan.supp:log_path=$logs/tsan"
fi

# ---- tests ---------------------------------------------------------------------------------------
# Timing tests (the teleop loop's period) check their bounds only without a sanitizer.
export SAMFOV_UNDER_SANITIZER=1
ctest_args=(--test-dir "$build" --output-on-failure -j"$jobs" --timeout $((600 * factor)))
if [ "$mode" = thread ] && [ ${#ctest_extra[@]} -eq 0 ]; then
  # The tests of the built targets (test_eval, test_perception_apriltag, test_perception_cli,
  # test_operator_server, test_teleop_realtime).
  ctest_extra=(-R '^((Eval|EvalCli|AprilTagSynthetic|AprilTagRealData|PerceptionBadInput|CliDetect|CliDetectUrdf|OperatorServer|ServerTest)\.|teleop_realtime$)')
fi
set +e
ctest "${ctest_args[@]}" "${ctest_extra[@]}" 2>&1 | tee "$build/check-sanitize-ctest.log"
ctest_rc=${PIPESTATUS[0]}
extra_rc=0
if [ "$mode" = thread ]; then
  # The threaded paths no test drives with more than one thread: the detector's worker pool.
  work="$build/check-sanitize-work"
  rm -rf "$work" && mkdir -p "$work"
  echo "== samfov detect --threads 4 (third_party/visp-apriltag, recordings/yaw_reveal cam0)"
  "$build/bin/samfov" detect --threads 4 --json "$root"/datasets/third_party/visp-apriltag/*.png \
    "$root"/datasets/recordings/yaw_reveal/cam0/data/*.png >"$work/detect.jsonl" || extra_rc=1
  echo "== samfov eval --jobs 2 (yaw_reveal twice)"
  mkdir -p "$work/seqs" && cp -r "$root/datasets/recordings/yaw_reveal" "$work/seqs/a" &&
    cp -r "$root/datasets/recordings/yaw_reveal" "$work/seqs/b"
  "$build/bin/samfov" eval "$work/seqs/a" "$work/seqs/b" --jobs 2 --out "$work/eval" --no-plot \
    --quiet || extra_rc=1
fi
set -e
t2=$(date +%s)

# ---- report --------------------------------------------------------------------------------------
shopt -s nullglob
reports=("$logs"/*)
echo
echo "check-sanitize.sh ($mode): build $((t1 - t0)) s, tests $((t2 - t1)) s, ctest exit $ctest_rc"
if [ ${#reports[@]} -gt 0 ]; then
  echo "${#reports[@]} sanitizer report(s) in $logs:"
  for r in "${reports[@]}"; do
    echo "---- $r"
    grep -m1 -E 'ERROR: |WARNING: ThreadSanitizer|runtime error:' "$r" || head -3 "$r"
    grep -m1 -E 'SUMMARY:' "$r" || true
  done
fi
if [ "$ctest_rc" != 0 ] || [ "$extra_rc" != 0 ] || [ ${#reports[@]} -gt 0 ]; then
  echo "check-sanitize.sh: FAILED (see above and $build/check-sanitize-ctest.log)"
  exit 1
fi
echo "check-sanitize.sh: clean"
