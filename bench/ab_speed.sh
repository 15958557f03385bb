#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Interleaved A/B speed of two irnuc binaries: `irnuc bench` (kalman, kalman-robust; 1 and 2
# threads) and file-to-file `irnuc correct` of a 640x512x100 simulation, ROUNDS times, in the
# same run so that machine load hits both alike. Usage: bench/ab_speed.sh A_BIN B_BIN [ROUNDS]
set -euo pipefail
A=$(realpath "$1") B=$(realpath "$2") R=${3:-5}
work="${IRNUC_AB_DIR:-/tmp/irnuc-ab}"
mkdir -p "$work" && cd "$work"
[ -f in.npy ] || "$B" simulate --size 640x512 --frames 100 -o in.npy --truth t.npy -q
for r in $(seq "$R"); do
  for m in kalman kalman-robust; do
    for th in 1 2; do
      for side in A B; do
        bin=$A; [ $side = B ] && bin=$B
        v=$("$bin" bench --method $m --threads $th --frames 200 2>&1 | tail -1 | grep -o '[0-9.]* Mpix/s' | head -1)
        echo "bench $m threads=$th $side $v"
      done
    done
    for side in A B; do
      bin=$A; [ $side = B ] && bin=$B
      s=$(date +%s.%N); "$bin" correct in.npy -o out_$side.npy --method $m 2>/dev/null; e=$(date +%s.%N)
      echo "file $m $side $(awk "BEGIN {print $e - $s}") s"
    done
  done
done
