"""How long is the path reference's route? The planned path against the straight line, geometry only.

    .venv/bin/python scripts/research/path_length.py --world DenseStatic --seed 1000 --episodes 100

For each seed, the route that ``path-cbf``'s planner (:class:`uavnav_mj.policies.planner.PathPlanner`, its
default margin) lays around the static cylinders from the start to the target, followed in 2 m
steps with a new waypoint at each (no vehicle, no filter, the target where it starts). Printed: the
summed route lengths over the summed straight-line distances, and the median and largest episode
ratio. With the path reference's mission time over the straight line at v_max, it splits
``path-cbf``'s time into its route and its speed.

``--flown`` flies the episodes through ``path-cbf`` instead and counts the decisions at which its
planner fell back to the target with no clear segment to it (the row's ``planner_fallbacks``): how often
the reference was, for a decision, only ``goal-cbf``.
"""

from __future__ import annotations

import argparse

import numpy as np

from uavnav_mj.eval import make_env
from uavnav_mj.policies.methods import PathFilter, method, run_episode
from uavnav_mj.policies.planner import PathPlanner

STEP = 2.0
"""m flown toward the waypoint before the next one is asked for."""


def route(planner: PathPlanner, start: np.ndarray, target: np.ndarray, centres: np.ndarray, radii: np.ndarray,
          arena: tuple[float, float], reach: float = 0.5, max_steps: int = 10_000) -> float:
    """The length of the planner's route from ``start`` to within ``reach`` m of ``target``, m. A route
    that needs the planner's fallback (straight at the target with no clear segment) is refused: its
    length would run through cylinders."""
    pos, length, falls = np.array(start, float), 0.0, planner.fallbacks
    for _ in range(max_steps):
        if float(np.hypot(*(target - pos))) < reach:
            return length
        step = planner.waypoint(pos, target, centres, radii, arena) - pos
        if planner.fallbacks != falls:
            raise RuntimeError(f"at {pos.round(2)}: no clear segment to the target {target} or to any cell "
                               "that leads to it; the route would run through a cylinder")
        n = float(np.hypot(*step))
        if n < 1e-9:
            raise RuntimeError(f"at {pos.round(2)}: the waypoint is where the UAV is, {reach} m or more from "
                               f"the target {target}")
        pos = pos + step / n * min(n, STEP)
        length += min(n, STEP)
    raise RuntimeError(f"no route from {start} to {target} within {max_steps} steps of {STEP} m")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--world", required=True, choices=["DenseStatic", "DenseDynamic"])
    p.add_argument("--seed", type=int, default=1000)
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--flown", action="store_true", help="fly path-cbf and count its planner's fallbacks")
    args = p.parse_args()
    if args.episodes < 1:
        p.error(f"--episodes {args.episodes}: expected at least 1")
    if args.flown:
        falls, decisions, episodes = 0, 0, 0
        for seed in range(args.seed, args.seed + args.episodes):
            env = make_env(args.world, method("path-cbf"))
            row = run_episode(env, None, seed)  # as the benchmark flies it: path-cbf uses no policy
            n = row["planner_fallbacks"]
            falls, decisions, episodes = falls + n, decisions + row["decisions"], episodes + (n > 0)
            env.close()
        print(f"{args.world}, seeds {args.seed}-{args.seed + args.episodes - 1}: path-cbf's planner fell back at "
              f"{falls} of {decisions} decisions, in {episodes} of {args.episodes} episodes")
        return
    lengths, straight = [], []
    for seed in range(args.seed, args.seed + args.episodes):
        env = make_env(args.world, method("path-cbf"))
        env.reset(seed=seed)
        inp = env.unwrapped.filter_input(np.zeros(2))
        lengths.append(route(PathPlanner(), inp.position, inp.target, *PathFilter.static_cylinders(inp), inp.arena))
        straight.append(float(np.hypot(*(inp.target - inp.position))))
        env.close()
    ratio = np.array(lengths) / np.array(straight)
    print(f"{args.world}, seeds {args.seed}-{args.seed + args.episodes - 1}: planned route / straight line "
          f"{sum(lengths) / sum(straight):.3f} (summed), median episode {np.median(ratio):.3f}, largest "
          f"{ratio.max():.3f}")


if __name__ == "__main__":
    main()
