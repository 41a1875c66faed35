#!/usr/bin/env bash
# Installs the Debian packages (idempotent), configures and builds into
# ${DCSLAM_BUILD_DIR:-build}. Shared by the main-job and test commands.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup_debian.sh
BUILD_DIR="${DCSLAM_BUILD_DIR:-build}"
GENERATOR=()
if command -v ninja > /dev/null; then GENERATOR=(-G Ninja); fi
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
  cmake -S . -B "$BUILD_DIR" "${GENERATOR[@]}" -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$BUILD_DIR" -j"$(nproc)"
