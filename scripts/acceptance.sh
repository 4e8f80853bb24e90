#!/usr/bin/env bash
# The acceptance runs of the safety filters (seeds 10000-19999, never used for tuning), in chunks
# of 500 episodes so that an interrupted run keeps what finished: one JSON per chunk under $OUT.
# Skips chunks already written. Usage: bash scripts/acceptance.sh
#   OUT      folder of the chunks (default docs/results/acceptance: round 1, seeds 10000-14999)
#   START    first seed (default 10000); END: one past the last seed of every method (default none)
#   LIDAR_EPISODES ORACLE_EPISODES GOAL_EPISODES V1_EPISODES OURS_EPISODES: episodes per world and method
#   (OURS_EPISODES, default 0: ours-lidar-cbf, the shipped ours-zeroshot through lidar-cbf)
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
OUT=${OUT:-docs/results/acceptance}
START=${START:-10000}
mkdir -p "$OUT"
# chunk by chunk, each method in turn, so that a run stopped early covers every method alike
declare -A EPISODES=([lidar-cbf]=${LIDAR_EPISODES:-2500} [oracle-cbf]=${ORACLE_EPISODES:-2500}
                     [goal-cbf]=${GOAL_EPISODES:-1500} [lidar-cbf-v1]=${V1_EPISODES:-1500}
                     [ours-lidar-cbf]=${OURS_EPISODES:-0})
most=0
for m in "${!EPISODES[@]}"; do [ "${EPISODES[$m]}" -gt "$most" ] && most=${EPISODES[$m]}; done
for start in $(seq "$START" 500 $((START + most - 1))); do
  for m in lidar-cbf oracle-cbf goal-cbf lidar-cbf-v1 ours-lidar-cbf; do
    last=$((START + EPISODES[$m]))
    [ -n "${END:-}" ] && [ "$last" -gt "$END" ] && last=$END
    [ "$start" -ge "$last" ] && continue
    count=$((last - start < 500 ? last - start : 500))
    for w in DenseStatic DenseDynamic; do
      f="$OUT/$w-$m-$start.json"
      [ -f "$f" ] || [ -f "$f.gz" ] && continue  # done (the committed chunks are kept as .json.gz)
      "$PY" -m uavnav_mj.eval --world "$w" --method "$m" --episodes "$count" --seed "$start" --json "$f" \
        --no-progress > "$OUT/.log-$w-$m-$start.txt" 2>&1
    done
  done
done
