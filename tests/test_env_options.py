"""Environment options beyond the paper's: the metric observation (lengths in metres over r_cap,
the same in an arena of any size), the motion variant (the scan of 1 s ago beside the present one)
and flying starts; the paper's stay the default, bit for bit, and a policy refuses an environment
whose observation means something else."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from uavnav_mj.core.geometry import wrap_angle
from uavnav_mj.policies.policy import DEFAULT_POLICY, Policy, config_to_dict
from uavnav_mj.task import observation as ob
from uavnav_mj.task.env import UavNavEnv
from uavnav_mj.task.observation import DISTANCE, FAN, METRIC_HIGH, METRIC_LOW, bounds, metric_observation
from uavnav_mj.worlds.catalog import WORLDS


def test_metric_observation_against_geometry():
    env = UavNavEnv("DenseStatic", observation="metric")
    obs, info = env.reset(seed=5000)
    x, y = info["position"][:2]
    xt, yt = info["target"]
    r_cap = env.config.r_cap
    walls = np.clip(np.array([100.0 - x, 100.0 - y, x, y]) / r_cap, 0.0, 1.0)
    np.testing.assert_allclose(obs[:4], walls, rtol=1e-6)
    assert obs[DISTANCE] == pytest.approx(min(math.hypot(xt - x, yt - y), r_cap) / r_cap, rel=1e-6)
    np.testing.assert_allclose(obs[FAN], env.sim.fan_ranges / r_cap, rtol=1e-6)
    assert env.observation_space.contains(obs)
    assert (env.observation_space.low == METRIC_LOW).all() and (env.observation_space.high == METRIC_HIGH).all()
    with pytest.raises(ValueError, match="observation='polar'"):
        bounds("polar")
    with pytest.raises(ValueError, match="observation='polar'"):
        UavNavEnv("DenseStatic", observation="polar")


def test_metric_observation_is_the_same_at_every_arena_scale():
    # the same local situation, 40 m from the west and south walls or 500 m: only what lies within
    # r_cap (50 m) differs
    fan, geometry = np.full(9, 20.0), (0.3, 25.0, 0.4)
    small = metric_observation(40.0, 40.0, 1.0, 3.0, fan, 100.0, 100.0, 5.0, 50.0, geometry)
    large = metric_observation(500.0, 500.0, 1.0, 3.0, fan, 1000.0, 1000.0, 5.0, 50.0, geometry)
    np.testing.assert_array_equal(small[4:], large[4:])
    assert (large[:4] == 1.0).all()  # walls beyond r_cap read as far
    np.testing.assert_allclose(small[:4], [1.0, 1.0, 0.8, 0.8])


def test_boundary_distance_against_hand_geometry():
    # a 100 x 60 m arena, from (30, 20): east 70 m, north 40 m, a ray at 45 deg leaves through the top
    assert ob.boundary_distance(30.0, 20.0, 0.0, 100.0, 60.0) == pytest.approx(70.0)
    assert ob.boundary_distance(30.0, 20.0, math.pi / 2, 100.0, 60.0) == pytest.approx(40.0)
    assert ob.boundary_distance(30.0, 20.0, math.pi, 100.0, 60.0) == pytest.approx(30.0)
    assert ob.boundary_distance(30.0, 20.0, -math.pi / 2, 100.0, 60.0) == pytest.approx(20.0)
    assert ob.boundary_distance(30.0, 20.0, math.pi / 4, 100.0, 60.0) == pytest.approx(40.0 * math.sqrt(2.0))
    assert ob.boundary_distance(30.0, 20.0, -3 * math.pi / 4, 100.0, 60.0) == pytest.approx(20.0 * math.sqrt(2.0))
    assert ob.boundary_distance(-1.0, 20.0, 0.0, 100.0, 60.0) == 0.0  # outside: no distance left


def test_ego_observation_against_geometry_and_the_same_at_every_heading():
    env = UavNavEnv("DenseStatic", observation="ego")
    obs, info = env.reset(seed=5000)
    x, y = info["position"][:2]
    xt, yt = info["target"]
    yaw, r_cap = env.sim.yaw, env.config.r_cap
    axes = [ob.boundary_distance(x, y, yaw + a, 100.0, 100.0) for a in (0.0, math.pi / 2, math.pi, -math.pi / 2)]
    np.testing.assert_allclose(obs[:4], np.clip(np.array(axes) / r_cap, 0.0, 1.0), rtol=1e-6)
    rel = math.atan2(yt - y, xt - x) - yaw
    assert (obs[4], obs[15]) == (pytest.approx(math.sin(rel), abs=1e-6), pytest.approx(math.cos(rel), abs=1e-6))
    np.testing.assert_allclose(obs[FAN], env.sim.fan_ranges / r_cap, rtol=1e-6)
    assert env.observation_space.contains(obs)
    # the same situation turned by 90 deg about the centre of a square arena reads the same (the metric
    # observation does not), and a heading of -1e-4 rad reads as one of +1e-4 does (no jump facing east)
    fan = np.full(9, 20.0)

    def both(variant, x, y, yaw, xt, yt):
        geometry = ob.target_geometry(x, y, yaw, xt, yt)
        return ob.observe(variant, x, y, yaw, 3.0, xt, yt, fan, 100.0, 100.0, 5.0, 50.0, geometry)

    a, b = both("ego", 20.0, 10.0, 0.3, 60.0, 30.0), both("ego", 90.0, 20.0, 0.3 + math.pi / 2, 70.0, 60.0)
    np.testing.assert_allclose(a, b, atol=1e-6)
    assert not np.allclose(both("metric", 20.0, 10.0, 0.3, 60.0, 30.0), both("metric", 90.0, 20.0, 0.3 + math.pi / 2,
                                                                               70.0, 60.0), atol=1e-3)
    for variant, jump in (("ego", 0.0), ("metric", 2.0)):  # facing east, the target due west and a hair off it
        east = [both(variant, 50.0, 50.0, yaw, 10.0, 50.0 + dy) for yaw, dy in ((-1e-4, -1e-3), (1e-4, 1e-3))]
        assert np.abs(east[0] - east[1]).max() == pytest.approx(jump, abs=1e-3), variant


def test_the_paper_observation_stays_the_default_bit_for_bit():
    a, b = UavNavEnv("DenseDynamic"), UavNavEnv("DenseDynamic", observation="paper", start_speed_max=0.0)
    oa, _ = a.reset(seed=5001)
    ob, _ = b.reset(seed=5001)
    for _ in range(20):
        act = np.array([0.5, -0.2])
        oa, ra, done_a, cut_a, _ = a.step(act)
        ob, rb, *_ = b.step(act)
        np.testing.assert_array_equal(oa, ob)
        assert ra == rb
        if done_a or cut_a:
            break


def test_flying_start_along_the_heading():
    speeds = []
    for seed in range(5000, 5010):
        env = UavNavEnv("Train", start_speed_max=4.0)
        obs, info = env.reset(seed=seed)
        v = env.sim.velocity[:2]
        speed = float(np.hypot(*v))
        assert 0.0 <= speed <= 4.0
        if speed > 1e-6:
            assert math.atan2(v[1], v[0]) == pytest.approx(env.sim.yaw, abs=1e-9)
        assert obs[3] == pytest.approx(speed / env.config.v_max, rel=1e-6)
        again = UavNavEnv("Train", start_speed_max=4.0)
        again.reset(seed=seed)
        np.testing.assert_array_equal(again.sim.velocity, env.sim.velocity)  # from the seed
        speeds.append(speed)
    assert max(speeds) > 1.0  # drawn, not all at rest
    with pytest.raises(ValueError, match="start_speed_max=6.0"):
        UavNavEnv("Train", start_speed_max=6.0)


def test_a_policy_refuses_an_observation_of_another_meaning():
    paper = Policy.load(DEFAULT_POLICY)
    paper.check_env(UavNavEnv("DenseStatic").config)  # shipped before the field existed: the paper's
    metric_env = UavNavEnv("DenseStatic", observation="metric")
    with pytest.raises(ValueError, match="observation: policy 'paper' vs env 'metric'"):
        paper.check_env(metric_env.config)
    meta = {**paper.metadata, "env_config": config_to_dict(metric_env.config)}
    metric = Policy(paper.weights, paper.biases, meta)
    metric.check_env(metric_env.config)
    with pytest.raises(ValueError, match="observation: policy 'metric' vs env 'paper'"):
        metric.check_env(dataclasses.replace(metric_env.config, observation="paper"))


def test_train_config_options():
    from uavnav_mj.train.trainer import TrainConfig

    cfg = TrainConfig(observation="metric", start_speed_max=3.0, decision_hz=10.0, seed=2)
    assert cfg.name == "mptd3-pbrs-random-metric-fly3-10hz-seed2"
    assert TrainConfig().name == "mptd3-pbrs-random"
    with pytest.raises(ValueError, match="observation"):
        TrainConfig(observation="polar")
    with pytest.raises(ValueError, match="start_speed_max"):
        TrainConfig(start_speed_max=-1.0)
    assert WORLDS["Train"].width == 1000.0


def test_speed_action_sets_the_speed_and_braking_is_no_fixed_point():
    env = UavNavEnv("Train", action="speed")
    env.reset(seed=5002)
    env.step(np.array([-1.0, 0.0]))  # full brake: speed 0
    _, _, _, _, info = env.step(np.array([0.2, 0.0]))
    assert np.hypot(*info["v_des"]) == pytest.approx(0.6 * env.config.v_max)  # at once, from rest
    paper = UavNavEnv("Train")
    paper.reset(seed=5002)
    paper.step(np.array([-1.0, 0.0]))
    _, _, _, _, info = paper.step(np.array([0.2, 0.0]))
    assert np.hypot(*info["v_des"]) == pytest.approx(0.2 * paper.config.a_max)  # accelerated for 1 s
    with pytest.raises(ValueError, match="action='jump'"):
        UavNavEnv("Train", action="jump")
    with pytest.raises(ValueError, match="action: policy 'paper' vs env 'speed'"):
        Policy.load(DEFAULT_POLICY).check_env(env.config)


def test_bearing_action_heads_relative_to_the_target_bearing():
    env = UavNavEnv("DenseDynamic", action="bearing")  # a moving target: the bearing is read at each decision
    env.reset(seed=5003)
    for lam_th in (0.0, 0.5, -0.25, 1.0, 0.0):
        p, t = env.sim.position.copy(), env.target.copy()
        bearing = math.atan2(t[1] - p[1], t[0] - p[0])
        _, _, term, trunc, info = env.step(np.array([0.6, lam_th]))
        want = bearing + lam_th * math.pi
        assert np.hypot(*info["v_des"]) == pytest.approx(0.8 * env.config.v_max)
        np.testing.assert_allclose(info["v_des"], 0.8 * env.config.v_max * np.array([math.cos(want), math.sin(want)]),
                                   atol=1e-9)
        assert abs(wrap_angle(env.heading_command - want)) < 1e-12
        if term or trunc:
            break
    # no rate limit: a half turn in one decision at 10 Hz, where the rate action turns omega_max / 10
    fast = UavNavEnv("Train", action="bearing", decision_hz=10)
    fast.reset(seed=5004)
    fast.step(np.array([0.0, 0.0]))
    before = fast.heading_command
    fast.step(np.array([0.0, 1.0]))
    turned = abs(wrap_angle(fast.heading_command - before))
    assert turned == pytest.approx(math.pi, abs=0.05)  # the bearing itself moved a little in 0.1 s


def test_the_benchmark_gives_a_policy_the_environment_it_was_trained_for():
    from uavnav_mj.eval import make_env

    paper = Policy.load(DEFAULT_POLICY)
    assert paper.env_options() == {"observation": "paper", "action": "paper"}
    cfg = config_to_dict(UavNavEnv("DenseStatic", observation="metric", action="speed").config)
    ours = Policy(paper.weights, paper.biases, {**paper.metadata, "env_config": cfg})
    env = make_env("DenseStatic", "lidar-cbf", ours)
    assert (env.config.observation, env.config.action) == ("metric", "speed")
    assert make_env("DenseStatic", "goal-cbf", ours).config.observation == "paper"  # no policy there
    assert make_env("DenseStatic", "lidar-cbf", paper).config.observation == "paper"


def test_every_world_has_its_gymnasium_id():
    import gymnasium as gym

    import uavnav_mj

    assert sorted(uavnav_mj.ENV_IDS.values()) == sorted(WORLDS)
    env = gym.make("uavnav_mj/TrainClustered-v0", observation="metric")
    obs, _ = env.reset(seed=5000)
    assert env.observation_space.contains(obs)
    env.close()


def test_resample_scan_against_analytic_geometry():
    # a straight wall 10 m east of the sensor: d(phi) = 10 / cos(phi); 24 rays at 15 deg, the last
    # ones given as negative azimuths (the scan wraps at 2 pi)
    az = np.radians(np.arange(24) * 15.0 - 180.0)
    ranges = np.where(np.cos(az) > 0.2, 10.0 / np.maximum(np.cos(az), 1e-9), 50.0)
    on_rays = ob.resample_scan(ranges, az, np.radians([-45.0, 0.0, 30.0, 360.0]))
    np.testing.assert_allclose(on_rays, 10.0 / np.cos(np.radians([-45.0, 0.0, 30.0, 0.0])))
    # linear in angle between two rays, also across the wrap (-15 deg, given as 165 + 180, and 0)
    halfway = ob.resample_scan(ranges, az, np.radians([7.5, -7.5, 352.5]))
    np.testing.assert_allclose(halfway, 0.5 * (10.0 + 10.0 / np.cos(np.radians(15.0))))


def _between_rays(ranges: np.ndarray, azimuths: np.ndarray, phi: float) -> float:
    """The scan at world azimuth ``phi``, linear in angle between the two rays either side of it (the test's
    own reading, not ``resample_scan``)."""
    offset = (azimuths - phi + math.pi) % (2 * math.pi) - math.pi  # each ray's signed angle from phi
    below, above = np.flatnonzero(offset <= 0.0), np.flatnonzero(offset > 0.0)
    lo, hi = below[np.argmax(offset[below])], above[np.argmin(offset[above])]
    w = -offset[lo] / (offset[hi] - offset[lo])
    return float((1.0 - w) * ranges[lo] + w * ranges[hi])


def test_motion_observation_shows_the_scan_of_one_second_ago():
    r_cap = 50.0
    for hz in (1.0, 10.0):
        env = UavNavEnv("DenseDynamic", observation="metric-motion", action="speed", decision_hz=hz)
        obs, info = env.reset(seed=5003)
        assert obs.shape == (29,) and env.observation_space.shape == (29,)
        space = env.observation_space
        assert (space.low == ob.MOTION_LOW).all() and (space.high == ob.MOTION_HIGH).all()
        # at the start the past scan is the present one: the ring holds the fan's directions
        np.testing.assert_allclose(obs[ob.PAST_FAN], obs[FAN], atol=1e-5)
        assert (obs[ob.DISPLACEMENT] == 0.0).all()
        np.testing.assert_array_equal(obs[:18], UavNavEnv("DenseDynamic", observation="metric", action="speed",
                                                          decision_hz=hz).reset(seed=5003)[0])
        back = round(hz)  # decisions in 1 s
        scans = [(env.sim.ring_ranges, env.sim.ring_azimuths, info["position"][:2].copy())]
        for k in range(1, 3 * back + 1):  # three seconds, turning: the look-back is 1 s, not the episode's start
            obs, _, done, cut, info = env.step(np.array([0.6, 0.3]))
            assert not (done or cut) and env.observation_space.contains(obs)
            scans.append((env.sim.ring_ranges, env.sim.ring_azimuths, info["position"][:2].copy()))
            ring, azimuths, then = scans[max(0, k - back)]
            past = [_between_rays(ring, azimuths, phi) / r_cap for phi in env.sim.fan_azimuths]
            np.testing.assert_allclose(obs[ob.PAST_FAN], np.minimum(past, 1.0), rtol=1e-6, atol=1e-6)
            dx, dy = info["position"][:2] - then
            yaw = env.sim.yaw
            body = np.array([np.cos(yaw) * dx + np.sin(yaw) * dy, np.cos(yaw) * dy - np.sin(yaw) * dx]) / 5.0
            np.testing.assert_allclose(obs[ob.DISPLACEMENT], body, rtol=1e-5, atol=1e-6)
        assert np.hypot(dx, dy) > 1.0  # it flew, so the entries were tested on a real displacement
    for hz in (0.5, 2.5):  # 1 s is no whole number of decision periods
        with pytest.raises(ValueError, match=f"looks back 1.0 s.*decision_hz={hz}"):
            UavNavEnv("DenseDynamic", observation="metric-motion", decision_hz=hz)
    with pytest.raises(ValueError, match="needs motion entries"):
        ob.observe("metric-motion", 1.0, 1.0, 0.0, 0.0, 5.0, 5.0, np.full(9, 50.0), 100.0, 100.0, 5.0, 50.0,
                (0.0, 5.0, 0.0))


def test_a_motion_policy_refuses_an_environment_without_motion():
    paper = Policy.load(DEFAULT_POLICY)
    motion_env = UavNavEnv("DenseStatic", observation="metric-motion")
    with pytest.raises(ValueError, match=r"maps 18 observations .* \(observation='metric-motion'\) has 29"):
        paper.check_env(motion_env.config)
    rng = np.random.default_rng(0)
    weights = [rng.normal(size=(29, 8)), rng.normal(size=(8, 2))]
    meta = {**paper.metadata, "env_config": config_to_dict(motion_env.config)}
    motion = Policy(weights, [np.zeros(8), np.zeros(2)], meta)
    motion.check_env(motion_env.config)
    assert motion.env_options()["observation"] == "metric-motion"
    with pytest.raises(ValueError, match=r"maps 29 observations .* \(observation='metric'\) has 18"):
        motion.check_env(dataclasses.replace(motion_env.config, observation="metric"))


@pytest.mark.parametrize("variant", ["metric", "ego"])
def test_turned_is_the_observation_of_the_turned_situation(variant):
    # a 100 x 100 m arena: the UAV at (20, 10) heading 0.3 rad, the target at (60, 30); turned by
    # 90 deg about the arena's centre that is the UAV at (90, 20) heading 0.3 + pi / 2, the target at (70, 60)
    fan = np.full(9, 20.0)

    def obs(x, y, yaw, xt, yt):
        geometry = ob.target_geometry(x, y, yaw, xt, yt)
        return ob.observe(variant, x, y, yaw, 3.0, xt, yt, fan, 100.0, 100.0, 5.0, 50.0, geometry)

    turns = [(20.0, 10.0, 0.3, 60.0, 30.0), (90.0, 20.0, 0.3 + math.pi / 2, 70.0, 60.0),
             (80.0, 90.0, 0.3 + math.pi, 40.0, 70.0), (10.0, 80.0, 0.3 - math.pi / 2, 30.0, 40.0)]
    for k, situation in enumerate(turns):
        np.testing.assert_allclose(ob.turned(variant, obs(*turns[0]), k), obs(*situation), atol=1e-5)
    with pytest.raises(ValueError, match="observation='paper'"):
        ob.turned("paper", obs(*turns[0]), 1)


def test_turned_leaves_the_motion_entries_as_they_are():
    # the past scan is read along the current fan rays and the displacement is in the body frame: a
    # turn moves only what the metric part reads in the world frame
    geometry = ob.target_geometry(20.0, 10.0, 0.3, 60.0, 30.0)
    motion = np.concatenate([np.full(9, 0.4), [0.5, -0.2]])
    obs = ob.observe("metric-motion", 20.0, 10.0, 0.3, 3.0, 60.0, 30.0, np.full(9, 20.0), 100.0, 100.0, 5.0, 50.0,
                     geometry, motion)
    for k in range(4):
        out = ob.turned("metric-motion", obs, k)
        np.testing.assert_array_equal(out[ob.OBS_DIM:], obs[ob.OBS_DIM:])
        np.testing.assert_array_equal(out[:ob.OBS_DIM], ob.turned("metric", obs[:ob.OBS_DIM], k))
