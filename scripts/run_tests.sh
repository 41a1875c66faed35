#!/usr/bin/env bash
# The README's test command: set up, build, run every test with CTest.
# Tests labelled "heavy" are benchmark-sized and left to benchmarks/; pass
# DCSLAM_TEST_ALL=1 to include them.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
BUILD_DIR="${DCSLAM_BUILD_DIR:-build}"
EXCLUDE=(-LE heavy)
if [ "${DCSLAM_TEST_ALL:-0}" = "1" ]; then EXCLUDE=(); fi
ctest --test-dir "$BUILD_DIR" -j2 --output-on-failure --timeout 900 "${EXCLUDE[@]}"
