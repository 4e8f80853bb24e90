#!/usr/bin/env bash
# Every long run behind the README's safety figures, in order, each resumable (skips finished
# output): the acceptance runs, the stress suite on acceptance seeds, the default benchmark, then
# the acceptance runs extended to 5,000 episodes a world. On one machine this takes ~1.5 h.
set -uo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
bash scripts/acceptance.sh
[ -f docs/results/stress.json ] || "$PY" scripts/stress.py --seed 15000 --episodes 100 > docs/results/acceptance/.log-stress.txt 2>&1
[ -f results/benchmark.json ] || "$PY" -m uavnav_mj.eval --no-progress > docs/results/acceptance/.log-benchmark.txt 2>&1
LIDAR_EPISODES=5000 ORACLE_EPISODES=5000 bash scripts/acceptance.sh
