"""Collision forensics: a collision replays bit for bit from its seed and v* log, and the
hindsight search finds an escape on the real physics when one exists."""

from __future__ import annotations

import numpy as np
import pytest

from uavnav_mj.policies.methods import method, run_episode
from uavnav_mj.safety.forensics import ReplayFilter, hindsight
from uavnav_mj.task.env import UavNavEnv


def _a_collision():
    m = method("clf-qp")  # no obstacle barrier: it collides often
    env = UavNavEnv("DenseStatic", decision_hz=10.0, velocity_filter=m.make_filter(), track_clearance=True)
    from uavnav_mj.policies.policy import DEFAULT_POLICY, Policy

    policy = Policy.load(DEFAULT_POLICY)
    for seed in range(5000, 5040):
        env.reset(seed=seed)
        log, done, info = [], False, {}
        obs, _ = env.reset(seed=seed)
        while not done:
            obs, _, terminated, truncated, info = env.step(policy(obs))
            log.append(info["v_star"])
            done = terminated or truncated
        if info["outcome"] == "collision":
            return seed, np.array(log), info
    raise AssertionError("no collision of clf-qp in 40 tuning seeds")


def test_collision_replays_bit_for_bit_and_hindsight_finds_an_escape():
    seed, log, info = _a_collision()
    env = UavNavEnv("DenseStatic", decision_hz=10.0, velocity_filter=ReplayFilter(log, len(log), np.zeros(2)))
    env.reset(seed=seed)
    for _ in range(len(log)):
        _, _, terminated, truncated, replay = env.step(np.zeros(2))
        if terminated or truncated:
            break
    assert replay["outcome"] == "collision"
    assert replay["mission_time"] == info["mission_time"]
    assert np.array_equal(replay["position"], info["position"])
    result = hindsight("DenseStatic", seed, log, len(log), window_s=1.0, every=5)
    assert result["avoidable"] and result["escape"]["seconds_before_impact"] <= 1.0


def test_collision_rows_carry_a_report():
    seed, _, _ = _a_collision()
    m = method("clf-qp")
    env = UavNavEnv("DenseStatic", decision_hz=10.0, velocity_filter=m.make_filter(), track_clearance=True)
    from uavnav_mj.policies.policy import DEFAULT_POLICY, Policy

    row = run_episode(env, Policy.load(DEFAULT_POLICY), seed)
    rep = row["collision_report"]
    assert row["outcome"] == "collision" and rep["gap_at_end_m"] <= 0.01
    assert rep["obstacle_moving"] in (True, False) and rep["hindsight"] is None
    assert rep["last_2s_tracking_error_mean"] is not None


class _ZeroEveryThird:
    """A velocity filter that passes v_des and answers zero at every third call: there the env keeps the
    action's own heading, which v* does not carry."""

    def reset(self) -> None:
        self.k = 0

    def __call__(self, inp) -> np.ndarray:
        self.k += 1
        return np.zeros(2) if self.k % 3 == 0 else inp.v_des


def test_a_replay_needs_the_heading_log_where_v_star_is_zero():
    from uavnav_mj.safety.forensics import replay

    env = UavNavEnv("DenseStatic", decision_hz=10.0, action="bearing", velocity_filter=_ZeroEveryThird())
    env.reset(seed=5005)
    actions = np.random.default_rng(5005).uniform(-1.0, 1.0, size=(30, 2))
    v_stars, headings = [], []
    for a in actions:
        _, _, terminated, truncated, info = env.step(a)
        v_stars.append(info["v_star"])
        headings.append(env.heading_command)
        assert not (terminated or truncated)
    faithful = replay("DenseStatic", 5005, np.array(v_stars), len(v_stars), heading_log=np.array(headings))
    assert np.array_equal(faithful.position, env.position) and np.array_equal(faithful.velocity, env.velocity)
    blind = replay("DenseStatic", 5005, np.array(v_stars), len(v_stars))  # the yaw drifts where v* is zero
    assert not np.array_equal(blind.position, env.position)
    with pytest.raises(ValueError, match="decisions=31 must be in"):
        replay("DenseStatic", 5005, np.array(v_stars), 31)
