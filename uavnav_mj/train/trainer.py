"""Train MPTD3 (or plain TD3) on the MuJoCo training worlds: ``python -m uavnav_mj.train``.

Every hyperparameter lives in :class:`TrainConfig`, with the reason for each choice where the paper
is silent. A run writes into ``--out``:

* ``episodes.csv``: one row per finished training episode (step, length, outcome, return, ...);
* ``tb/run_1/``: TensorBoard logs (SB3's, dumped after every episode, and ours: ``rollout/success_rate_100``);
* ``checkpoint/``: everything ``--resume`` needs (``model.zip``: weights, optimisers and SB3's counters;
  ``buffer.pkl``: the replay pools with their sampling generator; ``rng.json``: the Python, NumPy,
  torch and action-space generators; ``state.json``: step, episode count, configuration, wall
  time and why it was written), every ``--checkpoint-every`` steps, at the end, and on SIGINT
  (Ctrl-C) or SIGTERM;
* at the end ``model.zip`` (SB3), ``policy/`` (the shippable weights + JSON, see :mod:`uavnav_mj.policies.policy`)
  and ``metadata.json`` (environment configuration, hyperparameters, versions, seed, wall time, commit).

**Stopping and resuming.** On SIGINT or SIGTERM the CLI finishes the current rollout and its
updates, saves a checkpoint and exits with one line naming it and status 130 (SIGINT) or 143
(SIGTERM); a second signal stops at once, without a checkpoint. ``--resume`` continues from the
checkpoint to ``--steps``: the episode in flight at the checkpoint is dropped (its transitions
are routed as a failure), the episode log and TensorBoard drop what a killed run wrote after the
checkpoint, and the generators continue from their saved states, so a resumed run is
deterministic, though not identical to an uninterrupted one (the environment restarts with a new
episode). Training needs the ``train`` extra (torch, Stable-Baselines3): ``pip install 'uavnav_mj[train]'``;
this module itself imports without it.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import dataclasses
import functools
import json
import os
import random
import shutil
import signal
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from uavnav_mj.core import provenance
from uavnav_mj.core.config import ACTIONS, OBSERVATIONS, filter_calls
from uavnav_mj.task.rewards import REWARDS as reward_configs
from uavnav_mj.train.envs import training_env
from uavnav_mj.worlds.catalog import world_name

LAYOUT_NAMES = {"TrainFixed": "fixed", "TrainClustered": "clustered", "TrainEdges": "edges", "TrainWalls": "walls",
                "TrainFields": "fields", "TrainCross": "cross",
                "TrainCorners": "corners", "TrainConfined": "confined", "TrainFourCorners": "four",
                "TrainCornersPrecise": "precise", "TrainArrival": "arrival"}
"""A training world's part of a run's name (``random`` for Train)."""
TRAIN_WORLDS = ("Train", *LAYOUT_NAMES)
ENV_OPTIONS = ("observation", "action", "start_speed_max", "decision_hz", "filter_hz")
"""TrainConfig fields passed to the environment when they differ from their (the paper's) defaults."""
REWARDS = tuple(reward_configs)
BUFFERS = ("mptd3", "plain")
COLLECTORS = ("process", "inline")
EPISODE_FIELDS = ("step", "episode", "length", "outcome", "success", "return", "mission_time")
TB_RUN = "run_1"
"""TensorBoard sub-folder of ``tb/`` (SB3's name for the first run): a resumed run writes into it too."""
TRAIN_EXTRA = "pip install 'uavnav_mj[train]'"


@dataclass(frozen=True)
class TrainConfig:
    """One training run. Defaults are the shipped policies' settings."""

    world: str = "Train"
    reward: str = "pbrs"
    observation: str = "paper"
    """The environment's observation variant (``EnvConfig.observation``)."""
    action: str = "paper"
    """The action's meaning (``EnvConfig.action``)."""
    start_speed_max: float = 0.0
    """Flying starts up to this speed, m/s (``EnvConfig.start_speed_max``; 0: at rest)."""
    decision_hz: float = 1.0
    """Decision rate of the training environment (the paper's: 1 Hz; ``steps`` count decisions)."""
    buffer: str = "mptd3"
    steps: int = 1_000_000
    """Environment steps (1 Hz decisions), the paper's 1e6."""
    seed: int = 0
    n_envs: int = 1
    net_arch: tuple[int, ...] = (128, 128)
    """Actor and each critic. The paper is silent; SB3's TD3 default [400, 300] costs ~6x the
    FLOPs per update, and on 2 CPU cores the update, not the 1 ms physics step, is the budget. An
    18-dim observation and a 2-dim action do not need more (scripts/bench/bench_train.py)."""
    batch_size: int = 128
    """SB3 uses 256, Fujimoto et al. 100; 128 halves the update cost of 256."""
    learning_rate: float = 1e-3
    """SB3's TD3 default (the paper builds on SB3)."""
    gamma: float = 0.99
    """TD3's discount: a 100 s horizon at 1 Hz (0.999 keeps it at 10 Hz). With the ``pbrs-exact``
    reward it must equal the reward's gamma (0.99) so that the shaping telescopes exactly."""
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
    collector: str = "process"
    """``process``: a collector process steps the environment while the learner updates
    (:mod:`uavnav_mj.train.pipeline`); ``inline``: SB3's own loop, collection and updates in turn."""
    filter: str | None = None
    """A benchmark method (``uavnav_mj.policies.methods``) whose velocity filter flies the policy's v_des
    during training, each environment with a fresh one: the safety filter in the loop (``None``: the
    policy alone, the paper's)."""
    filter_hz: float | None = None
    """The filter's rate (``EnvConfig.filter_hz``: e.g. 10 above 1 Hz decisions; ``None``: once a
    decision)."""

    def __post_init__(self) -> None:
        choices = {"world": TRAIN_WORLDS, "reward": REWARDS, "buffer": BUFFERS, "collector": COLLECTORS,
                   "observation": OBSERVATIONS, "action": ACTIONS}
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
        if not (isinstance(self.start_speed_max, (int, float)) and 0.0 <= self.start_speed_max):
            raise ValueError(f"start_speed_max must be a number >= 0 (m/s), got {self.start_speed_max!r}")
        if not (isinstance(self.decision_hz, (int, float)) and self.decision_hz > 0):
            raise ValueError(f"decision_hz must be a number > 0 (Hz), got {self.decision_hz!r}")
        if isinstance(self.gamma, bool) or not (isinstance(self.gamma, (int, float)) and 0.0 < self.gamma <= 1.0):
            raise ValueError(f"gamma must be a number in (0, 1], got {self.gamma!r}")
        if self.filter is not None:
            from uavnav_mj.policies.methods import method

            if not isinstance(self.filter, str) or method(self.filter).make_filter() is None:
                raise ValueError(f"filter={self.filter!r} must be a method with a velocity filter (e.g. lidar-cbf)")
        if self.filter_hz is not None:
            if self.filter is None:
                raise ValueError(f"filter_hz={self.filter_hz!r} needs a filter (--filter METHOD)")
            filter_calls(self.filter_hz, self.decision_hz)
        if reward_configs[self.reward].__dict__.get("k_I", 0.0) > 0.0 and self.filter is None:
            raise ValueError(f"reward={self.reward!r} penalises the filter's intervention: it needs --filter METHOD")
        if self.reward == "pbrs-exact" and self.gamma != 0.99:
            raise ValueError(f"gamma={self.gamma!r}: the pbrs-exact reward telescopes with gamma 0.99 only")
        if not 0.0 <= self.eta <= 1.0:
            raise ValueError(f"eta must be in [0, 1], got {self.eta!r}")
        if not self.net_arch or any(isinstance(h, bool) or not isinstance(h, int) or h < 1 for h in self.net_arch):
            raise ValueError(f"net_arch must be a non-empty tuple of positive ints, got {self.net_arch!r}")

    @property
    def name(self) -> str:
        """e.g. ``mptd3-pbrs-random``; a seed other than 0 (the shipped runs') is appended: ``...-seed1``."""
        algo = "mptd3" if self.buffer == "mptd3" else "td3"
        layouts = LAYOUT_NAMES.get(self.world, "random")
        base = f"{algo}-{self.reward}-{layouts}"
        if self.observation != "paper":
            base += f"-{self.observation}"
        if self.action != "paper":
            base += f"-{self.action}"
        if self.start_speed_max:
            base += f"-fly{self.start_speed_max:g}"
        if self.decision_hz != 1.0:
            base += f"-{self.decision_hz:g}hz"
        if self.gamma != 0.99:
            base += f"-g{float(self.gamma)!r}"  # every digit: 0.9999999 is not 1
        if self.temp_size != 100:
            base += f"-temp{self.temp_size}"
        if self.filter is not None:
            base += f"-filter-{self.filter}" + ("" if self.filter_hz is None else f"-{self.filter_hz:g}hz")
        return base if self.seed == 0 else f"{base}-seed{self.seed}"


def software_versions() -> dict[str, str]:
    return provenance.software_versions("stable-baselines3", "torch")


def make_vec_env(cfg: TrainConfig):
    """The training vector env: ``DummyVecEnv`` of ``Monitor``-wrapped envs, in this process
    (``inline``) or in a collector process (``process``, see :mod:`uavnav_mj.train.pipeline`)."""
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    env_id, kwargs = f"uavnav_mj/{cfg.world}-v0", env_kwargs(cfg)
    if cfg.collector == "process":
        from uavnav_mj.train.pipeline import pipelined_env

        probe = training_env(env_id, kwargs, cfg.filter)
        spaces = probe.observation_space, probe.action_space
        probe.close()
        spec = {"env_id": env_id, "env_kwargs": kwargs, "filter": cfg.filter, "n_envs": cfg.n_envs,
                "train_freq": cfg.train_freq, "noise": cfg.action_noise, "learning_starts": cfg.learning_starts,
                "seed": cfg.seed}
        return pipelined_env(spec, *spaces)

    def factory():
        return Monitor(training_env(env_id, kwargs, cfg.filter))

    return DummyVecEnv([factory for _ in range(cfg.n_envs)])


def algorithm(cfg: TrainConfig) -> type:
    """The SB3 algorithm class of a run: ``FastTD3``, or ``PipelinedTD3`` with a collector process."""
    if cfg.collector == "process":
        from uavnav_mj.train.pipeline import pipelined_td3_class

        return pipelined_td3_class()
    from uavnav_mj.train.td3 import FastTD3

    return FastTD3


def build_model(cfg: TrainConfig, env, tensorboard_log: str | None):
    import torch
    from stable_baselines3.common.noise import NormalActionNoise

    from uavnav_mj.train.buffers import MultiPoolReplayBuffer

    buffer_kwargs: dict[str, Any] = {}
    buffer_class = None
    if cfg.buffer == "mptd3":
        buffer_class = MultiPoolReplayBuffer
        buffer_kwargs = {"temp_size": cfg.temp_size, "eta": cfg.eta}
    torch.set_num_threads(cfg.torch_threads)
    return algorithm(cfg)(
        "MlpPolicy", env, learning_rate=cfg.learning_rate, buffer_size=cfg.buffer_size,
        learning_starts=cfg.learning_starts, batch_size=cfg.batch_size, tau=cfg.tau, gamma=cfg.gamma,
        train_freq=cfg.train_freq, gradient_steps=cfg.gradient_steps, policy_delay=cfg.policy_delay,
        target_policy_noise=cfg.target_policy_noise, target_noise_clip=cfg.target_noise_clip,
        action_noise=NormalActionNoise(np.zeros(2), cfg.action_noise * np.ones(2)),
        replay_buffer_class=buffer_class, replay_buffer_kwargs=buffer_kwargs,
        policy_kwargs={"net_arch": list(cfg.net_arch)}, tensorboard_log=tensorboard_log,
        seed=cfg.seed, device="cpu", verbose=0,
    )


def require_train_extra() -> None:
    """Raise ``ModuleNotFoundError`` naming the ``train`` extra when torch or Stable-Baselines3 is missing."""
    for module in ("torch", "stable_baselines3"):
        try:
            __import__(module)
        except ImportError as exc:
            raise ModuleNotFoundError(f"training needs {module}, which is not installed ({exc}); "
                                      f"install the train extra: {TRAIN_EXTRA}", name=module) from None


class StopFlag(Protocol):
    """What :func:`train` polls to stop early: a ``threading.Event`` will do."""

    def is_set(self) -> bool: ...


class TrainingInterrupted(Exception):
    """:func:`train` stopped early because ``stop`` was set; ``checkpoint`` holds the state at ``step``."""

    def __init__(self, step: int, total: int, checkpoint: Path):
        super().__init__(f"stopped at step {step:,} of {total:,}; checkpoint saved to {checkpoint}")
        self.step, self.total, self.checkpoint = step, total, checkpoint


# ---------------------------------------------------------------------------------- episode log
def read_episodes(path: Path) -> list[dict[str, Any]]:
    """The rows of ``episodes.csv``; a torn last row (a run killed while writing it) is left out."""
    if not path.is_file():
        return []
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    return [r for r in rows if all(r.get(k) not in (None, "") for k in EPISODE_FIELDS)]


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


def _truncate_episode_log(path: Path, step: int) -> list[dict[str, Any]]:
    """Drop log rows written after the checkpoint at ``step`` (that part of the run is redone);
    returns the rows kept."""
    rows = [r for r in read_episodes(path) if int(r["step"]) <= step]
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=EPISODE_FIELDS)
        writer.writeheader()
        writer.writerows(rows)
    os.replace(tmp, path)
    return rows


