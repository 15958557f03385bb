#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Configures and builds irnuc in ./build (Release, Ninja); extra arguments go to CMake.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j"$(nproc)"
