#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Runs every method on the two sequences of method_hashes.sh with two irnuc binaries (OLD NEW) and
# compares the outputs byte for byte and the stats CSVs value for value (their number text may
# differ). Usage: compare_outputs.sh OLD NEW
set -euo pipefail
A=$(readlink -f "$1"); B=$(readlink -f "$2")
d=$(mktemp -d); cd "$d"
"$A" simulate -o demo.npy --truth demo.t.npy 2>/dev/null
"$A" simulate --bits 14 --size 97x61 --frames 300 --scenario ghost --ghost-stare-start 100 \
  --ghost-leave 150 --ghost-resume 200 -o g.npy --truth g.t.npy 2>/dev/null
run() {
  local name=$1; shift
  "$A" correct "$@" -o a.npy --stats a.csv 2>/dev/null || { echo "$name A-FAILED"; return; }
  "$B" correct "$@" -o b.npy --stats b.csv 2>/dev/null || { echo "$name B-FAILED"; return; }
  local img=same st=same
  cmp -s a.npy b.npy || img=DIFF
  /usr/bin/python3 - a.csv b.csv <<'PY' || st=DIFF
import sys,csv,math
a=list(csv.reader(open(sys.argv[1]))); b=list(csv.reader(open(sys.argv[2])))
assert a[0]==b[0], (a[0],b[0])
assert len(a)==len(b)
for ra,rb in zip(a[1:],b[1:]):
    for x,y in zip(ra,rb):
        fx,fy=float(x),float(y)
        if not (fx==fy or (math.isnan(fx) and math.isnan(fy))):
            if abs(fx-fy) > 1e-7*max(abs(fx),abs(fy)): raise SystemExit(1)
PY
  echo "$name output=$img stats=$st"
}
for seq in demo g; do
  for m in kalman-robust kalman kalman-dg cs lms gated-lms highpass; do run "$seq:$m" $seq.npy --method $m; done
  run "$seq:kalman-t2" $seq.npy --method kalman --threads 2
  run "$seq:kalman-probe" $seq.npy --method kalman --probe 5,7
  run "$seq:lms-box" $seq.npy --method lms --four-neighbor 0 --mask 5
  run "$seq:lms-adaptive" $seq.npy --method lms --adaptive 1
  run "$seq:dg-rows" $seq.npy --method kalman-dg --destripe-rows 1 --gate-source 0
done
rm -rf "$d"
