#!/usr/bin/env bash
# Acceptance round 3 (issue 34): the tracked filters, frozen at the commit this runs from, on the next
# unused acceptance block, 100000-109999 (of it: the first 100 seeds a world, 100000-100099), run once
# from a clean checkout. Every stress condition of protocol v1, both dense worlds, and the round-2 filters
# beside the tracked ones on the same seeds (a paired comparison). Report: scripts/acceptance3_report.py.
#   bash scripts/acceptance3.sh            # WORKERS=2 by default; resumable (each JSON streams its rows)
#   ONLY="nominal latency-1" bash scripts/acceptance3.sh   # some of the conditions (two processes side by side)
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
OUT=${OUT:-docs/results/acceptance-3}
WORKERS=${WORKERS:-2}
SEED=100000
N=${N:-100}
if [ -n "$(git status --porcelain --untracked-files=no)" ]; then
  echo "acceptance runs from a clean checkout: commit first" >&2; exit 2
fi
mkdir -p "$OUT"
commit=$(git rev-parse HEAD)
if [ -f "$OUT/commit.txt" ] && [ "$(cat "$OUT/commit.txt")" != "$commit" ]; then
  echo "$OUT was started at $(cat "$OUT/commit.txt"), this is $commit: a round runs one frozen design" >&2; exit 2
fi
echo "$commit" > "$OUT/commit.txt"
methods=(--method ensemble-lidar-cbf-tracked --method goal-cbf-tracked --method ensemble-lidar-cbf --method goal-cbf)
run() {  # condition name, then its flags
  local name=$1; shift
  if [ -n "${ONLY:-}" ] && [[ " $ONLY " != *" $name "* ]]; then return; fi
  "$PY" -m uavnav_mj.eval --world DenseStatic --world DenseDynamic "${methods[@]}" --episodes "$N" --seed "$SEED" \
    "$@" --workers "$WORKERS" --json "$OUT/$name.json" --resume --no-progress | tail -n 1
}
run nominal
run range-noise-0.05 --range-noise 0.05
run dropout-0.1 --range-dropout 0.1
run latency-1 --sensing-latency 1
run cylinders-3mps --obstacle-speed-max 3
