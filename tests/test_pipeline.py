"""The collector process (uavnav_mj.train.pipeline): reproducible from the seed, the same bookkeeping as
SB3's loop, and a failing collector is an error, not a hang."""

import numpy as np
import pytest

from uavnav_mj.train.pipeline import CollectorError, pipelined_env, pipelined_td3_class
from uavnav_mj.train.trainer import TrainConfig, read_episodes, train

pytest.importorskip("stable_baselines3")

TINY = dict(steps=300, learning_starts=100, checkpoint_every=1000, net_arch=(16, 16), temp_size=20)


def test_a_process_run_is_reproducible_from_its_seed(tmp_path):
    cfg = TrainConfig(seed=5, collector="process", **TINY)
    a, b = train(cfg, tmp_path / "a", progress=False), train(cfg, tmp_path / "b", progress=False)
    rows_a, rows_b = read_episodes(tmp_path / "a" / "episodes.csv"), read_episodes(tmp_path / "b" / "episodes.csv")
    assert rows_a == rows_b and len(rows_a) >= 2  # seed 5 ends episodes at steps 77, 170, 215, 244
    wa, wb = np.load(a / "actor.npz"), np.load(b / "actor.npz")
    assert all(np.array_equal(wa[k], wb[k]) for k in wa)


def test_the_collector_fills_the_pools_like_the_inline_loop(tmp_path):
    from uavnav_mj.train.trainer import build_model, make_vec_env

    for collector in ("inline", "process"):
        cfg = TrainConfig(seed=3, collector=collector, **{**TINY, "steps": 200})
        env = make_vec_env(cfg)
        try:
            model = build_model(cfg, env, None)
            model.learn(200)
            buf = model.replay_buffer
            stored = buf.success.size + buf.failure.size + buf.temp_len(0)
            assert model.num_timesteps == 200 and stored == 200, (collector, stored)
            assert len(model.ep_info_buffer) == sum(buf.episodes_routed.values())  # Monitor saw each episode
        finally:
            env.close()


def test_a_failing_collector_raises_with_its_traceback():
    import gymnasium as gym

    import uavnav_mj  # noqa: F401

    probe = gym.make("uavnav_mj/Train-v0")
    spec = {"env_id": "uavnav_mj/Train-v0", "env_kwargs": {"reward": "no-such-reward"}, "n_envs": 1,
            "train_freq": 4, "noise": 0.1, "learning_starts": 10, "seed": 0}
    env = pipelined_env(spec, probe.observation_space, probe.action_space)
    model = pipelined_td3_class()("MlpPolicy", env, policy_kwargs={"net_arch": [8]}, device="cpu")
    with pytest.raises(CollectorError, match="no-such-reward"):
        model.learn(10)
    env.close()
    with pytest.raises(RuntimeError, match="PipelinedTD3"):
        pipelined_env(spec, probe.observation_space, probe.action_space).reset()
