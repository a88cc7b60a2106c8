#!/usr/bin/env bash
# make sanitize (docs/robustness.md): the test suites under sanitizers, each in its own build
# directory (build/ and .venv's package are left alone).
#   asan  gcc, -fsanitize=address,undefined -fno-sanitize-recover=undefined (build-asan/):
#         the whole CTest suite (fuzz replays and the install-consumer test included), then
#         the pytest suite against the instrumented modules (build-asan/python/clumpdem, a copy
#         of the package sources beside them, first on PYTHONPATH), with libasan and
#         libstdc++ preloaded into the uninstrumented Python.
#   tsan  clang, -fsanitize=thread, OpenMP from clang's libomp with the Archer tool
#         (build-tsan/): the CTest suite with OMP_NUM_THREADS=2 and CLUMPDEM_THREADS=2 (every
#         World steps with 2 threads; the threads tests run 2 and 3).
# SANITIZE_PARTS ("asan tsan") picks the parts; JOBS the build and ctest parallelism.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
PARTS=${SANITIZE_PARTS:-asan tsan}
JOBS=${JOBS:-$(nproc)}
CLANG_VERSION=${CLANG_VERSION:-14}
PY=$ROOT/.venv/bin/python
SUPP=$ROOT/tools/sanitizers

timed() {  # timed LABEL COMMAND...: runs it and prints its wall time
  local label=$1 t0=$SECONDS
  shift
  "$@"
  echo "sanitize: $label took $((SECONDS - t0)) s"
}

for part in $PARTS; do
  case $part in
  asan)
    B=build-asan
    if [ ! -f $B/CMakeCache.txt ]; then
      CC=gcc CXX=g++ cmake -S . -B $B -DCMAKE_BUILD_TYPE=Release -DCLUMPDEM_SANITIZE=address,undefined \
        -DCLUMPDEM_BUILD_BENCHMARKS=OFF -DPython_EXECUTABLE="$PY" \
        -DCLUMPDEM_PYTHON_OUTPUT_DIR="$ROOT/$B/python/clumpdem" >/dev/null
    fi
    # The discovery of the GoogleTest cases runs the instrumented test programs at build time.
    export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
    export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$SUPP/ubsan.supp"
    export LSAN_OPTIONS="suppressions=$SUPP/lsan.supp"
    timed "asan build" cmake --build $B -j"$JOBS"
    timed "asan ctest" bash -c "cd $B && ctest --output-on-failure -j$JOBS"
    mkdir -p $B/python/clumpdem
    cp bindings/python/clumpdem/*.py $B/python/clumpdem/
    # Python itself is not instrumented and leaks by design (interned objects, arenas at exit):
    # leak detection is off for the Python suite only.
    LIBASAN=$(g++ -print-file-name=libasan.so)
    LIBSTDCXX=$(g++ -print-file-name=libstdc++.so)
    ASAN_OPTIONS="detect_leaks=0:abort_on_error=1" LD_PRELOAD="$LIBASAN $LIBSTDCXX" PYTHONPATH="$ROOT/$B/python" \
      "$PY" -c "import clumpdem, sys; f = clumpdem._core.__file__; print('sanitize: pytest uses', f); sys.exit(not f.startswith('$ROOT/$B/'))"
    ASAN_OPTIONS="detect_leaks=0:abort_on_error=1" LD_PRELOAD="$LIBASAN $LIBSTDCXX" PYTHONPATH="$ROOT/$B/python" \
      timed "asan pytest" "$PY" -m pytest -q -p no:cacheprovider tests/python
    unset ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS
    ;;
  tsan)
    B=build-tsan
    if [ ! -f $B/CMakeCache.txt ]; then
      CC=clang-$CLANG_VERSION CXX=clang++-$CLANG_VERSION cmake -S . -B $B -DCMAKE_BUILD_TYPE=Release \
        -DCLUMPDEM_SANITIZE=thread -DCLUMPDEM_BUILD_BENCHMARKS=OFF -DCLUMPDEM_BUILD_PYTHON=OFF \
        -DOpenMP_CXX_FLAGS=-fopenmp=libomp -DOpenMP_CXX_LIB_NAMES=omp \
        -DOpenMP_omp_LIBRARY=/usr/lib/llvm-$CLANG_VERSION/lib/libomp.so >/dev/null
    fi
    # Every World of the suite steps with 2 threads (World::default_threads), not only the
    # tests that set threads themselves.
    export OMP_NUM_THREADS=2 CLUMPDEM_THREADS=2
    export OMP_TOOL_LIBRARIES=/usr/lib/llvm-$CLANG_VERSION/lib/libarcher.so
    export ARCHER_OPTIONS="verbose=0"
    export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1:suppressions=$SUPP/tsan.supp"
    timed "tsan build" cmake --build $B -j"$JOBS"
    timed "tsan ctest" bash -c "cd $B && ctest --output-on-failure -j$JOBS"
    unset OMP_NUM_THREADS CLUMPDEM_THREADS OMP_TOOL_LIBRARIES ARCHER_OPTIONS TSAN_OPTIONS
    ;;
  *)
    echo "sanitize: unknown part '$part' (asan, tsan)" >&2
    exit 2
    ;;
  esac
done
