#!/usr/bin/env bash
# Everything measured of ours-zeroshot after its training runs (issue 12), each step resumable:
#   bash scripts/research/ours_report.sh ablation # tuning seeds: the 3e5-step runs in TrainClustered-v0 (ablation.sh did Train-v0)
#   bash scripts/research/ours_report.sh select   # tuning seeds: ours' three seeds after 6e5 steps, in both training worlds
#   bash scripts/research/ours_report.sh test     # Train-v0 test of the three seeds (RUN=corners|...): 1000 episodes, seeds 1000-1999
#   bash scripts/research/ours_report.sh test-policy # the same test of POLICY (default: the shipped ours-zeroshot)
#   bash scripts/research/ours_report.sh edges    # tuning seeds: the TrainEdges-v0 ablation (patches against the walls)
#   bash scripts/research/ours_report.sh longer   # tuning seeds: the TrainEdges runs continued to 1.2e6 steps
#   bash scripts/research/ours_report.sh walls    # tuning seeds: the TrainWalls-v0 ablation (starts at a wall, moving target)
#   bash scripts/research/ours_report.sh fields   # tuning seeds: the TrainFields-v0 ablation (starts beside a field at a wall)
#   bash scripts/research/ours_report.sh cross    # tuning seeds: the TrainCross-v0 ablation (missions across a field from its wall)
#   bash scripts/research/ours_report.sh corners  # tuning seeds: the TrainCorners-v0 ablation (those fields in corners)
#   bash scripts/research/ours_report.sh confined # tuning seeds: the TrainConfined-v0 ablation (patches keep their moving ones)
#   bash scripts/research/ours_report.sh motion   # tuning seeds: the motion observation (the scan of 1 s ago beside today's)
#   bash scripts/research/ours_report.sh cautious # tuning seeds: the cautious reward (a failure costs 300, not 100)
#   bash scripts/research/ours_report.sh 2hz      # tuning seeds: decisions at 2 Hz in training, tested at 2 Hz (rl-2hz)
#   bash scripts/research/ours_report.sh filter   # tuning seeds: lidar-cbf in the training loop, judged through lidar-cbf
#   bash scripts/research/ours_report.sh filter3  # tuning seeds: round 9, the filter in the loop over three seeds (filter_rule.py)
#   bash scripts/research/ours_report.sh four     # tuning seeds: round 10, TrainFourCorners (a dense field in each corner)
#   bash scripts/research/ours_report.sh bearing  # tuning seeds: round 11, the bearing action (heading relative to the target's)
#   bash scripts/research/ours_report.sh brake    # tuning seeds: round 12, a stopping-distance penalty in the reward
#   bash scripts/research/ours_report.sh brake-walls # tuning seeds: round 13, that penalty with the walls in it
#   bash scripts/research/ours_report.sh wide     # tuning seeds: round 14, 256 x 256 networks (--net-arch 256 256)
#   bash scripts/research/ours_report.sh ego      # tuning seeds: round 15, the egocentric observation (--observation ego)
#   bash scripts/research/ours_report.sh ego-confirm # fresh tuning seeds: round 16, the ego seeds 0-2 on 1,000 new episodes
#   bash scripts/research/ours_report.sh ego-select  # tuning seeds: the ego seeds in the seven worlds of the shipping rule
#   bash scripts/research/ours_report.sh precise  # tuning seeds: round 17, the ego configuration in TrainCornersPrecise
#   bash scripts/research/ours_report.sh arrival  # tuning seeds: round 18, the ego configuration in TrainArrival
#   bash scripts/research/ours_report.sh arrival-select  # tuning seeds: round 18's choice among its seeds, should it adopt
#   bash scripts/research/ours_report.sh ensemble # fresh tuning seeds: round 19, the mean of the three ego seeds against seed 2
#   bash scripts/research/ours_report.sh ensemble-new # fresh tuning seeds: round 20, the mean of three new ego seeds
#   bash scripts/research/ours_report.sh ensemble-c # after round 20: a third ensemble (ego seeds 6-8), for the spread
#   bash scripts/research/ours_report.sh intervention # tuning seeds: round 21 (issue 34), a penalty on the filter's intervention
#   bash scripts/research/ours_report.sh intervention-ensemble # fresh tuning seeds: round 21's stage 2, seeds 3-5
#   bash scripts/research/ours_report.sh fresh    # after the choice: the shipped ours-zeroshot raw on 500 acceptance seeds a world
#   bash scripts/research/ours_report.sh transfer # after the choice: every seed of RUN=corners|... raw in the dense worlds
#   bash scripts/research/ours_report.sh filtered # after the choice: every seed of RUN through lidar-cbf in the dense worlds
# ours' runs were continued from 3e5 to 6e5 steps (train --steps 600000 --resume); their 3e5 policies are
# kept as RUNS/ours-seedS/policy-300k.
# Tuning seeds (5000-5699) only for the choice; no dense world before the policy is shipped.
# RUNS=DIR (default runs/ablation) holds the runs; results go to docs/results/ours-ablation and docs/results/ours.
# WORKERS=N (default 1; 2 for transfer) evaluation processes (the episodes are seeded one by one: the same results
# with any N). POLICY and NAME: see test-policy and fresh.
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
RUNS=${RUNS:-runs/ablation}
mkdir -p docs/results/ours-ablation docs/results/ours
evaluate() {  # evaluate JSON ARGS...: run (or resume, or skip if done) one eval into JSON
  local json=$1; shift
  [ -f "$json" ] || [ -f "$json.gz" ] && return 0  # done (docs/results/ours-ablation and ours/ are kept as .json.gz)
  local resume=(); [ -f "$json.episodes.jsonl" ] && resume=(--resume)
  "$PY" -m uavnav_mj.eval "$@" --workers "${WORKERS:-1}" --no-progress --json "$json" "${resume[@]}"
}
trained() {  # trained DIR STEPS: the policy in DIR is the run's export after STEPS steps
  "$PY" -c "import json, sys; m = json.load(open(sys.argv[1] + '/policy.json')); sys.exit(m['num_timesteps'] != int(sys.argv[2]))" "$1" "$2" \
    || { echo "ours_report.sh: $1 is not the policy after $2 steps" >&2; exit 1; }
}
world_suffix() {  # world_suffix WORLD: the results file's suffix for WORLD ("" for Train, -clustered, -edges)
  case $1 in Train) echo "" ;; TrainClustered) echo -clustered ;; TrainEdges) echo -edges ;;
    TrainWalls) echo -walls ;; TrainFields) echo -fields ;; TrainCross) echo -cross ;;
    TrainCorners) echo -corners ;; TrainConfined) echo -confined ;; TrainFourCorners) echo -four ;;
    TrainCornersPrecise) echo -precise ;; TrainArrival) echo -arrival ;;
    *) echo "ours_report.sh: no results suffix for world '$1'" >&2; exit 2 ;; esac
}
tune_seeds() {  # tune_seeds RUN WORLD...: each seed in SEEDS (default 0 1 2) of RUN's 6e5-step policy in each WORLD,
  # raw at TUNE_METHOD (default rl-1hz: the rate the runs were trained at)
  local run=$1 seed world suffix; shift
  for seed in ${SEEDS:-0 1 2}; do
    trained "$(policy_600k "$run-seed$seed")" 600000
    for world in "$@"; do
      suffix=$(world_suffix "$world")
      evaluate "docs/results/ours-ablation/$run-seed$seed$suffix.json" --world "$world" \
        --method "${TUNE_METHOD:-rl-1hz}" --policy "$(policy_600k "$run-seed$seed")" --episodes 500 --seed 5000
    done
  done
}
policy_label() {  # policy_label POLICY: NAME if set, else the policy's folder name (a run's "policy" folder: the run's)
  local b; b=$(basename "$1"); [ "$b" = policy ] && b=$(basename "$(dirname "$1")")
  echo "${NAME:-$b}"
}
ensemble_of() {  # ensemble_of NAME DIR SEED...: the mean-action ensemble NAME of those ego seeds' 6e5-step runs,
  # built once into RUNS/DIR/policy (make_ensemble.py reads each run's policy/)
  local name=$1 dir=$2 seed runs=(); shift 2
  for seed in "$@"; do trained "$RUNS/ego-seed$seed/policy" 600000; runs+=("$RUNS/ego-seed$seed"); done
  [ -f "$RUNS/$dir/policy/policy.json" ] || "$PY" scripts/make_ensemble.py --name "$name" --out "$RUNS/$dir/policy" \
    "${runs[@]}"
}
policy_600k() {  # policy_600k NAME: the run's 6e5-step policy (kept as policy-600k once a run went on)
  if [ -d "$RUNS/$1/policy-600k" ]; then echo "$RUNS/$1/policy-600k"; else echo "$RUNS/$1/policy"; fi
}
case ${1:-} in
  ablation)  # the 3e5-step ablation runs in TrainClustered-v0 (ablation.sh tested them in Train-v0)
    for name in paper-seed0 stall-seed0 metric-seed0 ours-seed0 ours-seed1 ours-seed2; do
      policy="$RUNS/$name/policy"; [ -d "$RUNS/$name/policy-300k" ] && policy="$RUNS/$name/policy-300k"
      trained "$policy" 300000
      evaluate "docs/results/ours-ablation/$name-clustered.json" --world TrainClustered --method rl-1hz \
        --policy "$policy" --episodes 500 --seed 5000
    done ;;
  select)  # ours' three seeds at 6e5 steps (the final configuration) in both training worlds: the choice
    for seed in 0 1 2; do
      trained "$RUNS/ours-seed$seed/policy" 600000
      for world in Train TrainClustered; do
        suffix=$(world_suffix "$world")  # a plain assignment, so that set -e stops on an unknown world
        evaluate "docs/results/ours-ablation/ours-seed$seed-600k$suffix.json" --world "$world" --method rl-1hz \
          --policy "$RUNS/ours-seed$seed/policy" --episodes 500 --seed 5000
      done
    done ;;
  longer)  # the TrainEdges runs continued to 1.2e6 steps (train --steps 1200000 --resume), in the three training
    # worlds: does more training help? (an ablation on tuning seeds; the shipped policy is the 6e5 one)
    # SEEDS="0 1" picks seeds (two invocations on disjoint seeds can share the machine's two cores)
    for seed in ${SEEDS:-0 1 2}; do
      trained "$RUNS/edges-seed$seed/policy" 1200000
      for world in TrainEdges Train TrainClustered; do
        suffix=$(world_suffix "$world")
        evaluate "docs/results/ours-ablation/edges-seed$seed-1200k$suffix.json" --world "$world" --method rl-1hz \
          --policy "$RUNS/edges-seed$seed/policy" --episodes 500 --seed 5000
      done
    done ;;
  test)  # a configuration's three seeds (6e5 steps): Train-v0's test, 1000 episodes; RUN=corners (the shipped
    # configuration, the default), or another run name (ours: the TrainClustered one shipped first; edges, fields, ...)
    # SEEDS (default 0 1 2) picks the seeds (RUN=ego SEEDS="3 4 5": round 20's members)
    run=${RUN:-corners}
    for seed in ${SEEDS:-0 1 2}; do
      trained "$(policy_600k "$run-seed$seed")" 600000
      evaluate "docs/results/ours/train-test-$run-seed$seed.json" --world Train --method rl-1hz \
        --policy "$(policy_600k "$run-seed$seed")" --episodes 1000 --seed 1000
    done ;;
  test-policy)  # Train-v0's test of POLICY (default ours-zeroshot, a shipped name or a policy folder): 1000
    # episodes, seeds 1000-1999, to docs/results/ours/train-test-<NAME, or its folder's name>.json
    policy=${POLICY:-ours-zeroshot}
    evaluate "docs/results/ours/train-test-$(policy_label "$policy").json" --world Train --method rl-1hz \
      --policy "$policy" --episodes 1000 --seed 1000 ;;
  edges)  # the wall-patch ablation: ours' configuration trained in TrainEdges against the same in TrainClustered
    # (both seed 0, 6e5 steps, the process collector), and ours' shipped seeds, in the three training worlds
    # seeds 1 and 2 in TrainEdges: the final configuration's other seeds, and the choice of the shipped one
    # (the TrainEdges runs went on to 1.2e6 steps: their 6e5 policies are kept as RUNS/edges-seedS/policy-600k)
    names="clustered-proc-seed0 edges-seed0 edges-seed1 edges-seed2"
    for name in $names; do
      trained "$(policy_600k "$name")" 600000
    done
    for world in TrainEdges Train TrainClustered; do
      suffix=$(world_suffix "$world")
      for name in $names; do
        evaluate "docs/results/ours-ablation/$name$suffix.json" --world "$world" --method rl-1hz \
          --policy "$(policy_600k "$name")" --episodes 500 --seed 5000
      done
    done
    for seed in 0 1 2; do
      evaluate "docs/results/ours-ablation/ours-seed$seed-600k-edges.json" --world TrainEdges --method rl-1hz \
        --policy "$RUNS/ours-seed$seed/policy" --episodes 500 --seed 5000
    done ;;
  walls|fields)  # the wall-start ablations: ours' configuration trained in TrainWalls / TrainFields (seeds in SEEDS,
    # default 0 1 2; 6e5 steps, the process collector) in the training worlds, the TrainEdges seeds (the control)
    # in the new world(s), and for fields the TrainWalls seeds in TrainFields-v0
    worlds="TrainWalls TrainEdges Train TrainClustered"; controls="edges"
    [ "$1" = fields ] && { worlds="TrainFields $worlds"; controls="edges walls"; }
    for control in $controls; do
      for seed in 0 1 2; do
        [ -d "$RUNS/$control-seed$seed" ] || continue
        trained "$(policy_600k "$control-seed$seed")" 600000
        for world in TrainWalls TrainFields; do
          [[ " $worlds " == *" $world "* ]] || continue
          suffix=$(world_suffix "$world")
          evaluate "docs/results/ours-ablation/$control-seed$seed$suffix.json" --world "$world" --method rl-1hz \
            --policy "$(policy_600k "$control-seed$seed")" --episodes 500 --seed 5000
        done
      done
    done
    tune_seeds "$1" $worlds ;;
  cross|corners|confined)  # missions across a field: ours' configuration trained in TrainCross / TrainCorners /
    # TrainConfined (seeds in SEEDS, default 0 1 2; 6e5 steps, the process collector) in the training worlds, and the
    # control's seeds in CONTROLS (TrainFields for cross and corners, TrainCorners for confined) in the new world
    new=TrainCross; control=fields; worlds="TrainCross TrainFields TrainWalls TrainEdges Train TrainClustered"
    [ "$1" = corners ] && { new=TrainCorners; worlds="TrainCorners $worlds"; }
    [ "$1" = confined ] && { new=TrainConfined; control=corners; worlds="TrainConfined TrainCorners $worlds"; }
    suffix=$(world_suffix "$new")
    for seed in ${CONTROLS:-0 1 2}; do
      trained "$(policy_600k "$control-seed$seed")" 600000
      evaluate "docs/results/ours-ablation/$control-seed$seed$suffix.json" --world "$new" --method rl-1hz \
        --policy "$(policy_600k "$control-seed$seed")" --episodes 500 --seed 5000
    done
    tune_seeds "$1" $worlds ;;
  motion|cautious)  # TrainCorners' configuration with --observation metric-motion / --reward pbrs-cautious (seeds in
    # SEEDS, default 0 1 2; 6e5 steps) in the eight training worlds; their control, TrainCorners, has them all already
    tune_seeds "$1" TrainConfined TrainCorners TrainCross TrainFields TrainWalls TrainEdges Train TrainClustered ;;
  2hz)  # TrainCorners' configuration with decisions at 2 Hz (--decision-hz 2 --gamma 0.995 --temp-size 200 --reward
    # pbrs-2hz: the 1 Hz runs' horizon, outcome window and reward per second; SEEDS, default 0 1 2), tested at 2 Hz
    TUNE_METHOD=rl-2hz tune_seeds 2hz TrainCorners TrainConfined TrainCross TrainFields TrainWalls TrainEdges Train \
      TrainClustered ;;
  filter)  # TrainCorners' configuration with lidar-cbf in the training loop at 10 Hz (train --filter lidar-cbf
    # --filter-hz 10; SEEDS, default 0 1 2): through the filter as trained (rl-1hz-lidar-cbf) and at 10 Hz
    # (lidar-cbf) beside goal-cbf, 100 tuning episodes of TrainCorners-v0 (time ratios: scripts/time_ratio.py
    # --json F --pair rl-1hz-lidar-cbf:goal-cbf), then raw at 1 Hz in the eight training worlds; the control, the
    # shipped ours-zeroshot then (now ours-corners), through the same filters first
    evaluate docs/results/ours-ablation/corners-seed0-corners-filtered.json --world TrainCorners \
      --method goal-cbf --method rl-1hz-lidar-cbf --method lidar-cbf --policy ours-corners --episodes 100 --seed 5000
    for seed in ${SEEDS:-0 1 2}; do
      [ -d "$RUNS/filter-seed$seed" ] || continue
      trained "$(policy_600k "filter-seed$seed")" 600000
      evaluate "docs/results/ours-ablation/filter-seed$seed-corners-filtered.json" --world TrainCorners \
        --method goal-cbf --method rl-1hz-lidar-cbf --method lidar-cbf --policy "$(policy_600k "filter-seed$seed")" \
        --episodes 100 --seed 5000
    done
    tune_seeds filter TrainCorners TrainConfined TrainCross TrainFields TrainWalls TrainEdges Train TrainClustered ;;
  filter3)  # round 9 (scripts/research/filter_rule.py states the rule): on TrainCorners-v0 tuning seeds 5500-5699, never
    # used before it, goal-cbf and the shipped policy through lidar-cbf at 10 Hz (the control, as the benchmark
    # flies it), then each seed of the filter runs through lidar-cbf as trained and at 10 Hz; then raw at 1 Hz in Train-v0 and
    # TrainCorners-v0 (500 tuning episodes, seeds 5000-5499); then the rule's verdict
    evaluate docs/results/ours-ablation/corners-seed0-corners-5500.json --world TrainCorners \
      --method goal-cbf --method lidar-cbf --policy ours-corners --episodes 200 --seed 5500
    for seed in ${SEEDS:-0 1 2}; do
      trained "$(policy_600k "filter-seed$seed")" 600000
      evaluate "docs/results/ours-ablation/filter-seed$seed-corners-5500.json" --world TrainCorners \
        --method rl-1hz-lidar-cbf --method lidar-cbf --policy "$(policy_600k "filter-seed$seed")" \
        --episodes 200 --seed 5500
    done
    tune_seeds filter Train TrainCorners
    "$PY" scripts/research/filter_rule.py --seeds ${SEEDS:-0 1 2} ;;
  intervention)  # round 21 (intervention_rule.py states the rule): on TrainCorners-v0 tuning seeds 6000-6199, never used
    # before it, goal-cbf and the shipped ensemble through lidar-cbf at 10 Hz (the control); then seed 3 of the configuration
    # trained with --reward pbrs-intervention --filter lidar-cbf --filter-hz 10 (RUNS/intervention-seed3) as trained and at
    # 10 Hz; then raw at 1 Hz in Train-v0 (500 tuning episodes, seeds 5000-5499); then the rule's verdict
    evaluate docs/results/ours-ablation/ensemble-corners-6000.json --world TrainCorners \
      --method goal-cbf --method lidar-cbf --policy mptd3-corners-ensemble --episodes 200 --seed 6000
    for seed in ${SEEDS:-3}; do
      trained "$RUNS/intervention-seed$seed/policy" 600000
      evaluate "docs/results/ours-ablation/intervention-seed$seed-corners-6000.json" --world TrainCorners \
        --method rl-1hz-lidar-cbf --method lidar-cbf --policy "$RUNS/intervention-seed$seed/policy" \
        --episodes 200 --seed 6000
      evaluate "docs/results/ours-ablation/intervention-seed$seed.json" --world Train --method rl-1hz \
        --policy "$RUNS/intervention-seed$seed/policy" --episodes 500 --seed 5000
    done
    "$PY" scripts/research/intervention_rule.py --seeds ${SEEDS:-3} ;;
  intervention-ensemble)  # round 21, stage 2 (intervention_rule.py --ensemble states it): the mean action of seeds
    # 3-5 (RUNS/intervention-seedS, 6e5 steps each) against the shipped ensemble through lidar-cbf at 10 Hz, on fresh
    # TrainCorners-v0 tuning seeds 6200-6999; its raw Train-v0 (500, seeds 5000-5499); then the verdict
    for seed in 3 4 5; do trained "$RUNS/intervention-seed$seed/policy" 600000; done
    [ -f "$RUNS/intervention-ensemble/policy/policy.json" ] || "$PY" scripts/make_ensemble.py \
      --name intervention-ensemble --out "$RUNS/intervention-ensemble/policy" \
      "$RUNS/intervention-seed3" "$RUNS/intervention-seed4" "$RUNS/intervention-seed5"
    evaluate docs/results/ours-ablation/ensemble-corners-6200.json --world TrainCorners \
      --method goal-cbf --method lidar-cbf --policy mptd3-corners-ensemble --episodes 800 --seed 6200
    evaluate docs/results/ours-ablation/intervention-ensemble-corners-6200.json --world TrainCorners \
      --method rl-1hz-lidar-cbf --method lidar-cbf --policy "$RUNS/intervention-ensemble/policy" \
      --episodes 800 --seed 6200
    evaluate docs/results/ours-ablation/intervention-ensemble.json --world Train --method rl-1hz \
      --policy "$RUNS/intervention-ensemble/policy" --episodes 500 --seed 5000
    "$PY" scripts/research/intervention_rule.py --ensemble ;;
  four)  # round 10: TrainCorners' configuration trained in TrainFourCorners (SEEDS, default 0 1 2), raw at 1 Hz in
    # TrainFourCorners-v0 and the eight training worlds (the control, TrainCorners seed 0, has those already); the
    # control, ours-corners (that seed's policy, ours-zeroshot until round 16), in TrainFourCorners-v0, beside it
    evaluate docs/results/ours-ablation/corners-seed0-four.json --world TrainFourCorners --method rl-1hz \
      --policy ours-corners --episodes 500 --seed 5000
    tune_seeds four TrainFourCorners TrainCorners TrainConfined TrainCross TrainFields TrainWalls TrainEdges Train \
      TrainClustered ;;
  bearing)  # round 11: TrainCorners' configuration with the bearing action (train --action bearing; SEEDS, default
    # 0 1): through lidar-cbf at 10 Hz on TrainCorners-v0 tuning seeds 5500-5599, paired with the control's
    # corners-seed0-corners-5500.json (filter3 made it), then raw at 1 Hz in TrainCorners-v0 and Train-v0 (500
    # tuning episodes, seeds 5000-5499); then the verdict of the rule in docs/research/ours.md (scripts/research/bearing_rule.py)
    for seed in ${SEEDS:-0 1}; do
      trained "$(policy_600k "bearing-seed$seed")" 600000
      evaluate "docs/results/ours-ablation/bearing-seed$seed-corners-5500.json" --world TrainCorners \
        --method lidar-cbf --policy "$(policy_600k "bearing-seed$seed")" --episodes 100 --seed 5500
    done
    SEEDS=${SEEDS:-0 1} tune_seeds bearing TrainCorners Train
    "$PY" scripts/research/bearing_rule.py --seeds ${SEEDS:-0 1} ;;
  brake|brake-walls|wide|ego)  # rounds 12-15: TrainCorners' configuration with --reward pbrs-brake /
    # pbrs-brake-walls / --net-arch 256 256 / --observation ego (SEEDS, default 0 1), raw at 1 Hz in
    # TrainCorners-v0, TrainConfined-v0 and Train-v0 (500 tuning episodes,
    # seeds 5000-5499); the control, TrainCorners seed 0 (the shipped policy), has them already; then the rule
    SEEDS=${SEEDS:-0 1} tune_seeds "$1" TrainCorners TrainConfined Train
    "$PY" scripts/research/corners_rule.py --run "$1" --seeds ${SEEDS:-0 1} ;;
  precise)  # round 17: the ego configuration trained in TrainCornersPrecise (SEEDS, default 0 1) raw at 1 Hz in
    # TrainCornersPrecise-v0, TrainCorners-v0, TrainConfined-v0 and Train-v0 (500 tuning episodes, seeds
    # 5000-5499); the control, ego seed 2 (ours-zeroshot), in TrainCornersPrecise-v0 first; then the rule
    SEEDS=2 tune_seeds ego TrainCornersPrecise
    SEEDS=${SEEDS:-0 1} tune_seeds precise TrainCornersPrecise TrainCorners TrainConfined Train
    "$PY" scripts/research/corners_rule.py --run precise --seeds ${SEEDS:-0 1} ;;
  ego-confirm)  # round 16: the control (TrainCorners seed 0) and the ego seeds 0-2 raw at 1 Hz on 1,000 fresh
    # TrainCorners-v0 episodes (seeds 7000-7999), seed 2 also in TrainCorners-v0, TrainConfined-v0 and Train-v0 (500
    # tuning episodes, as round 15's seeds); then round 16's rule
    evaluate docs/results/ours-ablation/corners-seed0-corners-7000.json --world TrainCorners --method rl-1hz \
      --policy ours-corners --episodes 1000 --seed 7000
    for seed in 0 1 2; do
      trained "$(policy_600k "ego-seed$seed")" 600000
      evaluate "docs/results/ours-ablation/ego-seed$seed-corners-7000.json" --world TrainCorners --method rl-1hz \
        --policy "$(policy_600k "ego-seed$seed")" --episodes 1000 --seed 7000
    done
    SEEDS=2 tune_seeds ego TrainCorners TrainConfined Train
    "$PY" scripts/research/corners_rule.py --confirm ;;
  ego-select)  # round 16's choice among the ego seeds (SEEDS, default 0 1 2), should it adopt them: raw at 1 Hz in the
    # seven training worlds of the shipping rule (500 tuning episodes, seeds 5000-5499), before any dense world
    tune_seeds ego TrainCorners Train TrainClustered TrainEdges TrainWalls TrainFields TrainCross
    "$PY" - ${SEEDS:-0 1 2} <<'PYEOF'
