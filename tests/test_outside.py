"""uavnav_mj as outside code uses it: Stable-Baselines3 learners on vectorised envs, Gymnasium's own
wrappers and vector envs, and a user's code that holds the model and data across resets."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import NormalizeObservation, RecordEpisodeStatistics, TimeLimit
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import SubprocVecEnv

import uavnav_mj  # noqa: F401  (registers the ids)
from uavnav_mj.core import names


def test_sac_on_subproc_vec_env():
    # a fresh worker process has not imported uavnav_mj: the "module:" prefix of the id imports it
    venv = make_vec_env("uavnav_mj:uavnav_mj/DenseStatic-v0", n_envs=2, seed=0, vec_env_cls=SubprocVecEnv,
                        vec_env_kwargs={"start_method": "spawn"})
    try:
        model = SAC("MlpPolicy", venv, learning_starts=16, batch_size=16, buffer_size=1000,
                    policy_kwargs={"net_arch": [16, 16]}, seed=0, device="cpu")
        model.learn(64)
        assert model.num_timesteps == 64 and model.replay_buffer.size() == 32
        obs = venv.reset()
        action, _ = model.predict(obs, deterministic=True)
        assert action.shape == (2, 2) and np.all(np.abs(action) <= 1)
    finally:
        venv.close()


def test_ppo_at_10_hz():
    env = gym.make("uavnav_mj/DenseDynamic-v0", decision_hz=10.0)
    assert env.unwrapped.config.decision_hz == 10.0
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=32, n_epochs=1, policy_kwargs={"net_arch": [16]},
                seed=0, device="cpu")
    model.learn(128)
    assert model.num_timesteps == 128
    env.close()


def test_td3_with_monitor_logs_whole_episodes(tmp_path):
    env = Monitor(gym.make("uavnav_mj/DenseStatic-v0"), str(tmp_path / "monitor"))
    model = TD3("MlpPolicy", env, learning_starts=32, batch_size=16, buffer_size=1000,
                policy_kwargs={"net_arch": [16, 16]}, seed=0, device="cpu")
    model.learn(200)
    lengths = env.get_episode_lengths()
    assert lengths and sum(lengths) <= 200 and all(n >= 1 for n in lengths)
    lines = (tmp_path / "monitor.monitor.csv").read_text().splitlines()
    assert len(lines) == 2 + len(lengths)  # the JSON header, the column names, one row per episode
    env.close()


def test_gymnasium_wrappers():
    env = RecordEpisodeStatistics(NormalizeObservation(TimeLimit(gym.make("uavnav_mj/DenseStatic-v0"),
                                                                 max_episode_steps=5)))
    obs, _ = env.reset(seed=1)
    assert obs.shape == (18,)
    for k in range(5):  # noqa: B007  (k is read after the loop)
        obs, r, term, trunc, info = env.step(np.array([1.0, 0.0], dtype=np.float32))
        if term:
            break
    assert term or trunc  # TimeLimit truncates at 5 decisions unless the episode ended first
    assert "episode" in info and info["episode"]["l"] == k + 1
    assert np.all(np.isfinite(obs))
    env.close()


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_make_vec_with_wrappers(mode):
    envs = gym.make_vec("uavnav_mj/DenseStatic-v0", num_envs=2, vectorization_mode=mode,
                        wrappers=[RecordEpisodeStatistics], decision_hz=10.0)
    obs, _ = envs.reset(seed=[3, 4])
    assert obs.shape == (2, 18) and not np.array_equal(obs[0], obs[1])
    for _ in range(5):
        obs, rew, term, trunc, info = envs.step(np.ones((2, 2), dtype=np.float32))
    assert obs.shape == (2, 18) and rew.shape == (2,)
    envs.close()


def test_user_code_holding_model_and_data_stays_valid():
    import mujoco

    env = gym.make("uavnav_mj/DenseStatic-v0")
    m, d = env.unwrapped.model, env.unwrapped.data  # e.g. a viewer or a user's own sensor code
    for seed in (1, 2):
        env.reset(seed=seed)
        env.step(np.array([1.0, 0.0], dtype=np.float32))
        assert env.unwrapped.model is m and env.unwrapped.data is d
        body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, names.QUAD_BODY)
        assert body >= 0
        np.testing.assert_array_equal(d.xpos[body][:2], env.unwrapped.position[:2])
        # the obstacles the user's model holds are this episode's
        lay = env.unwrapped.layout
        geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, names.STATIC_OBSTACLE_GEOM.format(0))
        np.testing.assert_array_equal(m.geom_pos[geom][:2], lay.static_xy[0])
        assert m.geom_size[geom][0] == lay.static_r[0]
    env.close()
