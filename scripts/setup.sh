#!/usr/bin/env bash
# Idempotent set-up: installs the Debian packages mmexplore needs when any is missing
# (apt-get update once, then apt-get install -y), then configures and builds in Release.
#   scripts/setup.sh            build into build/
#   BUILD_DIR=dir scripts/setup.sh
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libassimp-dev libembree-dev libcli11-dev libyaml-cpp-dev nlohmann-json3-dev
  libpng-dev libstb-dev libomp-dev libgtest-dev libgmock-dev libbenchmark-dev liboctomap-dev
  python3-matplotlib python3-numpy python3-scipy parallel clang-format chromium ffmpeg python3-pil
  clang-14 libclang-rt-14-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi

BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DMMX_BUILD_TESTS=ON \
  -DMMX_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$BUILD_DIR" -j "$JOBS"
