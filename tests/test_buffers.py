"""The MPTD3 multi-pool buffer: routing, the sampling rule, pools, SB3 integration, save / load."""

from __future__ import annotations

from collections import deque

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from stable_baselines3.common.vec_env import DummyVecEnv

from uavnav_mj.train.buffers import MultiPoolReplayBuffer, _Pool, pool_sample_counts

OBS = gym.spaces.Box(-np.inf, np.inf, (3,), np.float32)
ACT = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)


def make(n_envs: int = 1, temp_size: int = 3, eta: float = 0.5, size: int = 1000) -> MultiPoolReplayBuffer:
    return MultiPoolReplayBuffer(size, OBS, ACT, device="cpu", n_envs=n_envs, temp_size=temp_size, eta=eta, seed=0)


def add(buf: MultiPoolReplayBuffer, idx: list[int], done: list[bool] | None = None,
        infos: list[dict] | None = None) -> None:
    """One vectorised add; transition ``i`` is coded as obs = (i, i, i), reward = i."""
    n = len(idx)
    obs = np.repeat(np.array(idx, dtype=np.float32)[:, None], 3, axis=1)
    buf.add(obs, obs + 0.5, np.zeros((n, 1)), np.array(idx, dtype=np.float32),
            np.array(done or [False] * n), infos or [{} for _ in range(n)])


def ids(pool: _Pool) -> list[int]:
    return [int(v) for v in pool.ordered()[:, 0]]


def dones(pool: _Pool) -> list[int]:
    return [int(v) for v in pool.ordered()[:, -1]]


def episode(buf: MultiPoolReplayBuffer, first: int, length: int, info: dict) -> None:
    for i in range(first, first + length):
        last = i == first + length - 1
        add(buf, [i], [last], [info if last else {}])


def test_success_episode_goes_to_success_pool_in_order():
    buf = make(temp_size=3)
    episode(buf, 0, 5, {"is_success": True})
    assert ids(buf.success) == [0, 1, 2, 3, 4]
    assert buf.failure.size == 0 and buf.temp_len(0) == 0
    assert dones(buf.success) == [0, 0, 0, 0, 1]


def test_failure_episode_keeps_overflow_in_success_pool():
    buf = make(temp_size=3)
    episode(buf, 0, 5, {"is_success": False})
    assert ids(buf.success) == [0, 1]  # overflowed the temporary pool before the episode ended
    assert ids(buf.failure) == [2, 3, 4]
    assert dones(buf.failure) == [0, 0, 1]


def test_short_failure_episode_never_reaches_success_pool():
    buf = make(temp_size=3)
    episode(buf, 0, 2, {"is_success": False})
    assert buf.success.size == 0 and ids(buf.failure) == [0, 1]


def test_time_out_is_a_failure_but_not_a_terminal():
    buf = make(temp_size=3)
    episode(buf, 0, 4, {"is_success": False, "TimeLimit.truncated": True})
    assert ids(buf.success) == [0] and ids(buf.failure) == [1, 2, 3]
    assert dones(buf.failure) == [0, 0, 0]
    rows = buf.sample_rows(64)
    assert rows[:, -1].sum() == 0


def test_two_envs_have_separate_temporary_pools():
    buf = make(n_envs=2, temp_size=2)
    # env 0 codes 0..3 (succeeds at its 4th step), env 1 codes 100..102 (collides at its 3rd)
    add(buf, [0, 100])
    add(buf, [1, 101])
    add(buf, [2, 102], [False, True], [{}, {"is_success": False}])
    assert ids(buf.success) == [0, 100]  # one overflow each (ordered by time)
    assert ids(buf.failure) == [101, 102]
    assert buf.temp_len(0) == 2 and buf.temp_len(1) == 0
    add(buf, [3, 200], [True, False], [{"is_success": True}, {}])
    assert ids(buf.success) == [0, 100, 1, 2, 3]
    assert buf.temp_len(1) == 1
    assert buf.episodes_routed == {"success": 1, "failure": 1}


def test_pending_episodes_are_routed_as_failures():
    buf = make(n_envs=2, temp_size=5)
    add(buf, [0, 10])
    add(buf, [1, 11])
    buf.end_pending_episodes()
    assert ids(buf.failure) == [0, 1, 10, 11] and buf.temp_len(0) == buf.temp_len(1) == 0


@pytest.mark.parametrize(
    ("batch", "d_s", "d_f", "eta", "expected"),
    [
        (10, 0, 0, 0.5, (0, 0)),
        (10, 100, 100, 0.3, (3, 7)),
        (10, 100, 100, 0.5, (5, 5)),
        (10, 2, 100, 0.5, (2, 8)),  # few successes: failures fill the batch
        (10, 100, 2, 0.5, (8, 2)),  # few failures: successes fill the batch
        (10, 0, 5, 0.5, (0, 5)),  # empty success pool
        (10, 5, 0, 0.5, (5, 0)),  # empty failure pool
        (10, 3, 4, 0.5, (3, 4)),  # less than a batch in all
        (10, 100, 100, 0.0, (0, 10)),
        (10, 100, 100, 1.0, (10, 0)),
        (7, 100, 100, 0.5, (3, 4)),  # floor(eta B)
    ],
)
def test_sample_counts_follow_the_rule(batch, d_s, d_f, eta, expected):
    assert pool_sample_counts(batch, d_s, d_f, eta) == expected


