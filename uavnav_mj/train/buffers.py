"""The MPTD3 multi-pool replay buffer (paper section III-D), as a Stable-Baselines3 replay buffer.

Every transition first enters its env's *temporary* FIFO pool. When that pool is full, its
oldest transition moves, unconditionally, to the *success* pool. At the end of an episode the
whole temporary pool moves to the success pool (the episode succeeded) or to the *failure*
pool (collision, out of bounds, crash, time-out). A time-out counts as a failure for routing only:
it is never a terminal for bootstrapping (the stored ``done`` is ``terminated``, not
``terminated or truncated``).

A batch of B draws ``n_f = min(D_f, B - min(D_s, eta B))`` transitions from the failure pool and
``n_s = min(D_s, B - n_f)`` from the success pool, uniformly with replacement inside each pool
(as SB3's own buffer does). The temporary pools are never sampled.

Pools are growable arrays, so a checkpoint (``save_replay_buffer``, a pickle of this object)
holds only what has been stored. Each full pool drops its oldest transition first.
"""

from __future__ import annotations

from uavnav_mj.core.extras import require

require("train", __name__)  # before the imports that need it: one line naming the extra

import math
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import BaseBuffer, ReplayBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.vec_env import VecNormalize

# Row layout of one stored transition: obs | next_obs | action | reward | done.
_FIELDS = ("obs", "next_obs", "action", "reward", "done")


