#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Builds the libFuzzer targets in ./build-san (scripts/sanitized_build.sh: clang 14, ASan+UBSan)
# and runs each for a bounded time from its seed corpus (fuzz/corpus/NAME), one per core at a
# time; prints execs/s and total execs per target. IRNUC_FUZZ_SECONDS (default 20) per target;
# IRNUC_FUZZ_TARGETS to choose ("npy tiff ..."). Exits non-zero when a target finds a crash (the reproducer is left in
# build-san/findings; add it to fuzz/corpus/NAME and as a regression test). Scratch files go to
# build-san/tmp and are removed by the targets at exit.
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${IRNUC_FUZZ_SECONDS:-20}"
all="npy tiff png pgm raw folder badpixels state"
if pkg-config --exists libavformat libavcodec libswscale libavutil 2>/dev/null; then all="$all video"; fi
targets="${IRNUC_FUZZ_TARGETS:-$all}"
bash scripts/sanitized_build.sh $(printf 'fuzz_%s ' $targets)
mkdir -p build-san/findings build-san/tmp
# One target: its log, then a line with execs and the exit status in build-san/fuzz_NAME.res.
run_target() {
  local t=$1 work="build-san/corpus-$1" log="build-san/fuzz_$1.log" rc
  mkdir -p "$work"  # grows as the fuzzer finds new coverage; seeds stay untouched
  set +e
  TMPDIR="$PWD/build-san/tmp" ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "build-san/fuzz/fuzz_$t" -max_total_time="$secs" -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="build-san/findings/$t-" "$work" "fuzz/corpus/$t" \
    >"$log" 2>&1
  rc=$?
  set -e
  echo "$rc" >"build-san/fuzz_$t.rc"
}
# One target per core at a time: each still runs its full time.
jobs_max="$(nproc)"
for t in $targets; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs_max" ]; do wait -n || true; done
  run_target "$t" &
done
wait
status=0
for t in $targets; do
  log="build-san/fuzz_$t.log"
  rc=$(cat "build-san/fuzz_$t.rc" 2>/dev/null || echo 1)
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  echo "fuzz_$t: ${secs} s, ${runs} execs, ${rate} execs/s, exit $rc"
  if [ "$rc" -ne 0 ]; then
    status=1
    grep -E "ERROR|SUMMARY|Test unit written" "$log" | head -5 || true
  fi
done
left=$(find build-san/tmp -mindepth 1 | wc -l)
if [ "$left" -ne 0 ]; then
  echo "fuzz: $left scratch files left in build-san/tmp"
  status=1
fi
exit $status
