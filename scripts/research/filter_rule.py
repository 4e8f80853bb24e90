"""Round 9's rule for the filter in the training loop, applied to its result files (issue 12).

    .venv/bin/python scripts/research/filter_rule.py [--dir docs/results/ours-ablation] [--seeds 0 1 2]

Written before any of its episodes were run (docs/research/ours.md, "The filter in the loop over three seeds").
On TrainCorners-v0 tuning seeds 5500-5699, each training seed S of the configuration
(``filter-seedS-corners-5500.json``: the policy as trained, ``rl-1hz-lidar-cbf``, and at 10 Hz,
``lidar-cbf``) is paired episode by episode with the shipped policy flown as the benchmark flies it
(``corners-seed0-corners-5500.json``: ``lidar-cbf``, beside ``goal-cbf`` for the report).
The configuration is adopted iff

* (a) at least two seeds have both paired mission-time ratios (as trained, and at 10 Hz) with
  their bootstrap 95 % interval below 1, and no seed has either interval above 1;
* (b) success through the filter, pooled over the seeds and both ways, is not below the
  control's with the Wilson intervals apart;

and the seed shipped is, among those meeting (a)'s "both below 1" whose raw Train-v0 tuning
success (``filter-seedS.json``, 500 episodes, seeds 5000-5499) is at least 97 %, the one with the
lowest ratio at 10 Hz. Raw success in TrainCorners-v0 (``filter-seedS-corners.json``) is reported,
not a criterion, beside the control's raw files (``corners-seed0.json``, ``corners-seed0-corners.json``).

Two cases the rule's text left open, settled before seeds 1 and 2 finished (nothing of theirs had
been evaluated): a seed with no episode that both it and the control reached counts as neither
below 1 nor above 1; and an adopted configuration with no seed above the raw floor ships nothing
(``ours-zeroshot`` stays). A run over other seeds than 0, 1 and 2 prints a partial report, not
the verdict.
"""

from __future__ import annotations

from pathlib import Path

from uavnav_mj.core.stats import wilson_apart
from uavnav_mj.eval.reports import paired_ratios, ratio_text, successes
from uavnav_mj.studies.rules import RAW_FLOOR, rule_arguments

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "docs" / "results" / "ours-ablation"
WORLD = "TrainCorners"
WAYS = ("rl-1hz-lidar-cbf", "lidar-cbf")
CONTROL = "lidar-cbf"
RULE_SEEDS = (0, 1, 2)


def verdict(seeds: dict[int, list[dict]], control: list[dict], raw_train: dict[int, tuple[int, int]]) -> dict:
    """The rule's verdict from each seed's episodes, the control's and each seed's raw Train-v0 (k, n).

    ``ratios[way]`` is None for a way with no episode that both the seed and the control reached."""
    per_seed, k_all, n_all = {}, 0, 0
    for seed, episodes in sorted(seeds.items()):
        ways = {way: paired_ratios(episodes, way, CONTROL, control).get(WORLD) for way in WAYS}
        below = all(r is not None and r["ci95"][1] < 1.0 for r in ways.values())
        above = any(r is not None and r["ci95"][0] > 1.0 for r in ways.values())
        for way in WAYS:
            k, n = successes(episodes, way, WORLD)
            k_all, n_all = k_all + k, n_all + n
        k, n = raw_train[seed]
        if n == 0:
            raise ValueError(f"seed {seed}: no raw Train-v0 episode to test the {RAW_FLOOR:.0%} floor on")
        per_seed[seed] = {"ratios": ways, "below": below, "above": above,
                          "raw_train": (k, n), "raw_ok": k / n >= RAW_FLOOR}
    k_c, n_c = successes(control, CONTROL, WORLD)
    if n_all == 0 or n_c == 0:
        raise ValueError(f"no {WORLD} episode through the filter ({n_all} of the seeds', {n_c} of the control's)")
    a = sum(s["below"] for s in per_seed.values()) >= 2 and not any(s["above"] for s in per_seed.values())
    b = wilson_apart(k_all, n_all, k_c, n_c) >= 0
    eligible = [s for s, r in per_seed.items() if r["below"] and r["raw_ok"]]
    ship = min(eligible, key=lambda s: per_seed[s]["ratios"]["lidar-cbf"]["ratio"]) if a and b and eligible else None
    return {"per_seed": per_seed, "a": a, "b": b, "success": (k_all, n_all), "control_success": (k_c, n_c),
            "adopted": a and b, "ship": ship}


def main() -> None:
    p, args, load = rule_arguments(__doc__, RULE_SEEDS, "filter3", RESULTS)

    def raw(name: str, world: str) -> tuple[int, int]:
        k, n = successes(load(name), "rl-1hz", world)
        if n == 0:
            p.error(f"{args.dir / name}: no raw rl-1hz episode in {world} (expected 500, seeds 5000-5499)")
        return k, n

    control = load("corners-seed0-corners-5500.json")
    seeds = {s: load(f"filter-seed{s}-corners-5500.json") for s in args.seeds}
    raw_train = {s: raw(f"filter-seed{s}.json", "Train") for s in args.seeds}
    try:
        v = verdict(seeds, control, raw_train)
    except ValueError as exc:
        p.error(str(exc))
    kg, ng = successes(control, "goal-cbf", WORLD)
    k0, n0 = raw("corners-seed0.json", "Train")
    kc0, nc0 = raw("corners-seed0-corners.json", WORLD)
    print(f"control (the shipped policy): raw Train-v0 {k0}/{n0}, raw {WORLD}-v0 {kc0}/{nc0}; goal-cbf {kg}/{ng}")
    for seed, r in v["per_seed"].items():
        k, n = r["raw_train"]
        kc, nc = raw(f"filter-seed{seed}-corners.json", WORLD)
        print(f"seed {seed}: against the control's {CONTROL}: "
              + ", ".join(ratio_text(way, x) for way, x in r["ratios"].items())
              + f"; both below 1: {r['below']}; raw Train-v0 {k}/{n}, raw {WORLD}-v0 {kc}/{nc} (reported)")
    k, n = v["success"]
    kc, nc = v["control_success"]
    print(f"(a) {v['a']}; (b) {v['b']}: success through the filter {k}/{n} against the control's {kc}/{nc}")
    if tuple(sorted(args.seeds)) != RULE_SEEDS:
        print(f"partial report over seeds {sorted(args.seeds)}: the rule's verdict needs seeds 0, 1 and 2")
        return
    if not v["adopted"]:
        print("verdict: not adopted")
    elif v["ship"] is None:
        print(f"verdict: adopted, but no seed faster both ways reaches the raw floor of {RAW_FLOOR:.0%}: "
              "nothing shipped (ours-zeroshot stays)")
    else:
        print(f"verdict: adopted; ship seed {v['ship']}")


if __name__ == "__main__":
    main()
