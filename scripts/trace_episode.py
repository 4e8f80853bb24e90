"""One benchmark episode, decision by decision, in ground truth: where the UAV was and what was near it.

    .venv/bin/python scripts/trace_episode.py --world TrainCorners --method lidar-cbf \\
        --policy ours-zeroshot --seed 5633 [--every 10] [--obstacle 111]
    .venv/bin/python scripts/trace_episode.py --world DenseDynamic --method intervention-lidar-cbf-tracked \\
        --seed 130190 --sensing-latency 1 --every 1     # a method bound to a policy needs no --policy

The episode is the benchmark's own (``uavnav_mj.eval.make_env`` and ``methods.run_episode``, the
same seed), so its outcome and mission time are those of the row in a results file. Every
``--every`` decisions it prints the time, the position, the policy's v_des and the flown v*,
and the cylinder nearest the UAV's surface (or the one ``--obstacle`` names): its index, the gap
(m, surface to surface, the UAV's radius included), its radius and velocity; then the row.
"""

from __future__ import annotations

import argparse

import numpy as np

from uavnav_mj.core.outcomes import RUNNING
from uavnav_mj.eval import make_env
from uavnav_mj.eval.episodes import add_condition_arguments, conditions_of
from uavnav_mj.policies.methods import METHODS, method, run_episode
from uavnav_mj.policies.policy import Policy
from uavnav_mj.worlds.catalog import world_name


def trace(world: str, method_name: str, seed: int, policy=None, every: int = 10,
          obstacle: int | None = None, conditions: dict | None = None) -> tuple[list[dict], dict]:
    """(one record every ``every`` decisions, the episode's result row); ``conditions``: sensing faults
    and the cylinders' top speed, as the benchmark's ``--range-noise`` etc."""
    env = make_env(world, method_name, policy, conditions=conditions)
    records: list[dict] = []
    count = [0]

    def hook(env, info) -> None:
        k = count[0]
        count[0] += 1
        if k % every and info.get("outcome", RUNNING) == RUNNING:
            return
        xy, radii, vel = env.obstacles()
        p = env.position[:2]
        gap = np.hypot(*(xy - p).T) - radii - env.config.r_uav
        if obstacle is not None and not 0 <= obstacle < len(radii):
            raise ValueError(f"--obstacle {obstacle}: the world has cylinders 0-{len(radii) - 1}")
        j = int(np.argmin(gap)) if obstacle is None else obstacle
        records.append({"decision": k, "time": float(info.get("mission_time", 0.0)), "position": p.copy(),
                        "v_des": np.asarray(info.get("v_des", (np.nan, np.nan)), float),
                        "v_star": np.asarray(info.get("v_star", (np.nan, np.nan)), float), "obstacle": j,
                        "gap": float(gap[j]), "radius": float(radii[j]), "obstacle_velocity": vel[j].copy()})

    row = run_episode(env, policy, seed, frame_hook=hook)
    return records, row


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--world", required=True, help="a world name, e.g. TrainCorners or DenseStatic-v0")
    p.add_argument("--method", required=True, help="one of: " + ", ".join(METHODS))
    p.add_argument("--policy", help="a shipped policy's name or a policy directory (methods that use one)")
    p.add_argument("--seed", type=int, required=True)
    p.add_argument("--every", type=int, default=10, help="print every N decisions (default 10)")
    p.add_argument("--obstacle", type=int, help="follow this cylinder instead of the nearest")
    add_condition_arguments(p)
    args = p.parse_args()
    try:
        world = world_name(args.world)
        m = method(args.method)
    except ValueError as exc:
        p.error(str(exc))
    if args.every < 1:
        p.error(f"--every {args.every}: expected a positive number of decisions")
    name = args.policy if args.policy is not None else m.policy  # a method bound to a shipped policy needs none
    if m.uses_policy and name is None:
        p.error(f"--method {m.name} flies a policy: name one with --policy")
    try:
        policy = Policy.load(name) if name is not None else None
        records, row = trace(world, m.name, args.seed, policy, args.every, args.obstacle, conditions_of(args))
    except (ValueError, FileNotFoundError) as exc:
        p.error(str(exc))
    print(f"{'dec':>5} {'t s':>6} {'x':>8} {'y':>8} {'v_des':>13} {'v*':>13} {'cyl':>4} {'gap m':>6} {'r m':>5} "
          f"{'cyl vel':>13}")

    def fmt(v) -> str:
        return f"({v[0]:5.2f},{v[1]:5.2f})"

    for r in records:
        print(f"{r['decision']:5d} {r['time']:6.1f} {r['position'][0]:8.2f} {r['position'][1]:8.2f} "
              f"{fmt(r['v_des']):>13} {fmt(r['v_star']):>13} {r['obstacle']:4d} {r['gap']:6.2f} {r['radius']:5.2f} "
              f"{fmt(r['obstacle_velocity']):>13}")
    print(f"outcome {row['outcome']} at {row['mission_time']:.2f} s, min clearance {row['min_clearance']:.3f} m")


if __name__ == "__main__":
    main()
