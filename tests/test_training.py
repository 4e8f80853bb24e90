"""FastTD3 against SB3's TD3, the shipped-policy format, and the training CLI (a tiny run and a resume)."""

from __future__ import annotations

import copy
import csv
import dataclasses
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import torch as th
from stable_baselines3 import TD3

from uavnav_mj.core.config import EnvConfig
from uavnav_mj.core.outcomes import OUTCOMES
from uavnav_mj.policies.policy import INTERFACE_FIELDS, Policy, config_to_dict
from uavnav_mj.train.td3 import BatchedTwinCritic, FastTD3
from uavnav_mj.train.trainer import TrainConfig, TrainingInterrupted, env_kwargs, main, rng_state, set_rng_state, train
from uavnav_mj.worlds.catalog import DENSE_STATIC, TRAIN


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
    for arch in ((), (0, 128), (True, 128), (128.0,)):
        with pytest.raises(ValueError, match="net_arch must be a non-empty tuple of positive ints"):
            TrainConfig(net_arch=arch)


def test_run_names_are_unique_per_world_reward_buffer_and_seed():
    assert TrainConfig().name == "mptd3-pbrs-random"  # the shipped runs (seed 0)
    assert TrainConfig(world="TrainFixed", reward="baseline", buffer="plain").name == "td3-baseline-fixed"
    assert TrainConfig(seed=1).name == "mptd3-pbrs-random-seed1"
    assert TrainConfig(world="TrainClustered").name == "mptd3-pbrs-clustered"  # not Train's default out folder
    assert (TrainConfig(decision_hz=10, gamma=0.999, temp_size=1000).name
            == "mptd3-pbrs-random-10hz-g0.999-temp1000")  # the 10 Hz ablation keeps the horizon in seconds
    assert TrainConfig(gamma=0.9999999).name != TrainConfig(gamma=1.0).name


@pytest.mark.parametrize("gamma", [0.0, 1.5, "0.99", True])
def test_gamma_outside_0_1_is_refused_by_name(gamma):
    with pytest.raises(ValueError, match=r"gamma must be a number in \(0, 1\]"):
        TrainConfig(gamma=gamma)


def test_pbrs_exact_refuses_a_discount_its_shaping_does_not_telescope_with():
    with pytest.raises(ValueError, match="pbrs-exact"):
        TrainConfig(reward="pbrs-exact", gamma=0.999)


def test_tiny_training_run_checkpoints_resumes_and_exports(tmp_path):
    out = tmp_path / "run"
    cfg = TrainConfig(steps=300, learning_starts=100, checkpoint_every=120, net_arch=(16, 16), temp_size=20)
    train(cfg, out, progress=False)
    state = json.loads((out / "checkpoint" / "state.json").read_text())
    assert state["num_timesteps"] == 300 and state["reason"] == "final"  # the end is a checkpoint too
    assert {p.name for p in (out / "checkpoint").iterdir()} == {"model.zip", "buffer.pkl", "rng.json", "state.json"}
    with pytest.raises(FileExistsError, match="--resume"):
        train(cfg, out, progress=False)
    with pytest.raises(ValueError, match=r"seed=0, not 5 \(only --steps may change\)"):
        train(dataclasses.replace(cfg, seed=5), out, resume=True, progress=False)
    # a save cut between its two renames leaves checkpoint.old: resume falls back to it
    (out / "checkpoint").rename(out / "checkpoint.old")
    policy_dir = train(dataclasses.replace(cfg, steps=400), out, resume=True, progress=False)
    assert json.loads((out / "checkpoint" / "state.json").read_text())["num_timesteps"] == 400
    assert not (out / "checkpoint.old").exists()
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["num_timesteps"] == 400 and meta["resumed"] is True
    assert meta["env_config"]["world"]["name"] == "Train" and meta["versions"]["mujoco"] == "4.0.1"
    assert meta["cpu"] and meta["cpu"] != "unknown" and meta["host"]  # the CPU is part of a result's provenance
    assert meta["train_config"]["seed"] == 0 and meta["wall_time_s"] > 0
    with (out / "episodes.csv").open() as f:
        rows = list(csv.DictReader(f))
    steps = [int(r["step"]) for r in rows]
    assert steps == sorted(steps) and all(r["outcome"] in OUTCOMES for r in rows)
    policy = Policy.load(policy_dir)
    policy.check_env(EnvConfig(world=TRAIN))
    assert policy(np.zeros(18)).shape == (2,)


