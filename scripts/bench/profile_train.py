"""Where a training run's time goes: cProfile of FastTD3 with the shipped settings on Train-v0.

    .venv/bin/python scripts/bench/profile_train.py [--steps 5000]

Trains ``--steps`` environment steps (after 1,000 random warm-up steps, unprofiled) and prints the
share of the profiled time spent in the update (``FastTD3.train``), the environment step, and inside
the environment the Python attitude controller (``thrusts``) and ``mj_step``, and in SB3's
``predict``. Profiling slows Python code more than compiled code, so the shares are indicative.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats

PARTS = (  # label, (file suffix, function name)
    ("update (FastTD3.train)", ("uavnav_mj/train/td3.py", "train")),
    ("environment step (UavNavEnv.step)", ("uavnav_mj/task/env.py", "step")),
    ("  attitude controller (thrusts)", ("uavnav_mj/sim/controller.py", "thrusts")),
    ("  mj_step", ("~", "<built-in method mujoco._functions.mj_step>")),
    ("SB3 predict", ("stable_baselines3/common/base_class.py", "predict")),
)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=5000)
    args = p.parse_args()
    if args.steps < 1:
        p.error(f"--steps must be >= 1, got {args.steps}")
    import torch

    from uavnav_mj.train.trainer import TrainConfig, build_model, make_vec_env

    cfg = TrainConfig(steps=args.steps + 1000, learning_starts=1000)
    torch.set_num_threads(cfg.torch_threads)
    model = build_model(cfg, make_vec_env(cfg), None)
    model.learn(1000)
    prof = cProfile.Profile()
    prof.enable()
    model.learn(args.steps, reset_num_timesteps=False)
    prof.disable()
    stats = pstats.Stats(prof).stats  # {(file, line, name): (cc, nc, tottime, cumtime, callers)}
    total = sum(v[2] for v in stats.values())
    print(f"{args.steps} steps profiled, {total:.1f} s in all")
    for label, (suffix, name) in PARTS:
        cum = max((v[3] for (f, _, n), v in stats.items() if f.endswith(suffix) and n == name), default=0.0)
        print(f"  {label:<36} {cum:6.1f} s  {cum / total:5.0%}")


if __name__ == "__main__":
    main()
