#!/usr/bin/env bash
# The FoV solver's brute-force campaign: 200 random scenes (CI runs 20), printing how many
# optima are within 0.5 deg of the 0.1 deg brute-force grid, the worst case and the speed-up.
set -euo pipefail
cd "$(dirname "$0")/.."
SCENES="${1:-200}"
cmake --build build -j2 --target test_fov_bruteforce
SAMFOV_FOV_SCENES="$SCENES" build/tests/test_fov_bruteforce
