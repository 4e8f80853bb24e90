"""The stress suite: attackers through every filter of ours never collide (a few seeds here; the
script runs hundreds), sensor faults corrupt exactly what they claim, the fast world is valid."""

from __future__ import annotations

import numpy as np
import pytest

from uavnav_mj.eval.stress import (
    ATTACKERS,
    Attacker,
    SensorFault,
    crowded_world,
    fast_cylinders_world,
    stress_episode,
    with_shield,
)
from uavnav_mj.task.filters import FilterInput


class _Echo:
    """An inner filter that records what it was given and returns v_des."""

    def __init__(self) -> None:
        self.seen: list[FilterInput] = []
        self.stats = None

    def reset(self) -> None:
        self.seen.clear()

    def __call__(self, inp: FilterInput) -> np.ndarray:
        self.seen.append(inp)
        return inp.v_des


def _inp(t=0.0, ranges=None):
    ranges = np.full(24, 50.0) if ranges is None else ranges
    return FilterInput(time=t, period=0.1, position=np.array([50.0, 50.0]), velocity=np.zeros(2), yaw=0.0,
                       v_des=np.zeros(2), ring_ranges=ranges, ring_angles=np.radians(15.0 * np.arange(24)),
                       r_cap=50.0, v_max=5.0, target=np.array([50.0, 95.0]), target_velocity=np.zeros(2),
                       target_speed_max=0.0, arena=(100.0, 100.0), r_uav=0.35,
                       oracle_obstacle_xy=np.array([[60.0, 50.0], [50.0, 44.0]]),
                       oracle_obstacle_r=np.array([1.0, 2.0]),
                       oracle_obstacle_vel=np.array([[0.0, 0.0], [1.0, 0.0]]))


def test_attackers_aim_where_they_say():
    nearest = Attacker(_Echo(), "nearest")
    assert np.allclose(nearest(_inp()), [0.0, -5.0])  # the 2 m cylinder 4 m below is nearer than the one 9 m right
    chase = Attacker(_Echo(), "chase")
    assert np.allclose(chase(_inp()), [0.0, -5.0])  # the moving one
    rnd = Attacker(_Echo(), "random", seed=3)
    a, b = rnd(_inp(0.0)), rnd(_inp(1.0))
    assert np.allclose(a, b) and np.hypot(*a) == pytest.approx(5.0)  # one heading for 2 s
    assert not np.allclose(a, rnd(_inp(2.0)))
    with pytest.raises(ValueError, match="kind='x'"):
        Attacker(_Echo(), "x")


def test_sensor_faults_corrupt_what_they_claim():
    ranges = np.full(24, 50.0)
    ranges[:12] = 5.0
    echo = _Echo()
    drop = SensorFault(echo, "drop", seed=0, drop=0.5)
    drop(_inp(ranges=ranges.copy()))
    seen = echo.seen[-1].ring_ranges
    assert set(np.unique(seen)) <= {5.0, 50.0} and 0 < np.sum(seen[:12] == 50.0) < 12
    noise = SensorFault(echo, "noise", seed=0, sigma=0.05)
    noise(_inp(ranges=ranges.copy()))
    d = echo.seen[-1].ring_ranges - ranges
    assert np.all(d[12:] == 0) and 0 < np.std(d[:12]) < 0.15
    late = SensorFault(echo, "latency")
    first, second = ranges.copy(), ranges.copy() + 1.0
    late(_inp(ranges=first))
    late(_inp(ranges=second))
    assert np.array_equal(echo.seen[-1].ring_ranges, first)  # the previous decision's scan
    with pytest.raises(ValueError, match="drop=1.5"):
        SensorFault(echo, "drop", drop=1.5)


def test_fast_world_has_3_m_s_cylinders():
    w = fast_cylinders_world()
    assert w.dynamic_speed_range[1] == 3.0 and w.name == "DenseDynamicFast3"
    c = crowded_world()
    assert (c.n_dynamic, c.dynamic_speed_range, c.n_static) == (30, (0.5, 3.0), 40) and c.name == "Crowd30x3"


def test_with_shield_replaces_the_settings_of_a_filter_or_a_wrapped_one():
    import dataclasses

    from uavnav_mj.policies.methods import method
    from uavnav_mj.safety.params import SHIELD_PARAMS

    params = dataclasses.replace(SHIELD_PARAMS, commit=0.0)
    for name in ("lidar-cbf", "goal-cbf"):  # goal-cbf wraps lidar-cbf's filter
        filt = method(name).make_filter()
        inner = getattr(filt, "inner", filt)
        old = inner.shield
        assert with_shield(filt, params) is filt and inner.shield is not old and inner.shield.params.commit == 0.0
    with pytest.raises(ValueError, match="no shield"):
        with_shield(method("clf-cbf-qp").make_filter(), params)


@pytest.mark.parametrize("world", ["DenseStatic", "DenseDynamic"])
@pytest.mark.parametrize("name", ["lidar-cbf", "oracle-cbf"])
def test_attackers_never_collide(world, name):
    for attacker in ATTACKERS:
        row = stress_episode(world, name, 9990, attacker=attacker, duration=30.0)
        assert row["outcome"] != "collision", (world, name, attacker, row.get("collision_report"))
        assert row["min_clearance"] > 0.0
