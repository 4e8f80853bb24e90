#!/usr/bin/env bash
# Every long run behind the README's safety figures, in order, each resumable (skips finished
# output): the acceptance runs, the stress suite on acceptance seeds, the default benchmark, then
# the acceptance runs extended to 5,000 episodes a world. On this machine it takes ~1.5 h.
# RESULTS=DIR puts the outputs under DIR (default: this checkout's docs/results and results).
set -uo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
RESULTS=${RESULTS:-$PWD}
export OUT="$RESULTS/docs/results/acceptance"
mkdir -p "$OUT" "$RESULTS/results"
bash scripts/acceptance.sh
[ -f "$RESULTS/docs/results/stress.json" ] || "$PY" scripts/stress.py --seed 15000 --episodes 100 \
  --json "$RESULTS/docs/results/stress.json" > "$OUT/.log-stress.txt" 2>&1
[ -f "$RESULTS/results/benchmark.json" ] || "$PY" -m uavnav_mj.eval --no-progress \
  --json "$RESULTS/results/benchmark.json" > "$OUT/.log-benchmark.txt" 2>&1
LIDAR_EPISODES=5000 ORACLE_EPISODES=5000 bash scripts/acceptance.sh
