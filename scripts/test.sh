#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite (CTest). Extra CMake arguments pass through.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh "$@"
BUILD_DIR=${BUILD_DIR:-build}
ctest --test-dir "$BUILD_DIR" --output-on-failure -j2 --timeout 600
