"""Collection and learning at once: a collector process steps the training environment while the
learner runs the gradient updates (``python -m uavnav_mj.train --collector process``).

SB3's off-policy loop alternates: collect ``train_freq`` steps, then run ``gradient_steps``
updates. Here both run at the same time on the two cores, in rounds of ``train_freq`` steps:

* the collector (:func:`_collector_main`, a spawned process without torch) owns the vector env
  (``DummyVecEnv`` of ``Monitor``-wrapped envs, as the sequential loop) and a NumPy copy of the
  actor. Round r is collected with the actor after the learner's round r - 2 (``LAG``): while the
  learner updates on round r - 1, the collector already steps round r. Exploration is SB3's: uniform
  random actions before ``learning_starts``, then the actor plus N(0, sigma) noise, clipped to the
  action space; all from the collector's own generator, seeded from the run's seed and start step.
* the learner (:class:`PipelinedVecEnv` and :class:`PipelinedTD3`) receives a round's transitions,
  routes them into the replay pools exactly as SB3 stores its own (``_store_transition``, callbacks,
  episode counters), runs its updates and publishes the actor's weights through shared memory.

The schedule is fixed (round r always uses the weights of round r - 2), so a run is reproducible
from its seed whatever the timing of the two processes; it is not the same run as the sequential
loop's (another noise stream, and the collecting policy is up to ``LAG`` rounds older: at most 11
updates instead of 3 with the shipped ``train_freq = gradient_steps = 4``). Checkpoints and
``--resume`` work as in the sequential loop: the rounds the collector ran ahead are dropped with
the episode in flight, and the resumed collector is seeded from the run's seed and the step.
"""

from __future__ import annotations

import multiprocessing as mp
from multiprocessing import shared_memory
from typing import Any

import numpy as np

LAG = 2
"""Round r is collected with the actor as it was after the learner's round r - LAG."""
SLOTS = LAG + 1
"""Weight slots in shared memory: the learner writes one while the collector copies another."""


def collector_seed(seed: int, start_step: int) -> np.random.SeedSequence:
    """The collector's generators for a run (or a resumed run) at ``start_step``."""
    return np.random.SeedSequence([int(seed), int(start_step), 0x5EED])


def actor_weights(actor) -> list[tuple[np.ndarray, np.ndarray]]:
    """(W (out, in), b) of the Linear layers of an SB3 TD3 actor's ``mu``: NumPy views of the
    parameters as torch keeps them (no copy; what the learner publishes every round)."""
    from torch import nn

    return [(m.weight.detach().cpu().numpy(), m.bias.detach().cpu().numpy())
            for m in actor.mu.modules() if isinstance(m, nn.Linear)]


def _forward(layers: list[tuple[np.ndarray, np.ndarray]], obs: np.ndarray) -> np.ndarray:
    x = obs.astype(np.float32)
    for i, (w, b) in enumerate(layers):
        x = x @ w + b
        x = np.maximum(x, 0.0) if i < len(layers) - 1 else np.tanh(x)
    return x


