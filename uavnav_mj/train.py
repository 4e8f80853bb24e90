"""Train MPTD3 (or plain TD3) on the MuJoCo training worlds: ``python -m uavnav_mj.train``.

Every hyperparameter lives in :class:`TrainConfig`, with the reason for each choice where the paper
is silent. A run writes into ``--out``:

* ``episodes.csv``: one row per finished training episode (step, length, outcome, return, ...);
* ``tb/``: TensorBoard logs (SB3's and ours: ``rollout/success_rate_100``);
* ``checkpoint/``: model and replay buffer every ``--checkpoint-every`` steps (``--resume`` picks it up);
* at the end ``model.zip`` (SB3), ``policy/`` (the shippable weights + JSON, see :mod:`uavnav_mj.policy`)
  and ``metadata.json`` (environment configuration, hyperparameters, versions, seed, wall time, commit).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import os
import platform
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from uavnav_mj import provenance
from uavnav_mj.config import world_name

TRAIN_WORLDS = ("Train", "TrainFixed")
REWARDS = ("pbrs", "pbrs-exact", "baseline")
BUFFERS = ("mptd3", "plain")
EPISODE_FIELDS = ("step", "episode", "length", "outcome", "success", "return", "mission_time")


@dataclass(frozen=True)
class TrainConfig:
    """One training run. Defaults are the shipped policies' settings."""

    world: str = "Train"
    reward: str = "pbrs"
    buffer: str = "mptd3"
    steps: int = 1_000_000
    """Environment steps (1 Hz decisions), the paper's 1e6."""
    seed: int = 0
    n_envs: int = 1
    net_arch: tuple[int, ...] = (128, 128)
    """Actor and each critic. The paper is silent; SB3's TD3 default [400, 300] costs ~6x the
    FLOPs per update, and on 2 CPU cores the update, not the 1 ms physics step, is the budget. An
    18-dim observation and a 2-dim action do not need more (scripts/bench_train.py)."""
    batch_size: int = 128
    """SB3 uses 256, Fujimoto et al. 100; 128 halves the update cost of 256."""
    learning_rate: float = 1e-3
    """SB3's TD3 default (the paper builds on SB3)."""
    gamma: float = 0.99
    """Must equal the PBRS gamma so that the shaping telescopes exactly."""
    tau: float = 0.005
    policy_delay: int = 2
    target_policy_noise: float = 0.2
    target_noise_clip: float = 0.5
    action_noise: float = 0.1
    """Gaussian exploration noise on the [-1, 1] action (TD3's standard 0.1)."""
    learning_starts: int = 10_000
    """Uniform random actions first: ~30 episodes of varied experience in every pool."""
    train_freq: int = 4
    gradient_steps: int = 4
    """One update per environment step, as in SB3's default, run four at a time to amortise the
    per-call overhead (the collecting policy is at most 3 updates stale)."""
    buffer_size: int = 1_000_000
    """Capacity of the success and of the failure pool each (plain: the one buffer): nothing of a
    1e6-step run is ever evicted."""
    temp_size: int = 100
    """Temporary FIFO length: the last 100 decisions (100 s, up to 500 m of flight) of an episode
    are labelled by its outcome; older ones go to the success pool."""
    eta: float = 0.5
    """Success share of a batch (paper: eta); half the batch from failure trajectories."""
    checkpoint_every: int = 50_000
    torch_threads: int = 1
    """1 thread per run: on 2 cores two runs in parallel beat one run on two threads."""

    def __post_init__(self) -> None:
        choices = {"world": TRAIN_WORLDS, "reward": REWARDS, "buffer": BUFFERS}
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name}={getattr(self, name)!r} must be one of {allowed}")
        for name in ("steps", "n_envs", "batch_size", "train_freq", "gradient_steps", "buffer_size",
                     "temp_size", "checkpoint_every", "torch_threads", "policy_delay"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        if not isinstance(self.learning_starts, int) or self.learning_starts < 0:
            raise ValueError(f"learning_starts must be an integer >= 0, got {self.learning_starts!r}")
        if not 0.0 <= self.eta <= 1.0:
            raise ValueError(f"eta must be in [0, 1], got {self.eta!r}")
        if not self.net_arch or any(not isinstance(h, int) or h < 1 for h in self.net_arch):
            raise ValueError(f"net_arch must be a non-empty tuple of positive ints, got {self.net_arch!r}")

    @property
    def name(self) -> str:
        """e.g. ``mptd3-pbrs-random``; a seed other than 0 (the shipped runs') is appended: ``...-seed1``."""
        algo = "mptd3" if self.buffer == "mptd3" else "td3"
        base = f"{algo}-{self.reward}-{'fixed' if self.world == 'TrainFixed' else 'random'}"
        return base if self.seed == 0 else f"{base}-seed{self.seed}"


def software_versions() -> dict[str, str]:
    return provenance.software_versions("stable-baselines3", "torch")


def git_commit() -> str | None:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10,
                             cwd=Path(__file__).resolve().parent)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                               text=True, timeout=10, cwd=Path(__file__).resolve().parent)
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    return out.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


