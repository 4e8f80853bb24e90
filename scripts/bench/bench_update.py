"""The TD3 gradient update alone: stock SB3 TD3, FastTD3's autograd update and its hand-written one, side by side.

    .venv/bin/python scripts/bench/bench_update.py [--rounds 15] [--updates 200] [--env] [--threads 1]

Every variant has the shipped network and batch ([128, 128], batch 128, ``TrainConfig``'s learning rate,
tau, delay and noise) and its own copy of one multi-pool buffer of 5,000 transitions: random data of the
environment's shapes, or with ``--env`` random-action steps of ``uavnav_mj/Train-v0``. Each round runs
``--updates`` updates of every variant (``train(gradient_steps, batch_size)`` as the training loop calls
it, ``gradient_steps = TrainConfig.gradient_steps``), in a rotating order so that load from other
processes hits all variants alike; printed: the median and the fastest round's microseconds per update,
and the ratio of the medians to stock SB3.

* ``sb3``: ``stable_baselines3.TD3`` (one ``ContinuousCritic`` Linear stack per critic, autograd, Adam)
* ``fast-autograd``: ``FastTD3(update_impl="autograd")``, the update before the hand-written one
* ``fast-manual``: ``FastTD3(update_impl="manual")``, the default (``"auto"``) for the shipped networks
"""

from __future__ import annotations

import argparse
import copy
import os
import statistics
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402
from stable_baselines3 import TD3  # noqa: E402
from stable_baselines3.common.logger import configure  # noqa: E402

import uavnav_mj  # noqa: E402,F401
from uavnav_mj.train.buffers import MultiPoolReplayBuffer  # noqa: E402
from uavnav_mj.train.td3 import FastTD3  # noqa: E402
from uavnav_mj.train.trainer import TrainConfig  # noqa: E402

TRANSITIONS = 5000
VARIANTS = {
    "sb3": (TD3, {}),
    "fast-autograd": (FastTD3, {"update_impl": "autograd"}),
    "fast-manual": (FastTD3, {"update_impl": "manual"}),
}


def fill(buffer: MultiPoolReplayBuffer, use_env: bool, seed: int = 0) -> None:
    """``TRANSITIONS`` transitions: random-action steps of Train-v0, or random data of its shapes."""
    rng = np.random.default_rng(seed)
    if use_env:
        env = gym.make("uavnav_mj/Train-v0")
        obs, _ = env.reset(seed=seed)
        for _ in range(TRANSITIONS):
            action = rng.uniform(-1, 1, 2).astype(np.float32)
            next_obs, reward, terminated, truncated, info = env.step(action)
            info = {**info, "TimeLimit.truncated": truncated and not terminated}
            buffer.add(obs[None], next_obs[None], action[None], np.array([reward]), np.array([terminated or truncated]),
                       [info])
            obs = env.reset()[0] if terminated or truncated else next_obs
        env.close()
    else:
        for _ in range(TRANSITIONS):
            done = rng.random() < 0.01
            buffer.add(rng.uniform(-1, 1, (1, 18)), rng.uniform(-1, 1, (1, 18)), rng.uniform(-1, 1, (1, 2)),
                       rng.normal(size=1), np.array([done]), [{"is_success": bool(rng.random() < 0.5)}])
    buffer.end_pending_episodes()


def build(algo, kwargs: dict, buffer: MultiPoolReplayBuffer, cfg: TrainConfig):
    model = algo("MlpPolicy", _Spaces(), learning_rate=cfg.learning_rate, batch_size=cfg.batch_size, tau=cfg.tau,
                 gamma=cfg.gamma, policy_delay=cfg.policy_delay, target_policy_noise=cfg.target_policy_noise,
                 target_noise_clip=cfg.target_noise_clip, policy_kwargs={"net_arch": list(cfg.net_arch)},
                 replay_buffer_class=MultiPoolReplayBuffer, buffer_size=10_000, seed=0, device="cpu", **kwargs)
    model.replay_buffer = copy.deepcopy(buffer)
    model.set_logger(configure(None, []))
    return model


class _Spaces(gym.Env):
    """The training environment's spaces, without its physics (the update never steps an environment)."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (18,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)

    def reset(self, *, seed=None, options=None):
        return np.zeros(18, np.float32), {}

    def step(self, action):
        return np.zeros(18, np.float32), 0.0, True, False, {}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rounds", type=int, default=15)
    p.add_argument("--updates", type=int, default=200, help="updates per variant per round")
    p.add_argument("--env", action="store_true", help="fill the buffer from Train-v0 instead of random data")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    cfg = TrainConfig()
    buffer = MultiPoolReplayBuffer(10_000, _Spaces.observation_space, _Spaces.action_space, device="cpu", seed=0)
    fill(buffer, args.env)
    models = {name: build(*VARIANTS[name], buffer, cfg) for name in args.variants}
    steps = cfg.gradient_steps
    calls = max(1, args.updates // steps)
    for model in models.values():  # warm-up (the manual update builds its buffers on its first call)
        model.train(gradient_steps=steps, batch_size=cfg.batch_size)
    times: dict[str, list[float]] = {name: [] for name in models}
    names = list(models)
    for r in range(args.rounds):
        for name in names[r % len(names):] + names[:r % len(names)]:
            model = models[name]
            t = time.perf_counter()
            for _ in range(calls):
                model.train(gradient_steps=steps, batch_size=cfg.batch_size)
            times[name].append((time.perf_counter() - t) / (calls * steps) * 1e6)
    base = statistics.median(times[names[0]])
    print(f"torch {torch.__version__}, {args.threads} thread(s), net {list(cfg.net_arch)}, batch {cfg.batch_size}, "
          f"{'Train-v0' if args.env else 'random'} buffer of {TRANSITIONS}; {args.rounds} rounds x {calls * steps} "
          f"updates per variant")
    print(f"{'variant':<15} {'us/update':>10} {'fastest':>9} {'ratio':>7} {'min per 1e6':>12}")
    for name, ts in times.items():
        med = statistics.median(ts)
        print(f"{name:<15} {med:>10.0f} {min(ts):>9.0f} {base / med:>6.2f}x {med / 60:>12.1f}")


if __name__ == "__main__":
    main()
