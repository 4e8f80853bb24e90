"""The limit search (``uavnav_mj.studies.limit``): interpolation of the recorded world, plans that keep
their clearance at every sample, the straight-line time in an empty arena, and one episode confirmed
on the physics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uavnav_mj.safety.vehicle import IDENTIFIED
from uavnav_mj.studies.limit import LimitParams, RecordedWorld, limit_episode, search


def world_with(centres, radii, velocities=None, duration=40.0, target=(90.0, 50.0)) -> RecordedWorld:
    times = np.arange(0.0, duration + 1e-9, 0.1)
    c0 = np.asarray(centres, float).reshape(-1, 2)
    vel = np.zeros_like(c0) if velocities is None else np.asarray(velocities, float).reshape(-1, 2)
    centres_t = c0[None] + times[:, None, None] * vel[None]
    targets = np.tile(np.asarray(target, float), (len(times), 1))
    return RecordedWorld(times, centres_t, np.asarray(radii, float), targets, (100.0, 100.0), 0.35, 5.0, 2.0)


def test_the_recorded_world_is_interpolated_between_decisions():
    w = world_with([[50.0, 50.0]], [2.0], velocities=[[1.0, -2.0]])
    c, g = w.at(np.array([0.05, 1.23, 99.0]))
    np.testing.assert_allclose(c[0, 0], [50.05, 49.9])
    np.testing.assert_allclose(c[1, 0], [51.23, 47.54])
    np.testing.assert_allclose(c[2, 0], w.centres[-1, 0])  # held after the last record
    np.testing.assert_allclose(g, np.tile([90.0, 50.0], (3, 1)))


def test_in_an_empty_arena_the_search_flies_straight_at_full_speed():
    w = world_with(np.zeros((0, 2)), np.zeros(0))
    res = search(w, np.array([10.0, 50.0]))
    assert res.found
    straight = (80.0 - (2.0 - LimitParams().goal_margin)) / 5.0
    far, _ = IDENTIFIED.hold(np.zeros(2), np.zeros(2), np.array([5.0, 0.0]), np.array([20.0]))
    lag = (100.0 - far[0, 0]) / 5.0 + IDENTIFIED.delay  # the time the lag and the delay cost from rest
    assert straight + lag - 0.1 <= res.time <= straight + lag + 0.1


def test_a_plan_keeps_its_clearance_from_moving_cylinders_at_every_decision():
    rng = np.random.default_rng(5003)
    centres = np.column_stack([rng.uniform(25, 75, 14), rng.uniform(30, 70, 14)])
    radii = rng.uniform(1.0, 3.0, 14)
    vel = rng.uniform(-1.5, 1.5, (14, 2))
    w = world_with(centres, radii, vel)
    p = LimitParams()
    res = search(w, np.array([10.0, 50.0]), p)
    assert res.found
    times = np.arange(len(res.positions)) * 0.1
    c, _ = w.at(times)
    gap = np.hypot(res.positions[:, None, 0] - c[:, :, 0], res.positions[:, None, 1] - c[:, :, 1]) - radii - w.r_uav
    assert gap.min() >= p.clearance - 1e-9
    assert res.time > (80.0 - 2.0) / 5.0  # no faster than a straight flight


def test_limit_parameters_are_checked():
    with pytest.raises(ValueError, match="segment=0.25"):
        LimitParams(segment=0.25)
    with pytest.raises(ValueError, match="speeds"):
        LimitParams(speeds=(1.5,))


def test_one_episode_is_searched_and_confirmed_on_the_physics():
    row = limit_episode("DenseDynamic", 5000)
    assert row["oracle_outcome"] == "success" and row["search_found"]
    assert row["confirm_outcome"] == "success" and row["confirm_min_clearance"] > 0
    assert row["limit_time"] == min(row["oracle_time"], row["confirm_time"])
    assert 1.0 <= row["limit_over_bound"] and math.isclose(row["limit_over_bound"],
                                                           row["limit_time"] / row["straight_line_s"], rel_tol=1e-3)