import sys
from uavnav_mj.core.resultfiles import read_json
suffixes = ["-corners", "", "-clustered", "-edges", "-walls", "-fields", "-cross"]
for seed in sys.argv[1:]:
    rows = [read_json(f"docs/results/ours-ablation/ego-seed{seed}{x}.json")["results"][0] for x in suffixes]
    print(f"ego seed {seed}: {sum(r['success'] for r in rows)} of {sum(r['episodes'] for r in rows)} over the seven worlds")
PYEOF
    ;;
  arrival)  # round 18: the ego configuration trained in TrainArrival (SEEDS, default 0 1) raw at 1 Hz in
    # TrainArrival-v0, TrainCorners-v0, TrainConfined-v0 and Train-v0 (500 tuning episodes, seeds 5000-5499);
    # the control, ego seed 2 (ours-zeroshot), in TrainArrival-v0 first; then the rule
    SEEDS=2 tune_seeds ego TrainArrival
    SEEDS=${SEEDS:-0 1} tune_seeds arrival TrainArrival TrainCorners TrainConfined Train
    "$PY" scripts/research/corners_rule.py --run arrival --seeds ${SEEDS:-0 1} ;;
  arrival-select)  # round 18's choice among its seeds (SEEDS, default 0 1 2), should it adopt them: each seed's
    # tuning successes summed over the rule's four worlds, before any dense world
    tune_seeds arrival TrainArrival TrainCorners TrainConfined Train
    "$PY" scripts/research/corners_rule.py --run arrival --select --seeds ${SEEDS:-0 1 2} ;;
  ensemble)  # round 19: the mean-action ensemble of the ego seeds 0-2 against ego seed 2 (ours-zeroshot), raw at
    # 1 Hz: both on 1,000 fresh TrainCorners-v0 episodes (seeds 8000-8999), the ensemble on the tuning files'
    # worlds (500 episodes, seeds 5000-5499); then the rule
    ensemble_of ours-ensemble ego-ensemble 0 1 2
    for name in ego-seed2 ego-ensemble; do
      evaluate "docs/results/ours-ablation/$name-corners-8000.json" --world TrainCorners --method rl-1hz \
        --policy "$RUNS/$name/policy" --episodes 1000 --seed 8000
    done
    for world in TrainCorners TrainConfined Train; do
      evaluate "docs/results/ours-ablation/ego-ensemble$(world_suffix "$world").json" --world "$world" \
        --method rl-1hz --policy "$RUNS/ego-ensemble/policy" --episodes 500 --seed 5000
    done
    "$PY" scripts/research/corners_rule.py --ensemble ;;
  ensemble-new)  # round 20: the mean-action ensemble of the new ego seeds 3-5 against ego seed 2 (ours-zeroshot), raw
    # at 1 Hz on 3,000 fresh episodes (seeds 9000-9999 of TrainCorners-v0, TrainConfined-v0, TrainArrival-v0), the
    # ensemble on Train-v0's tuning episodes (500, seeds 5000-5499); then the rule
    ensemble_of ours-ensemble-new ego-ensemble-new 3 4 5
    for name in ego-seed2 ego-ensemble-new; do
      for world in TrainCorners TrainConfined TrainArrival; do
        evaluate "docs/results/ours-ablation/$name$(world_suffix "$world")-9000.json" --world "$world" \
          --method rl-1hz --policy "$RUNS/$name/policy" --episodes 1000 --seed 9000
      done
    done
    evaluate docs/results/ours-ablation/ego-ensemble-new.json --world Train --method rl-1hz \
      --policy "$RUNS/ego-ensemble-new/policy" --episodes 500 --seed 5000
    "$PY" scripts/research/corners_rule.py --ensemble-new ;;
  ensemble-c)  # a report after round 20, never a choice: the mean of three new ego seeds 6-8 (trained as round 20's),
    # for the spread over ensembles: its Train-v0 test and raw in the dense worlds on the benchmark's seeds, and
    # the same of its members
    ensemble_of ours-ensemble-c ego-ensemble-c 6 7 8
    POLICY="$RUNS/ego-ensemble-c/policy" NAME=ego-ensemble-c bash "$0" test-policy
    evaluate docs/results/ours/transfer-ensemble-c.json --world DenseStatic --world DenseDynamic --method rl-1hz \
      --method rl-10hz --policy "$RUNS/ego-ensemble-c/policy" --episodes 100 --seed 1000
    RUN=ego SEEDS="6 7 8" bash "$0" test
    RUN=ego SEEDS="6 7 8" WORKERS=${WORKERS:-1} bash "$0" transfer ;;
  fresh)  # round 18's report after its decision, never a choice: POLICY (default ours-zeroshot) raw at 1 Hz and
    # 10 Hz in both dense worlds on acceptance seeds 18000-18499, which nothing of ours was tuned or chosen on
    policy=${POLICY:-ours-zeroshot}
    evaluate "docs/results/ours/fresh-$(policy_label "$policy").json" --world DenseStatic --world DenseDynamic --method rl-1hz \
      --method rl-10hz --policy "$policy" --episodes 500 --seed 18000 ;;
  transfer)  # a report after the policy was shipped, never a choice: each of a configuration's three seeds raw at
    # 1 Hz and 10 Hz in both dense worlds on the default benchmark's seeds (RUN=corners, the shipped
    # configuration and the default, or any other run name: fields, edges, ours, cross, confined, motion, cautious;
    # SEEDS picks)
    run=${RUN:-corners}
    for seed in ${SEEDS:-0 1 2}; do
      json="docs/results/ours/transfer-$run-seed$seed.json"
      [ -f "$json" ] || [ -f "$json.gz" ] || [ ! -d "$RUNS/$run-seed$seed" ] && continue
      trained "$(policy_600k "$run-seed$seed")" 600000
      "$PY" -m uavnav_mj.eval --world DenseStatic --world DenseDynamic --method rl-1hz --method rl-10hz \
        --policy "$(policy_600k "$run-seed$seed")" --episodes 100 --seed 1000 --workers "${WORKERS:-2}" --no-progress \
        --json "$json" $([ -f "$json.episodes.jsonl" ] && echo --resume)
    done ;;
  filtered)  # a report after the decision, never a choice: each seed of RUN (SEEDS, default 0 1 2) through lidar-cbf at
    # 10 Hz in both dense worlds on the default benchmark's seeds, for the time ratio against goal-cbf there
    # (scripts/time_ratio.py --json F --pair lidar-cbf:goal-cbf@docs/results/benchmark.json)
    run=${RUN:-corners}
    for seed in ${SEEDS:-0 1 2}; do
      [ -d "$RUNS/$run-seed$seed" ] || continue
      trained "$(policy_600k "$run-seed$seed")" 600000
      evaluate "docs/results/ours/filtered-$run-seed$seed.json" --world DenseStatic --world DenseDynamic \
        --method lidar-cbf --policy "$(policy_600k "$run-seed$seed")" --episodes 100 --seed 1000
    done ;;
  *) echo "ours_report.sh: expected 'ablation', 'select', 'test', 'edges', 'longer', 'walls', 'fields', 'cross', 'corners', 'confined', 'motion', 'cautious', '2hz', 'filter', 'filter3', 'four', 'bearing', 'brake', 'brake-walls', 'wide', 'ego', 'ego-confirm', 'ego-select', 'precise', 'arrival', 'arrival-select', 'ensemble', 'ensemble-new', 'ensemble-c', 'test-policy', 'fresh', 'transfer' or 'filtered', got '${1:-}'" >&2
     exit 2 ;;
esac
