"""Rangefinder LiDAR against analytic ray-circle geometry."""

import dataclasses
import math

import numpy as np
import pytest

from uavnav_mj.core.config import FAN_ANGLES, RING_ANGLES
from uavnav_mj.core.geometry import ray_circle as circle_distance
from uavnav_mj.task.env import UavNavEnv
from uavnav_mj.worlds.catalog import DENSE_STATIC, TRAIN


def ray_circle(p, angle, centres, radii, r_cap):
    """Distance along the horizontal ray from p at ``angle`` to the nearest circle, capped
    (``uavnav_mj.core.geometry.ray_circle``, tested against analytic cases in test_collision_geometry.py)."""
    return min([r_cap, *(float(circle_distance(p, np.array([angle]), c, r)[0]) for c, r in zip(centres, radii))])


def place_uav(env, xy, yaw, roll=0.0, pitch=0.0):
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    env.sim.set_pose((xy[0], xy[1], env.config.altitude),
                 (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                  cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy))


@pytest.mark.parametrize("world", [DENSE_STATIC, TRAIN])
def test_lidar_matches_analytic_ray_circle(world):
    env = UavNavEnv(world)
    rng = np.random.default_rng(11)
    checked = 0
    for episode in range(4):
        env.reset(seed=episode)
        centres, radii, _ = env.obstacles()
        for _ in range(25):
            xy = rng.uniform([0, 0], [world.width, world.height])
            if np.any(np.hypot(*(centres - xy).T) - radii < 1.0):
                continue
            yaw = rng.uniform(-math.pi, math.pi)
            place_uav(env, xy, yaw)
            for angles, got in ((FAN_ANGLES, env.fan_ranges), (RING_ANGLES, env.ring_ranges)):
                want = [ray_circle(xy, yaw + a, centres, radii, env.config.r_cap) for a in angles]
                np.testing.assert_allclose(got, want, atol=1e-3)
            checked += 1
    assert checked > 50


def test_tilted_hover_in_empty_arena_reads_r_cap(empty_world):
    env = UavNavEnv(empty_world)
    env.reset(seed=0)
    for roll, pitch in ((0.0, math.radians(10)), (math.radians(-20), math.radians(15)), (0.45, -0.45)):
        place_uav(env, (500.0, 500.0), 0.3, roll, pitch)
        assert np.all(env.fan_ranges == env.config.r_cap)
        assert np.all(env.ring_ranges == env.config.r_cap)


def test_tilted_rays_still_see_a_cylinder(empty_world):
    # a cylinder 20 m ahead: a 10 deg pitch-down tilt must not lose it (the ray would have met the
    # ground at 11.5 m from 2 m altitude if there were one) and the reading stays horizontal
    world = dataclasses.replace(empty_world, n_static=1, radius_range=(2.0, 2.0))
    env = UavNavEnv(world)
    env.reset(seed=0)
    c, r, _ = env.obstacles()
    p = c[0] - np.array([22.0, 0.0])
    place_uav(env, p, 0.0, 0.0, math.radians(10))
    front = env.fan_ranges[len(FAN_ANGLES) // 2]
    assert front == pytest.approx(20.0, abs=1e-3)


def test_uav_never_sees_itself(empty_world):
    env = UavNavEnv(empty_world)
    env.reset(seed=0)
    for yaw in np.linspace(-3, 3, 7):
        place_uav(env, (500.0, 500.0), yaw)
        assert np.all(env.ring_ranges == env.config.r_cap) and np.all(env.fan_ranges == env.config.r_cap)
