"""FastTD3 against SB3's TD3, the shipped-policy format, and the training CLI (a tiny run and a resume)."""

from __future__ import annotations

import copy
import csv
import dataclasses
import json

import numpy as np
import pytest
import torch as th
from stable_baselines3 import TD3

from uavnav_mj.config import DENSE_STATIC, TRAIN, EnvConfig
from uavnav_mj.policy import INTERFACE_FIELDS, Policy, config_to_dict
from uavnav_mj.td3 import BatchedTwinCritic, FastTD3
from uavnav_mj.train import TrainConfig, main, train


def _spaces():
    import gymnasium as gym

    return (gym.spaces.Box(-1.0, 1.0, (18,), np.float32), gym.spaces.Box(-1.0, 1.0, (2,), np.float32))


def test_batched_critic_equals_per_critic_linear_layers():
    from stable_baselines3.common.torch_layers import FlattenExtractor

    obs_space, act_space = _spaces()
    critic = BatchedTwinCritic(obs_space, act_space, [16, 8], FlattenExtractor(obs_space), 18)
    obs, act = th.randn(5, 18), th.rand(5, 2) * 2 - 1
    q = critic(obs, act)
    assert len(q) == 2 and q[0].shape == (5, 1)
    x = th.cat([obs, act], 1)
    for k in range(2):
        h = x
        for i, (w, b) in enumerate(zip(critic.weights, critic.biases)):
            h = h @ w[k] + b[k, 0]
            h = th.relu(h) if i < 2 else h
        th.testing.assert_close(q[k], h)
    th.testing.assert_close(critic.q1_forward(obs, act), q[0])
    assert not th.allclose(q[0], q[1])  # independently initialised


class _Toy:
    """A 1-step problem with a known optimum: reward = -(a - 0.5)^2."""

    @staticmethod
    def env():
        import gymnasium as gym

        class Env(gym.Env):
            observation_space, action_space = _spaces()

            def reset(self, *, seed=None, options=None):
                super().reset(seed=seed)
                return self.observation_space.sample() * 0, {}

            def step(self, a):
                return np.zeros(18, np.float32), -float(np.sum((a - 0.5) ** 2)), True, False, {"is_success": True}

        return Env()


def test_fast_td3_matches_sb3_td3_update_for_update():
    """Same initial weights, same batches, same noise: the same parameters after 20 updates."""
    kw = {"learning_starts": 50, "batch_size": 32, "policy_kwargs": {"net_arch": [16, 16]}, "seed": 3,
          "device": "cpu", "train_freq": 1, "gradient_steps": 0}
    ours, ref = FastTD3("MlpPolicy", _Toy.env(), **kw), TD3("MlpPolicy", _Toy.env(), **kw)
    ours.learn(100)
    ref.learn(100)
    # Copy weights and buffer so that both start from the same state.
    ref.actor.load_state_dict(ours.actor.state_dict())
    ref.actor_target.load_state_dict(ours.actor_target.state_dict())
    for k, q in enumerate(ref.critic.q_networks):
        for layer, (w, b) in zip([m for m in q if isinstance(m, th.nn.Linear)],
                                 zip(ours.critic.weights, ours.critic.biases)):
            layer.weight.data.copy_(w[k].T)
            layer.bias.data.copy_(b[k, 0])
    ref.critic_target.load_state_dict(ref.critic.state_dict())
    ours.critic_target.load_state_dict(ours.critic.state_dict())
    ref.replay_buffer = copy.deepcopy(ours.replay_buffer)
    ref.critic.optimizer = th.optim.Adam(ref.critic.parameters(), lr=1e-3)
    ref.actor.optimizer = th.optim.Adam(ref.actor.parameters(), lr=1e-3)
    for model in (ours, ref):
        th.manual_seed(7)
        np.random.seed(7)
        model.train(gradient_steps=20, batch_size=32)
    ref_actor = [p.detach() for p in ref.actor.parameters()]
    for a, b in zip(ours.actor.parameters(), ref_actor):
        th.testing.assert_close(a.detach(), b, atol=2e-5, rtol=1e-4)
    q_ours = ours.critic(th.zeros(4, 18), th.full((4, 2), 0.3))
    q_ref = ref.critic(th.zeros(4, 18), th.full((4, 2), 0.3))
    for a, b in zip(q_ours, q_ref):
        th.testing.assert_close(a, b, atol=2e-5, rtol=1e-4)


def _policy(meta=None):
    rng = np.random.default_rng(0)
    shapes = [(18, 8), (8, 8), (8, 2)]
    meta = meta or {"name": "toy", "env_config": config_to_dict(EnvConfig(world=TRAIN))}
    return Policy([rng.normal(size=s) for s in shapes], [rng.normal(size=s[1]) for s in shapes], meta)


def test_policy_roundtrip_and_sb3_extraction(tmp_path):
    model = FastTD3("MlpPolicy", _Toy.env(), policy_kwargs={"net_arch": [16, 16]}, seed=0, device="cpu")
    policy = Policy.from_sb3(model, {"name": "x", "env_config": {}})
    obs = np.random.default_rng(1).uniform(-1, 1, (10, 18)).astype(np.float32)
    expected, _ = model.predict(obs, deterministic=True)
    np.testing.assert_allclose(policy(obs), expected, atol=1e-5)
    loaded = Policy.load(policy.save(tmp_path / "p"))
    np.testing.assert_allclose(loaded(obs), policy(obs), atol=1e-6)
    assert json.loads((tmp_path / "p" / "policy.json").read_text())["layers"] == [[18, 16], [16, 16], [16, 2]]


