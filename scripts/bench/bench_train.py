"""Training throughput: stock SB3 TD3 against our FastTD3 setup, side by side, on the real environment.

    .venv/bin/python scripts/bench/bench_train.py [--steps 20000] [--threads 1]

Each configuration trains on ``uavnav_mj/Train-v0`` (MuJoCo physics, 1 Hz decisions, multi-pool
buffer) for ``--steps`` environment steps after 1,000 random warm-up steps, one update per step.
Printed per configuration: updates/s of the update alone, environment steps/s end to end, and the
projected wall time of a 1e6-step run; then the ratios against stock SB3.

* ``sb3-default``: stock ``TD3`` with its defaults ([400, 300] networks, batch 256, one update per step)
* ``sb3-lean``: stock ``TD3`` with our network and batch ([128, 128], batch 128), 4 updates every 4 steps
* ``fast-autograd``: ``FastTD3(update_impl="autograd")`` (batched twin critic, fused Adam, autograd)
* ``fast``: ``FastTD3`` with its default, hand-written update (no autograd; flat Adam), the shipped settings
* ``pipeline``: ``fast`` fed by the collector process (``train --collector process``, the default;
  :mod:`uavnav_mj.train.pipeline`): the environment steps while the learner updates
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import TD3
from stable_baselines3.common.noise import NormalActionNoise

import uavnav_mj  # noqa: F401
from uavnav_mj.train.buffers import MultiPoolReplayBuffer
from uavnav_mj.train.pipeline import pipelined_td3_class
from uavnav_mj.train.td3 import FastTD3
from uavnav_mj.train.trainer import TrainConfig, make_vec_env

WARMUP = 1000


def run(name: str, algo, steps: int, env=None, **kw) -> dict[str, float]:
    env = gym.make("uavnav_mj/Train-v0") if env is None else env
    model = algo("MlpPolicy", env, learning_starts=WARMUP, seed=0, device="cpu",
                 action_noise=NormalActionNoise(np.zeros(2), 0.1 * np.ones(2)),
                 replay_buffer_class=MultiPoolReplayBuffer, replay_buffer_kwargs={"temp_size": 100, "eta": 0.5},
                 **kw)
    spent, counted = [0.0], [0]
    train = model.train

    def timed_train(gradient_steps: int, batch_size: int) -> None:
        t = time.perf_counter()
        train(gradient_steps=gradient_steps, batch_size=batch_size)
        spent[0] += time.perf_counter() - t
        counted[0] += gradient_steps

    model.train = timed_train
    model.learn(WARMUP)
    t0 = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    wall = time.perf_counter() - t0
    updates = counted[0]
    env.close()
    return {"name": name, "updates_per_s": updates / spent[0], "steps_per_s": steps / wall,
            "hours_per_1e6": 1e6 / (steps / wall) / 3600, "updates": updates}


def main() -> None:  # (spawns the collector process: keep the __main__ guard below)
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=20_000)
    p.add_argument("--threads", type=int, default=1)
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    cfg = TrainConfig()
    lean = {"policy_kwargs": {"net_arch": list(cfg.net_arch)}, "batch_size": cfg.batch_size,
            "train_freq": cfg.train_freq, "gradient_steps": cfg.gradient_steps}
    results = [
        run("sb3-default", TD3, args.steps),
        run("sb3-lean", TD3, args.steps, **lean),
        run("fast-autograd", FastTD3, args.steps, update_impl="autograd", **lean),
        run("fast", FastTD3, args.steps, **lean),
        run("pipeline", pipelined_td3_class(), args.steps,
            env=make_vec_env(TrainConfig(collector="process", learning_starts=WARMUP)), **lean),
    ]
    base = results[0]
    print(f"torch threads {args.threads}, {args.steps} steps each after {WARMUP} warm-up steps")
    print(f"{'config':<14} {'updates/s':>10} {'env steps/s':>12} {'h per 1e6':>10} {'upd ratio':>10} {'e2e ratio':>10}")
    for r in results:
        print(f"{r['name']:<14} {r['updates_per_s']:>10.0f} {r['steps_per_s']:>12.0f} {r['hours_per_1e6']:>10.2f} "
              f"{r['updates_per_s'] / base['updates_per_s']:>10.2f} {r['steps_per_s'] / base['steps_per_s']:>10.2f}")


if __name__ == "__main__":
    main()
