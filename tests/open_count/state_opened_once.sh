#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# A run opens its --state-in file once (issue 25: the method, parameters and state are resolved
# once, in the pipeline library): the CLI (state and calibration warm start), the Python module
# (correct_file, Corrector.load) and the GStreamer element, counted by the LD_PRELOAD shim
# count_opens.so (every open/openat/fopen of the file, by real path).
# Usage: state_opened_once.sh IRNUC_CLI SHIM WORK_DIR [PYTHON_MODULE_DIR] [GST_PLUGIN_DIR]
set -euo pipefail
cli=$1 shim=$2 work=$3 pydir=${4:-} gstdir=${5:-}
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

# opens FILE CMD...: runs CMD with the shim watching FILE, prints how many times FILE was opened.
opens() {
  local file=$1
  shift
  rm -f count.txt
  LD_PRELOAD=$shim IRNUC_COUNT_OPENS=$PWD/$file IRNUC_COUNT_OPENS_OUT=$PWD/count.txt "$@" \
    >run.out 2>&1 || { cat run.out >&2; fail "$*"; }
  if [ -f count.txt ]; then wc -l <count.txt | tr -d ' '; else echo 0; fi
}

"$cli" simulate --size 32x24 --frames 40 -o in.npy --truth t.npy 2>/dev/null
"$cli" correct in.npy -o a.npy --method kalman --frames 0:20 --state-out s.irnuc 2>/dev/null
# The shim sees an open it should: the input opened by a run is counted.
n=$(opens in.npy "$cli" correct in.npy -o b.npy --method kalman)
[ "$n" -ge 1 ] || fail "the shim counted no open of the input (LD_PRELOAD not effective?)"

# No --method (the state's runs) and a --frames range (resumed at the frames the state saw):
# the three things once read from three opens of the state.
n=$(opens s.irnuc "$cli" correct in.npy -o c.npy --state-in s.irnuc --frames 20: --stats c.csv)
[ "$n" = 1 ] || fail "irnuc correct --state-in opened the state $n times"
n=$(opens s.irnuc "$cli" correct in.npy -o d.npy --method kalman --state-in s.irnuc --frames 20:)
[ "$n" = 1 ] || fail "irnuc correct --method --state-in opened the state $n times"
"$cli" calibrate --help >/dev/null 2>&1 || true
/usr/bin/python3 - <<'PY' || fail "writing a calibration"
import numpy as np
np.save("cal.npy", np.stack([np.ones((24, 32), np.float32), np.zeros((24, 32), np.float32)]))
PY
n=$(opens cal.npy "$cli" correct in.npy -o e.npy --method kalman --state-in cal.npy)
[ "$n" = 1 ] || fail "irnuc correct --state-in CALIBRATION opened it $n times"

if [ -n "$pydir" ]; then
  export PYTHONPATH=$pydir
  n=$(opens s.irnuc /usr/bin/python3 -c \
    "import irnuc; irnuc.correct_file('in.npy', 'f.npy', state_in='s.irnuc', frames='20:')")
  [ "$n" = 1 ] || fail "irnuc.correct_file(state_in=...) opened the state $n times"
  n=$(opens s.irnuc /usr/bin/python3 -c "import irnuc; irnuc.Corrector.load('s.irnuc')")
  [ "$n" = 1 ] || fail "irnuc.Corrector.load opened the state $n times"
fi

if [ -n "$gstdir" ] && command -v gst-launch-1.0 >/dev/null; then
  export GST_PLUGIN_PATH=$gstdir GST_REGISTRY=$work/registry.bin
  "$cli" convert in.npy -o in.u16 --out-dtype u16 2>/dev/null
  cp s.irnuc g.irnuc
  # The element saves the state again at end of stream (a temporary renamed over it): only
  # the reading open is of g.irnuc itself.
  n=$(opens g.irnuc timeout 120 gst-launch-1.0 -q filesrc location=in.u16 ! rawvideoparse \
    width=32 height=24 format=gray16-le framerate=30/1 ! irnuc method=kalman \
    state-location=g.irnuc ! fakesink)
  [ "$n" = 1 ] || fail "the GStreamer element opened its state $n times"
fi
echo "state files opened once"
