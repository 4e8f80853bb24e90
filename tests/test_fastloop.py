"""The compiled substep loop against the reference: the control law bit for bit, whole episodes
bit for bit (every way an episode ends), and the margin of its contact check against MuJoCo's."""

import math

import mujoco
import numpy as np
import pytest

from uavnav_mj.core.outcomes import OUTCOMES
from uavnav_mj.policies.methods import method
from uavnav_mj.sim import fastloop
from uavnav_mj.task.env import UavNavEnv

pytestmark = pytest.mark.skipif(not fastloop.AVAILABLE, reason=f"compiled loop unavailable: {fastloop.REASON}")


def test_control_law_is_bit_identical_to_the_reference():
    env = UavNavEnv("DenseStatic")
    env.reset(seed=0)
    ctrl = env.sim.controller
    law, out = ctrl.law_constants(), np.empty(4)
    rng = np.random.default_rng(0)
    for _ in range(5000):
        q = rng.normal(size=4)
        qpos = np.concatenate([rng.uniform(0, 100, 2), rng.uniform(1.5, 2.5, 1), q / np.linalg.norm(q)])
        qvel = rng.normal(scale=[5, 5, 1, 3, 3, 3])
        sp = (rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(-10, 10), 2.0)
        fastloop.thrust_law(law, qpos, qvel, *sp, out)
        assert tuple(out) == ctrl.thrusts(qpos.tolist(), qvel.tolist(), *sp)


def _episodes(world, hz, seeds, compiled, filt=None, max_decisions=400):
    env = UavNavEnv(world, decision_hz=hz, track_clearance=True,
                    velocity_filter=method(filt).make_filter() if filt else None)
    env.sim.compiled = compiled
    rows = []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        obs, _ = env.reset(seed=seed)
        trace = [obs]
        for _ in range(max_decisions):
            obs, r, term, trunc, info = env.step(rng.uniform(-0.3, 1.0, 2))
            trace += [obs, [r, info["mission_time"], info["min_clearance"]], info["position"]]
            if term or trunc:
                break
        rows.append((info["outcome"], np.concatenate([np.ravel(t) for t in trace])))
    return rows


@pytest.mark.parametrize("world,hz,filt", [("Train", 1.0, None), ("DenseStatic", 1.0, None),
                                            ("DenseDynamic", 1.0, None), ("DenseDynamic", 10.0, None),
                                            ("DenseDynamic", 10.0, "oracle-cbf")])
def test_episodes_are_bit_identical_to_the_reference_loop(world, hz, filt):
    seeds, n = (range(3), 150) if world == "Train" else (range(8), 400) if filt is None else (range(2), 400)
    ref, fast = _episodes(world, hz, seeds, False, filt, n), _episodes(world, hz, seeds, True, filt, n)
    assert [o for o, _ in fast] == [o for o, _ in ref]
    for (_, a), (_, b) in zip(ref, fast):
        assert a.shape == b.shape and np.array_equal(a, b)
    if world.startswith("Dense") and filt is None:  # the seeds end in more than one way
        assert len({o for o, _ in ref}) >= 2 and {o for o, _ in ref} <= set(OUTCOMES)


def test_two_envs_interleaved_in_one_process_equal_each_alone():
    alone = [_episodes("DenseStatic", 10.0, [s], True)[0][1] for s in (5, 6)]
    envs = [UavNavEnv("DenseStatic", decision_hz=10.0, track_clearance=True) for _ in range(2)]
    traces = [[env.reset(seed=s)[0]] for env, s in zip(envs, (5, 6))]
    rngs = [np.random.default_rng(s) for s in (5, 6)]
    live = [True, True]
    while any(live):
        for k, env in enumerate(envs):
            if live[k]:
                obs, r, term, trunc, info = env.step(rngs[k].uniform(-0.3, 1.0, 2))
                traces[k] += [obs, [r, info["mission_time"], info["min_clearance"]], info["position"]]
                live[k] = not (term or trunc)
    for a, t in zip(alone, traces):
        assert np.array_equal(a, np.concatenate([np.ravel(x) for x in t]))


def test_mujoco_reports_contact_only_inside_the_near_contact_margin():
    env = UavNavEnv("DenseStatic")
    env.reset(seed=1)
    m, d, sim = env.model, env.data, env.sim
    xy, r, _ = sim.obstacles()
    r_uav = env.config.r_uav
    rng = np.random.default_rng(0)
    contacts = 0
    for _ in range(3000):
        j = rng.integers(len(r))
        ang = rng.uniform(-math.pi, math.pi)
        gap = rng.uniform(-2e-3, 3e-3)
        p = xy[j] + (r[j] + r_uav + gap) * np.array([math.cos(ang), math.sin(ang)])
        sim.set_pose((p[0], p[1], env.config.altitude + rng.uniform(-0.3, 0.3)), (1.0, 0.0, 0.0, 0.0))
        mujoco.mj_collision(m, d)
        true_gap = float((np.hypot(*(xy - p).T) - r - r_uav).min())
        if d.ncon:
            contacts += 1
            assert true_gap < fastloop.NEAR_CONTACT, true_gap
        else:
            assert true_gap > -1e-9, true_gap  # and no contact is missed by MuJoCo at a real overlap
    assert contacts > 500
