#!/usr/bin/env bash
# The soak (issue 14): the default peg-in-hole mission in a loop in one process for SIM_HOURS of
# simulated time (default 1), each run with a new seed and start yaw and random sensor and camera
# faults; one row per mission in OUT (default runs/soak/soak.csv) with its result, the tracker's
# errors and the resident size. About 2 wall seconds per simulated second on 2 cores.
#   tools/soak.sh [SIM_HOURS] [OUT] [BUILD_DIR]
set -euo pipefail
hours="${1:-1}"
out="${2:-runs/soak/soak.csv}"
build="${3:-build}"
bin="$build/bin/samfov_soak"
if [ ! -x "$bin" ]; then
  echo "soak: $bin not built (cmake --build $build --target samfov_soak)" >&2
  exit 2
fi
mkdir -p "$(dirname "$out")"
"$bin" datasets/missions/peg_in_hole.yaml --sim-hours "$hours" --out "$out"