def make_vec_env(cfg: TrainConfig):
    import gymnasium as gym
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    import uavnav_mj  # noqa: F401  (registers the ids)

    def factory():
        return Monitor(gym.make(f"uavnav_mj/{cfg.world}-v0", reward=cfg.reward))

    return DummyVecEnv([factory for _ in range(cfg.n_envs)])


def build_model(cfg: TrainConfig, env, tensorboard_log: str | None):
    import torch
    from stable_baselines3.common.noise import NormalActionNoise

    from uavnav_mj.buffers import MultiPoolReplayBuffer
    from uavnav_mj.td3 import FastTD3

    buffer_kwargs: dict[str, Any] = {}
    buffer_class = None
    if cfg.buffer == "mptd3":
        buffer_class = MultiPoolReplayBuffer
        buffer_kwargs = {"temp_size": cfg.temp_size, "eta": cfg.eta}
    torch.set_num_threads(cfg.torch_threads)
    return FastTD3(
        "MlpPolicy", env, learning_rate=cfg.learning_rate, buffer_size=cfg.buffer_size,
        learning_starts=cfg.learning_starts, batch_size=cfg.batch_size, tau=cfg.tau, gamma=cfg.gamma,
        train_freq=cfg.train_freq, gradient_steps=cfg.gradient_steps, policy_delay=cfg.policy_delay,
        target_policy_noise=cfg.target_policy_noise, target_noise_clip=cfg.target_noise_clip,
        action_noise=NormalActionNoise(np.zeros(2), cfg.action_noise * np.ones(2)),
        replay_buffer_class=buffer_class, replay_buffer_kwargs=buffer_kwargs,
        policy_kwargs={"net_arch": list(cfg.net_arch)}, tensorboard_log=tensorboard_log,
        seed=cfg.seed, device="cpu", verbose=0,
    )