# ---------------------------------------------------------------------------------- generators
def rng_state(model) -> dict[str, Any]:
    """The generators a training run draws from, as JSON: Python's and NumPy's global ones (SB3's
    action noise), torch's (target-policy smoothing) and the action space's (the warm-up's uniform
    actions). The replay buffer's sampling generator is saved with the buffer."""
    import torch

    py = random.getstate()
    name, keys, pos, has_gauss, cached = np.random.get_state()
    return {
        "python": [py[0], list(py[1]), py[2]],
        "numpy": [name, keys.tolist(), int(pos), int(has_gauss), float(cached)],
        "torch": torch.get_rng_state().tolist(),
        "action_space": model.action_space.np_random.bit_generator.state,
    }


def set_rng_state(model, state: dict[str, Any]) -> None:
    """Restore the generators saved by :func:`rng_state`."""
    import torch

    version, internal, gauss = state["python"]
    random.setstate((version, tuple(internal), gauss))
    name, keys, pos, has_gauss, cached = state["numpy"]
    np.random.set_state((name, np.asarray(keys, dtype=np.uint32), pos, has_gauss, cached))
    torch.set_rng_state(torch.tensor(state["torch"], dtype=torch.uint8))
    model.action_space.np_random.bit_generator.state = state["action_space"]


