"""Obstacle and target kinematics: no overlap, constant speed, reflections, turn hazard."""

import dataclasses
import math

import numpy as np

from uavnav_mj.config import DENSE_DYNAMIC, DENSE_STATIC
from uavnav_mj.env import UavNavEnv
from uavnav_mj.motion import time_to_contact, time_to_walls


def test_time_to_contact_matches_brute_force():
    rng = np.random.default_rng(0)
    ts = np.linspace(0, 20, 200001)
    for _ in range(200):
        rel, vel = rng.uniform(-10, 10, 2), rng.uniform(-2, 2, 2)
        rsum = rng.uniform(0.5, 3)
        if np.hypot(*rel) <= rsum:
            continue
        d = np.hypot(rel[0] + vel[0] * ts, rel[1] + vel[1] * ts)
        hit = np.flatnonzero(d <= rsum)
        want = ts[hit[0]] if hit.size else np.inf
        got = float(time_to_contact(rel, vel, np.float64(rsum)))
        if np.isinf(want):
            assert got > 19.99
        else:
            assert abs(got - want) < 2e-4


def test_time_to_walls():
    t = time_to_walls(np.array([[5.0, 5.0]]), np.array([[-1.0, 0.5]]), np.array([1.0]), (0.0, 0.0, 10.0, 10.0))
    assert t[0] == 4.0


def test_dynamic_obstacles_never_overlap_and_keep_speed():
    long_static = dataclasses.replace(DENSE_STATIC, name="LongStatic", mission_time=600.0)
    env = UavNavEnv(long_static, decision_hz=10.0)
    env.reset(seed=5)
    lay = env.layout
    speeds0 = np.hypot(*lay.dynamic_vel.T)
    x0, y0, x1, y1 = env.config.world.obstacle_region
    min_pair = min_static = min_wall = np.inf
    for _ in range(6000):  # 600 s; the UAV hovers below the obstacle band
        *_, term, trunc, _ = env.step(np.array([-1.0, 0.0]))
        assert not term
        xy, r = env.sim.dynamic_xy(), lay.dynamic_r
        gaps = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) - r[:, None] - r[None]
        min_pair = min(min_pair, gaps[np.triu_indices(len(r), 1)].min())
        sg = np.hypot(*(xy[:, None] - lay.static_xy[None]).transpose(2, 0, 1)) - r[:, None] - lay.static_r[None]
        min_static = min(min_static, sg.min())
        min_wall = min(min_wall, (xy[:, 0] - r - x0).min(), (x1 - xy[:, 0] - r).min(),
                       (xy[:, 1] - r - y0).min(), (y1 - xy[:, 1] - r).min())
        speeds = np.hypot(*env.sim.obstacle_motion.vel.T)
        np.testing.assert_allclose(speeds, speeds0, rtol=1e-12)
        np.testing.assert_allclose(np.hypot(*env.sim.dynamic_joint_velocities().T), speeds0, rtol=1e-9)
    assert min_pair >= 0.0 and min_static >= 0.0 and min_wall >= 0.0
    assert env.sim.obstacle_motion.reflections > 50


def test_moving_target_stays_in_region_clear_and_turns_at_the_hazard_rate():
    long_dynamic = dataclasses.replace(DENSE_DYNAMIC, name="LongDynamic", mission_time=600.0)
    env = UavNavEnv(long_dynamic, decision_hz=10.0, crash_altitude_error=5.0)
    env.reset(seed=2)
    w = env.config.world
    x0, y0, x1, y1 = w.target_region
    ns = len(env.layout.static_r)
    covered = 0
    for _ in range(5000):  # 500 s
        *_, term, trunc, info = env.step(np.array([-1.0, 0.0]))
        assert not term
        tx, ty = info["target"]
        assert x0 - 1e-9 <= tx <= x1 + 1e-9 and y0 - 1e-9 <= ty <= y1 + 1e-9
        xy, r, _ = env.obstacles()
        gaps = np.hypot(*(xy - info["target"]).T) - r
        assert gaps[:ns].min() >= 0.0  # never inside a static cylinder
        covered += bool(gaps[ns:].min() < 0.0)  # a faster moving one may pass over it briefly
        assert abs(math.hypot(*env.sim.target_motion.vel) - w.target_speed) < 1e-12
    assert covered < 0.02 * 5000
    assert env.sim.target_motion.turns > 30  # Poisson, rate -ln(0.9)/s over 500 s: ~53 expected
