"""Where a filter's time goes: per method, on seeded episodes (tuning seeds by default), the share of
flight time spent slow, with the shield overriding, near the target, and squeezing between cylinders.

    .venv/bin/python scripts/time_budget.py --episodes 50                 # lidar-cbf, goal-cbf, ensemble-lidar-cbf
    .venv/bin/python scripts/time_budget.py --method goal-cbf --world DenseStatic --json out.json

Per successful episode, decision by decision (ground truth from the simulator):

* ``slow``: the UAV's speed under 2 m/s;
* ``override``: the filter changed the policy's v_des by more than 0.5 m/s (``|v* - v_des|``), and
  the mean size of that change;
* ``near_target``: within 10 m of the target (where the CLF slows the approach);
* ``gap``: two cylinder surfaces within 2.5 m + the UAV's diameter of the UAV at once (a passage);
* ``time / bound``: mission time over the straight-line bound (start distance / v_max).

Prints one line per (world, method) with each share as a mean over episodes and its 95 % bootstrap
interval (``uavnav_mj.core.stats.bootstrap_ci``).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from uavnav_mj.core.stats import bootstrap_ci
from uavnav_mj.eval import make_env
from uavnav_mj.eval.episodes import policy_for
from uavnav_mj.policies.methods import method, run_episode
from uavnav_mj.policies.policy import DEFAULT_POLICY, Policy

SLOW = 2.0
OVERRIDE = 0.5
NEAR_TARGET = 10.0
GAP = 2.5


class Budget:
    """A ``frame_hook`` that classifies every decision of one episode."""

    def __init__(self) -> None:
        self.rows: list[tuple[bool, float, bool, bool]] = []

    def __call__(self, env, info) -> None:
        u = env.unwrapped if hasattr(env, "unwrapped") else env
        if "v_des" not in info:
            return  # after reset
        p = u.position[:2]
        speed = float(np.hypot(*u.velocity))
        change = float(np.hypot(*(np.asarray(info["v_star"]) - np.asarray(info["v_des"]))))
        near = float(np.hypot(*(p - u.target))) < NEAR_TARGET
        xy, r, _ = u.obstacles()
        surface = np.hypot(*(xy - p).T) - r
        gap = int(np.sum(surface < GAP + 2 * u.config.r_uav)) >= 2
        self.rows.append((speed < SLOW, change, near, gap))


def episode(world: str, name: str, seed: int, policy) -> dict:
    m = method(name)
    pol = policy_for(m, policy)
    env = make_env(world, m, pol)
    budget = Budget()
    row = run_episode(env, pol, seed, frame_hook=budget)
    env.close()
    a = np.array(budget.rows, dtype=float) if budget.rows else np.zeros((1, 4))
    over = a[:, 1] > OVERRIDE
    return {"seed": seed, "outcome": row["outcome"],
            "time_over_bound": row["mission_time"] / (row["start_distance"] / env.config.v_max),
            "slow": float(a[:, 0].mean()), "override": float(over.mean()),
            "override_size": float(a[over, 1].mean()) if over.any() else 0.0,
            "near_target": float(a[:, 2].mean()), "gap": float(a[:, 3].mean())}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--method", action="append", help="repeatable (default: lidar-cbf, goal-cbf, ensemble-lidar-cbf)")
    p.add_argument("--world", action="append", choices=("DenseStatic", "DenseDynamic"))
    p.add_argument("--episodes", type=int, default=50)
    p.add_argument("--seed", type=int, default=5000, help="default 5000: tuning seeds")
    p.add_argument("--policy", default=DEFAULT_POLICY)
    p.add_argument("--json", type=Path)
    args = p.parse_args(argv)
    names = args.method or ["lidar-cbf", "goal-cbf", "ensemble-lidar-cbf"]
    for n in names:
        try:
            method(n)
        except ValueError as exc:
            p.error(str(exc))
    policy = Policy.load(args.policy)
    out = []
    keys = ("time_over_bound", "slow", "override", "override_size", "near_target", "gap")
    print(f"{'world':<13}{'method':<20}{'n':>4}  " + "  ".join(f"{k:<22}" for k in keys))
    for world in args.world or ["DenseStatic", "DenseDynamic"]:
        for name in names:
            eps = [episode(world, name, args.seed + i, policy) for i in range(args.episodes)]
            succ = [e for e in eps if e["outcome"] == "success"]
            entry = {"world": world, "method": name, "episodes": len(eps), "successes": len(succ), "rows": eps}
            cells = []
            for k in keys:
                vals = [e[k] for e in succ]
                if vals:
                    lo, hi = bootstrap_ci(vals, np.mean)
                    entry[k] = {"mean": float(np.mean(vals)), "ci95": [lo, hi]}
                    cells.append(f"{np.mean(vals):.3f} ({lo:.3f}-{hi:.3f})")
                else:
                    cells.append("-")
            out.append(entry)
            print(f"{world:<13}{name:<20}{len(succ):>4}  " + "  ".join(f"{c:<22}" for c in cells), flush=True)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        from uavnav_mj.core import provenance

        doc = {"command": " ".join(["scripts/time_budget.py", *(argv or sys.argv[1:])]),
               "git_commit": provenance.git_commit(), "versions": provenance.software_versions("proxsuite", "daqp"),
               **provenance.machine(), "seed": args.seed, "policy": args.policy, "results": out}
        args.json.write_text(json.dumps(doc, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
