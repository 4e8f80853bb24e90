"""Side-by-side A/B of shield settings on tuning seeds: the same seeds through each arm.

Two suites. ``crowd``: ``oracle-cbf`` (or ``--method``) in a crowded stress world (30 moving
cylinders at up to 3 m/s, :func:`uavnav_mj.eval.stress.crowded_world`) under the three attackers, 60-s
episodes, where the shield often has no admissible command. ``policy``: the benchmark's own
episodes (the main policy through ``oracle-cbf``, ``lidar-cbf`` and ``goal-cbf`` in both dense
worlds), to see that nothing else moved. Arms (``--arms``): ``old`` (the rules before round 2 of
the shield: sets alone when nothing is admissible, no evasive backups for candidates, no reversal
rule, no commitment), ``new`` (the shipped ``SHIELD_PARAMS``) and ``velocity`` (a round-3
candidate). Prints collisions with 95 % Wilson
intervals per arm and writes every episode to ``--jsonl`` (appends; resumable).

    .venv/bin/python scripts/research/ab_shield.py crowd --seed 6300 --episodes 144 \
        --jsonl docs/results/shield-ab/crowd.jsonl
    .venv/bin/python scripts/research/ab_shield.py policy --seed 5200 --episodes 130 \
        --jsonl docs/results/shield-ab/policy.jsonl
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from uavnav_mj.core.stats import wilson
from uavnav_mj.eval.stress import ATTACKERS, crowded_world, stress_episode
from uavnav_mj.safety.params import SHIELD_PARAMS

ARMS = {
    "old": dataclasses.replace(SHIELD_PARAMS, likely_weight=0.0, unsafe_no_reversal=False, evasive_backups=False,
                               commit=0.0),
    "new": SHIELD_PARAMS,
    "velocity": dataclasses.replace(SHIELD_PARAMS, reversal_of_velocity=True),
}
"""``velocity``: a candidate for round 3, the nominal's reversal judged against the velocity flown
after a brake (round 2's acceptance collisions came through that gap)."""
KEEP = ("outcome", "min_clearance", "shield_unsafe", "mission_time")


def episodes(suite: str, seeds: range, methods: list[str]):
    if suite == "crowd":
        world = crowded_world()
        for seed in seeds:
            for m in methods:
                for attacker in ATTACKERS:
                    yield {"seed": seed, "world": world.name, "method": m, "attacker": attacker}, \
                        dict(world=world, method_name=m, seed=seed, attacker=attacker, duration=60.0)
    else:
        from uavnav_mj.policies.policy import DEFAULT_POLICY, Policy

        policy = Policy.load(DEFAULT_POLICY)
        for seed in seeds:
            for world in ("DenseStatic", "DenseDynamic"):
                for m in methods:
                    yield {"seed": seed, "world": world, "method": m}, \
                        dict(world=world, method_name=m, seed=seed, policy=policy)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("suite", choices=("crowd", "policy"))
    p.add_argument("--seed", type=int, required=True, help="first seed (tuning seeds 5000-9999 only)")
    p.add_argument("--episodes", type=int, default=100, help="seeds per cell")
    p.add_argument("--method", action="append", default=None)
    p.add_argument("--jsonl", type=Path, required=True)
    p.add_argument("--arms", default="old,new", help=f"comma-separated, of {', '.join(ARMS)} (default old,new)")
    args = p.parse_args(argv)
    arms = [a for a in args.arms.split(",") if a]
    unknown = [a for a in arms if a not in ARMS]
    if unknown or not arms:
        p.error(f"--arms {args.arms!r}: expected a comma-separated list of {', '.join(ARMS)}")
    if not (5000 <= args.seed and args.seed + args.episodes <= 10000):
        p.error(f"--seed {args.seed} --episodes {args.episodes}: tuning seeds are 5000-9999")
    methods = args.method or (["oracle-cbf"] if args.suite == "crowd" else ["oracle-cbf", "lidar-cbf", "goal-cbf"])
    args.jsonl.parent.mkdir(parents=True, exist_ok=True)
    done = set()
    if args.jsonl.exists():
        for line in args.jsonl.read_text().splitlines():
            r = json.loads(line)
            done.add((r["seed"], r["world"], r["method"], r.get("attacker"), r["arm"]))
    with args.jsonl.open("a") as out:
        for key, kwargs in episodes(args.suite, range(args.seed, args.seed + args.episodes), methods):
            for arm in arms:
                params = ARMS[arm]
                if (key["seed"], key["world"], key["method"], key.get("attacker"), arm) in done:
                    continue
                row = stress_episode(shield=params, **kwargs)
                out.write(json.dumps({**key, "arm": arm, **{k: row.get(k) for k in KEEP}}) + "\n")
                out.flush()
    report(args.jsonl)
    return 0


def report(path: Path) -> None:
    rows = [json.loads(line) for line in path.read_text().splitlines()]
    cells: dict[tuple, dict[str, list]] = defaultdict(lambda: defaultdict(list))
    for r in rows:
        cells[(r["world"], r["method"])][r["arm"]].append(r)
    print(f"{'world':<16}{'method':<12}{'arm':<9}{'episodes':>9}{'collisions':>11}  {'95 % CI':<15}"
          f"{'success':>8}{'unsafe episodes':>16}{'mean time s':>12}")
    for (world, m), arms in sorted(cells.items()):
        for arm in ARMS:
            eps = arms.get(arm, [])
            if not eps:
                continue
            n, c = len(eps), sum(e["outcome"] == "collision" for e in eps)
            lo, hi = wilson(c, n)
            print(f"{world:<16}{m:<12}{arm:<9}{n:>9}{c:>11}  {100 * lo:5.2f}-{100 * hi:5.2f} %  "
                  f"{sum(e['outcome'] == 'success' for e in eps):>7}{sum(e['shield_unsafe'] > 0 for e in eps):>16}"
                  f"{np.mean([e['mission_time'] for e in eps]):>12.2f}")


if __name__ == "__main__":
    sys.exit(main())