class _Pool:
    """A FIFO ring of transitions stored as one float32 row each, grown on demand up to ``capacity``."""

    def __init__(self, width: int, capacity: int, initial: int = 4096) -> None:
        self.width = width
        self.capacity = capacity
        self.rows = np.empty((min(initial, capacity), width), dtype=np.float32)
        self.start = 0  # index of the oldest row once the ring has wrapped
        self.size = 0

    def extend(self, rows: np.ndarray) -> None:
        n = len(rows)
        if n == 0:
            return
        if n >= self.capacity:  # only the newest `capacity` rows can stay
            self._grow(self.capacity)
            self.rows[:] = rows[n - self.capacity:]
            self.start, self.size = 0, self.capacity
            return
        needed = self.size + n
        if needed > len(self.rows) and len(self.rows) < self.capacity:
            self._grow(min(self.capacity, max(needed, 2 * len(self.rows))))
        cap = len(self.rows)
        end = (self.start + self.size) % cap if self.size < cap else self.start
        first = min(n, cap - end)
        self.rows[end:end + first] = rows[:first]
        self.rows[:n - first] = rows[first:]
        overflow = max(0, self.size + n - cap)
        self.size = min(cap, self.size + n)
        self.start = (self.start + overflow) % cap

    def _grow(self, new_len: int) -> None:
        if new_len <= len(self.rows):
            return
        ordered = self.ordered()
        self.rows = np.empty((new_len, self.width), dtype=np.float32)
        self.rows[: self.size] = ordered
        self.start = 0

    def ordered(self) -> np.ndarray:
        """The stored rows, oldest first (a copy)."""
        idx = (self.start + np.arange(self.size)) % len(self.rows)
        return self.rows[idx]

    def take(self, idx: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Rows at logical positions ``idx`` (0 = oldest), into ``out`` if given."""
        if self.start:
            idx = (self.start + idx) % len(self.rows)
        return np.take(self.rows, idx, axis=0, out=out, mode="clip" if out is not None else "raise")

    def __getstate__(self) -> dict[str, Any]:
        # Pickle only the stored rows, oldest first.
        return {"width": self.width, "capacity": self.capacity, "rows": self.ordered()}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.width, self.capacity = state["width"], state["capacity"]
        rows = state["rows"]
        self.rows = np.empty((max(len(rows), min(4096, self.capacity)), self.width), dtype=np.float32)
        self.rows[: len(rows)] = rows
        self.start, self.size = 0, len(rows)


def pool_sample_counts(batch_size: int, n_success: int, n_failure: int, eta: float) -> tuple[int, int]:
    """``(n_s, n_f)`` of the paper's rule for a batch of ``batch_size``."""
    cap_s = min(n_success, math.floor(eta * batch_size))
    n_f = min(n_failure, batch_size - cap_s)
    n_s = min(n_success, batch_size - n_f)
    return n_s, n_f


class MultiPoolReplayBuffer(ReplayBuffer):
    """Temporary / success / failure pools with the MPTD3 sampling rule; drop-in for SB3 off-policy algorithms.

    ``buffer_size`` (SB3's argument) is the capacity of the success and of the failure pool unless
    ``success_size`` / ``failure_size`` are given. ``temp_size`` is the length of each env's
    temporary FIFO, ``eta`` the success share of a batch. ``seed`` seeds the sampling generator
    (``None``: drawn from NumPy's global generator, which SB3 seeds from the algorithm's seed).
    """

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        device: th.device | str = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        handle_timeout_termination: bool = True,
        *,
        temp_size: int = 100,
        eta: float = 0.5,
        success_size: int | None = None,
        failure_size: int | None = None,
        seed: int | None = None,
    ) -> None:
        if not isinstance(observation_space, spaces.Box) or not isinstance(action_space, spaces.Box):
            raise ValueError(
                f"MultiPoolReplayBuffer needs Box observation and action spaces, got "
                f"{observation_space!r} and {action_space!r}"
            )
        if optimize_memory_usage:
            raise ValueError("optimize_memory_usage=True is not supported by MultiPoolReplayBuffer")
        if not handle_timeout_termination:
            raise ValueError("MultiPoolReplayBuffer always masks time-limit truncation; "
                             "handle_timeout_termination must be True")
        for name, value in (("buffer_size", buffer_size), ("temp_size", temp_size), ("n_envs", n_envs),
                            ("success_size", success_size), ("failure_size", failure_size)):
            if value is not None and (not isinstance(value, (int, np.integer)) or value < 1):
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        if not (isinstance(eta, (int, float)) and 0.0 <= eta <= 1.0):
            raise ValueError(f"eta must be in [0, 1], got {eta!r}")
        # BaseBuffer only: the parent's __init__ would allocate (buffer_size, n_envs) arrays we never use.
        BaseBuffer.__init__(self, buffer_size, observation_space, action_space, device, n_envs=n_envs)
        self.optimize_memory_usage = False
        self.handle_timeout_termination = True
        self.temp_size = int(temp_size)
        self.eta = float(eta)
        self.obs_dim = int(np.prod(observation_space.shape))
        self.act_dim = int(np.prod(action_space.shape))
        self.width = 2 * self.obs_dim + self.act_dim + 2
        self.success = _Pool(self.width, int(success_size or buffer_size))
        self.failure = _Pool(self.width, int(failure_size or buffer_size))
        self._temp = [np.empty((self.temp_size, self.width), dtype=np.float32) for _ in range(n_envs)]
        self._temp_len = [0] * n_envs
        self._temp_start = [0] * n_envs
        self.rng = np.random.default_rng(np.random.randint(2**63) if seed is None else seed)
        self.episodes_routed = {"success": 0, "failure": 0}

    # -- sizes -----------------------------------------------------------------------------------
    def size(self) -> int:
        """Transitions that can be sampled (success + failure pools)."""
        return self.success.size + self.failure.size

    def temp_len(self, env: int) -> int:
        return self._temp_len[env]

    def reset(self) -> None:
        self.success = _Pool(self.width, self.success.capacity)
        self.failure = _Pool(self.width, self.failure.capacity)
        self._temp_len = [0] * self.n_envs
        self._temp_start = [0] * self.n_envs
        self.episodes_routed = {"success": 0, "failure": 0}
        self.pos, self.full = 0, False

    # -- adding ----------------------------------------------------------------------------------
    def add(
        self,
        obs: np.ndarray,
        next_obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        obs = np.asarray(obs, dtype=np.float32).reshape(self.n_envs, self.obs_dim)
        next_obs = np.asarray(next_obs, dtype=np.float32).reshape(self.n_envs, self.obs_dim)
        action = np.asarray(action, dtype=np.float32).reshape(self.n_envs, self.act_dim)
        reward = np.asarray(reward, dtype=np.float32).reshape(self.n_envs)
        done = np.asarray(done).reshape(self.n_envs)
        if len(infos) != self.n_envs:
            raise ValueError(f"add() got {len(infos)} infos for n_envs={self.n_envs}")
        for i in range(self.n_envs):
            truncated = bool(infos[i].get("TimeLimit.truncated", False))
            terminal = bool(done[i]) and not truncated
            row = np.concatenate([obs[i], next_obs[i], action[i], (reward[i], float(terminal))])
            self._push_temp(i, row)
            if done[i]:
                self.end_episode(i, success=bool(infos[i].get("is_success", False)))

    def _push_temp(self, env: int, row: np.ndarray) -> None:
        buf, n, start = self._temp[env], self._temp_len[env], self._temp_start[env]
        if n == self.temp_size:  # overflow: the oldest goes to the success pool
            self.success.extend(buf[start:start + 1])
            buf[start] = row
            self._temp_start[env] = (start + 1) % self.temp_size
        else:
            buf[(start + n) % self.temp_size] = row
            self._temp_len[env] = n + 1

    def end_episode(self, env: int, success: bool) -> None:
        """Move env ``env``'s temporary pool to the success or the failure pool (oldest first)."""
        n, start = self._temp_len[env], self._temp_start[env]
        rows = self._temp[env][(start + np.arange(n)) % self.temp_size]
        (self.success if success else self.failure).extend(rows)
        self.episodes_routed["success" if success else "failure"] += 1
        self._temp_len[env], self._temp_start[env] = 0, 0

    def end_pending_episodes(self) -> None:
        """Route every unfinished episode as a failure (used when a run resumes from a checkpoint:
        the interrupted episodes never finish, and like a time-out they are failures for routing)."""
        for env in range(self.n_envs):
            if self._temp_len[env]:
                self.end_episode(env, success=False)

    # -- sampling --------------------------------------------------------------------------------
    def sample_counts(self, batch_size: int) -> tuple[int, int]:
        return pool_sample_counts(batch_size, self.success.size, self.failure.size, self.eta)

    def sample_rows(self, batch_size: int) -> np.ndarray:
        """``batch_size`` rows by the pool rule: success rows first, then failure rows."""
        return self.sample_rows_many(batch_size, 1)[0]

    def sample_rows_many(self, batch_size: int, n_batches: int) -> np.ndarray:
        """``n_batches`` batches, shape ``(n_batches, n_s + n_f, width)``: the rows that as many
        successive :meth:`sample_rows` calls draw (the same generator calls, in the same order), gathered
        with one indexing per pool."""
        if self.size() == 0:
            raise RuntimeError("cannot sample: the success and failure pools are both empty "
                               "(no episode has finished and no transition has overflowed)")
        n_s, n_f = self.sample_counts(batch_size)
        idx_s = np.empty((n_batches, n_s), dtype=np.int64)
        idx_f = np.empty((n_batches, n_f), dtype=np.int64)
        for k in range(n_batches):
            if n_s:
                idx_s[k] = self.rng.integers(0, self.success.size, n_s)
            if n_f:
                idx_f[k] = self.rng.integers(0, self.failure.size, n_f)
        out = np.empty((n_batches, n_s + n_f, self.width), dtype=np.float32)
        if n_s:
            self.success.take(idx_s, out=out[:, :n_s])
        if n_f:
            self.failure.take(idx_f, out=out[:, n_s:])
        return out

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> ReplayBufferSamples:
        rows = self.sample_rows(batch_size)
        o, a = self.obs_dim, self.act_dim
        obs, next_obs = rows[:, :o], rows[:, o:2 * o]
        if env is not None:
            obs, next_obs = self._normalize_obs(obs, env), self._normalize_obs(next_obs, env)
        reward = rows[:, 2 * o + a:2 * o + a + 1]
        if env is not None:
            reward = self._normalize_reward(reward, env).astype(np.float32)
        shape = self.observation_space.shape
        data = (
            obs.reshape((-1, *shape)),
            rows[:, 2 * o:2 * o + a].reshape((-1, *self.action_space.shape)),
            next_obs.reshape((-1, *shape)),
            rows[:, -1:],
            reward,
        )
        return ReplayBufferSamples(*(th.as_tensor(np.ascontiguousarray(x), device=self.device) for x in data))
