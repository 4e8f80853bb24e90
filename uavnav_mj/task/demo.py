"""A short demonstration rollout on every world with a scripted goal-seeking policy.

    python -m uavnav_mj.task.demo [--episodes 5] [--seed 0] [--hz 10]

The scripted policy has no obstacle avoidance: it turns towards the target at the full rate and
flies at full speed. It shows the simulator at work (and how often plain goal-seeking collides)
until the learned policy and the safety filter exist. Prints one row per world.
"""

from __future__ import annotations

import argparse
import math
import time
from collections import Counter

import numpy as np

from uavnav_mj.core.geometry import wrap_angle
from uavnav_mj.task.env import OUTCOMES, UavNavEnv
from uavnav_mj.task.observation import BETA
from uavnav_mj.worlds.catalog import WORLDS


def goal_seeking_action(obs: np.ndarray) -> np.ndarray:
    """Full speed; heading rate proportional to the signed angle to the target (from the obs)."""
    yaw = obs[2] * math.pi
    err = wrap_angle(obs[BETA] * math.pi - yaw)
    return np.array([1.0, float(np.clip(err / math.radians(45.0), -1.0, 1.0))], dtype=np.float32)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--hz", type=float, default=10.0, help="decision rate, Hz")
    args = ap.parse_args(argv)
    if args.episodes < 1:
        ap.error(f"--episodes must be >= 1, got {args.episodes}")
    print(f"scripted goal-seeking policy, {args.episodes} episodes per world at {args.hz:g} Hz, seed {args.seed}")
    print(f"{'world':<14}" + "".join(f"{o:>15}" for o in OUTCOMES) + f"{'mission s':>11}{'wall s':>8}")
    for name in WORLDS:
        env = UavNavEnv(name, decision_hz=args.hz)
        counts: Counter[str] = Counter()
        times = []
        t0 = time.perf_counter()
        for ep in range(args.episodes):
            obs, info = env.reset(seed=args.seed + ep)
            done = False
            while not done:
                obs, _, term, trunc, info = env.step(goal_seeking_action(obs))
                done = term or trunc
            counts[info["outcome"]] += 1
            times.append(info["mission_time"])
        wall = time.perf_counter() - t0
        print(f"{name:<14}" + "".join(f"{counts[o]:>15}" for o in OUTCOMES)
              + f"{np.mean(times):>11.1f}{wall:>8.1f}")
        env.close()


if __name__ == "__main__":
    main()
