"""Round 11's rule for the bearing action, applied to its result files (issue 12).

    .venv/bin/python scripts/research/bearing_rule.py [--dir docs/results/ours-ablation] [--seeds 0 1]

Written before any of its episodes were run (docs/research/ours.md, "The bearing action"). The control is
``ours-corners`` (``TrainCorners`` seed 0, the shipped ``ours-zeroshot`` until round 16). The
configuration is adopted iff

* (a) through ``lidar-cbf`` at 10 Hz on ``TrainCorners-v0`` tuning seeds 5500-5599
  (``bearing-seedS-corners-5500.json``), each seed's mission-time ratio, paired episode by episode
  with the control's (``corners-seed0-corners-5500.json``), has its bootstrap 95 % interval below
  1, and the seeds' pooled success there is not below the control's on those seeds with the Wilson
  intervals apart;
* (b) raw at 1 Hz on 500 tuning episodes (5000-5499), no seed is below the control in
  ``TrainCorners-v0`` (``corners-seed0-corners.json``) with the Wilson intervals apart, and each
  seed reaches the issue's 97 % floor in ``Train-v0`` (``bearing-seedS.json``).

The ratio against ``goal-cbf`` on the same seeds is printed beside it and decides nothing. A seed
with no episode that both it and the control reached counts as not below 1.
"""

from __future__ import annotations

from pathlib import Path

from uavnav_mj.core.stats import wilson_apart
from uavnav_mj.eval.reports import paired_ratios, ratio_text, successes
from uavnav_mj.studies.rules import RAW_FLOOR, print_two_seed_verdict, rule_arguments

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "docs" / "results" / "ours-ablation"
WORLD = "TrainCorners"
METHOD = "lidar-cbf"
FILTER_SEEDS = range(5500, 5600)
RULE_SEEDS = (0, 1)


def verdict(filtered: dict[int, list[dict]], control: list[dict], raw_corners: dict[int, tuple[int, int]],
            raw_train: dict[int, tuple[int, int]], control_corners: tuple[int, int]) -> dict:
    """The rule's verdict. ``filtered[seed]``: the seed's episodes through the filter; ``control``:
    the control's (only seeds in FILTER_SEEDS count); ``raw_*``: (successes, episodes) raw at 1 Hz."""
    control = [e for e in control if e["seed"] in FILTER_SEEDS]
    per_seed, k_all, n_all = {}, 0, 0
    for seed, episodes in sorted(filtered.items()):
        episodes = [e for e in episodes if e["seed"] in FILTER_SEEDS]
        ratio = paired_ratios(episodes, METHOD, METHOD, control).get(WORLD)
        goal = paired_ratios(episodes, METHOD, "goal-cbf", control).get(WORLD)
        k, n = successes(episodes, METHOD, WORLD)
        k_all, n_all = k_all + k, n_all + n
        (kc, nc), (kt, nt) = raw_corners[seed], raw_train[seed]
        if nc == 0 or nt == 0:
            raise ValueError(f"seed {seed}: no raw episode ({nc} in {WORLD}-v0, {nt} in Train-v0)")
        per_seed[seed] = {"ratio": ratio, "goal_ratio": goal, "success": (k, n),
                          "faster": ratio is not None and ratio["ci95"][1] < 1.0,
                          "raw_corners": (kc, nc), "raw_train": (kt, nt),
                          "raw_corners_ok": wilson_apart(kc, nc, *control_corners) >= 0,
                          "raw_train_ok": kt / nt >= RAW_FLOOR}
    k_c, n_c = successes(control, METHOD, WORLD)
    if n_all == 0 or n_c == 0:
        raise ValueError(f"no {WORLD} episode through the filter ({n_all} of the seeds', {n_c} of the control's)")
    a = all(s["faster"] for s in per_seed.values()) and wilson_apart(k_all, n_all, k_c, n_c) >= 0
    b = all(s["raw_corners_ok"] and s["raw_train_ok"] for s in per_seed.values())
    return {"per_seed": per_seed, "a": a, "b": b, "success": (k_all, n_all), "control_success": (k_c, n_c),
            "adopted": a and b}


def main() -> None:
    p, args, load = rule_arguments(__doc__, RULE_SEEDS, "bearing", RESULTS)

    def raw(name: str, world: str) -> tuple[int, int]:
        return successes(load(name), "rl-1hz", world)

    control = load("corners-seed0-corners-5500.json")
    try:
        v = verdict({s: load(f"bearing-seed{s}-corners-5500.json") for s in args.seeds}, control,
                    {s: raw(f"bearing-seed{s}-corners.json", WORLD) for s in args.seeds},
                    {s: raw(f"bearing-seed{s}.json", "Train") for s in args.seeds},
                    raw("corners-seed0-corners.json", WORLD))
    except ValueError as exc:
        p.error(str(exc))
    for seed, r in v["per_seed"].items():
        (k, n), (kc, nc), (kt, nt) = r["success"], r["raw_corners"], r["raw_train"]
        print(f"seed {seed}: through {METHOD} {k}/{n}; " + ratio_text("against the control", r["ratio"])
              + "; " + ratio_text("against goal-cbf (reported)", r["goal_ratio"])
              + f"; raw {WORLD}-v0 {kc}/{nc}, raw Train-v0 {kt}/{nt}")
    (k, n), (kc, nc) = v["success"], v["control_success"]
    print(f"(a) {v['a']}: pooled success through the filter {k}/{n} against the control's {kc}/{nc}; (b) {v['b']}")
    print_two_seed_verdict(args.seeds, RULE_SEEDS, v["adopted"])


if __name__ == "__main__":
    main()
