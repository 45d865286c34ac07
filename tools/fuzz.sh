#!/usr/bin/env bash
# tools/fuzz.sh [SECONDS] [TARGET...]: builds the libFuzzer targets of tests/fuzz (clang,
# ASan+UBSan, -DSAMFOV_FUZZ=ON) in their own build folder and runs each for SECONDS (default 60),
# then prints per target the executions, the coverage (cov/ft of libFuzzer's last status line)
# and the crashes found. Crash, timeout (> 1 s) and OOM inputs are written to
# tests/fuzz/regressions/<target>/, which ctest replays: triage each (tests/fuzz/README.md).
#
# Environment: SAMFOV_FUZZ_BUILD (build folder, default build-fuzz), SAMFOV_FUZZ_JOBS (default 2),
# SAMFOV_FUZZ_FORK=1 (libFuzzer's -fork=1 with -ignore_crashes: keeps going after a crash),
# SAMFOV_FUZZ_NO_BUILD=1 (run the programs already built).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-60}"
[ $# -gt 0 ] && shift
build="${SAMFOV_FUZZ_BUILD:-$root/build-fuzz}"
jobs="${SAMFOV_FUZZ_JOBS:-2}"

# ---- the toolchain: clang with libFuzzer's runtime (Debian: clang, libfuzzer-14-dev) ----------
probe_dir="$(mktemp -d)"
trap 'rm -rf "$probe_dir"' EXIT
probe() {
  command -v clang++ >/dev/null &&
    printf 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }\n' \
      >"$probe_dir/probe.cpp" &&
    clang++ -fsanitize=fuzzer,address,undefined "$probe_dir/probe.cpp" -o "$probe_dir/probe" \
      >/dev/null 2>&1
}
if ! probe; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "fuzz.sh: installing clang and libfuzzer-14-dev"
    apt-get install -y --no-install-recommends clang libfuzzer-14-dev >/dev/null
  fi
  if ! probe; then
    echo "fuzz.sh: clang++ cannot link -fsanitize=fuzzer; install: sudo apt-get install clang libfuzzer-14-dev" >&2
    exit 1
  fi
fi

# ---- the targets -------------------------------------------------------------------------------
if [ $# -gt 0 ]; then
  targets=("$@")
else
  targets=()
  for f in "$root"/tests/fuzz/*_fuzz.cpp; do
    t="$(basename "$f" _fuzz.cpp)"
    targets+=("$t")
  done
fi
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
if [ ! -f "$build/CMakeCache.txt" ]; then
  # Only what the targets link is built (no tests, examples or CLI); symbols for the reports.
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_COMPILER=clang++ "${launcher[@]}" -DSAMFOV_FUZZ=ON -DSAMFOV_BUILD_TESTS=OFF \
    -DSAMFOV_BUILD_EXAMPLES=OFF >/dev/null
fi
build_targets=()
for t in "${targets[@]}"; do
  [ -f "$root/tests/fuzz/${t}_fuzz.cpp" ] || { echo "fuzz.sh: no target '$t' (tests/fuzz/${t}_fuzz.cpp)" >&2; exit 1; }
  build_targets+=("fuzz_$t")
done
[ "${SAMFOV_FUZZ_NO_BUILD:-0}" = 1 ] || cmake --build "$build" -j"$jobs" --target "${build_targets[@]}"

# ---- run ---------------------------------------------------------------------------------------
# Decoders honour this cap (pixels) before allocating: a PNG header may claim 2^31 x 2^31.
export OPENCV_IO_MAX_IMAGE_PIXELS=4194304
export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}"
# Third-party leaks only, each justified in the file.
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
fork_args=()
[ "${SAMFOV_FUZZ_FORK:-0}" = 1 ] &&
  fork_args=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
summary=()
status=0
triage=0
for t in "${targets[@]}"; do
  work="$build/fuzz-work/$t"
  found="$root/tests/fuzz/regressions/$t"
  mkdir -p "$work/corpus" "$found"
  before="$(find "$found" -type f | wc -l)"
  dict=()
  [ -f "$root/tests/fuzz/dict/$t.dict" ] && dict=(-dict="$root/tests/fuzz/dict/$t.dict")
  echo "fuzz.sh: $t for ${seconds} s (log: $work/fuzz.log)"
  # New inputs go to the work corpus (first folder); the seeds in git stay as they are.
  set +e
  (cd "$work" && "$build/bin/fuzz_$t" "$work/corpus" "$root/tests/fuzz/corpus/$t" "${dict[@]}" \
    "${fork_args[@]}" -max_total_time="$seconds" -timeout=1 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$found/" >"$work/fuzz.log" 2>&1)
  rc=$?
  set -e
  # A run that never started (no program, a crash in the seeds) has no status lines.
  execs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/fuzz.log" | grep -o '[0-9]*$' |
    tail -1 || true)"
  last="$(grep -E '^#[0-9]+' "$work/fuzz.log" | tail -1 || true)"
  [ -z "$execs" ] && execs="$(sed -E 's/^#([0-9]+).*/\1/' <<<"$last")"
  cov="$(grep -o 'cov: [0-9]*' <<<"$last" | grep -o '[0-9]*' || true)"
  ft="$(grep -o 'ft: [0-9]*' <<<"$last" | grep -o '[0-9]*' || true)"
  crashes=$(($(find "$found" -type f | wc -l) - before))
  if [ "$crashes" -gt 0 ]; then
    status=1
    triage=1
  elif [ "$rc" -ne 0 ]; then
    status=1
    crashes="rc=$rc"  # did not run to the end without leaving an input: see its fuzz.log
  fi
  summary+=("$(printf '%-20s %8s s %12s %8s %8s %8s' "$t" "$seconds" "${execs:-?}" "${cov:-?}" \
    "${ft:-?}" "$crashes")")
done
printf '\n%-20s %10s %12s %8s %8s %8s\n' target time executions cov ft crashes
printf '%s\n' "${summary[@]}"
[ "$triage" -ne 0 ] && echo "fuzz.sh: new inputs in tests/fuzz/regressions/<target>/: triage them (tests/fuzz/README.md)"
exit "$status"
