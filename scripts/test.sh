#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Quick start: installs what is missing, builds irnuc and runs the whole test suite (C++ and Python),
# then the suite once more under ASan+UBSan and each libFuzzer target for a bounded time.
# IRNUC_SANITIZE=0 skips the ASan pass, IRNUC_FUZZ_SECONDS=0 the fuzzers.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/check_format.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
if [ -d python/tests ]; then
  PYTHONPATH="$PWD/build/python:$PWD/python" IRNUC_CLI="$PWD/build/tools/irnuc/irnuc" \
    /usr/bin/python3 -m pytest -q python/tests
fi
if [ "${IRNUC_SANITIZE:-1}" != 0 ]; then
  time bash scripts/asan_tests.sh
fi
if [ "${IRNUC_FUZZ_SECONDS:-60}" != 0 ]; then
  time bash scripts/fuzz.sh
fi
