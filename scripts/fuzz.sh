#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Builds the libFuzzer targets (clang 14, ASan+UBSan, ./build-fuzz) and runs each for a bounded
# time from its seed corpus (fuzz/corpus/NAME); prints execs/s and total execs per target.
# IRNUC_FUZZ_SECONDS (default 60) per target; IRNUC_FUZZ_TARGETS to choose ("npy tiff ...").
# Exits non-zero when a target finds a crash (the reproducer is left in build-fuzz/findings).
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${IRNUC_FUZZ_SECONDS:-60}"
targets="${IRNUC_FUZZ_TARGETS:-npy tiff png pgm raw}"
cxx="$(command -v clang++-14 || command -v clang++)"
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$cxx" \
  -DIRNUC_FUZZ=ON -DIRNUC_BUILD_TESTS=OFF -DIRNUC_BUILD_TOOLS=OFF -DIRNUC_BUILD_PYTHON=OFF \
  -DIRNUC_BUILD_BENCH=OFF -DIRNUC_WITH_VIDEO=OFF >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target $(printf 'fuzz_%s ' $targets)
mkdir -p build-fuzz/findings build-fuzz/tmp
status=0
for t in $targets; do
  work="build-fuzz/corpus-$t"  # grows as the fuzzer finds new coverage; seeds stay untouched
  mkdir -p "$work"
  log="build-fuzz/fuzz_$t.log"
  set +e
  TMPDIR="$PWD/build-fuzz/tmp" ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "build-fuzz/fuzz/fuzz_$t" -max_total_time="$secs" -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="build-fuzz/findings/$t-" "$work" "fuzz/corpus/$t" \
    >"$log" 2>&1
  rc=$?
  set -e
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  echo "fuzz_$t: ${secs} s, ${runs} execs, ${rate} execs/s, exit $rc"
  if [ $rc -ne 0 ]; then
    status=1
    grep -E "ERROR|SUMMARY|Test unit written" "$log" | head -5 || true
  fi
done
exit $status
