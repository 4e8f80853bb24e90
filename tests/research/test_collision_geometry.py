"""The collision diagnostic's geometry: its ray-circle distance against analytic cases and against the
simulator's own rangefinders, so that "a fan ray returned the cylinder" means what it says."""

import math

import numpy as np
import pytest
from helpers import load_script

from uavnav_mj.core.geometry import ray_circle
from uavnav_mj.task.env import UavNavEnv

geometry = load_script("research/collision_geometry")


def test_ray_circle_against_analytic_distances():
    tangent = math.asin(2.0 / 10.0)
    az = np.array([0.0, math.pi, tangent - 1e-6, tangent + 1e-6, math.pi / 2])
    d = ray_circle(np.zeros(2), az, np.array([10.0, 0.0]), 2.0)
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
            nearest = np.min([ray_circle(p, az, c, r) for c, r in zip(xy, radii)], axis=0)
            hit = ranges < r_cap - 1e-6
            assert np.all(np.abs(ranges[hit] - nearest[hit]) < geometry.TOL)  # a return is the nearest cylinder
            assert np.all(nearest[~hit] >= r_cap - geometry.TOL)  # no return: no cylinder within r_cap
            checked += int(hit.sum())
        _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, 2))
        if term or trunc:
            break
    assert checked > 20  # the dense world put cylinders in front of the rays


def test_a_reading_at_r_cap_is_no_return_even_at_the_cylinders_distance():
    analytic = np.array([50.0, 12.0])
    assert not geometry.returned(np.array([50.0, 30.0]), analytic, r_cap=50.0)  # r_cap: nothing hit
    assert geometry.returned(np.array([49.95, 30.0]), np.array([50.0, 12.0]), r_cap=50.0)
    assert geometry.returned(np.array([50.0, 12.05]), analytic, r_cap=50.0)


def test_the_fan_sector_follows_its_outer_rays_across_the_wrap():
    fan = np.radians(np.linspace(150.0, 270.0, 9))  # a fan centred on 210 deg, across +-180 deg
    assert geometry.in_sector(math.radians(-150.0), fan, 0.0)  # 210 deg
    assert geometry.in_sector(math.radians(-95.0), fan, 0.0)  # 265 deg, inside its edge
    assert not geometry.in_sector(math.radians(-80.0), fan, 0.0)  # 280 deg, outside
    assert geometry.in_sector(math.radians(-80.0), fan, math.radians(11.0))  # a wide cylinder reaches in


def test_describe_reads_a_cylinder_ahead_that_closes_in():
    fan_az = np.radians(np.linspace(-60.0, 60.0, 9))
    ring_az = np.radians(np.arange(24) * 15.0)
    s = {"p": np.zeros(2), "v": np.array([2.0, 0.0]), "yaw": 0.0, "xy": np.array([[10.0, 0.0], [0.0, -20.0]]),
         "r": np.array([2.0, 1.0]), "vel": np.array([[-1.0, 0.0], [0.0, 0.0]]), "r_cap": 50.0,
         "fan_az": fan_az, "ring_az": ring_az, "fan": np.full(9, 50.0), "ring": np.full(24, 50.0)}
    s["fan"][4] = s["ring"][0] = 8.0  # the centre ray and the ring's first ray see cylinder 0
    ahead = geometry.describe(s, 0)
    assert ahead["bearing_deg"] == 0.0 and ahead["surface_m"] == 8.0 and ahead["closing_speed"] == 3.0
    assert ahead["in_fan_sector"] and ahead["fan_returned"] and ahead["ring_returned"]
    aside = geometry.describe(s, 1)  # 90 deg to the right, outside the fan, seen by no ray
    assert aside["bearing_deg"] == -90.0 and not aside["in_fan_sector"]
    assert not aside["fan_returned"] and not aside["ring_returned"] and aside["closing_speed"] == 0.0


def test_before_holds_the_last_sensings_the_policy_acted_on_newest_first():
    from uavnav_mj.eval import make_env
    from uavnav_mj.policies.methods import run_episode
    from uavnav_mj.policies.policy import Policy

    geometry.init_worker("ours-corners", "TrainCorners")
    policy = Policy.load("ours-corners")
    for seed in (5052, 5250, 5313, 5336):  # tuning seeds whose flights end in a collision within 5 s
        out = geometry.episode((seed, 3))
        if "before" in out and out["decisions"] >= 4:
            break
    else:
        pytest.fail("none of the short collision seeds collided: pick others")
    env = make_env("TrainCorners", "rl-1hz", policy, track_clearance=False)  # the same flight, every sensing
    every: list[dict] = []
    row = run_episode(env, policy, seed, frame_hook=lambda e, info: every.append(geometry.sensing(e.sim)))
    assert row["collision_report"]["obstacle"] == out["obstacle"]
    assert len(every) == out["decisions"] + 1  # after the reset and after every decision
    k = out["obstacle"]
    assert out["before"] == [geometry.describe(s, k) for s in every[-2:-5:-1]]  # the contact's own frame excluded