class _WeightBoard:
    """``SLOTS`` copies of the actor's flat float32 weights in shared memory, each tagged with the
    round it belongs to. The learner writes each layer as torch keeps it (W (out, in), b); readers
    get W transposed, (in, out) and C-contiguous, for ``x @ W + b``."""

    def __init__(self, shapes: list[tuple[tuple[int, ...], tuple[int, ...]]], name: str | None = None) -> None:
        self.shapes = shapes
        """Each layer's (W (out, in), b) shape."""
        self.size = sum(int(np.prod(w)) + int(np.prod(b)) for w, b in shapes)
        nbytes = SLOTS * self.size * 4
        self.shm = shared_memory.SharedMemory(name=name, create=name is None, size=nbytes)
        self.flat = np.ndarray((SLOTS, self.size), dtype=np.float32, buffer=self.shm.buf)

    def write(self, version: int, weights: list[tuple[np.ndarray, np.ndarray]]) -> None:
        """``weights``: (W (out, in), b) per layer (:func:`actor_weights`)."""
        row = self.flat[version % SLOTS]
        pos = 0
        for w, b in weights:
            for a in (w, b):
                row[pos:pos + a.size] = a.reshape(-1)
                pos += a.size

    def read(self, version: int) -> list[tuple[np.ndarray, np.ndarray]]:
        row = self.flat[version % SLOTS]
        out, pos = [], 0
        for ws, bs in self.shapes:
            nw, nb = int(np.prod(ws)), int(np.prod(bs))
            out.append((row[pos:pos + nw].reshape(ws).T.copy(),  # a copy even where a dimension is 1
                        row[pos + nw:pos + nw + nb].reshape(bs).copy()))
            pos += nw + nb
        return out

    def close(self, unlink: bool = False) -> None:
        self.flat = None
        self.shm.close()
        if unlink:
            self.shm.unlink()


def _collector_main(conn, spec: dict[str, Any]) -> None:
    """The collector process: see the module docstring. Messages in: ("weights", round),
    ("stop",). Out: ("reset", obs), then ("round", r, actions, new_obs, rewards, dones, infos) per
    round, or ("error", text). SIGINT and SIGTERM are ignored: a signal to the whole process group
    (Ctrl-C in a terminal, ``kill -- -PGID``) is the learner's to handle, which saves its checkpoint
    and then stops the collector with ("stop",)."""
    import signal
    import traceback

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    board = None
    try:
        from stable_baselines3.common.monitor import Monitor
        from stable_baselines3.common.vec_env import DummyVecEnv

        from uavnav_mj.train.envs import training_env  # registers the ids

        kwargs = spec["env_kwargs"]
        venv = DummyVecEnv([lambda: Monitor(training_env(spec["env_id"], kwargs, spec.get("filter")))
                            for _ in range(spec["n_envs"])])
        rng = np.random.default_rng(collector_seed(spec["seed"], spec["start_step"]))
        venv.seed(int(rng.integers(2**31)))
        board = _WeightBoard(spec["shapes"], name=spec["shm"])
        low, high = spec["low"], spec["high"]
        n, freq, sigma = spec["n_envs"], spec["train_freq"], spec["noise"]
        step, starts = spec["start_step"], spec["learning_starts"]
        obs = venv.reset()
        conn.send(("reset", obs))
        published, layers, have = -1, None, None
        r = 0
        while True:
            need = r - LAG  # the weights of the learner's round r - LAG (-1 ... : the initial ones)
            while published < need:
                msg = conn.recv()
                if msg[0] == "stop":
                    return
                published = msg[1]
            if have != max(need, -1):
                have = max(need, -1)
                layers = board.read(have)
            actions, new_obs, rewards, dones, infos = [], [], [], [], []
            for _ in range(freq):
                if step < starts:
                    a = rng.uniform(low, high, size=(n, len(low))).astype(np.float32)
                else:
                    a = np.clip(_forward(layers, obs) + rng.normal(0.0, sigma, size=(n, len(low))), low, high)
                    a = a.astype(np.float32)
                obs, rew, done, info = venv.step(a)
                actions.append(a)
                new_obs.append(obs)
                rewards.append(rew)
                dones.append(done)
                infos.append(info)
                step += n
            conn.send(("round", r, actions, new_obs, rewards, dones, infos))
            r += 1
    except (EOFError, BrokenPipeError, KeyboardInterrupt):
        return
    except Exception:
        try:
            conn.send(("error", traceback.format_exc(limit=8)))
        except (BrokenPipeError, OSError):
            pass
    finally:
        if board is not None:
            board.close()


class CollectorError(RuntimeError):
    """The collector process failed; the message holds its traceback."""


