#!/usr/bin/env bash
# The ablation behind ours-zeroshot (issue 12), one queue of runs per call, each resumable:
# train 3e5 MPTD3 steps on one core, then test the policy in Train-v0 on tuning seeds only
# (500 episodes from seed 5000, raw, at the policy's decision rate). No dense world and no dense seed is used.
#   bash scripts/research/ablation.sh paper:0 stall:0 ours:1     # NAME:SEED ...
# RUNS=DIR (default runs/ablation) holds the runs; the test rows go to docs/results/ours-ablation/.
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
RUNS=${RUNS:-runs/ablation}
RESULTS=${RESULTS:-docs/results/ours-ablation}
STEPS=${STEPS:-300000}
mkdir -p "$RUNS" "$RESULTS"
for item in "$@"; do
  name=${item%%:*}; seed=${item##*:}
  case $name in
    paper)  opts=(--world Train) ;;                                                     # the paper's configuration
    stall)  opts=(--world Train --action speed --start-speed-max 5) ;;                   # + no absorbing stall
    metric) opts=(--world Train --observation metric --action speed --start-speed-max 5) ;;  # + metric observation
    ours)   opts=(--world TrainClustered --observation metric --action speed --start-speed-max 5) ;;  # + dense patches
    # + 10 Hz decisions, with the 100 s horizon and outcome window of the 1 Hz runs kept in seconds
    ours10) opts=(--world TrainClustered --observation metric --action speed --start-speed-max 5
                  --decision-hz 10 --gamma 0.999 --temp-size 1000) ;;
    *) echo "ablation.sh: unknown configuration '$name' (expected paper, stall, metric, ours or ours10)" >&2; exit 2 ;;
  esac
  method=rl-1hz; [ "$name" = ours10 ] && method=rl-10hz   # each policy is tested at its own decision rate
  out="$RUNS/$name-seed$seed"
  if [ ! -f "$out/policy/policy.json" ]; then
    resume=(); [ -f "$out/checkpoint/state.json" ] && resume=(--resume)
    "$PY" -m uavnav_mj.train "${opts[@]}" --steps "$STEPS" --seed "$seed" --collector inline --threads 1 \
      --checkpoint-every 50000 --no-progress --out "$out" "${resume[@]}"
  fi
  json="$RESULTS/$name-seed$seed.json"
  resume=(); [ -f "$json.episodes.jsonl" ] && resume=(--resume)
  [ -f "$json" ] || [ -f "$json.gz" ] || "$PY" -m uavnav_mj.eval --world Train --method "$method" --policy "$out/policy" \
    --episodes 500 --seed 5000 --workers 1 --no-progress --json "$json" "${resume[@]}"
done
