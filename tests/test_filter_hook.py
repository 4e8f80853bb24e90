"""The velocity-filter hook: v* replaces v_des, commands re-synchronise, bad output is refused."""

import math

import numpy as np
import pytest

from uavnav_mj.task.env import UavNavEnv
from uavnav_mj.task.filters import FilterInput


class Recorder:
    def __init__(self, fn):
        self.fn, self.inputs, self.resets = fn, [], 0

    def reset(self):
        self.resets += 1

    def __call__(self, inp: FilterInput):
        self.inputs.append(inp)
        return self.fn(inp)


def test_filter_replaces_v_des_and_resyncs_commands():
    # a filter that rotates v_des by 90 deg and halves it
    rot = Recorder(lambda inp: 0.5 * np.array([-inp.v_des[1], inp.v_des[0]]))
    env = UavNavEnv("DenseStatic", decision_hz=10.0, velocity_filter=rot)
    env.reset(seed=0)
    assert rot.resets == 1
    theta0 = env.heading_command
    _, _, _, _, info = env.step(np.array([1.0, 0.0]))
    inp = rot.inputs[-1]
    assert inp.ring_ranges.shape == (24,) and inp.ring_angles.shape == (24,)
    np.testing.assert_allclose(info["v_des"], inp.v_des)
    np.testing.assert_allclose(info["v_star"], 0.5 * np.array([-inp.v_des[1], inp.v_des[0]]))
    assert env.speed_command == pytest.approx(0.5 * 0.2)  # |v*|: a_max * 0.1 s, halved
    assert math.isclose((env.heading_command - theta0) % (2 * math.pi), math.pi / 2, abs_tol=1e-9)


def test_zero_velocity_filter_keeps_heading_and_holds_position():
    stop = Recorder(lambda inp: np.zeros(2))
    env = UavNavEnv("DenseStatic", decision_hz=10.0, velocity_filter=stop)
    obs, _ = env.reset(seed=1)
    theta0, p0 = env.heading_command, obs[:2].copy()
    for _ in range(30):
        obs, *_ = env.step(np.array([1.0, 1.0]))
    # v* = 0 every time: the commanded speed stays 0; the heading integrates the turn action only
    assert env.speed_command == 0.0
    assert env.heading_command != theta0
    assert np.allclose(obs[:2], p0, atol=0.01)


@pytest.mark.parametrize("bad", [np.zeros(3), np.array([np.nan, 0.0])])
def test_bad_filter_output_raises(bad):
    env = UavNavEnv("DenseStatic", velocity_filter=Recorder(lambda inp: bad))
    env.reset(seed=0)
    with pytest.raises(ValueError, match="velocity_filter returned"):
        env.step(np.zeros(2))


def test_filter_ring_points_lie_on_obstacles():
    rec = Recorder(lambda inp: inp.v_des)
    env = UavNavEnv("DenseStatic", decision_hz=10.0, velocity_filter=rec)
    env.reset(seed=3)
    for _ in range(20):
        *_, term, trunc, _ = env.step(np.array([1.0, 0.2]))
        if term or trunc:
            break
    for inp in rec.inputs:
        pts = inp.ring_points
        if len(pts):
            d = np.hypot(*(pts[:, None] - inp.oracle_obstacle_xy[None]).transpose(2, 0, 1)) - inp.oracle_obstacle_r
            assert np.all(np.abs(d).min(axis=1) < 0.05)  # every return is on some cylinder's surface


def test_filter_rate_runs_the_filter_within_the_decision_on_fresh_sensings():
    """filter_hz=10 at decision_hz=1: ten calls a decision, 0.1 s apart, each with the decision's
    v_des, the period 0.1 s and the sensing of its own instant (the ring moves as the UAV flies)."""
    rec = Recorder(lambda inp: inp.v_des)
    env = UavNavEnv("DenseStatic", decision_hz=1.0, velocity_filter=rec, filter_hz=10.0, action="speed")
    env.reset(seed=3)
    assert env.config.filter_calls == 10
    _, _, term, _, info = env.step(np.array([0.5, 0.0]))
    assert not term and len(rec.inputs) == 10
    np.testing.assert_allclose([inp.time for inp in rec.inputs], np.arange(10) * 0.1, atol=1e-9)
    assert all(inp.period == pytest.approx(0.1) for inp in rec.inputs)
    assert all(np.array_equal(inp.v_des, info["v_des"]) for inp in rec.inputs)
    positions = np.array([inp.position for inp in rec.inputs])
    assert np.all(np.linalg.norm(np.diff(positions, axis=0), axis=1) > 1e-3)  # each call saw the UAV moved on
    assert any(not np.array_equal(a.ring_ranges, b.ring_ranges) for a, b in zip(rec.inputs, rec.inputs[1:]))
    assert info["mission_time"] == pytest.approx(1.0)