def test_policy_files_are_never_unpickled(tmp_path):
    _policy().save(tmp_path)
    np.savez(tmp_path / "actor.npz", w0=np.array([object()], dtype=object))  # a pickled payload
    with pytest.raises(ValueError, match="allow_pickle"):
        Policy.load(tmp_path)


def test_policy_checks_the_environment_interface():
    policy = _policy()
    policy.check_env(EnvConfig(world=DENSE_STATIC, decision_hz=10.0))  # other world, other rate: fine
    with pytest.raises(ValueError, match=r"v_max: policy 5\.0 vs env 4\.0"):
        policy.check_env(EnvConfig(world=TRAIN, v_max=4.0))
    assert "gains" in INTERFACE_FIELDS


def test_policy_load_errors_name_the_problem(tmp_path):
    with pytest.raises(FileNotFoundError, match="no-such-policy"):
        Policy.load("no-such-policy")
    _policy().save(tmp_path)
    meta = json.loads((tmp_path / "policy.json").read_text())
    (tmp_path / "policy.json").write_text(json.dumps({**meta, "format": "other/9"}))
    with pytest.raises(ValueError, match="other/9"):
        Policy.load(tmp_path)
    with pytest.raises(ValueError, match="observation has 3 entries"):
        _policy()(np.zeros(3))


def test_train_config_rejects_bad_values():
    with pytest.raises(ValueError, match="world='Dense"):
        TrainConfig(world="DenseStatic")
    with pytest.raises(ValueError, match="steps must be an integer >= 1, got 0"):
        TrainConfig(steps=0)
    with pytest.raises(ValueError, match="eta"):
        TrainConfig(eta=2.0)


def test_run_names_are_unique_per_world_reward_buffer_and_seed():
    assert TrainConfig().name == "mptd3-pbrs-random"  # the shipped runs (seed 0)
    assert TrainConfig(world="TrainFixed", reward="baseline", buffer="plain").name == "td3-baseline-fixed"
    assert TrainConfig(seed=1).name == "mptd3-pbrs-random-seed1"


def test_tiny_training_run_checkpoints_resumes_and_exports(tmp_path):
    out = tmp_path / "run"
    cfg = TrainConfig(steps=300, learning_starts=100, checkpoint_every=120, net_arch=(16, 16), temp_size=20)
    train(cfg, out, progress=False)
    state = json.loads((out / "checkpoint" / "state.json").read_text())
    assert state["num_timesteps"] == 240  # the last checkpoint before the end
    with pytest.raises(FileExistsError, match="--resume"):
        train(cfg, out, progress=False)
    with pytest.raises(ValueError, match="only --steps may change"):
        train(dataclasses.replace(cfg, seed=5), out, resume=True, progress=False)
    policy_dir = train(dataclasses.replace(cfg, steps=400), out, resume=True, progress=False)
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["num_timesteps"] == 400 and meta["resumed"] is True
    assert meta["env_config"]["world"]["name"] == "Train" and meta["versions"]["mujoco"] == "4.0.1"
    assert meta["train_config"]["seed"] == 0 and meta["wall_time_s"] > 0
    with (out / "episodes.csv").open() as f:
        rows = list(csv.DictReader(f))
    steps = [int(r["step"]) for r in rows]
    assert steps == sorted(steps) and all(r["outcome"] in ("success", "collision", "out_of_bounds", "timeout")
                                          for r in rows)
    policy = Policy.load(policy_dir)
    policy.check_env(EnvConfig(world=TRAIN))
    assert policy(np.zeros(18)).shape == (2,)


def test_cli_resume_without_checkpoint_fails(tmp_path):
    with pytest.raises(FileNotFoundError, match="no checkpoint"):
        main(["--steps", "10", "--out", str(tmp_path / "none"), "--resume", "--no-progress"])


def test_shipped_policies_load_fit_their_world_and_fly():
    """Every policy in assets/policies loads without unpickling, fits the environment it was trained
    in, and flies one seeded episode of it deterministically (same actions twice)."""
    from uavnav_mj.config import WORLDS
    from uavnav_mj.env import UavNavEnv
    from uavnav_mj.policy import DEFAULT_POLICY, shipped_policies

    names = shipped_policies()
    assert DEFAULT_POLICY in names
    assert {"mptd3-pbrs-random", "mptd3-pbrs-fixed", "mptd3-baseline-random"} <= set(names)
    for name in names:
        policy = Policy.load(name)
        meta = policy.metadata
        assert meta["num_timesteps"] >= 1_000_000, name
        world = meta["env_config"]["world"]["name"]
        env = UavNavEnv(WORLDS[world])
        policy.check_env(env.config)
        runs = []
        for _ in range(2):
            obs, _ = env.reset(seed=7)
            actions = []
            for _ in range(20):
                a = policy(obs)
                assert a.shape == (2,) and np.all(np.abs(a) <= 1.0), (name, a)
                actions.append(a)
                obs, _, term, trunc, _ = env.step(a)
                if term or trunc:
                    break
            runs.append(np.array(actions))
        assert np.array_equal(runs[0], runs[1]), name
