"""The rule of rounds 12-15 against the shipped ``TrainCorners`` policy, applied to their result files (issue 12).

    .venv/bin/python scripts/corners_rule.py [--dir docs/results/ours-ablation] [--seeds 0 1] [--run brake]

Written for round 12 before any of its episodes were run (docs/ours.md, "A stopping distance in the reward"). The
control is ``TrainCorners`` seed 0, the shipped ``ours-zeroshot``; every figure is raw at 1 Hz on
tuning episodes (``ours_report.sh`` runs 500, seeds 5000-5499; the script counts what the files
hold). The configuration is adopted iff

* (a) both seeds are above the control in ``TrainCorners-v0`` (``brake-seedS-corners.json``
  against ``corners-seed0-corners.json``), and at least one with the Wilson 95 % intervals apart;
* (b) neither seed is below the control with the intervals apart in ``TrainConfined-v0`` or
  ``Train-v0``, and each reaches the issue's 97 % floor in ``Train-v0``.

Round 13 (``--run brake-walls``, the walls in the penalty), round 14 (``--run wide``, 256 x 256
networks) and round 15 (``--run ego``, the egocentric observation) are judged by the same rule
against the same control.
"""

from __future__ import annotations

import sys
from pathlib import Path

from uavnav_mj.stats import wilson_apart

sys.path.insert(0, str(Path(__file__).parent))  # the scripts beside this one
import filter_rule  # noqa: E402

successes = filter_rule.successes
RAW_FLOOR = filter_rule.RAW_FLOOR
RULE_SEEDS = (0, 1)
RUNS = ("brake", "brake-walls", "wide", "ego")
"""The runs judged by this rule: rounds 12, 13, 14 and 15."""
WORLDS = {"TrainCorners": "-corners", "TrainConfined": "-confined", "Train": ""}
"""The rule's worlds and their result files' suffixes (``ours_report.sh``'s ``world_suffix``)."""


def verdict(raw: dict[int, dict[str, tuple[int, int]]], control: dict[str, tuple[int, int]]) -> dict:
    """The rule's verdict. ``raw[seed][world]`` and ``control[world]``: (successes, episodes) raw at
    1 Hz in each world of WORLDS."""
    per_seed = {}
    for world in WORLDS:
        if control[world][1] == 0:
            raise ValueError(f"the control has no {world}-v0 episode")
    for seed, cells in sorted(raw.items()):
        for world in WORLDS:
            if cells[world][1] == 0:
                raise ValueError(f"seed {seed}: no {world}-v0 episode")
        (k, n), (kc, nc) = cells["TrainCorners"], control["TrainCorners"]
        kt, nt = cells["Train"]
        per_seed[seed] = {"above": k / n > kc / nc, "apart_above": wilson_apart(k, n, kc, nc) > 0,
                          "worse": [w for w in ("TrainConfined", "Train") if wilson_apart(*cells[w], *control[w]) < 0],
                          "floor": kt / nt >= RAW_FLOOR}
    a = all(s["above"] for s in per_seed.values()) and any(s["apart_above"] for s in per_seed.values())
    b = all(not s["worse"] and s["floor"] for s in per_seed.values())
    return {"per_seed": per_seed, "a": a, "b": b, "adopted": a and b}


def main() -> None:
    p, args, load = filter_rule.rule_arguments(__doc__, RULE_SEEDS, lambda a: a.run,
                                               {"--run": {"choices": RUNS, "default": RUNS[0]}})

    def cells(run: str) -> dict[str, tuple[int, int]]:
        return {w: successes(load(f"{run}{suffix}.json"), "rl-1hz", w) for w, suffix in WORLDS.items()}

    control = cells("corners-seed0")
    raw = {s: cells(f"{args.run}-seed{s}") for s in args.seeds}
    try:
        v = verdict(raw, control)
    except ValueError as exc:
        p.error(str(exc))
    print("control (TrainCorners seed 0): " + ", ".join(f"{w}-v0 {k}/{n}" for w, (k, n) in control.items()))
    for seed, r in v["per_seed"].items():
        print(f"seed {seed}: " + ", ".join(f"{w}-v0 {k}/{n}" for w, (k, n) in raw[seed].items())
              + f"; above in TrainCorners-v0 {r['above']} (intervals apart {r['apart_above']}); "
              + f"worse with intervals apart in {r['worse'] or 'none'}; {RAW_FLOOR:.0%} floor {r['floor']}")
    print(f"(a) {v['a']}; (b) {v['b']}")
    filter_rule.print_two_seed_verdict(args.seeds, RULE_SEEDS, v["adopted"])


if __name__ == "__main__":
    main()