def test_the_exported_policy_records_the_environment_options_it_was_trained_with(tmp_path):
    """A run with the metric observation, the speed action, flying starts and 10 Hz decisions exports
    a policy whose metadata says so: the benchmark then builds that environment for it, and refuses
    the paper's (a policy recorded as the paper's would be flown with the wrong observation)."""
    cfg = TrainConfig(steps=200, learning_starts=100, checkpoint_every=1000, net_arch=(16, 16), temp_size=20,
                      observation="metric", action="speed", start_speed_max=2.0, decision_hz=10.0,
                      collector="inline")
    policy = Policy.load(train(cfg, tmp_path / "run", progress=False))
    assert policy.env_options() == {"observation": "metric", "action": "speed"}
    recorded = policy.metadata["env_config"]
    assert (recorded["start_speed_max"], recorded["decision_hz"]) == (2.0, 10.0)
    policy.check_env(EnvConfig(world=TRAIN, observation="metric", action="speed"))
    with pytest.raises(ValueError, match="observation: policy 'metric' vs env 'paper'"):
        policy.check_env(EnvConfig(world=TRAIN))


class _StopAfter:
    """A stop flag that is set from the ``n + 1``-th rollout boundary on (one every ``train_freq`` steps)."""

    def __init__(self, n: int):
        self.n, self.calls = n, 0

    def is_set(self) -> bool:
        self.calls += 1
        return self.calls > self.n


def _episode_log(out):
    with (out / "episodes.csv").open() as f:
        return list(csv.DictReader(f))


def _tensorboard_steps(out) -> dict[str, list[int]]:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(out / "tb" / "run_1"))
    acc.Reload()
    return {tag: [e.step for e in acc.Scalars(tag)] for tag in acc.Tags()["scalars"]}


@pytest.mark.parametrize("collector,seed", [("inline", 1), ("process", 3)])
def test_stopped_run_resumes_to_the_planned_steps_without_duplicate_logs(tmp_path, collector, seed):
    """A run stopped at step 40 checkpoints there; resuming reaches the planned 300 steps. Resuming
    again from that step-40 checkpoint (as after a hard kill at step 300) redoes the same 260 steps:
    the episode log and TensorBoard hold each episode once, and the run is the same as the first resume."""
    out = tmp_path / "run"
    # the seeds' episodes end before the stop (inline seed 1: step 36; process seed 3: 31) and after it
    cfg = TrainConfig(steps=300, seed=seed, learning_starts=100, checkpoint_every=1000, net_arch=(16, 16),
                      temp_size=20, collector=collector)
    with pytest.raises(TrainingInterrupted, match=r"stopped at step 40 of 300; checkpoint saved to .*checkpoint"):
        train(cfg, out, progress=False, stop=_StopAfter(10))
    state = json.loads((out / "checkpoint" / "state.json").read_text())
    assert state["num_timesteps"] == 40 and state["reason"] == "interrupted"
    early = tmp_path / "checkpoint-40"
    shutil.copytree(out / "checkpoint", early)
    rows_40 = _episode_log(out)
    assert all(int(r["step"]) <= 40 for r in rows_40)

    train(cfg, out, resume=True, progress=False)
    assert json.loads((out / "metadata.json").read_text())["num_timesteps"] == 300
    first = _episode_log(out)
    assert len(first) > len(rows_40), "no episode ended after the checkpoint: the test would prove nothing"
    first_actor = np.load(out / "policy" / "actor.npz")["w0"]

    shutil.rmtree(out / "checkpoint")
    shutil.copytree(early, out / "checkpoint")  # the last checkpoint a killed run left
    train(cfg, out, resume=True, progress=False)
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["num_timesteps"] == 300 and meta["training"]["episodes"] == len(first)
    rows = _episode_log(out)
    assert [int(r["episode"]) for r in rows] == list(range(1, len(rows) + 1))
    assert rows == first  # deterministic from the checkpoint: generators restored, env re-seeded
    np.testing.assert_array_equal(np.load(out / "policy" / "actor.npz")["w0"], first_actor)
    tb = _tensorboard_steps(out)
    assert tb["rollout/success_rate_100"] == [int(r["step"]) for r in rows]  # each episode once
    assert all(steps == sorted(set(steps)) for steps in tb.values())


