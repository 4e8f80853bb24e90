"""Obstacle and target kinematics: no overlap, constant speed, reflections, turn hazard; the compiled
reflection step against the NumPy reference."""

import dataclasses
import math

import numpy as np
import pytest

from uavnav_mj.task.env import UavNavEnv
from uavnav_mj.worlds import motionloop
from uavnav_mj.worlds.catalog import DENSE_DYNAMIC, DENSE_STATIC, TRAIN_CONFINED, TRAIN_CORNERS
from uavnav_mj.worlds.layout import sample_layout
from uavnav_mj.worlds.motion import ObstacleMotion, TargetMotion, time_to_contact, time_to_walls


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


def test_a_confined_patch_keeps_its_moving_cylinders_and_the_others_roam():
    env = UavNavEnv(TRAIN_CONFINED, decision_hz=1.0)
    env.reset(seed=3)
    lay, motion = env.layout, env.sim.obstacle_motion
    k = TRAIN_CONFINED.cluster_dynamic
    patches = np.repeat(lay.patches, k, axis=0)  # the patches' moving cylinders come first, patch by patch
    n_patch = len(patches)
    np.testing.assert_array_equal(motion.regions[:n_patch], patches)
    np.testing.assert_array_equal(motion.regions[n_patch:], np.broadcast_to(TRAIN_CONFINED.obstacle_region,
                                                                            (TRAIN_CONFINED.n_dynamic, 4)))
    # the simulator's motion, stepped on its own (the slide joints follow it: see the test above)
    xy0 = xy = env.sim.dynamic_xy()
    r, t = lay.dynamic_r[:n_patch, None], 0.0
    for _ in range(6000):  # 600 s: at up to 2 m/s, long enough to leave an 82 m patch many times over
        motion.update(t, xy)
        xy = xy + motion.vel * motion.tick
        t += motion.tick
        assert np.all(xy[:n_patch] - r >= patches[:, :2] - 1e-9)
        assert np.all(xy[:n_patch] + r <= patches[:, 2:] + 1e-9)
    assert motion.reflections > 20
    assert np.hypot(*(xy - xy0)[n_patch:].T).max() > 100.0  # a sparse moving cylinder is not held to a patch


