#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Configures ./build-san (clang 14, ASan+UBSan, libFuzzer coverage; IRNUC_FUZZ=ON) once for both
# the sanitized unit tests (scripts/asan_tests.sh) and the fuzz targets (scripts/fuzz.sh), then
# builds the targets given as arguments. Kept small for CI: -O1, no tools, Python, GStreamer or
# benchmarks, and the Highway kernels compiled for one (the baseline) target only
# (HWY_COMPILE_ONLY_STATIC): the dispatch over five targets is what made the sanitized build of
# kalman_kernel_simd.cpp take most of 25 minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
cxx="$(command -v clang++-14 || command -v clang++)"
if [ ! -f build-san/build.ninja ]; then
  cmake -S . -B build-san -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_COMPILER="$cxx" \
    -DCMAKE_CXX_FLAGS="-O1 -DHWY_COMPILE_ONLY_STATIC=1" -DIRNUC_FUZZ=ON -DIRNUC_BUILD_TESTS=ON \
    -DIRNUC_BUILD_TOOLS=OFF -DIRNUC_BUILD_PYTHON=OFF -DIRNUC_BUILD_BENCH=OFF \
    -DIRNUC_WITH_GSTREAMER=OFF >/dev/null
fi
cmake --build build-san -j"$(nproc)" --target "$@"
