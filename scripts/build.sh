#!/usr/bin/env bash
# Installs dependencies (Debian bookworm) and builds sphdrop into build/ (Release).
# Extra CMake arguments are passed through, e.g. scripts/build.sh -DSPHDROP_WERROR=ON
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)"
