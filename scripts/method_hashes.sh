#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Prints sha256 prefixes of every method's output and stats on two simulated sequences, to show a
# refactor changes no result: run with the old and the new binary and diff. With OLD as second
# argument each run is also made with OLD and compared: the output byte for byte, the stats CSV
# value for value (its number text may differ). Usage: method_hashes.sh [IRNUC [OLD]]
set -euo pipefail
B=$(readlink -f "${1:-build/tools/irnuc/irnuc}")
OLD=${2:+$(readlink -f "$2")}
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
cd "$d"
"$B" simulate -o demo.npy --truth demo.t.npy 2>/dev/null
"$B" simulate --bits 14 --size 97x61 --frames 300 --scenario ghost --ghost-stare-start 100 \
  --ghost-leave 150 --ghost-resume 200 -o g.npy --truth g.t.npy 2>/dev/null
# Exit 0 when the two stats CSVs hold the same values (relative 1e-7: %.9g text against the
# shortest round trip).
same_stats() {
  /usr/bin/python3 - "$1" "$2" <<'PY'
import csv, math, sys
a = list(csv.reader(open(sys.argv[1])))
b = list(csv.reader(open(sys.argv[2])))
if a[0] != b[0] or len(a) != len(b):
    sys.exit(1)
for ra, rb in zip(a[1:], b[1:]):
    for x, y in zip(ra, rb):
        fx, fy = float(x), float(y)
        if fx != fy and not (math.isnan(fx) and math.isnan(fy)) \
                and abs(fx - fy) > 1e-7 * max(abs(fx), abs(fy)):
            sys.exit(1)
PY
}
run() {
  local name=$1; shift
  rm -f o.npy o.csv
  if ! "$B" correct "$@" -o o.npy --stats o.csv 2>/dev/null; then
    echo "$name FAILED"
    return
  fi
  local line="$name $(sha256sum < o.npy | cut -c1-16) stats=$(sha256sum < o.csv | cut -c1-16)"
  if [ -n "$OLD" ]; then
    rm -f p.npy p.csv
    if ! "$OLD" correct "$@" -o p.npy --stats p.csv 2>/dev/null; then
      line="$line old=FAILED"
    else
      local img=same st=same
      cmp -s o.npy p.npy || img=DIFF
      same_stats o.csv p.csv || st=DIFF
      line="$line old: output=$img stats-values=$st"
    fi
  fi
  echo "$line"
}
for seq in demo g; do
  for m in $("$B" methods | grep -E '^[a-z-]+:' | cut -d: -f1 | grep -v two-point); do
    run "$seq:$m" $seq.npy --method $m
  done
  run "$seq:kalman-t2" $seq.npy --method kalman --threads 2
  run "$seq:kalman-probe" $seq.npy --method kalman --probe 5,7
  run "$seq:lms-box" $seq.npy --method lms --four-neighbor 0 --mask 5
  run "$seq:lms-adaptive" $seq.npy --method lms --adaptive 1
  run "$seq:dg-rows" $seq.npy --method kalman-dg --destripe-rows 1 --gate-source 0
done
