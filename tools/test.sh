#!/usr/bin/env bash
# Installs the dependencies, builds (Release, warnings as errors when SAMFOV_WERROR=ON) and runs
# the whole test suite through ctest. This is the README's second quick-start command.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DSAMFOV_WERROR="${SAMFOV_WERROR:-OFF}"
cmake --build build -j2
ctest --test-dir build --output-on-failure -j2 --timeout 600