def test_identity_filter_at_10hz_flies_as_no_filter():
    """Splitting a decision into ten filtered parts changes nothing when the filter returns v_des:
    the flight is the unfiltered one (the heading re-synchronised by atan2 to within rounding)."""
    def flight(**kw):
        env = UavNavEnv("DenseDynamic", decision_hz=1.0, action="speed", **kw)
        env.reset(seed=11)
        rng, out = np.random.default_rng(5), []
        for _ in range(8):
            _, _, term, trunc, info = env.step(rng.uniform(-1, 1, size=2))
            out.append((info["position"].copy(), info["outcome"]))
            if term or trunc:
                break
        return out

    plain, split = flight(), flight(velocity_filter=Recorder(lambda inp: inp.v_des), filter_hz=10.0)
    assert [o for _, o in plain] == [o for _, o in split]
    np.testing.assert_allclose([p for p, _ in plain], [p for p, _ in split], atol=1e-7)


@pytest.mark.parametrize("filter_hz", [0.5, 1.5, 15.0, float("nan"), True])
def test_filter_rate_must_split_the_decision_evenly(filter_hz):
    with pytest.raises(ValueError, match=r"filter_hz="):
        UavNavEnv("DenseStatic", decision_hz=1.0, filter_hz=filter_hz)


def test_intervention_reward_is_the_mean_cut_over_the_decisions_filter_calls():
    """``pbrs-intervention`` (k_I = 0.5) adds reward_I = -k_I mean_calls |v* - v_des| / v_max to the
    paper's terms; here a filter that flies half of v_des for the first four calls of ten and v_des
    after. The penalty is recomputed from the recorded calls; the paper's reward has no reward_I."""
    calls = []

    def half_early(inp):
        calls.append(inp)
        return inp.v_des * (0.5 if (len(calls) - 1) % 10 < 4 else 1.0)

    env = UavNavEnv("DenseStatic", decision_hz=1.0, velocity_filter=Recorder(half_early), filter_hz=10.0,
                    action="speed", reward="pbrs-intervention")
    env.reset(seed=3)
    for _ in range(3):
        _, r, term, trunc, info = env.step(np.array([0.6, 0.1]))
        cut = 4 * 0.5 * float(np.hypot(*info["v_des"])) / 10 / env.config.v_max
        assert info["reward_I"] == pytest.approx(-0.5 * cut, abs=1e-12) and cut > 0.1
        assert r == pytest.approx(sum(v for k, v in info.items() if k.startswith("reward_")), abs=1e-9)
        assert not (term or trunc)
    plain = UavNavEnv("DenseStatic", decision_hz=1.0, velocity_filter=Recorder(lambda inp: inp.v_des),
                      filter_hz=10.0, action="speed")
    plain.reset(seed=3)
    assert "reward_I" not in plain.step(np.array([0.6, 0.1]))[4]


def test_intervention_reward_needs_a_filter():
    with pytest.raises(ValueError, match=r"k_I=0.5 .*needs a velocity_filter"):
        UavNavEnv("DenseStatic", reward="pbrs-intervention")


def test_intervention_reward_of_a_decision_cut_short_is_the_mean_over_the_calls_made():
    """Flown at full speed along its start heading, the UAV ends the episode inside a decision (a
    collision or an exit between filter calls); the last decision's reward_I is the mean over the
    calls it made, not over ten. The filter cuts v_des by half on each decision's first call only."""
    calls = []

    def first_half(inp):
        calls.append(inp)
        return inp.v_des * (0.5 if round(inp.time * 10) % 10 == 0 else 1.0)  # a decision's first call: t = k s

    for seed in range(20):
        calls.clear()
        env = UavNavEnv("DenseStatic", decision_hz=1.0, velocity_filter=Recorder(first_half), filter_hz=10.0,
                        action="speed", reward="pbrs-intervention")
        env.reset(seed=seed)
        for _ in range(60):
            before = len(calls)
            _, _, term, trunc, info = env.step(np.array([1.0, 0.0]))
            if term or trunc:
                break
        made = len(calls) - before
        if term and made < 10:  # ended between two of the decision's calls
            cut = 0.5 * float(np.hypot(*info["v_des"])) / made / env.config.v_max
            assert info["reward_I"] == pytest.approx(-0.5 * cut, abs=1e-12)
            return
    pytest.fail("no episode of 20 ended inside a decision")