def test_generator_states_round_trip_through_json():
    import random

    model = FastTD3("MlpPolicy", _Toy.env(), policy_kwargs={"net_arch": [8]}, seed=4, device="cpu")

    def draw():
        return (random.random(), np.random.rand(3).tolist(), th.rand(3).tolist(), model.action_space.sample().tolist())

    saved = json.loads(json.dumps(rng_state(model)))
    expected = draw()
    assert draw() != expected
    set_rng_state(model, saved)
    assert draw() == expected


def _run_cmd(out, *extra):
    return [sys.executable, "-m", "uavnav_mj.train", "--steps", "600", "--learning-starts", "200",
            "--checkpoint-every", "100", "--out", str(out), "--no-progress", *extra]


def _wait_for_checkpoint(out, proc=None, timeout=60.0):
    deadline = time.monotonic() + timeout
    while not (out / "checkpoint" / "state.json").is_file():
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"the run ended (status {proc.returncode}) before its first checkpoint: "
                                 f"{proc.communicate()[1][-2000:]}")
        if time.monotonic() > deadline:
            raise AssertionError(f"no checkpoint in {out} after {timeout} s")
        time.sleep(0.01)


@pytest.mark.parametrize("group", [False, True], ids=["learner", "process-group"])
def test_sigterm_saves_a_checkpoint_exits_cleanly_and_resume_completes(tmp_path, group):
    # group: the signal reaches the collector process too, as Ctrl-C in a terminal or `kill -- -PGID` does; the
    # collector leaves the stopping to the learner, which still saves its checkpoint
    out = tmp_path / "run"
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "osmesa")}
    proc = subprocess.Popen(_run_cmd(out), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            start_new_session=group)
    try:
        _wait_for_checkpoint(out, proc)  # the first periodic checkpoint, at step 100 of 600
        if group:
            os.killpg(proc.pid, signal.SIGTERM)
        else:
            proc.send_signal(signal.SIGTERM)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 143, (proc.returncode, stderr)
    assert "Traceback" not in stderr and stdout == ""
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("SIGTERM: stopped at step "), stderr
    assert f"checkpoint saved to {out / 'checkpoint'}" in lines[0] and "--resume" in lines[0]
    state = json.loads((out / "checkpoint" / "state.json").read_text())
    assert state["reason"] == "interrupted" and 100 <= state["num_timesteps"] < 600
    assert f"step {state['num_timesteps']:,} of 600" in lines[0]
    assert not (out / "metadata.json").exists()

    done = subprocess.run(_run_cmd(out, "--resume"), capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"policy written to {out / 'policy'}"
    meta = json.loads((out / "metadata.json").read_text())
    assert meta["num_timesteps"] == 600 and meta["resumed"] is True
    rows = _episode_log(out)
    assert [int(r["episode"]) for r in rows] == list(range(1, len(rows) + 1))
    assert meta["training"]["episodes"] == len(rows)


def test_sigint_in_main_checkpoints_returns_130_and_restores_the_handlers(tmp_path, capsys):
    out = tmp_path / "run"
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    running = threading.Event()

    def interrupt():
        _wait_for_checkpoint(out)
        if running.is_set():
            os.kill(os.getpid(), signal.SIGINT)

    running.set()
    sender = threading.Thread(target=interrupt, daemon=True)
    sender.start()
    try:  # 100,000 steps: the run is far from done when the signal comes
        code = main(["--steps", "100000", "--checkpoint-every", "50", "--out", str(out), "--no-progress"])
    finally:
        running.clear()
        sender.join(timeout=60)
    assert code == 130
    err = capsys.readouterr().err.strip()
    assert err.startswith("SIGINT: stopped at step ") and f"checkpoint saved to {out / 'checkpoint'}" in err
    assert "\n" not in err
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before
    state = json.loads((out / "checkpoint" / "state.json").read_text())
    assert state["reason"] == "interrupted" and 50 <= state["num_timesteps"] < 100_000


def test_cli_user_errors_are_one_line(tmp_path, capsys):
    def error(argv):
        with pytest.raises(SystemExit) as exc:
            main([*argv, "--no-progress"])
        assert exc.value.code == 2
        return capsys.readouterr().err.strip().splitlines()[-1]

    assert "no checkpoint at" in error(["--steps", "10", "--out", str(tmp_path / "none"), "--resume"])
    assert "steps must be an integer >= 1, got 0" in error(["--steps", "0", "--out", str(tmp_path / "x")])
    assert "got (256, 0)" in error(["--net-arch", "256", "0", "--out", str(tmp_path / "x")])
    assert "invalid int value: 'wide'" in error(["--net-arch", "wide", "--out", str(tmp_path / "x")])
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "episodes.csv").write_text("step\n")
    assert "already holds a run; pass --resume" in error(["--steps", "10", "--out", str(tmp_path / "old")])


