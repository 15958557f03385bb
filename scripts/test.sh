#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Quick start and CI (.ci/run): installs what is missing, builds irnuc and runs the whole test
# suite (C++ and Python), then ASan+UBSan over the core and I/O unit tests and every libFuzzer
# target for IRNUC_FUZZ_SECONDS (default 20) each, both from one sanitized clang build
# (./build-san; scripts/asan_tests.sh, scripts/fuzz.sh). IRNUC_SANITIZE=0 leaves the sanitized
# part out; IRNUC_ASAN_FULL=1 makes the sanitizer pass the full gcc one over everything
# (./build-asan, about 22 min more on 2 cores). Each stage prints its wall time.
set -euo pipefail
cd "$(dirname "$0")/.."
stage() {
  local t0=$SECONDS
  "$@"
  echo "test.sh: '$*' took $((SECONDS - t0)) s"
}
stage bash scripts/install-deps.sh
stage bash scripts/check_format.sh
stage bash scripts/build.sh
stage ctest --test-dir build --output-on-failure -j"$(nproc)"
if [ -d python/tests ]; then
  PYTHONPATH="$PWD/build/python:$PWD/python" IRNUC_CLI="$PWD/build/tools/irnuc/irnuc" \
    stage /usr/bin/python3 -m pytest -q python/tests
fi
if [ "${IRNUC_SANITIZE:-1}" != 0 ]; then
  stage bash scripts/asan_tests.sh
  IRNUC_FUZZ_SECONDS="${IRNUC_FUZZ_SECONDS:-20}" stage bash scripts/fuzz.sh
fi
echo "test.sh: all passed in $SECONDS s"
