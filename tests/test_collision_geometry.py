"""The collision diagnostic's geometry: its ray-circle distance against analytic cases and against the
simulator's own rangefinders, so that "a fan ray returned the cylinder" means what it says."""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from uavnav_mj.env import UavNavEnv

_SCRIPT = Path(__file__).parents[1] / "scripts" / "collision_geometry.py"
_SPEC = importlib.util.spec_from_file_location("collision_geometry", _SCRIPT)
geometry = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(geometry)


def test_ray_circle_against_analytic_distances():
    tangent = math.asin(2.0 / 10.0)
    az = np.array([0.0, math.pi, tangent - 1e-6, tangent + 1e-6, math.pi / 2])
    d = geometry.ray_circle(np.zeros(2), az, np.array([10.0, 0.0]), 2.0)
    assert d[0] == pytest.approx(8.0)
    assert d[1] == math.inf and d[3] == math.inf and d[4] == math.inf  # behind, past the tangent, beside
    assert d[2] == pytest.approx(math.sqrt(96.0), abs=0.02)  # grazing: about the tangent point's distance


def test_every_fan_and_ring_return_is_a_cylinder_at_its_analytic_distance():
    env = UavNavEnv("DenseDynamic")
    rng = np.random.default_rng(5000)
    env.reset(seed=5000)
    checked = 0
    for _ in range(12):
        sim = env.unwrapped.sim
        xy, radii, _ = sim.obstacles()
        p, r_cap = sim.position[:2], env.unwrapped.config.r_cap
        for ranges, az in ((sim.fan_ranges, sim.fan_azimuths), (sim.ring_ranges, sim.ring_azimuths)):
            nearest = np.min([geometry.ray_circle(p, az, c, r) for c, r in zip(xy, radii)], axis=0)
            hit = ranges < r_cap - 1e-6
            assert np.all(np.abs(ranges[hit] - nearest[hit]) < geometry.TOL)  # a return is the nearest cylinder
            assert np.all(nearest[~hit] >= r_cap - geometry.TOL)  # no return: no cylinder within r_cap
            checked += int(hit.sum())
        _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, 2))
        if term or trunc:
            break
    assert checked > 20  # the dense world put cylinders in front of the rays