def read_episodes(path: Path) -> list[dict[str, Any]]:
    if not path.is_file():
        return []
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def training_summary(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Training-time figures as the paper reports them: over every training episode, the fraction
    that succeeded and the mean episode length in steps (all episodes, and successful ones)."""
    if not rows:
        return {"episodes": 0}
    success = np.array([int(r["success"]) for r in rows], dtype=bool)
    length = np.array([int(r["length"]) for r in rows], dtype=float)
    outcomes: dict[str, int] = {}
    for r in rows:
        outcomes[r["outcome"]] = outcomes.get(r["outcome"], 0) + 1
    return {
        "episodes": len(rows), "success_rate": float(success.mean()), "mean_steps": float(length.mean()),
        "mean_steps_success": float(length[success].mean()) if success.any() else None, "outcomes": outcomes,
    }


class Progress(BaseCallback):
    """Episode log, live progress bar, TensorBoard success rate and checkpoints."""

    def __init__(self, cfg: TrainConfig, out: Path, start_step: int, episodes_done: int, show_bar: bool,
                 wall_before: float = 0.0):
        super().__init__()
        self.wall_origin = time.time() - wall_before
        self.cfg, self.out = cfg, out
        self.episode = episodes_done
        self.returns = np.zeros(cfg.n_envs)
        self.recent: list[int] = []
        self.next_checkpoint = (start_step // cfg.checkpoint_every + 1) * cfg.checkpoint_every
        self.start_step = start_step
        self.bar = None
        self.show_bar = show_bar
        self.csv_file = None
        self.writer = None

    def _on_training_start(self) -> None:
        path = self.out / "episodes.csv"
        new = not path.is_file()
        self.csv_file = path.open("a", newline="")
        self.writer = csv.DictWriter(self.csv_file, fieldnames=EPISODE_FIELDS)
        if new:
            self.writer.writeheader()
        if self.show_bar:
            from tqdm import tqdm

            self.bar = tqdm(total=self.cfg.steps, initial=self.start_step, unit="step",
                            desc=self.cfg.name, smoothing=0.05, mininterval=2.0)

    def _on_step(self) -> bool:
        rewards, dones, infos = self.locals["rewards"], self.locals["dones"], self.locals["infos"]
        self.returns += rewards
        for i, done in enumerate(dones):
            if not done:
                continue
            info = infos[i]
            self.episode += 1
            success = int(bool(info.get("is_success", False)))
            self.writer.writerow({
                "step": self.num_timesteps, "episode": self.episode, "length": info["decisions"],
                "outcome": info["outcome"], "success": success, "return": f"{self.returns[i]:.4f}",
                "mission_time": f"{info['mission_time']:.2f}",
            })
            self.returns[i] = 0.0
            self.recent = (self.recent + [success])[-100:]
            self.logger.record("rollout/success_rate_100", float(np.mean(self.recent)))
        if self.bar is not None:
            self.bar.n = self.num_timesteps
            if self.recent:
                self.bar.set_postfix(episodes=self.episode, success100=f"{np.mean(self.recent):.0%}",
                                     refresh=False)
            if self.num_timesteps % 1000 < self.cfg.n_envs:
                self.bar.refresh()
        return True

    def _on_rollout_end(self) -> None:
        # After the rollout's transitions are stored (on_step runs before SB3 stores the current one).
        if self.num_timesteps >= self.next_checkpoint:
            self.csv_file.flush()
            save_checkpoint(self.model, self.out, self.cfg, self.episode, time.time() - self.wall_origin)
            while self.next_checkpoint <= self.num_timesteps:
                self.next_checkpoint += self.cfg.checkpoint_every

    def _on_training_end(self) -> None:
        if self.bar is not None:
            self.bar.close()
        if self.csv_file is not None:
            self.csv_file.close()


def save_checkpoint(model, out: Path, cfg: TrainConfig, episodes: int, wall_time_s: float) -> None:
    """Write model, buffer and state into ``checkpoint.tmp`` and swap it in: a crash mid-save
    leaves the previous checkpoint intact."""
    tmp, final = out / "checkpoint.tmp", out / "checkpoint"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    model.save(tmp / "model.zip")
    model.save_replay_buffer(tmp / "buffer.pkl")
    state = {"num_timesteps": int(model.num_timesteps), "episodes": episodes, "config": dataclasses.asdict(cfg),
             "wall_time_s": round(wall_time_s, 1), "saved_at": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    (tmp / "state.json").write_text(json.dumps(state, indent=2) + "\n")
    old = out / "checkpoint.old"
    shutil.rmtree(old, ignore_errors=True)
    if final.exists():
        final.rename(old)
    tmp.rename(final)
    shutil.rmtree(old, ignore_errors=True)


def _truncate_episode_log(path: Path, step: int) -> int:
    """Drop log rows written after the checkpoint at ``step`` (that part of the run is redone)."""
    rows = [r for r in read_episodes(path) if int(r["step"]) <= step]
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=EPISODE_FIELDS)
        writer.writeheader()
        writer.writerows(rows)
    return len(rows)


def train(cfg: TrainConfig, out: str | Path, resume: bool = False, progress: bool = True) -> Path:
    """Run (or resume) one training run into ``out``; returns the exported policy directory."""
    from uavnav_mj.policy import Policy, config_to_dict
    from uavnav_mj.td3 import FastTD3

    out = Path(out)
    ckpt = out / "checkpoint"
    if resume:
        if not (ckpt / "state.json").is_file():
            raise FileNotFoundError(f"--resume: no checkpoint at {ckpt} (expected {ckpt / 'state.json'})")
        state = json.loads((ckpt / "state.json").read_text())
        saved = TrainConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in state["config"].items()})
        if dataclasses.replace(saved, steps=cfg.steps) != cfg:
            raise ValueError(f"--resume: the checkpoint was made with {saved}, not {cfg} (only --steps may change)")
    elif ckpt.exists() or (out / "episodes.csv").exists():
        raise FileExistsError(f"{out} already holds a run; pass --resume to continue it or choose another --out")
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.json").write_text(json.dumps(dataclasses.asdict(cfg), indent=2) + "\n")

    env = make_vec_env(cfg)
    tb = str(out / "tb")
    started = time.time()
    wall_before = 0.0
    if resume:
        import torch

        torch.set_num_threads(cfg.torch_threads)
        model = FastTD3.load(ckpt / "model.zip", env=env, device="cpu", tensorboard_log=tb)
        model.load_replay_buffer(ckpt / "buffer.pkl")
        if hasattr(model.replay_buffer, "end_pending_episodes"):
            model.replay_buffer.end_pending_episodes()
        start_step = int(model.num_timesteps)
        episodes = _truncate_episode_log(out / "episodes.csv", start_step)
        # A resumed run is deterministic too, but not identical to an uninterrupted one.
        model.set_random_seed(cfg.seed + start_step)
        wall_before = float(state.get("wall_time_s", 0.0))
    else:
        model = build_model(cfg, env, tb)
        start_step, episodes = 0, 0
    remaining = cfg.steps - start_step
    if remaining > 0:
        callback = Progress(cfg, out, start_step, episodes, progress, wall_before)
        model.learn(total_timesteps=remaining, callback=callback, reset_num_timesteps=not resume,
                    tb_log_name="run", log_interval=None)
    wall = wall_before + time.time() - started
    model.save(out / "model.zip")
    env_cfg = env.envs[0].unwrapped.config
    meta = {
        "name": cfg.name, "algorithm": "MPTD3" if cfg.buffer == "mptd3" else "TD3",
        "train_config": dataclasses.asdict(cfg), "env_id": f"uavnav_mj/{cfg.world}-v0",
        "env_config": config_to_dict(env_cfg), "versions": software_versions(), "git_commit": git_commit(),
        "num_timesteps": int(model.num_timesteps), "wall_time_s": round(wall, 1), "resumed": resume,
        "training": training_summary(read_episodes(out / "episodes.csv")),
        "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "host": platform.node(),
        "command": " ".join([Path(sys.executable).name, "-m", "uavnav_mj.train", *sys.argv[1:]]),
    }
    (out / "metadata.json").write_text(json.dumps(meta, indent=2) + "\n")
    policy = Policy.from_sb3(model, meta)
    policy.check_env(env_cfg)
    env.close()
    return policy.save(out / "policy")


def _train_world(text: str) -> str:
    try:
        name = world_name(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    if name not in TRAIN_WORLDS:
        raise argparse.ArgumentTypeError(f"world {text!r}: training runs in {TRAIN_WORLDS} only")
    return name


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m uavnav_mj.train", description=__doc__.split("\n\n")[0])
    p.add_argument("--world", default="Train", type=_train_world, metavar="WORLD",
                   help=f"one of {TRAIN_WORLDS}, or its Gymnasium id (e.g. uavnav_mj/Train-v0)")
    p.add_argument("--reward", default="pbrs", choices=REWARDS)
    p.add_argument("--buffer", default="mptd3", choices=BUFFERS)
    p.add_argument("--steps", type=int, default=TrainConfig.steps)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--n-envs", type=int, default=1)
    p.add_argument("--checkpoint-every", type=int, default=TrainConfig.checkpoint_every)
    p.add_argument("--threads", type=int, default=TrainConfig.torch_threads, help="torch threads")
    p.add_argument("--out", type=Path, default=None,
                   help="output folder (default runs/<name>, e.g. runs/mptd3-pbrs-random-seed1)")
    p.add_argument("--resume", action="store_true", help="continue from <out>/checkpoint")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    cfg = TrainConfig(world=args.world, reward=args.reward, buffer=args.buffer, steps=args.steps, seed=args.seed,
                      n_envs=args.n_envs, checkpoint_every=args.checkpoint_every, torch_threads=args.threads)
    out = args.out or Path("runs") / cfg.name
    os.environ.setdefault("MUJOCO_GL", "egl")
    policy_dir = train(cfg, out, resume=args.resume, progress=not args.no_progress)
    print(f"policy written to {policy_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
