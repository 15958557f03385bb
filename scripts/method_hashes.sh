#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Prints sha256 prefixes of every method's output and stats on two simulated sequences, to show a
# refactor changes no result: run with the old and the new binary and diff. Usage: method_hashes.sh [IRNUC]
set -euo pipefail
B=$(readlink -f "${1:-build/tools/irnuc/irnuc}")
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
cd "$d"
"$B" simulate -o demo.npy --truth demo.t.npy 2>/dev/null
"$B" simulate --bits 14 --size 97x61 --frames 300 --scenario ghost --ghost-stare-start 100 \
  --ghost-leave 150 --ghost-resume 200 -o g.npy --truth g.t.npy 2>/dev/null
run() {
  local name=$1; shift
  rm -f o.npy o.csv
  if "$B" correct "$@" -o o.npy --stats o.csv 2>/dev/null; then
    echo "$name $(sha256sum < o.npy | cut -c1-16) stats=$(sha256sum < o.csv | cut -c1-16)"
  else
    echo "$name FAILED"
  fi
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
