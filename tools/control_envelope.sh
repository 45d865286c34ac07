#!/usr/bin/env bash
# The controllers' numeric envelope at full size (issue 14): 10^6 random states through both
# controllers in both base modes (plus 2.5e5 on the coaxial mount and the near-singular set),
# the same test ctest runs on a 20000-state sample. Prints one line per controller with the
# status counts; exits non-zero on any non-finite or over-limit command, an undocumented status,
# a non-finite input without the safe command, or an allocation.
#   tools/control_envelope.sh [STATES] [BUILD_DIR]
set -euo pipefail
states="${1:-1000000}"
build="${2:-build}"
bin="$build/tests/test_control_envelope"
if [ ! -x "$bin" ]; then
  echo "control_envelope: $bin not built (cmake --build $build --target test_control_envelope)" >&2
  exit 2
fi
start=$(date +%s)
SAMFOV_ENVELOPE_STATES="$states" "$bin" --gtest_brief=1 | grep -E "^envelope|FAILED|PASSED"
echo "control_envelope: $states states in $(( $(date +%s) - start )) s"