# ---------------------------------------------------------------------------------- checkpoints
def save_checkpoint(model, out: Path, cfg: TrainConfig, episodes: int, wall_time_s: float,
                    reason: str = "periodic") -> Path:
    """Write model, buffer, generators and state into ``checkpoint.tmp`` and swap it in: a crash
    mid-save leaves the previous checkpoint intact (as ``checkpoint`` or, between the two renames,
    ``checkpoint.old``, which :func:`find_checkpoint` falls back to)."""
    tmp, final, old = out / "checkpoint.tmp", out / "checkpoint", out / "checkpoint.old"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    model.save(tmp / "model.zip")
    model.save_replay_buffer(tmp / "buffer.pkl")
    (tmp / "rng.json").write_text(json.dumps(rng_state(model)) + "\n")
    state = {"num_timesteps": int(model.num_timesteps), "episodes": episodes, "config": dataclasses.asdict(cfg),
             "wall_time_s": round(wall_time_s, 1), "reason": reason,
             "saved_at": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    (tmp / "state.json").write_text(json.dumps(state, indent=2) + "\n")  # last: marks the folder complete
    if final.exists():
        shutil.rmtree(old, ignore_errors=True)
        final.rename(old)
    tmp.rename(final)
    shutil.rmtree(old, ignore_errors=True)
    return final


def find_checkpoint(out: Path) -> Path | None:
    """``out/checkpoint``, or ``out/checkpoint.old`` when a save was cut between its two renames."""
    for folder in (out / "checkpoint", out / "checkpoint.old"):
        if (folder / "state.json").is_file():
            return folder
    return None


def _config_from_dict(d: dict[str, Any]) -> TrainConfig:
    return TrainConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})


