"""The low-level controller on the MuJoCo quadrotor: hover, velocity step, turn."""

import ast
import math
from pathlib import Path

import numpy as np
import pytest

import uavnav_mj.sim.controller as controller_module
from uavnav_mj.sim.controller import yaw_from_quat
from uavnav_mj.task.env import UavNavEnv


def fly(env, vx, vy, yaw, seconds):
    """Hold a setpoint for ``seconds``; returns per-physics-step (velocity, z, yaw) traces."""
    vel, z, yaws = [], [], []
    for _ in range(round(seconds / env.config.dt)):
        env.sim.fly(vx, vy, yaw)
        vel.append(env.velocity)
        z.append(float(env.position[2]))
        yaws.append(yaw_from_quat(*env.sim.quaternion.tolist()))
    return np.array(vel), np.array(z), np.array(yaws)


@pytest.fixture
def env(empty_world):
    e = UavNavEnv(empty_world, decision_hz=100.0)  # one physics step per fly() call
    e.reset(seed=0)
    return e


def test_hover_thrust_equals_weight(env):
    fly(env, 0.0, 0.0, env.heading_command, 3.0)
    total = float(np.sum(env.sim.rotor_thrusts))
    mg = env.sim.controller.params.mass * 9.81
    assert total == pytest.approx(mg, rel=0.01)
    assert abs(env.position[2] - env.config.altitude) < 0.01


def test_velocity_step_response(env):
    fly(env, 0.0, 0.0, 0.0, 2.0)
    vel, z, _ = fly(env, 5.0, 0.0, 0.0, 4.0)
    speed = vel[:, 0]
    t = np.arange(1, len(speed) + 1) * env.config.dt
    t90 = t[np.argmax(speed >= 4.5)]
    assert speed.max() >= 4.5 and t90 <= 2.0
    assert speed.max() <= 5.5  # overshoot < 10 %
    assert np.max(np.abs(z - env.config.altitude)) < 0.2


def test_full_rate_turn_at_vmax_holds_altitude(env):
    fly(env, 5.0, 0.0, 0.0, 4.0)
    yaw, zs, yaw_err = 0.0, [], []
    # 1 Hz decisions at full turn rate: the heading jumps by omega_max each second
    for _ in range(8):
        yaw += env.config.omega_max
        _, z, yaws = fly(env, 5.0 * math.cos(yaw), 5.0 * math.sin(yaw), yaw, 1.0)
        zs.append(z)
        yaw_err.append(abs((yaws[-1] - yaw + math.pi) % (2 * math.pi) - math.pi))
    assert np.max(np.abs(np.concatenate(zs) - env.config.altitude)) < 0.2
    assert max(yaw_err) < math.radians(5)  # heading settles within each decision period


def test_controller_never_imports_the_simulator():
    tree = ast.parse(Path(controller_module.__file__).read_text())
    imported = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {n.module.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
    assert not imported & {"mujoco", "dm_control"}


def test_thrusts_within_limits_under_extreme_setpoints(env):
    c = env.sim.controller
    rng = np.random.default_rng(0)
    for _ in range(2000):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        qpos = [0.0, 0.0, rng.uniform(0, 4), *q]
        qvel = list(rng.normal(scale=5, size=6))
        f = c.thrusts(qpos, qvel, *rng.normal(scale=20, size=2), rng.uniform(-4, 4), 2.0)
        assert all(0.0 <= v <= c.params.thrust_max for v in f) and all(math.isfinite(v) for v in f)