def test_confined_motion_draws_the_corners_layout_and_refuses_an_inert_setting():
    for seed in range(5):
        a = sample_layout(TRAIN_CONFINED, np.random.default_rng(seed))
        b = sample_layout(TRAIN_CORNERS, np.random.default_rng(seed))
        for name in ("static_xy", "static_r", "dynamic_xy", "dynamic_r", "dynamic_vel", "patches"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
        assert b.dynamic_region is None and a.dynamic_region.shape == (len(a.dynamic_r), 4)
    with pytest.raises(ValueError, match="cluster_motion_in_patch=True needs clusters"):
        dataclasses.replace(DENSE_DYNAMIC, cluster_motion_in_patch=True)
    with pytest.raises(ValueError, match="cluster_motion_in_patch must be True or False"):
        dataclasses.replace(TRAIN_CORNERS, cluster_motion_in_patch=1)
    with pytest.raises(ValueError, match=r"region has shape \(3,\), expected \(4,\) or \(1, 4\)"):
        ObstacleMotion(np.zeros((1, 2)), np.ones(1), np.zeros((0, 2)), np.zeros(0), (0, 0, 10), 0.1)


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


def _crowded_scene(rng: np.random.Generator, n: int, m: int):
    """n moving circles and m static ones packed in a 20 x 20 m box (placed without overlap),
    fast enough that many contacts fall within one long tick."""
    xy, r = [], []
    while len(r) < n + m:
        p, rad = rng.uniform(1.5, 18.5, 2), rng.uniform(0.3, 1.2)
        if all(np.hypot(*(p - q)) >= rad + s for q, s in zip(xy, r)):
            xy.append(p)
            r.append(rad)
    xy, r = np.array(xy), np.array(r)
    vel = rng.uniform(-3, 3, (n, 2))
    return xy[:n], vel, r[:n], xy[n:], r[n:]


@pytest.mark.skipif(not motionloop.AVAILABLE, reason=f"compiled motion unavailable: {motionloop.REASON}")
@pytest.mark.parametrize("per_cylinder", [False, True])
@pytest.mark.parametrize("n,m", [(1, 0), (2, 0), (6, 0), (5, 8), (12, 20), (3, 40)])
def test_compiled_reflections_equal_the_numpy_reference_bit_for_bit(n, m, per_cylinder):
    rng = np.random.default_rng(100 * n + m)
    region = (0.0, 0.0, 20.0, 20.0)
    events = reflections = 0
    for _ in range(60):
        xy, vel, r, sxy, sr = _crowded_scene(rng, n, m)
        if per_cylinder:  # each circle in its own box around it (a dense patch's), some boxes shared
            lo = np.maximum(xy - r[:, None] - rng.uniform(0.0, 6.0, (n, 2)), 0.0)
            hi = np.minimum(xy + r[:, None] + rng.uniform(0.0, 6.0, (n, 2)), 20.0)
            region = np.hstack([lo, hi])
            region[n // 2:] = (0.0, 0.0, 20.0, 20.0)
        tick = float(rng.choice([0.1, 0.5, 1.5]))  # long ticks: several contacts, several passes
        fast = ObstacleMotion(vel, r, sxy, sr, region, tick, compiled=True)
        ref = ObstacleMotion(vel, r, sxy, sr, region, tick, compiled=False)
        t = 0.0
        for _ in range(40):
            changed = fast.update(t, xy)
            assert changed == ref.update(t, xy)
            assert np.array_equal(fast.vel, ref.vel) and fast.next_event == ref.next_event
            assert fast.reflections == ref.reflections
            events += changed
            t += tick
            xy = xy + fast.vel * tick
        reflections += ref.reflections
    assert events > 100  # the scenes did exercise reflections
    if n > 1 or m:
        assert reflections > events  # and some events needed several passes


@pytest.mark.skipif(not motionloop.AVAILABLE, reason=f"compiled motion unavailable: {motionloop.REASON}")
def test_compiled_target_reflections_equal_the_numpy_reference_bit_for_bit():
    rng = np.random.default_rng(11)
    region = (2.0, 2.0, 18.0, 18.0)
    mirrored = 0
    for trial in range(40):
        oxy, ovel, r, _, _ = _crowded_scene(rng, 10, 0)
        ovel[:4] = 0.0  # some static, some moving
        start = np.array([10.0, 10.0]) + rng.uniform(-7, 7, 2)
        vel = rng.uniform(-2, 2, 2)
        fast, ref = (TargetMotion(start, vel, region, 0.3, 0.5, 0.5, np.random.default_rng(trial), compiled=c)
                     for c in (True, False))
        t = 0.0
        for _ in range(60):
            before = ref.vel.copy()
            fast.update(t, oxy, r, ovel)
            ref.update(t, oxy, r, ovel)
            assert np.array_equal(fast.vel, ref.vel) and fast.next_event == ref.next_event
            assert fast.position(t + 0.3) == ref.position(t + 0.3)
            mirrored += not np.array_equal(before, ref.vel)
            t += 0.5
            oxy = oxy + ovel * 0.5
    assert mirrored > 200


def test_compiled_motion_refuses_when_it_is_unavailable(monkeypatch):
    monkeypatch.setattr(motionloop, "AVAILABLE", False)
    monkeypatch.setattr(motionloop, "REASON", "disabled for the test")
    with pytest.raises(RuntimeError, match="disabled for the test"):
        ObstacleMotion(np.zeros((1, 2)), np.ones(1), np.zeros((0, 2)), np.zeros(0), (0, 0, 10, 10), 0.1,
                       compiled=True)
    assert not ObstacleMotion(np.zeros((1, 2)), np.ones(1), np.zeros((0, 2)), np.zeros(0), (0, 0, 10, 10),
                              0.1).compiled


@pytest.mark.skipif(not motionloop.AVAILABLE, reason=f"compiled motion unavailable: {motionloop.REASON}")
def test_a_dense_dynamic_episode_is_the_same_with_the_compiled_and_the_reference_motions():
    runs = []
    for compiled in (True, False):
        env = UavNavEnv(DENSE_DYNAMIC, decision_hz=10.0)
        obs, _ = env.reset(seed=7)
        env.sim.obstacle_motion.compiled = env.sim.target_motion.compiled = compiled
        rng = np.random.default_rng(3)
        trace = [obs]
        for _ in range(600):
            obs, reward, term, trunc, _ = env.step(rng.uniform(-1, 1, 2))
            trace.append(np.append(obs, reward))
            if term or trunc:
                break
        trace.append(np.append(env.sim.obstacle_motion.vel.ravel(), env.sim.target_motion.vel))
        runs.append((np.concatenate(trace), env.sim.obstacle_motion.reflections))
    assert runs[0][1] == runs[1][1] > 5
    assert np.array_equal(runs[0][0], runs[1][0])


def test_the_probed_dot_rounding_is_how_numpy_rounds_here():
    # the compiled reflections copy NumPy's 2-vector dot; the probe must name its rounding exactly
    from fractions import Fraction

    assert motionloop.FUSED_DOT is not None or not motionloop.AVAILABLE
    rng = np.random.default_rng(5)
    for _ in range(2000):
        u, v = rng.normal(size=2), rng.normal(size=2)
        if motionloop.FUSED_DOT:
            want = float(Fraction(u[1]) * Fraction(v[1]) + Fraction(float(u[0] * v[0])))
        else:
            want = float(u[0] * v[0] + u[1] * v[1])
        assert float(u @ v) == want


@pytest.mark.skipif(not motionloop.AVAILABLE, reason=f"compiled motion unavailable: {motionloop.REASON}")
def test_the_compiled_dot_is_numpys_to_the_bit_signed_zeros_included():
    rng = np.random.default_rng(6)
    pairs = [rng.normal(size=4) for _ in range(3000)]
    pairs += [np.array(p, dtype=float) for p in ((0.0, 0.0, -1.0, -2.0), (-0.0, 0.0, 1.0, 2.0), (0.0, -0.0, -1.0, 1.0),
                                                 (-0.0, -0.0, 1.0, 1.0), (1.0, 1.0, 0.0, -0.0), (2.0, -3.0, 3.0, 2.0))]
    for ax, ay, bx, by in pairs:
        want = float(np.array([ax, ay]) @ np.array([bx, by]))
        got = motionloop.dot(ax, ay, bx, by)
        assert np.float64(got).tobytes() == np.float64(want).tobytes(), (ax, ay, bx, by, got, want)


@pytest.mark.skipif(not motionloop.AVAILABLE, reason=f"compiled motion unavailable: {motionloop.REASON}")
def test_the_target_reflects_alike_with_no_obstacles_given_as_flat_empty_arrays():
    runs = []
    for compiled in (True, False):
        target = TargetMotion((5.0, 5.0), (1.0, 0.5), (0.0, 0.0, 10.0, 10.0), 0.2, 0.5, 0.5,
                              np.random.default_rng(1), compiled=compiled)
        for k in range(40):
            target.update(0.5 * k, np.zeros(0), np.zeros(0), np.zeros(0))
        runs.append((target.vel.tolist(), target.next_event, target.position(20.0)))
    assert runs[0] == runs[1]
