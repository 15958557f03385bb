#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# ASan+UBSan over the core and I/O unit tests (state files included), in ./build-san (see
# scripts/sanitized_build.sh); scripts/test.sh runs it in CI. The tests that prove "no large
# allocation" by capping a child's address space (RLIMIT_AS) run without the cap here (ASan
# reserves terabytes of shadow memory): their refusals and messages are still checked. Left
# out, by name, only what cannot run under ASan:
#  - the soak test (label soak; irnuc_soak_tests_NOT_BUILT): 10^5 frames per method, hours
#    under ASan (not built here).
#  - install_and_find_package: installs the package and builds a consumer against it, no unit
#    test of the code (the plain pass runs it).
# IRNUC_ASAN_FULL=1 instead builds everything with gcc's sanitizers (./build-asan, video off)
# and runs the whole ctest and pytest suites (about 22 min more on 2 cores; opt-in).
set -euo pipefail
cd "$(dirname "$0")/.."
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
if [ "${IRNUC_ASAN_FULL:-0}" = 0 ]; then
  bash scripts/sanitized_build.sh irnuc_core_tests irnuc_io_tests
  ctest --test-dir build-san --output-on-failure -j"$(nproc)" -LE soak \
    -E "_NOT_BUILT$|install_and_find_package"
  exit 0
fi
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIRNUC_BUILD_BENCH=OFF \
  -DIRNUC_WITH_VIDEO=OFF -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_MODULE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
cmake --build build-asan -j"$(nproc)"
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -LE soak \
  -E "install_and_find_package|RefusedBeforeAllocating|CraftedHugeHeaderIsAQuick|AHugeDeclaredFrameCostsNothing|Compare\.GhostSequenceTableCsvAndReport|Compare\.MethodParametersAreScopedPerMethod|gstreamer_element"
if [ "${IRNUC_ASAN_PYTEST:-1}" != 0 ] && [ -d python/tests ]; then
  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 LD_PRELOAD="$(g++ -print-file-name=libasan.so)" \
    PYTHONPATH="$PWD/build-asan/python:$PWD/python" \
    IRNUC_CLI="$PWD/build-asan/tools/irnuc/irnuc" /usr/bin/python3 -m pytest -q python/tests
fi
