#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Builds everything with -fsanitize=address,undefined (./build-asan, gcc, video off) and runs
# ctest, then the pytest suite with libasan preloaded into python3 (IRNUC_ASAN_PYTEST=0 skips
# it). Leak checking is off for pytest (the interpreter keeps its allocations at exit). Left out
# of the ctest pass: tests that cap the address space (ASan reserves terabytes of shadow) and
# tests whose CLI starts python3 or gst-launch on the sanitized modules without the runtime.
set -euo pipefail
cd "$(dirname "$0")/.."
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIRNUC_BUILD_BENCH=OFF \
  -DIRNUC_WITH_VIDEO=OFF -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_MODULE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
cmake --build build-asan -j"$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -LE soak \
  -E "install_and_find_package|RefusedBeforeAllocating|CraftedHugeHeaderIsAQuick|Compare\.GhostSequenceTableCsvAndReport|Compare\.MethodParametersAreScopedPerMethod|gstreamer_element"
if [ "${IRNUC_ASAN_PYTEST:-1}" != 0 ] && [ -d python/tests ]; then
  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 LD_PRELOAD="$(g++ -print-file-name=libasan.so)" \
    PYTHONPATH="$PWD/build-asan/python:$PWD/python" \
    IRNUC_CLI="$PWD/build-asan/tools/irnuc/irnuc" /usr/bin/python3 -m pytest -q python/tests
fi
