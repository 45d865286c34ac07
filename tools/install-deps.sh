#!/usr/bin/env bash
# The one list of system packages samfov needs (Debian 12). Idempotent: re-running
# installs nothing new. Run as root, or with sudo available.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config clang-format
  # perception, optimisation and simulation (docs/architecture.md, Modules)
  libopencv-dev libapriltag-dev libeigen3-dev libceres-dev libbullet-dev
  # model, files, CLI
  liburdfdom-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  # tests and benchmarks (KDL is a test-only peer)
  libgtest-dev libgmock-dev libbenchmark-dev liborocos-kdl-dev
  # offscreen rendering: OpenGL ES 3 through EGL (Mesa llvmpipe, surfaceless)
  libegl-dev libgles-dev libegl-mesa0 libgl1-mesa-dri
  # plots
  python3 python3-matplotlib python3-numpy
  # teleoperation: game controllers (SDL2), the operator's web page (cpp-httplib), and the
  # browser test (Debian's headless Chromium driven through ChromeDriver)
  libsdl2-dev libcpp-httplib-dev chromium chromium-driver
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
