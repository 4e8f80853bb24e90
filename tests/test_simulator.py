"""The simulator: one model for the env's life, equal to a fresh compile; copy and pickle mid-episode."""

import copy
import pickle

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import uavnav_mj  # noqa: F401  (registers the ids)
from uavnav_mj.core.config import EnvConfig
from uavnav_mj.policies.methods import method
from uavnav_mj.sim.scene import Scene
from uavnav_mj.sim.simulator import LAYOUT_FIELDS, Simulator
from uavnav_mj.task.env import UavNavEnv
from uavnav_mj.worlds.catalog import WORLDS
from uavnav_mj.worlds.layout import sample_layout, sample_start_target


def _arrays(m: mujoco.MjModel) -> dict[str, np.ndarray]:
    out = {}
    for name in dir(m):
        if not name.startswith("_"):
            v = getattr(m, name, None)
            if isinstance(v, np.ndarray):
                out[name] = v
    return out


@pytest.mark.parametrize("world", ["Train", "DenseDynamic"])
def test_model_keeps_its_identity_and_equals_a_fresh_compile(world):
    env = UavNavEnv(world)
    model, data = env.model, env.data
    for seed in (1, 2, 3):
        env.reset(seed=seed)
        assert env.model is model and env.data is data
        fresh = Scene(env.config).compile(env.layout)
        ours, theirs = _arrays(model), _arrays(fresh)
        assert ours.keys() == theirs.keys()
        for name in theirs:
            if name == "opt_disableflags":
                continue
            assert np.array_equal(ours[name], theirs[name]), name
        assert model.stat.meansize == fresh.stat.meansize
    # every field that moved is one the simulator knows to copy
    assert set(LAYOUT_FIELDS) >= {"geom_pos", "geom_size", "body_pos", "bvh_aabb"}


def test_physics_and_lidar_equal_a_freshly_compiled_model():
    cfg = EnvConfig(world=WORLDS["DenseStatic"])
    sim = Simulator(cfg)
    rng = np.random.default_rng(4)
    for _ in range(2):  # a layout written over another one
        layout = sample_layout(cfg.world, rng)
        sim.reset(layout, sample_start_target(cfg.world, layout, rng), np.random.default_rng(0))
    fm = Scene(cfg).compile(layout)
    fm.opt.disableflags = sim.model.opt.disableflags
    fd = mujoco.MjData(fm)
    mujoco.mj_copyData(fd, fm, sim.data)
    m, d = sim.model, sim.data
    for k in range(300):
        f = sim.controller.thrusts(d.qpos[:7].tolist(), d.qvel[:6].tolist(), 3.0, 1.0, 0.3, cfg.altitude)
        d.ctrl[:4] = fd.ctrl[:4] = f
        mujoco.mj_step(m, d)
        mujoco.mj_step(fm, fd)
        assert np.array_equal(d.qpos, fd.qpos) and d.ncon == fd.ncon, k
    for model, dat in ((m, d), (fm, fd)):
        model.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
        mujoco.mj_forward(model, dat)
    assert np.any(d.sensordata < cfg.r_cap)  # the rays see cylinders
    assert np.array_equal(d.sensordata, fd.sensordata)


def _continue(env, actions):
    out = []
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append(np.concatenate([obs, [r, info["mission_time"]], info["position"], info["v_star"]]))
        if term or trunc:
            obs, _ = env.reset()
            out.append(obs)
    return np.concatenate(out)


@pytest.mark.parametrize("how", ["deepcopy", "pickle"])
def test_copy_mid_episode_continues_bit_identically(how):
    env = gym.make("uavnav_mj/DenseDynamic-v0", decision_hz=10.0)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(30):
        env.step(rng.uniform(-1, 1, 2))
    twin = copy.deepcopy(env) if how == "deepcopy" else pickle.loads(pickle.dumps(env))
    assert twin.unwrapped.model is not env.unwrapped.model
    actions = rng.uniform(-0.2, 1, (400, 2))  # long enough to end an episode and reset in both
    a, b = _continue(env, actions), _continue(twin, actions)
    assert np.array_equal(a, b)


def test_copy_with_our_filter_continues_bit_identically():
    env = UavNavEnv("DenseStatic", decision_hz=10.0, velocity_filter=method("lidar-cbf").make_filter(),
                    track_clearance=True)
    env.reset(seed=8)
    for _ in range(40):
        env.step(np.array([1.0, 0.0]))
    twin = pickle.loads(pickle.dumps(env))
    actions = np.tile([1.0, 0.1], (100, 1))
    assert np.array_equal(_continue(env, actions), _continue(twin, actions))


def test_no_class_keeps_more_than_25_attributes():
    env = UavNavEnv("DenseDynamic", decision_hz=10.0, track_clearance=True, render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.zeros(2))
    for obj in (env, env.sim):
        assert len(vars(obj)) <= 25, (type(obj).__name__, sorted(vars(obj)))


def _grazing_start(sim: Simulator) -> tuple[float, float]:
    """Put the UAV 0.4 m from a cylinder's surface, alone with it, and return the unit direction to it."""
    xy, r, _ = sim.obstacles()
    r_uav, z = sim.config.r_uav, sim.config.altitude
    for i, a in ((i, a) for i in range(len(r)) for a in np.linspace(0, 2 * np.pi, 8, endpoint=False)):
        u = np.array([np.cos(a), np.sin(a)])
        p = xy[i] + (r[i] + r_uav + 0.4) * u
        others = np.hypot(*(xy - p).T) - r - r_uav
        if np.delete(others, i).min() > 3.0 and 5 < p[0] < sim.config.world.width - 5 \
                and 5 < p[1] < sim.config.world.height - 5:
            sim.set_pose((p[0], p[1], z), (1.0, 0.0, 0.0, 0.0))
            return -u
    raise AssertionError("no cylinder with room around it")


@pytest.mark.parametrize("compiled", [True, False])
def test_a_contact_in_the_state_before_a_flights_last_step_ends_it(compiled):
    # mj_step finds the contacts of the state it starts from, so those of the state before a flight's
    # last step come with the last step: once dropped, a graze of one physics step read as clear
    cfg = EnvConfig(world=WORLDS["DenseStatic"])
    sim = Simulator(cfg, track_clearance=True)
    rng = np.random.default_rng(4)
    layout = sample_layout(cfg.world, rng)
    sim.reset(layout, sample_start_target(cfg.world, layout, rng), np.random.default_rng(0))
    u = _grazing_start(sim)
    assert sim.event is None
    probe, gaps = copy.deepcopy(sim), []

    def log():
        xy, r, _ = probe.obstacles()
        p = probe.position
        gaps.append(float((np.hypot(xy[:, 0] - p[0], xy[:, 1] - p[1]) - r - cfg.r_uav).min()))

    probe.substep_callback = log
    assert probe.fly(3.0 * u[0], 3.0 * u[1], 0.0, nsteps=500) == "collision"
    touch = next(k for k, g in enumerate(gaps) if g < 0) + 1  # the first state that touches, after step `touch`
    assert probe.step_count == touch + 1  # MuJoCo's contact, found by the step from that state
    sim.compiled = compiled
    assert sim.fly(3.0 * u[0], 3.0 * u[1], 0.0, nsteps=touch + 1) == "collision"  # that step is the last
    assert sim.step_count == touch + 1 and sim.min_clearance == min(gaps[:touch + 1])
