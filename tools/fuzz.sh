#!/usr/bin/env bash
# make fuzz: builds the fuzz harnesses of tests/fuzz with clang, libFuzzer, ASan and UBSan
# (build-fuzz/), runs each C++ harness for FUZZ_SECONDS, then the Python readers' fuzzer for
# FUZZ_SECONDS in all. New crash, hang and out-of-memory inputs are saved to
# tests/fuzz/regressions/<reader>/ (make test replays them from then on). docs/robustness.md.
#   FUZZ_SECONDS (60)  FUZZ_TIMEOUT (10 s per input)  FUZZ_RSS_MB (2048)  FUZZ_READERS (all)
#   FUZZ_PYTHON (1: also the Python readers)  JOBS (build)  FUZZ_BUILD (build-fuzz)
set -euo pipefail
cd "$(dirname "$0")/.."
SECS=${FUZZ_SECONDS:-60}
TIMEOUT=${FUZZ_TIMEOUT:-10}
RSS=${FUZZ_RSS_MB:-2048}
BUILD=${FUZZ_BUILD:-build-fuzz}
READERS=${FUZZ_READERS:-stl obj voxels voxel_template template}
JOBS=${JOBS:-$(nproc)}
CLANG_VERSION=${CLANG_VERSION:-14}

if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  CC=clang-$CLANG_VERSION CXX=clang++-$CLANG_VERSION cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCLUMPDEM_FUZZ=ON -DCLUMPDEM_BUILD_TESTS=OFF -DCLUMPDEM_BUILD_PYTHON=OFF -DCLUMPDEM_WITH_BULLET=OFF \
    -DCLUMPDEM_WITH_ODE=OFF -DCLUMPDEM_BUILD_BENCHMARKS=OFF >/dev/null
fi
cmake --build "$BUILD" -j"$JOBS"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tools/sanitizers/lsan.supp}
export ASAN_SYMBOLIZER_PATH=${ASAN_SYMBOLIZER_PATH:-$(command -v llvm-symbolizer-$CLANG_VERSION || command -v llvm-symbolizer || true)}
status=0
summary=()
for r in $READERS; do
  work="$BUILD/corpus/$r"  # the growing corpus (libFuzzer adds new inputs to the first directory)
  out="tests/fuzz/regressions/$r"
  mkdir -p "$work" "$out"
  log="$BUILD/fuzz-$r.log"
  before=$(ls "$out" | wc -l)
  echo "fuzz: $r for ${SECS} s (log $log)"
  # The template harness takes allocator_may_return_null=1 itself (fuzz_template.cpp); the
  # malloc limit is then ASan's, not libFuzzer's (which would count terabyte requests as OOM).
  extra=()
  [ "$r" != template ] || extra=(-malloc_limit_mb=1000000000)
  # Fork mode goes on after a finding; each finding is written to $out as crash-/timeout-/oom-<sha1>.
  "$BUILD/tests/fuzz/fuzz_$r" "${extra[@]}" -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
    -max_total_time="$SECS" -timeout="$TIMEOUT" -rss_limit_mb="$RSS" -artifact_prefix="$out/" \
    -print_final_stats=1 "$work" "tests/fuzz/corpus/$r" >"$log" 2>&1 || true
  # Short names: crash-<sha1> -> crash-<first 12 hex digits>.
  for f in "$out"/crash-* "$out"/timeout-* "$out"/oom-* "$out"/leak-* "$out"/slow-unit-*; do
    [ -e "$f" ] || continue
    b=$(basename "$f"); short="${b%-*}-$(echo "${b##*-}" | cut -c1-12)"
    [ "$b" = "$short" ] || mv -f "$f" "$out/$short"
  done
  new=$(( $(ls "$out" | wc -l) - before ))
  execs=$(grep -oE '^#[0-9]+' "$log" | tail -1 | tr -d '#')
  rate=$(grep -oE 'exec/s:? [0-9]+' "$log" | tail -1 | awk '{print $2}')
  summary+=("$r: ${execs:-?} executions in ${SECS} s (last exec/s ${rate:-?}), $new new finding(s) in $out")
  [ "$new" -eq 0 ] || status=1
done

if [ "${FUZZ_PYTHON:-1}" = 1 ]; then
  echo "fuzz: Python readers for ${SECS} s"
  .venv/bin/python tests/fuzz/fuzz_python_readers.py --seconds "$SECS" --timeout "$TIMEOUT" --memory-mb "$RSS" || status=1
fi
printf '%s\n' "${summary[@]}"
[ "$status" -eq 0 ] || echo "fuzz: findings saved; make test replays them (list one in tests/fuzz/known_failures.txt only while its fix is pending)"
exit "$status"