def env_kwargs(cfg: TrainConfig) -> dict[str, Any]:
    """The keyword arguments of the training environment (``gym.make``): the reward, and each of
    ``ENV_OPTIONS`` that differs from its (the paper's) default; the paper's runs keep their exact
    kwargs. The exported policy's ``env_config`` is the configuration they make."""
    kwargs: dict[str, Any] = {"reward": cfg.reward}
    for name in ENV_OPTIONS:
        if getattr(cfg, name) != getattr(TrainConfig, name):
            kwargs[name] = getattr(cfg, name)
    return kwargs


def check_out(cfg: TrainConfig, out: str | Path, resume: bool) -> dict[str, Any] | None:
    """Check that ``out`` fits the request before anything is built: with ``resume``, it holds a
    checkpoint of the same configuration (only ``steps`` may differ), returned as its state;
    without, it holds no run. Raises ``FileNotFoundError`` / ``FileExistsError`` / ``ValueError``
    with a one-line message."""
    out = Path(out)
    if not resume:
        if find_checkpoint(out) is not None or (out / "episodes.csv").exists():
            raise FileExistsError(f"{out} already holds a run; pass --resume to continue it or choose another --out")
        return None
    ckpt = find_checkpoint(out)
    if ckpt is None:
        raise FileNotFoundError(f"--resume: no checkpoint at {out / 'checkpoint'} "
                                f"(expected {out / 'checkpoint' / 'state.json'})")
    state = json.loads((ckpt / "state.json").read_text())
    saved = _config_from_dict(state["config"])
    if dataclasses.replace(saved, steps=cfg.steps) != cfg:
        diffs = [f"{f.name}={getattr(saved, f.name)!r}, not {getattr(cfg, f.name)!r}" for f in dataclasses.fields(cfg)
                 if f.name != "steps" and getattr(saved, f.name) != getattr(cfg, f.name)]
        raise ValueError(f"--resume: the checkpoint in {ckpt} was made with {'; '.join(diffs)} "
                         "(only --steps may change)")
    return {**state, "folder": str(ckpt)}


