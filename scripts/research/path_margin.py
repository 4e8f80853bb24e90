"""Tune the ground-truth path reference's margin (``PlannerParams.margin``) on tuning seeds.

    .venv/bin/python scripts/research/path_margin.py --world DenseStatic --seed 5000 --episodes 100 \
        --margins 0.6 1.2 2.0 3.0 --json docs/results/path-reference/margin-DenseStatic.json

Flies ``goal-cbf`` and ``path-cbf`` with each margin on the same seeds and prints, per margin, the
success and the paired ratio of summed mission times against ``goal-cbf`` (bootstrap 95 % interval
over the episodes both reached). ``path-cbf`` is a reference, not ours: tuning it on dense-world
tuning seeds (5000-9999) touches nothing of ``ours-zeroshot``. The margin chosen here is then the
default of :class:`uavnav_mj.policies.planner.PlannerParams`, and the reference is reported on other seeds.
"""

from __future__ import annotations

import argparse
import functools
import sys
from pathlib import Path

import numpy as np

from uavnav_mj.core.provenance import write_episode_report
from uavnav_mj.core.stats import sum_ratio, wilson
from uavnav_mj.eval import TIMING_KEYS, make_env
from uavnav_mj.policies.methods import method, path_cbf_filter, register_method, run_episode
from uavnav_mj.policies.planner import PlannerParams


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--world", required=True, choices=["DenseStatic", "DenseDynamic"])
    p.add_argument("--seed", type=int, default=5000)
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--margins", type=float, nargs="+", default=[0.6, 1.2, 2.0, 3.0])
    p.add_argument("--json", type=Path)
    args = p.parse_args()
    if not (5000 <= args.seed and args.seed + args.episodes <= 10000):
        p.error(f"--seed {args.seed} --episodes {args.episodes}: tuning uses seeds 5000-9999 only")
    if args.episodes < 1:
        p.error(f"--episodes {args.episodes}: expected at least 1")
    if not all(np.isfinite(m) and m >= 0 for m in args.margins) or len({f"{m:g}" for m in args.margins}) < len(
            args.margins):
        p.error(f"--margins {args.margins}: expected distinct finite numbers >= 0")
    names = {}
    for margin in args.margins:
        names[margin] = f"path-cbf-m{margin:g}"
        register_method(names[margin], functools.partial(path_cbf_filter, params=PlannerParams(margin=margin)),
                        f"path-cbf, margin {margin:g} m",
                        uses_policy=False, safety=True, replace=True)
    rows = []
    for seed in range(args.seed, args.seed + args.episodes):
        for name in ("goal-cbf", *names.values()):  # as the benchmark flies them: neither uses a policy
            row = run_episode(make_env(args.world, method(name)), None, seed, explain=True)
            row = {k: v for k, v in row.items() if k not in TIMING_KEYS}  # wall clock
            rows.append({"world": args.world, "method": name, "seed": seed, **row})
        print(f"seed {seed}: " + ", ".join(f"{r['method']} {r['outcome']} {r['mission_time']:.1f} s"
                                            for r in rows[-len(names) - 1:]), file=sys.stderr, flush=True)
    goal = {r["seed"]: r["mission_time"] for r in rows if r["method"] == "goal-cbf" and r["outcome"] == "success"}
    print(f"{args.world}, seeds {args.seed}-{args.seed + args.episodes - 1}; goal-cbf "
          f"{len(goal)} / {args.episodes}, mean {np.mean(list(goal.values())):.1f} s")
    for margin, name in names.items():
        mine = {r["seed"]: r["mission_time"] for r in rows if r["method"] == name and r["outcome"] == "success"}
        both = sorted(set(mine) & set(goal))
        r = sum_ratio(np.array([mine[s] for s in both]), np.array([goal[s] for s in both]))
        lo, hi = wilson(len(mine), args.episodes)
        fails = {o: sum(x["method"] == name and x["outcome"] == o for x in rows)
                 for o in ("collision", "out_of_bounds", "timeout")}
        print(f"margin {margin:g} m: success {len(mine)} / {args.episodes} ({100 * lo:.1f}-{100 * hi:.1f} %), "
              f"failures {fails}; time against goal-cbf {r['ratio']:.3f} ({r['ci95'][0]:.3f}-{r['ci95'][1]:.3f}) "
              f"over {r['seeds']} paired episodes")
    if args.json:
        write_episode_report(args.json, " ".join(["scripts/research/path_margin.py", *sys.argv[1:]]), vars(args) | {
            "json": str(args.json)}, rows)


if __name__ == "__main__":
    main()