def test_shipped_policies_load_fit_their_world_and_fly():
    """Every policy in assets/policies loads without unpickling, fits the environment it was trained
    in, and flies one seeded episode of it deterministically (same actions twice)."""
    from uavnav_mj.policies.policy import DEFAULT_POLICY, EnsemblePolicy, shipped_policies
    from uavnav_mj.task.env import UavNavEnv
    from uavnav_mj.worlds.catalog import WORLDS

    names = shipped_policies()
    assert DEFAULT_POLICY in names
    assert {"mptd3-pbrs-random", "mptd3-pbrs-fixed", "mptd3-baseline-random", "mptd3-corners-ensemble",
            "mptd3-corners-ego"} <= set(names)
    assert isinstance(Policy.load("mptd3-corners-ensemble"), EnsemblePolicy)  # round 20's mean of three runs
    through = Policy.load("mptd3-corners-intervention")  # round 21's: trained through lidar-cbf, its intervention paid
    assert isinstance(through, EnsemblePolicy) and len(through.members) == 3
    for member in through.members:
        cfg = member.metadata["train_config"]
        assert (cfg["reward"], cfg["filter"], cfg["filter_hz"], cfg["world"]) == (
            "pbrs-intervention", "lidar-cbf", 10.0, "TrainCorners")
    for name in names:
        policy = Policy.load(name)
        for member in policy.members if isinstance(policy, EnsemblePolicy) else [policy]:
            meta = member.metadata
            assert meta["num_timesteps"] == meta["train_config"]["steps"] >= 600_000, name  # finished runs
        meta = policy.metadata
        world = meta["env_config"]["world"]["name"]
        env = UavNavEnv(WORLDS[world], **policy.env_options())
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


def test_the_filter_in_the_loop_is_named_checked_and_flies_every_call(tmp_path):
    """``--filter METHOD --filter-hz HZ``: the run's name and metadata say so; bad values are refused
    by name; a recording filter in the loop is called filter_hz / decision_hz times a decision."""
    from uavnav_mj.policies.methods import register_method, unregister_method

    cfg = TrainConfig(world="TrainCorners", filter="lidar-cbf", filter_hz=10.0)
    assert cfg.name == "mptd3-pbrs-corners-filter-lidar-cbf-10hz"
    assert env_kwargs(cfg)["filter_hz"] == 10.0 and "filter" not in env_kwargs(cfg)
    for kwargs, needle in (({"filter": "rl-1hz"}, "filter='rl-1hz' must be a method with a velocity filter"),
                           ({"filter": "nope"}, "method='nope'"), ({"filter_hz": 10.0}, "needs a filter"),
                           ({"filter": "lidar-cbf", "filter_hz": 15.5}, "filter_hz=15.5")):
        with pytest.raises(ValueError, match=needle):
            TrainConfig(**kwargs)
    calls = []

    class Count:
        def reset(self):
            pass

        def __call__(self, inp):
            calls.append(inp.period)
            return inp.v_des

    register_method("count-test", lambda solver: Count(), "counts its calls")
    try:
        cfg = TrainConfig(steps=150, learning_starts=100, checkpoint_every=1000, net_arch=(16, 16), temp_size=20,
                          action="speed", filter="count-test", filter_hz=5.0, collector="inline")
        policy = Policy.load(train(cfg, tmp_path / "run", progress=False))
    finally:
        unregister_method("count-test")
    assert policy.metadata["train_config"]["filter"] == "count-test"
    assert policy.metadata["env_config"]["filter_hz"] == 5.0
    episodes = len(_episode_log(tmp_path / "run"))
    steps = policy.metadata["num_timesteps"]
    assert 5 * steps - 4 * episodes <= len(calls) <= 5 * steps  # an episode can end mid-decision
    assert all(period == pytest.approx(0.2) for period in calls)


def test_the_intervention_reward_needs_a_filter_in_the_loop():
    from uavnav_mj.train.trainer import TrainConfig

    with pytest.raises(ValueError, match="pbrs-intervention.*--filter METHOD"):
        TrainConfig(world="TrainCorners", reward="pbrs-intervention")
    assert TrainConfig(world="TrainCorners", reward="pbrs-intervention", filter="lidar-cbf",
                       filter_hz=10.0).name == "mptd3-pbrs-intervention-corners-filter-lidar-cbf-10hz"