# ---------------------------------------------------------------------------------- SB3 pieces
@functools.cache
def _sb3_classes() -> tuple[type, type]:
    """The classes built on SB3, defined on first use so that the module imports without it."""
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.logger import TensorBoardOutputFormat

    class TensorBoard(TensorBoardOutputFormat):
        """SB3's TensorBoard writer with ``purge_step``: TensorBoard hides the events a killed run
        wrote at or after it, so a resumed curve has no doubled stretch."""

        def __init__(self, folder: str, purge_step: int | None = None):
            from torch.utils.tensorboard import SummaryWriter

            self.writer = SummaryWriter(log_dir=folder, purge_step=purge_step)
            self._is_closed = False

    class Progress(BaseCallback):
        """Episode log, live progress bar, TensorBoard success rate, checkpoints and the stop flag."""

        def __init__(self, cfg: TrainConfig, out: Path, start_step: int, episodes_done: int, show_bar: bool,
                     wall_before: float = 0.0, stop: StopFlag | None = None, recent: list[int] | None = None,
                     checkpointed: bool = False):
            super().__init__()
            self.wall_origin = time.time() - wall_before
            self.cfg, self.out, self.stop = cfg, out, stop
            self.episode = episodes_done
            self.returns = np.zeros(cfg.n_envs)
            self.recent: list[int] = list(recent or [])[-100:]
            self.next_checkpoint = (start_step // cfg.checkpoint_every + 1) * cfg.checkpoint_every
            self.start_step = start_step
            self.saved_step = start_step if checkpointed else None
            """the step of the checkpoint on disk, when it is this run's current state"""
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

        def _on_rollout_start(self) -> None:
            # A rollout boundary: the last rollout's transitions are stored and its updates done, so
            # a checkpoint here is a state that learn() can continue from as if never stopped.
            if self.stop is not None and self.stop.is_set():
                path = self.checkpoint("interrupted")
                raise TrainingInterrupted(int(self.num_timesteps), self.cfg.steps, path)
            if self.num_timesteps >= self.next_checkpoint:
                self.checkpoint("periodic")
                while self.next_checkpoint <= self.num_timesteps:
                    self.next_checkpoint += self.cfg.checkpoint_every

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

        def checkpoint(self, reason: str) -> Path:
            """Save the run's state now, unless the checkpoint on disk already is it."""
            path = self.out / "checkpoint"
            if self.saved_step == self.num_timesteps:
                return path
            if self.csv_file is not None:  # (closed at the end of learn(): flushed)
                self.csv_file.flush()
            for fmt in self.logger.output_formats:
                if hasattr(fmt, "writer") and hasattr(fmt.writer, "flush"):
                    fmt.writer.flush()
            path = save_checkpoint(self.model, self.out, self.cfg, self.episode, time.time() - self.wall_origin,
                                   reason)
            self.saved_step = int(self.num_timesteps)
            return path

        def close(self) -> None:
            if self.bar is not None:
                self.bar.close()
                self.bar = None
            if self.csv_file is not None:
                self.csv_file.close()
                self.csv_file = None

        def _on_training_end(self) -> None:
            self.close()

    return Progress, TensorBoard


def _tensorboard_logger(folder: Path, purge_step: int | None):
    from stable_baselines3.common.logger import Logger

    _, tensorboard = _sb3_classes()
    folder.mkdir(parents=True, exist_ok=True)
    return Logger(str(folder), [tensorboard(str(folder), purge_step)])


# ---------------------------------------------------------------------------------- training
def train(cfg: TrainConfig, out: str | Path, resume: bool = False, progress: bool = True,
          stop: StopFlag | None = None) -> Path:
    """Run (or resume) one training run into ``out``; returns the exported policy directory.

    ``stop`` (e.g. a ``threading.Event``) is polled at every rollout boundary (every
    ``train_freq`` steps): once set, the run saves a checkpoint and raises
    :class:`TrainingInterrupted`. Installs no signal handler (:func:`main` does).
    """
    require_train_extra()
    from uavnav_mj.policies.policy import Policy, config_to_dict
    from uavnav_mj.task.env import make_config

    out = Path(out)
    state = check_out(cfg, out, resume)
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.json").write_text(json.dumps(dataclasses.asdict(cfg), indent=2) + "\n")

    started = time.time()
    env = make_vec_env(cfg)
    callback = model = None
    try:
        wall_before, rows = 0.0, []
        if state is not None:
            import torch

            ckpt = Path(state["folder"])
            torch.set_num_threads(cfg.torch_threads)
            model = algorithm(cfg).load(ckpt / "model.zip", env=env, device="cpu")
            model.load_replay_buffer(ckpt / "buffer.pkl")
            if hasattr(model.replay_buffer, "end_pending_episodes"):
                model.replay_buffer.end_pending_episodes()
            start_step = int(model.num_timesteps)
            rows = _truncate_episode_log(out / "episodes.csv", start_step)
            if (ckpt / "rng.json").is_file():
                set_rng_state(model, json.loads((ckpt / "rng.json").read_text()))
                env.seed(cfg.seed + start_step)  # the episode in flight is lost; a new one starts
                env.start_step = start_step  # (a collector process seeds itself from seed and step)
            else:  # a checkpoint from before generator states were saved
                model.set_random_seed(cfg.seed + start_step)
            wall_before = float(state.get("wall_time_s", 0.0))
            model.set_logger(_tensorboard_logger(out / "tb" / TB_RUN, purge_step=start_step + 1))
        else:
            model = build_model(cfg, env, None)
            start_step = 0
            model.set_logger(_tensorboard_logger(out / "tb" / TB_RUN, purge_step=None))
        remaining = cfg.steps - start_step
        if remaining > 0:
            progress_type, _ = _sb3_classes()
            callback = progress_type(cfg, out, start_step, len(rows), progress, wall_before, stop,
                                     recent=[int(r["success"]) for r in rows[-100:]],
                                     checkpointed=state is not None and Path(state["folder"]) == out / "checkpoint")
            model.learn(total_timesteps=remaining, callback=callback, reset_num_timesteps=state is None,
                        log_interval=1)
            callback.checkpoint("final")
            callback.close()
        wall = wall_before + time.time() - started
        model.save(out / "model.zip")
        options = env_kwargs(cfg)
        env_cfg = make_config(cfg.world, options.pop("decision_hz", 1.0), options.pop("reward"), options)
        meta = {
            "name": cfg.name, "algorithm": "MPTD3" if cfg.buffer == "mptd3" else "TD3",
            "train_config": dataclasses.asdict(cfg), "env_id": f"uavnav_mj/{cfg.world}-v0",
            "env_config": config_to_dict(env_cfg), "versions": software_versions(),
            "git_commit": provenance.git_commit(),
            "num_timesteps": int(model.num_timesteps), "wall_time_s": round(wall, 1), "resumed": resume,
            "training": training_summary(read_episodes(out / "episodes.csv")),
            "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"), **provenance.machine(),
            "command": " ".join([Path(sys.executable).name, "-m", "uavnav_mj.train", *sys.argv[1:]]),
        }
        (out / "metadata.json").write_text(json.dumps(meta, indent=2) + "\n")
        policy = Policy.from_sb3(model, meta)
        policy.check_env(env_cfg)
        return policy.save(out / "policy")
    finally:
        if callback is not None:
            callback.close()
        if model is not None and getattr(model, "_custom_logger", False):
            model.logger.close()
        env.close()


