#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Quick start: installs what is missing, builds irnuc, installs it (as root), runs `irnuc demo` and
# says what finds the GStreamer element and the Python module.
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

# Where the GStreamer element and the Python module ended up, and what finds them.
if [ "$(id -u)" = 0 ] && [ -z "${IRNUC_NO_INSTALL:-}" ]; then
  prefix=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' build/CMakeCache.txt)
  gstdir=$(sed -n 's/^IRNUC_GST_PLUGIN_DIR:STRING=//p' build/CMakeCache.txt)
  pydir=$(sed -n 's/^IRNUC_PYTHON_INSTALL_DIR:STRING=//p' build/CMakeCache.txt)
else
  prefix=$PWD/build gstdir=gst pydir=python
fi
case "$gstdir" in /*) ;; *) gstdir="$prefix/$gstdir" ;; esac
case "$pydir" in /*) ;; *) pydir="$prefix/$pydir" ;; esac
if [ -e "$gstdir/libgstirnuc.so" ]; then
  if gst-inspect-1.0 irnuc >/dev/null 2>&1; then
    echo "demo.sh: GStreamer finds the element: gst-inspect-1.0 irnuc"
  elif GST_PLUGIN_PATH="$gstdir" gst-inspect-1.0 irnuc >/dev/null 2>&1; then
    echo "demo.sh: for the GStreamer element (gst-inspect-1.0 irnuc), first: export GST_PLUGIN_PATH=$gstdir"
  else
    echo "demo.sh: GStreamer cannot load $gstdir/libgstirnuc.so (gst-inspect-1.0 $gstdir/libgstirnuc.so says why)" >&2
  fi
fi
if /usr/bin/python3 -c "import irnuc" >/dev/null 2>&1; then
  echo "demo.sh: Debian's /usr/bin/python3 imports irnuc from $pydir"
else
  echo "demo.sh: for /usr/bin/python3: export PYTHONPATH=$pydir"
fi
echo "demo.sh: another interpreter or a venv: /usr/bin/python3 -m venv --system-site-packages VENV &&" \
     "VENV/bin/pip install --no-build-isolation $PWD (see README, Python)"