@pytest.mark.parametrize(("n_success_eps", "n_failure_eps"), [(3, 3), (0, 3), (3, 0), (1, 5)])
def test_sample_draws_exactly_the_counts_from_each_pool(n_success_eps, n_failure_eps):
    buf = make(temp_size=50, eta=0.5)
    code = 0
    for _ in range(n_success_eps):  # success codes are < 10_000
        episode(buf, code, 10, {"is_success": True})
        code += 10
    code = 10_000
    for _ in range(n_failure_eps):  # failure codes are >= 10_000
        episode(buf, code, 10, {"is_success": False})
        code += 10
    n_s, n_f = buf.sample_counts(32)
    samples = buf.sample(32)
    got = samples.observations[:, 0].numpy()
    assert (got < 10_000).sum() == n_s and (got >= 10_000).sum() == n_f
    assert len(got) == n_s + n_f == min(32, buf.size())
    np.testing.assert_allclose(samples.next_observations.numpy(), samples.observations.numpy() + 0.5)
    np.testing.assert_allclose(samples.rewards[:, 0].numpy(), got)
    assert samples.observations.shape == (len(got), 3) and samples.actions.shape == (len(got), 1)
    assert samples.dones.shape == samples.rewards.shape == (len(got), 1)


def test_sampling_empty_buffer_raises():
    buf = make()
    add(buf, [0])  # still in the temporary pool
    with pytest.raises(RuntimeError, match="both empty"):
        buf.sample(8)


@settings(max_examples=60, deadline=None)
@given(capacity=st.integers(1, 20), chunks=st.lists(st.integers(0, 30), max_size=12))
def test_pool_is_a_bounded_fifo(capacity, chunks):
    pool, ref, code = _Pool(2, capacity, initial=2), deque(maxlen=capacity), 0
    for n in chunks:
        rows = np.arange(code, code + n, dtype=np.float32)[:, None].repeat(2, axis=1)
        pool.extend(rows)
        ref.extend(range(code, code + n))
        code += n
        assert ids(pool) == list(ref)
        assert pool.size == len(ref) and len(pool.rows) <= capacity


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"eta": 1.5}, "eta"), ({"temp_size": 0}, "temp_size"), ({"n_envs": 0}, "n_envs"),
     ({"optimize_memory_usage": True}, "optimize_memory_usage")],
)
def test_bad_arguments_are_rejected(kwargs, match):
    with pytest.raises(ValueError, match=match):
        MultiPoolReplayBuffer(100, OBS, ACT, **kwargs)


class _Counter(gym.Env):
    """Observation = global step code; episodes of 7 steps, alternately succeeding and failing,
    every third one a time-out."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (3,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def __init__(self, offset: int) -> None:
        self.offset, self.t, self.ep, self.code = offset, 0, 0, offset

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.full(3, self.code, np.float32), {}

    def step(self, action):
        self.t += 1
        self.code += 1
        end = self.t == 7
        timeout = end and self.ep % 3 == 2
        info = {"is_success": end and not timeout and self.ep % 2 == 0}
        if end:
            self.ep += 1
        return np.full(3, self.code, np.float32), 0.0, end and not timeout, timeout, info


def _td3(n_envs: int):
    from uavnav_mj.train.td3 import FastTD3

    env = DummyVecEnv([lambda i=i: _Counter(1000 * i) for i in range(n_envs)])
    return FastTD3("MlpPolicy", env, learning_starts=20, batch_size=16, train_freq=1, gradient_steps=1,
                   policy_kwargs={"net_arch": [8, 8]}, replay_buffer_class=MultiPoolReplayBuffer,
                   replay_buffer_kwargs={"temp_size": 4, "eta": 0.5}, seed=1, device="cpu")


@pytest.mark.parametrize("n_envs", [1, 2])
def test_sb3_fills_the_pools_and_masks_time_outs(n_envs):
    model = _td3(n_envs)
    model.learn(70 * n_envs)
    buf = model.replay_buffer
    stored = buf.success.size + buf.failure.size + sum(buf.temp_len(i) for i in range(n_envs))
    assert stored == model.num_timesteps
    episodes = 10 * n_envs
    assert sum(buf.episodes_routed.values()) == episodes
    # Episode k of each env: success if k % 3 != 2 and k even; terminal unless a time-out.
    terminal_eps = sum(1 for k in range(10) if k % 3 != 2) * n_envs
    assert buf.success.ordered()[:, -1].sum() + buf.failure.ordered()[:, -1].sum() == terminal_eps
    success_eps = sum(1 for k in range(10) if k % 3 != 2 and k % 2 == 0) * n_envs
    assert buf.episodes_routed["success"] == success_eps


def test_sb3_save_and_load_replay_buffer(tmp_path):
    model = _td3(2)
    model.learn(60)
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    fresh = _td3(2)
    fresh.load_replay_buffer(tmp_path / "buffer.pkl")
    a, b = model.replay_buffer, fresh.replay_buffer
    assert isinstance(b, MultiPoolReplayBuffer)
    np.testing.assert_array_equal(a.success.ordered(), b.success.ordered())
    np.testing.assert_array_equal(a.failure.ordered(), b.failure.ordered())
    assert [a.temp_len(i) for i in range(2)] == [b.temp_len(i) for i in range(2)]
    np.testing.assert_array_equal(a.sample_rows(32), b.sample_rows(32))  # the sampler's state travels too
    fresh.learn(30, reset_num_timesteps=False)  # and training goes on
