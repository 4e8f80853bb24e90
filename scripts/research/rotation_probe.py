"""How far a policy's action depends on the world frame: the situations it meets, turned by 90, 180
and 270 degrees about the UAV (walls and all), and the change in its action (issue 12, round 15).

    .venv/bin/python scripts/research/rotation_probe.py [--policy ours-zeroshot] [--world TrainCorners]
        [--episodes 30] [--seed 5000] [--json F]

The physics has no preferred direction, so a turned situation asks for the same action. The policy
flies ``--episodes`` seeded episodes raw at 1 Hz (tuning seeds by default); every observation it
meets is turned (``uavnav_mj.task.observation.turned``) and given to it again. Prints, for each turn, the
mean absolute change of lambda_v and lambda_th (each in [-1, 1]) and the share of decisions whose
lambda_th changes by more than 0.5 (more than 22.5 degrees a second of commanded turn). An ego
policy reads a turned situation as the same observation, so its changes are 0 by construction.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from uavnav_mj.eval import make_env
from uavnav_mj.policies.policy import Policy
from uavnav_mj.task.observation import turned
from uavnav_mj.worlds.catalog import WORLDS


def probe(policy: Policy, world: str, episodes: int, seed: int) -> dict:
    """The probe's figures for ``policy`` flown raw in ``world`` on seeds ``seed`` ... ``seed + episodes - 1``."""
    env = make_env(world, "rl-1hz", policy, track_clearance=False)
    variant = env.config.observation
    seen = []
    for s in range(seed, seed + episodes):
        obs, _ = env.reset(seed=s)
        done = False
        while not done:
            seen.append(obs)
            obs, _, terminated, truncated, _ = env.step(policy(obs))
            done = terminated or truncated
    base = np.array([policy(o) for o in seen])
    out = {"policy": policy.name, "world": world, "observation": variant, "episodes": episodes, "seed": seed,
           "decisions": len(seen), "turns": {}}
    for k in (1, 2, 3):
        diff = np.abs(np.array([policy(turned(variant, o, k)) for o in seen]) - base)
        out["turns"][str(90 * k)] = {"mean_abs_dlambda_v": float(diff[:, 0].mean()),
                                     "mean_abs_dlambda_th": float(diff[:, 1].mean()),
                                     "share_dlambda_th_over_0.5": float((diff[:, 1] > 0.5).mean())}
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policy", default="ours-zeroshot", help="a shipped policy's name or a policy folder")
    p.add_argument("--world", default="TrainCorners", choices=sorted(WORLDS))
    p.add_argument("--episodes", type=int, default=30)
    p.add_argument("--seed", type=int, default=5000)
    p.add_argument("--json", type=Path, default=None, help="also write the figures here")
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error(f"--episodes must be >= 1, got {args.episodes}")
    try:
        policy = Policy.load(args.policy)
        result = probe(policy, args.world, args.episodes, args.seed)
    except (ValueError, FileNotFoundError) as exc:
        p.error(str(exc))
    print(f"{result['policy']} ({result['observation']} observation) in {args.world}-v0, {args.episodes} episodes "
          f"from seed {args.seed}, {result['decisions']} decisions:")
    for turn, r in result["turns"].items():
        print(f"  turned {turn:>3} deg: mean |d lambda_v| {r['mean_abs_dlambda_v']:.3f}, mean |d lambda_th| "
              f"{r['mean_abs_dlambda_th']:.3f}, |d lambda_th| > 0.5 in {100 * r['share_dlambda_th_over_0.5']:.1f} %")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
