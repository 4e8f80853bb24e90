#!/usr/bin/env bash
# Acceptance rounds of the tracked filters (issue 34), each on a frozen design, from a clean checkout,
# on its own unused acceptance block (round 3: 100000-109999; round 4: 110000-119999; round 5:
# 120000-129999; round 6, round 21's policy against the shipped ensemble: 130000-139999; round 7, round 8's
# tracker against round 6's: 140000-149999; of each block,
# the first N seeds a world), run once. Every stress condition of protocol v1 (and, from round 4, all
# four faults at once), both dense worlds, and the round-2 filters beside the tracked ones on the same
# seeds (a paired comparison). Report: scripts/acceptance_tracked_report.py --round R.
#   ROUND=4 bash scripts/acceptance_tracked.sh          # WORKERS=2 by default; resumable (each JSON streams its rows)
#   ROUND=4 ONLY="nominal latency-1" bash scripts/acceptance_tracked.sh   # some of the conditions
#   ROUND=5 FIRST=200 N=800 METHODS="ensemble-lidar-cbf-tracked" OUT=docs/results/acceptance-5-ext \
#     bash scripts/acceptance_tracked.sh   # more seeds of the round's block (120200-120999), some methods
#   ROUND=6 N=200 METHODS="intervention-lidar-cbf-tracked ensemble-lidar-cbf-tracked intervention-lidar-cbf \
#     ensemble-lidar-cbf" bash scripts/acceptance_tracked.sh   # round 6 (scripts/research/intervention_rule.py)
#   ROUND=7 N=400 METHODS="intervention-lidar-cbf-tracked intervention-lidar-cbf-tracked-r6 \
#     ensemble-lidar-cbf-tracked" bash scripts/acceptance_tracked.sh   # round 7 (scripts/research/consistency_rule.py)
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
ROUND=${ROUND:?"name the round: ROUND=3 (seeds 100000-), 4 (110000-), 5 (120000-), 6 (130000-) or 7 (140000-)"}
case "$ROUND" in
  3) SEED=100000 ;;
  4) SEED=110000 ;;
  5) SEED=120000 ;;
  6) SEED=130000 ;;
  7) SEED=140000 ;;
  *) echo "ROUND=$ROUND: rounds 3-7 have blocks (100000-109999, ..., 140000-149999); give a new round its own" >&2; exit 2 ;;
esac
OUT=${OUT:-docs/results/acceptance-$ROUND}
WORKERS=${WORKERS:-2}
N=${N:-100}
FIRST=${FIRST:-0}  # the block's seeds from SEED + FIRST: an extension of a round takes seeds it has not run
case "$FIRST" in ''|*[!0-9]*) echo "FIRST=$FIRST: expected a whole number of seeds" >&2; exit 2 ;; esac
if [ $((FIRST + N)) -gt 10000 ]; then echo "FIRST + N = $((FIRST + N)) leaves the block of 10,000 seeds" >&2; exit 2; fi
SEED=$((SEED + FIRST))
if [ -n "$(git status --porcelain --untracked-files=no)" ]; then
  echo "acceptance runs from a clean checkout: commit first" >&2; exit 2
fi
mkdir -p "$OUT"
commit=$(git rev-parse HEAD)
if [ -f "$OUT/commit.txt" ] && [ "$(cat "$OUT/commit.txt")" != "$commit" ]; then
  echo "$OUT was started at $(cat "$OUT/commit.txt"), this is $commit: a round runs one frozen design" >&2; exit 2
fi
echo "$commit" > "$OUT/commit.txt"
methods=()
for m in ${METHODS:-ensemble-lidar-cbf-tracked goal-cbf-tracked ensemble-lidar-cbf goal-cbf}; do methods+=(--method "$m"); done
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
if [ "$ROUND" -ge 4 ]; then
  run all-four --range-noise 0.05 --range-dropout 0.1 --sensing-latency 1 --obstacle-speed-max 3
fi
