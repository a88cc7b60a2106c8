#!/usr/bin/env bash
# An engine change measured against the peers before and after, in one run: builds COMMIT
# (default: ce3cf80, the engine before issue 11) in a worktree beside this checkout, then runs
# compare.py from the baseline tree and from this one alternately, REPS times (one rep each,
# LIGGGHTS beside each), so that the machine's drift hits both alike. Prints each run's lines;
# the ratio to compare is clumpdem / liggghts per pair of lines (docs/performance.md, issue 11).
#
#   scenarios/benchmarks/before_after.sh [COMMIT] [REPS] [compare.py options...]
#   scenarios/benchmarks/before_after.sh ce3cf80 4 --case settle_spheres --nz 10 --steps 10000
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
COMMIT=${1:-ce3cf80}
REPS=${2:-4}
shift $(( $# >= 2 ? 2 : $# ))
OPTS=("$@")
[ ${#OPTS[@]} -gt 0 ] || OPTS=(--case settle_spheres --nz 10 --steps 10000)
PY=$ROOT/.venv/bin/python
BASE=$ROOT/../clumpdem-base-$COMMIT
if [ ! -d "$BASE" ]; then git -C "$ROOT" worktree add --detach "$BASE" "$COMMIT"; fi
if [ ! -f "$BASE/build/CMakeCache.txt" ]; then
  cmake -S "$BASE" -B "$BASE/build" -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE="$PY" >/dev/null
fi
cmake --build "$BASE/build" -j"$(nproc)" --target _core clumpdem_settle >/dev/null
make -C "$ROOT" build >/dev/null
for rep in $(seq "$REPS"); do
  echo "# rep $rep: before ($COMMIT)"
  (cd "$BASE" && PYTHONPATH=$BASE/bindings/python $PY scenarios/benchmarks/compare.py "${OPTS[@]}" --reps 1 \
     --peers liggghts --no-cpp | grep '^rep')
  echo "# rep $rep: after ($(git -C "$ROOT" rev-parse --short HEAD))"
  (cd "$ROOT" && $PY scenarios/benchmarks/compare.py "${OPTS[@]}" --reps 1 --peers liggghts --no-cpp | grep '^rep')
done
