"""Gymnasium API, registration, determinism, spaces and bad input for every registered world."""

import dataclasses
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import uavnav_mj
from uavnav_mj.core.config import EnvConfig, WorldConfig
from uavnav_mj.task.env import OUTCOMES, UavNavEnv
from uavnav_mj.worlds.catalog import DENSE_STATIC, TRAIN

IDS = sorted(uavnav_mj.ENV_IDS)


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_check_env(env_id):
    env = gym.make(env_id)
    gym_check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_sb3_check_env(env_id):
    env = gym.make(env_id)
    sb3_check_env(env.unwrapped, warn=True)
    env.close()


def test_make_without_import():
    code = ("import gymnasium as gym; e = gym.make('uavnav_mj:uavnav_mj/DenseStatic-v0'); "
            "o, _ = e.reset(seed=1); print(o.shape)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "(18,)"


def test_make_vec_async():
    envs = gym.make_vec("uavnav_mj/DenseStatic-v0", num_envs=2, vectorization_mode="async")
    obs, _ = envs.reset(seed=3)
    assert obs.shape == (2, 18)
    for _ in range(5):
        obs, rew, term, trunc, info = envs.step(envs.action_space.sample())
    assert obs.shape == (2, 18) and rew.shape == (2,)
    assert not np.array_equal(obs[0], obs[1])  # the two envs got different seeds
    envs.close()


def test_model_and_data_exposed():
    env = gym.make("uavnav_mj/Train-v0").unwrapped
    env.reset(seed=0)
    import mujoco

    assert isinstance(env.model, mujoco.MjModel) and isinstance(env.data, mujoco.MjData)


def _rollout(env_id, seed, steps=60, hz=1.0):
    env = UavNavEnv(uavnav_mj.ENV_IDS[env_id], decision_hz=hz)
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    trace = [obs.copy()]
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, 2))
        trace += [obs.copy(), np.array([r]), info["position"].copy()]
        if term or trunc:
            obs, _ = env.reset()
            trace.append(obs.copy())
    return np.concatenate([np.ravel(t) for t in trace])


@pytest.mark.parametrize("env_id", ["uavnav_mj/Train-v0", "uavnav_mj/DenseDynamic-v0"])
def test_same_seed_bit_identical(env_id):
    a, b = _rollout(env_id, 7), _rollout(env_id, 7)
    assert a.shape == b.shape and np.array_equal(a, b)


def test_observations_in_space_10000_random_steps():
    rng = np.random.default_rng(0)
    total = 0
    for env_id, hz in zip(IDS, (1.0, 10.0, 1.0, 10.0)):
        env = UavNavEnv(uavnav_mj.ENV_IDS[env_id], decision_hz=hz)
        obs, _ = env.reset(seed=total)
        for _ in range(2500):
            assert env.observation_space.contains(obs), (env_id, obs)
            # mostly forward with random turns, so episodes last and visit the whole arena
            obs, _, term, trunc, info = env.step(np.array([rng.uniform(-0.2, 1.0), rng.uniform(-1, 1)]))
            total += 1
            if term or trunc:
                assert env.observation_space.contains(obs), (env_id, obs)
                assert info["outcome"] in OUTCOMES
                obs, _ = env.reset()
    assert total == 10000


def test_bad_actions():
    env = UavNavEnv("DenseStatic")
    env.reset(seed=0)
    for bad in (np.zeros(3), np.zeros((1, 2)), 0.5):
        with pytest.raises(ValueError, match="shape"):
            env.step(bad)
    for bad in ([np.nan, 0.0], [0.0, np.inf]):
        with pytest.raises(ValueError, match="finite"):
            env.step(np.array(bad))


def test_out_of_range_action_is_clipped():
    a, b = UavNavEnv("DenseStatic"), UavNavEnv("DenseStatic")
    oa, _ = a.reset(seed=4)
    ob, _ = b.reset(seed=4)
    for _ in range(5):
        ra = a.step(np.array([7.0, -3.0]))
        rb = b.step(np.array([1.0, -1.0]))
        assert np.array_equal(ra[0], rb[0]) and ra[1] == rb[1]
        if ra[2] or ra[3]:
            break


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(dt=0.03), "integer multiple of the physics step"),
        (dict(decision_hz=3.0), "integer multiple of the physics step"),
        (dict(v_max=-1.0), "v_max"),
        (dict(r_cap=0.0), "r_cap"),
        (dict(warp=1), "unknown EnvConfig fields"),
    ],
)
def test_config_validation(kwargs, match):
    with pytest.raises(ValueError, match=match):
        UavNavEnv("DenseStatic", **kwargs)


def test_world_validation():
    with pytest.raises(ValueError, match="radius_range"):
        dataclasses.replace(DENSE_STATIC, radius_range=(-1.0, 2.0))
    with pytest.raises(ValueError, match="n_static"):
        dataclasses.replace(DENSE_STATIC, n_static=-3)
    with pytest.raises(ValueError, match="obstacle_region"):
        dataclasses.replace(DENSE_STATIC, obstacle_region=(0.0, 0.0, 200.0, 50.0))
    with pytest.raises(ValueError, match="world="):
        UavNavEnv("Moon")
    with pytest.raises(ValueError, match="reward="):
        UavNavEnv("DenseStatic", reward="dense")


def test_time_limit_is_truncation():
    world = dataclasses.replace(DENSE_STATIC, mission_time=3.0)
    env = UavNavEnv(world, decision_hz=1.0)
    env.reset(seed=0)
    results = [env.step(np.array([-1.0, 0.0])) for _ in range(3)]  # hover: never gets anywhere
    *_, term, trunc, info = results[-1]
    assert not term and trunc and info["outcome"] == "timeout" and not info["is_success"]
    assert info["mission_time"] == pytest.approx(3.0)
    assert all(not r[2] and not r[3] for r in results[:-1])


def test_success_terminates():
    world = dataclasses.replace(TRAIN, n_static=0, n_dynamic=0, start_region=(500.0, 500.0, 500.001, 500.001),
                                target_region=(530.0, 499.99, 530.001, 500.0), min_start_target_distance=0.0)
    env = UavNavEnv(world)
    obs, _ = env.reset(seed=0)
    env.heading_command = 0.0  # face the target, 30 m east
    for _ in range(30):
        obs, r, term, trunc, info = env.step(np.array([1.0, 0.0]))
        if term:
            break
    assert term and info["outcome"] == "success" and info["is_success"] and info["reward_T"] == 100.0


def test_render_rgb_array():
    env = UavNavEnv("DenseStatic", render_mode="rgb_array", render_size=(160, 120))
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8 and frame.std() > 5
    env.close()


def test_envconfig_is_frozen():
    cfg = EnvConfig(world=DENSE_STATIC)
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.dt = 0.02  # type: ignore[misc]
    assert isinstance(cfg.world, WorldConfig)


def test_demo_runs():
    from uavnav_mj.task.demo import main

    main(["--episodes", "1", "--hz", "1"])


def test_wheel_ships_the_assets(tmp_path):
    # a regular (non-editable) install must find assets/ as the package uavnav_mj.assets
    import zipfile
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation",
                    "-w", str(tmp_path), str(root)], check=True, capture_output=True)
    wheel = next(tmp_path.glob("uavnav_mj-*.whl"))
    files = set(zipfile.ZipFile(wheel).namelist())
    assert "uavnav_mj/assets/quadrotor.xml" in files and "uavnav_mj/task/env.py" in files
