#!/usr/bin/env bash
# The acceptance runs of the safety filters (seeds 10000+, never used for tuning), in chunks of
# 500 episodes so that an interrupted run keeps what finished: one JSON per chunk under
# docs/results/acceptance/. Skips chunks already written. Usage: bash scripts/acceptance.sh
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
OUT=${OUT:-docs/results/acceptance}
mkdir -p "$OUT"
run() {  # method episodes-per-world
  local m=$1 n=$2
  for start in $(seq 10000 500 $((10000 + n - 1))); do
    for w in DenseStatic DenseDynamic; do
      f="$OUT/$w-$m-$start.json"
      [ -f "$f" ] && continue
      "$PY" -m uavnav_mj.eval --world "$w" --method "$m" --episodes 500 --seed "$start" --json "$f" --no-progress \
        > "$OUT/.log-$w-$m-$start.txt" 2>&1
    done
  done
}
run lidar-cbf "${LIDAR_EPISODES:-2500}"
run oracle-cbf "${ORACLE_EPISODES:-2500}"
run goal-cbf "${GOAL_EPISODES:-1500}"
run lidar-cbf-v1 "${V1_EPISODES:-1500}"
