#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Quick start: installs what is missing, builds irnuc and runs the whole test suite (C++ and Python).
# IRNUC_SANITIZE=1 adds the suite once more under ASan+UBSan (about 22 min more on 2 cores) and
# IRNUC_FUZZ_SECONDS=N each libFuzzer target for N seconds (a second sanitized build).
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
if [ "${IRNUC_SANITIZE:-0}" != 0 ]; then
  time bash scripts/asan_tests.sh
fi
if [ "${IRNUC_FUZZ_SECONDS:-0}" != 0 ]; then
  time bash scripts/fuzz.sh
fi
