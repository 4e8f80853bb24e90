"""What a trained critic says about the action the actor takes: Q(s, a) across lambda_v.

    .venv/bin/python scripts/research/critic_probe.py --model runs/mptd3-pbrs-random/model.zip [--seed 1027]
        [--decisions 5] [--policy mptd3-pbrs-random]

Flies ``--decisions`` decisions of seed ``--seed`` in ``Train-v0`` with the shipped ``--policy``,
then prints the actor's action there and the first critic's Q(s, (lambda_v, 0)) for lambda_v from
-1 to +1. At a stall (the policy brakes at zero speed, see ``failure_report.py``) a Q that rises
with lambda_v means the critic prefers accelerating and the actor is the one that is wrong. The
model file is a training run's (``runs/<name>/model.zip``; runs are not committed).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--model", type=Path, required=True)
    p.add_argument("--seed", type=int, default=1027)
    p.add_argument("--decisions", type=int, default=5)
    p.add_argument("--policy", default="mptd3-pbrs-random")
    args = p.parse_args()
    if not args.model.is_file():
        p.error(f"--model {str(args.model)!r}: no such file (a training run's model.zip)")
    import torch

    from uavnav_mj.policies.policy import Policy
    from uavnav_mj.task.env import UavNavEnv
    from uavnav_mj.train.td3 import FastTD3

    # the buffer is not needed to query the networks
    model = FastTD3.load(args.model, device="cpu", custom_objects={"replay_buffer_kwargs": {}, "buffer_size": 10})
    policy = Policy.load(args.policy)
    env = UavNavEnv("Train", decision_hz=1.0)
    obs, _ = env.reset(seed=args.seed)
    for _ in range(args.decisions):
        obs, *_ = env.step(policy(obs))
    model_action = model.predict(obs, deterministic=True)[0]
    print(f"seed {args.seed} after {args.decisions} decisions: speed {obs[3] * env.config.v_max:.2f} m/s; "
          f"shipped actor {np.round(policy(obs), 3)}, model actor {np.round(model_action, 3)}")
    lam = np.linspace(-1.0, 1.0, 11)
    with torch.no_grad():
        o = torch.as_tensor(obs[None]).repeat(len(lam), 1)
        a = torch.as_tensor(np.stack([lam, np.zeros_like(lam)], 1), dtype=torch.float32)
        q = model.critic(o, a)[0].squeeze(1).numpy()
    print("lambda_v  Q")
    for lv, qv in zip(lam, q):
        print(f"{lv:8.1f}  {qv:7.3f}")


if __name__ == "__main__":
    main()