# ---------------------------------------------------------------------------------- CLI
@contextlib.contextmanager
def stop_on_signals(stop: threading.Event, received: list[int]) -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM set ``stop`` (and append their number to ``received``)
    instead of ending the process; a second one ends it at once, by the signal's default action.
    The previous handlers are restored on exit. Outside the main thread, installs nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame) -> None:
        if stop.is_set():
            signal.signal(signum, signal.SIG_DFL)
            signal.raise_signal(signum)
            return
        received.append(signum)
        stop.set()
        if sys.stderr.isatty():
            print(f"{signal.Signals(signum).name}: saving a checkpoint after this rollout "
                  "(again to stop at once, without one)", file=sys.stderr, flush=True)

    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    for s in previous:
        signal.signal(s, handler)
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)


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
    p.add_argument("--observation", default=TrainConfig.observation, choices=OBSERVATIONS,
                   help="observation variant (default: the paper's)")
    p.add_argument("--action", default=TrainConfig.action, choices=ACTIONS,
                   help="action meaning (default: the paper's acceleration; speed: lambda_v sets the speed; "
                        "bearing: the speed, and the heading relative to the target's bearing)")
    p.add_argument("--start-speed-max", type=float, default=TrainConfig.start_speed_max, metavar="M_S",
                   help="flying starts up to this speed (default 0: at rest, the paper's)")
    p.add_argument("--decision-hz", type=float, default=TrainConfig.decision_hz,
                   help="decision rate (default 1, the paper's)")
    p.add_argument("--gamma", type=float, default=TrainConfig.gamma,
                   help="TD3's discount (default 0.99, a 100 s horizon at 1 Hz; 0.999 keeps it at 10 Hz)")
    p.add_argument("--temp-size", type=int, default=TrainConfig.temp_size,
                   help="decisions an episode's outcome labels (default 100, 100 s at 1 Hz)")
    p.add_argument("--filter", default=None, metavar="METHOD",
                   help="a benchmark method whose velocity filter flies the policy during training (e.g. lidar-cbf; "
                   "default: none, the paper's)")
    p.add_argument("--filter-hz", type=float, default=None, metavar="HZ",
                   help="the filter's rate, a whole multiple of --decision-hz (default: once a decision)")
    p.add_argument("--net-arch", type=int, nargs="+", default=list(TrainConfig.net_arch), metavar="WIDTH",
                   help="hidden layer widths of the actor and each critic (default 128 128)")
    p.add_argument("--steps", type=int, default=TrainConfig.steps)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--n-envs", type=int, default=1)
    p.add_argument("--learning-starts", type=int, default=TrainConfig.learning_starts,
                   help="uniform random actions for this many steps before the first update")
    p.add_argument("--checkpoint-every", type=int, default=TrainConfig.checkpoint_every)
    p.add_argument("--threads", type=int, default=TrainConfig.torch_threads, help="torch threads")
    p.add_argument("--collector", default=TrainConfig.collector, choices=COLLECTORS,
                   help="process (default): the environment steps in a second process while the learner updates; "
                   "inline: SB3's loop, one after the other")
    p.add_argument("--out", type=Path, default=None,
                   help="output folder (default runs/<name>, e.g. runs/mptd3-pbrs-random-seed1)")
    p.add_argument("--resume", action="store_true", help="continue from <out>/checkpoint")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    try:
        cfg = TrainConfig(world=args.world, reward=args.reward, observation=args.observation, action=args.action,
                          start_speed_max=args.start_speed_max, decision_hz=args.decision_hz,
                          gamma=args.gamma, temp_size=args.temp_size, buffer=args.buffer, steps=args.steps,
                          seed=args.seed, n_envs=args.n_envs, learning_starts=args.learning_starts,
                          checkpoint_every=args.checkpoint_every, torch_threads=args.threads,
                          collector=args.collector, filter=args.filter, filter_hz=args.filter_hz,
                          net_arch=tuple(args.net_arch))
        out = args.out or Path("runs") / cfg.name
        check_out(cfg, out, args.resume)
        require_train_extra()
    except (ValueError, FileNotFoundError, FileExistsError, ModuleNotFoundError) as exc:
        p.error(str(exc))
    except KeyboardInterrupt:  # while torch imports, before the handlers are in place
        print("SIGINT: stopped before training started; nothing written", file=sys.stderr)
        return 128 + signal.SIGINT
    stop, received = threading.Event(), []
    try:
        with stop_on_signals(stop, received):
            policy_dir = train(cfg, out, resume=args.resume, progress=not args.no_progress, stop=stop)
    except TrainingInterrupted as exc:
        name = signal.Signals(received[0]).name if received else "stop"
        print(f"{name}: {exc} (continue with --resume)", file=sys.stderr)
        return 128 + received[0] if received else 1
    if received:  # the signal came after the last rollout: the run is complete all the same
        name = signal.Signals(received[0]).name
        print(f"{name} during the export, which finished: policy written to {policy_dir}", file=sys.stderr)
        return 128 + received[0]
    print(f"policy written to {policy_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
