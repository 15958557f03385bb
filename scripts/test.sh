#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Quick start: installs what is missing, builds irnuc and runs the whole test suite (C++ and Python).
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