def pipelined_env(spec: dict[str, Any], observation_space, action_space):
    """A :class:`PipelinedVecEnv` (SB3 is imported only here, so this module imports without it)."""
    from stable_baselines3.common.vec_env import VecEnv

    class PipelinedVecEnv(VecEnv):
        """The learner's end of the collector: SB3 sees a vector env whose steps arrive a round at a
        time (:meth:`next_round`); :class:`PipelinedTD3` consumes them. ``spec``: env_id,
        env_kwargs, filter (a method whose filter is in the loop, or None), n_envs, train_freq,
        noise, learning_starts, seed; ``start_step`` is set by the trainer before ``learn`` (0, or
        the step of the checkpoint resumed from)."""

        def __init__(self) -> None:
            self.spec = dict(spec)
            self.start_step = 0
            self.actor_source = None
            """``callable() -> actor weights`` (set by :class:`PipelinedTD3`): the weights the collector starts with"""
            self._proc = self._conn = self._board = None
            self._rounds = 0
            super().__init__(spec["n_envs"], observation_space, action_space)

        def reset(self) -> np.ndarray:
            """(Re)start the collector; returns the first observations."""
            if self.actor_source is None:
                raise RuntimeError("PipelinedVecEnv needs the actor's weights: train it with PipelinedTD3")
            return self.start(self.actor_source())

        def start(self, weights: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
            """(Re)start the collector with the actor ``weights`` (:func:`actor_weights`); returns the
            first observations."""
            self.close()
            self._board = _WeightBoard([(w.shape, b.shape) for w, b in weights])
            self._board.write(-1, weights)
            box = self.action_space
            spec = {**self.spec, "start_step": self.start_step, "shm": self._board.shm.name,
                    "shapes": self._board.shapes, "low": box.low.astype(np.float32),
                    "high": box.high.astype(np.float32)}
            ctx = mp.get_context("spawn")
            conn, child = ctx.Pipe()
            proc = ctx.Process(target=_collector_main, args=(child, spec), daemon=True, name="uavnav-collector")
            proc.start()  # (a script that trains must guard its top level with if __name__ == "__main__")
            child.close()
            self._proc, self._conn = proc, conn
            self._conn.send(("weights", -1))
            self._rounds = 0
            return self._receive("reset")[1]

        @property
        def running(self) -> bool:
            """The collector process is up (a further ``learn`` call continues its episodes)."""
            return self._proc is not None and self._proc.is_alive()

        def _receive(self, kind: str):
            try:
                msg = self._conn.recv()
            except EOFError:
                raise CollectorError(f"the collector process died (exit code {self._proc.exitcode})") from None
            if msg[0] == "error":
                raise CollectorError(f"the collector process failed:\n{msg[1]}")
            if msg[0] != kind:
                raise CollectorError(f"expected a {kind!r} message from the collector, got {msg[0]!r}")
            return msg

        def next_round(self) -> tuple[list, list, list, list, list]:
            """The next round's (actions, new_obs, rewards, dones, infos), one entry per vector step."""
            _, r, *data = self._receive("round")
            if r != self._rounds:
                raise CollectorError(f"round {r} arrived, expected {self._rounds}")
            self._rounds += 1
            return tuple(data)

        def publish(self, weights: list[tuple[np.ndarray, np.ndarray]]) -> None:
            """The actor after the learner's latest round (the round just consumed), as
            :func:`actor_weights` gives it."""
            version = self._rounds - 1
            self._board.write(version, weights)
            self._conn.send(("weights", version))

        def close(self) -> None:
            if self._proc is not None:
                try:
                    self._conn.send(("stop",))
                except (BrokenPipeError, OSError):
                    pass
                self._proc.join(timeout=10)
                if self._proc.is_alive():  # the collector ignores SIGTERM (see _collector_main)
                    self._proc.kill()
                    self._proc.join()
                self._conn.close()
                self._proc = self._conn = None
            if self._board is not None:
                self._board.close(unlink=True)
                self._board = None

        def step_async(self, actions) -> None:
            raise RuntimeError("PipelinedVecEnv is stepped by its collector: use PipelinedTD3")

        def step_wait(self):
            raise RuntimeError("PipelinedVecEnv is stepped by its collector: use PipelinedTD3")

        def get_attr(self, attr_name: str, indices=None) -> list[Any]:
            if attr_name == "render_mode":
                return [None] * self.num_envs
            raise AttributeError(f"PipelinedVecEnv has no attribute {attr_name!r} on its (remote) envs")

        def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
            raise AttributeError(f"PipelinedVecEnv cannot set {attr_name!r} on its (remote) envs")

        def env_method(self, method_name: str, *args, indices=None, **kwargs) -> list[Any]:
            raise AttributeError(f"PipelinedVecEnv cannot call {method_name!r} on its (remote) envs")

        def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
            from stable_baselines3.common.monitor import Monitor

            return [wrapper_class is Monitor] * self.num_envs

        def seed(self, seed: int | None = None):
            return [None] * self.num_envs  # the collector's generators come from collector_seed

    return PipelinedVecEnv()


def pipelined_td3_class():
    """``PipelinedTD3``: :class:`uavnav_mj.train.td3.FastTD3` fed by a :func:`pipelined_env` (defined on
    first use: it needs torch and SB3)."""
    from stable_baselines3.common.type_aliases import RolloutReturn

    from uavnav_mj.train.td3 import FastTD3

    class PipelinedTD3(FastTD3):
        """SB3's collection loop with the steps taken from the collector (see the module docstring):
        callbacks, episode counters, info buffer and ``_store_transition`` as in
        ``OffPolicyAlgorithm.collect_rollouts``; after every round's updates the actor is published."""

        def _setup_learn(self, total_timesteps, callback=None, reset_num_timesteps=True, tb_log_name="run",
                         progress_bar=False):
            if not self.env.running:
                self._last_obs = None  # SB3 then resets the env: the collector starts with the current actor
            self.env.actor_source = lambda: actor_weights(self.actor)
            return super()._setup_learn(total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar)

        def collect_rollouts(self, env, callback, train_freq, replay_buffer, action_noise=None, learning_starts=0,
                             log_interval=None):
            # no set_training_mode(False) here: this policy does not act (the collector does), and its
            # recursion over every module cost ~75 us a round
            callback.on_rollout_start()
            num_collected_steps = num_collected_episodes = 0
            actions_r, obs_r, rewards_r, dones_r, infos_r = env.next_round()
            for buffer_actions, new_obs, rewards, dones, infos in zip(actions_r, obs_r, rewards_r, dones_r, infos_r):
                actions = buffer_actions  # noqa: F841  (as in SB3: callbacks may read it from locals)
                self.num_timesteps += env.num_envs
                num_collected_steps += 1
                callback.update_locals(locals())
                if not callback.on_step():
                    return RolloutReturn(num_collected_steps * env.num_envs, num_collected_episodes,
                                         continue_training=False)
                self._update_info_buffer(infos, dones)
                self._store_transition(replay_buffer, buffer_actions, new_obs, rewards, dones, infos)
                self._update_current_progress_remaining(self.num_timesteps, self._total_timesteps)
                self._on_step()
                for done in dones:
                    if done:
                        num_collected_episodes += 1
                        self._episode_num += 1
                        if log_interval is not None and self._episode_num % log_interval == 0:
                            self.dump_logs()
            callback.on_rollout_end()
            if self.num_timesteps <= learning_starts:  # no updates follow this round: same weights
                env.publish(actor_weights(self.actor))
            return RolloutReturn(num_collected_steps * env.num_envs, num_collected_episodes, True)

        def train(self, gradient_steps: int, batch_size: int = 100) -> None:
            super().train(gradient_steps, batch_size)
            self.env.publish(actor_weights(self.actor))

    return PipelinedTD3


__all__ = ["LAG", "CollectorError", "actor_weights", "collector_seed", "pipelined_env", "pipelined_td3_class"]
