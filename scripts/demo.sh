#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Quick start: installs what is missing, builds irnuc, installs it (as root) and runs `irnuc demo`.
# Usage: scripts/demo.sh [DIR]  (default /tmp/irnuc-demo; IRNUC_NO_INSTALL=1: no cmake --install)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-${TMPDIR:-/tmp}/irnuc-demo}"
case "$out" in /*) ;; *) out="$PWD/$out" ;; esac
bash scripts/install-deps.sh
bash scripts/build.sh
cli=./build/tools/irnuc/irnuc
if [ "$(id -u)" = 0 ] && [ -z "${IRNUC_NO_INSTALL:-}" ]; then
  cmake --install build >/dev/null
  cli=$(command -v irnuc || echo /usr/local/bin/irnuc)
  echo "demo.sh: installed $cli (cmake --install build)"
else
  echo "demo.sh: not installed; as root: cmake --install build, or export PATH=\"$PWD/build/tools/irnuc:\$PATH\""
fi
"$cli" demo "$out"
