"""The velocity-filter hook: v* replaces v_des, commands re-synchronise, bad output is refused."""

import math

import numpy as np
import pytest

from uavnav_mj.env import UavNavEnv
from uavnav_mj.filters import FilterInput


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
