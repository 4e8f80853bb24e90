"""FastTD3's hand-written update against its autograd update, and what must survive it: SB3 save / load
(resume), the shipped-policy export, the fall-back to autograd, and the batched multi-pool sampling."""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3.common.logger import configure

from uavnav_mj.policies.policy import Policy
from uavnav_mj.train.buffers import MultiPoolReplayBuffer, _Pool
from uavnav_mj.train.td3 import FastTD3

OBS = gym.spaces.Box(-1.0, 1.0, (18,), np.float32)
ACT = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)


class _Spaces(gym.Env):
    """The training environment's spaces; the tests fill the replay buffer themselves."""

    observation_space, action_space = OBS, ACT

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(18, np.float32), {}

    def step(self, action):
        return np.zeros(18, np.float32), 0.0, True, False, {"is_success": True}


def _model(impl: str, buffer: str = "mptd3", arch=(128, 128), seed: int = 3, **kw) -> FastTD3:
    """A FastTD3 whose buffer holds 600 random transitions (the same for the same ``seed``)."""
    if buffer == "mptd3":
        kw["replay_buffer_class"] = MultiPoolReplayBuffer
    kw.setdefault("policy_kwargs", {})["net_arch"] = list(arch)
    model = FastTD3("MlpPolicy", _Spaces(), seed=seed, device="cpu", batch_size=64, update_impl=impl, **kw)
    model.set_logger(configure(None, []))
    rng = np.random.default_rng(0)
    for _ in range(600):
        model.replay_buffer.add(rng.uniform(-1, 1, (1, 18)), rng.uniform(-1, 1, (1, 18)), rng.uniform(-1, 1, (1, 2)),
                                rng.normal(size=1), np.array([rng.random() < 0.05]),
                                [{"is_success": bool(rng.random() < 0.5)}])
    if buffer == "mptd3":
        model.replay_buffer.end_pending_episodes()
        model.replay_buffer.rng = np.random.default_rng(5)
    return model


def _train(model: FastTD3, gradient_steps: int, seed: int = 7) -> None:
    th.manual_seed(seed)
    np.random.seed(seed)  # SB3's own buffers sample from NumPy's global generator
    model.train(gradient_steps=gradient_steps, batch_size=64)


def _assert_same_state(a: FastTD3, b: FastTD3, rtol: float = 1e-5) -> None:
    """Every parameter (online and target) and the Adam moments and steps, to ``rtol`` of each tensor's scale."""
    sa, sb = a.policy.state_dict(), b.policy.state_dict()
    assert list(sa) == list(sb)
    for name in sa:
        scale = sa[name].abs().max().item()
        th.testing.assert_close(sb[name], sa[name], rtol=0, atol=rtol * scale, msg=name)
    for opt_a, opt_b in ((a.actor.optimizer, b.actor.optimizer), (a.critic.optimizer, b.critic.optimizer)):
        for pa, pb in zip(opt_a.param_groups[0]["params"], opt_b.param_groups[0]["params"]):
            # no state yet (the autograd update before a first step) = step 0 and zero moments
            zero = {"step": th.tensor(0.0), "exp_avg": th.zeros_like(pa), "exp_avg_sq": th.zeros_like(pa)}
            st_a, st_b = opt_a.state.get(pa) or zero, opt_b.state.get(pb) or zero
            assert float(st_a["step"]) == float(st_b["step"])
            for key in ("exp_avg", "exp_avg_sq"):
                scale = st_a[key].abs().max().item()
                th.testing.assert_close(st_b[key], st_a[key], rtol=0, atol=rtol * scale + 1e-12)


@pytest.mark.parametrize("buffer", ["mptd3", "sb3"])
@pytest.mark.parametrize("gradient_steps", [1, 2, 5])
def test_manual_update_matches_autograd_update(buffer, gradient_steps):
    """Same initial weights, same batches, same noise: the same parameters, Adam state and logged losses."""
    ref, ours = _model("autograd", buffer), _model("manual", buffer)
    _assert_same_state(ref, ours, rtol=0.0)  # same seed: the same initial weights
    _train(ref, gradient_steps)
    _train(ours, gradient_steps)
    assert ours.manual_update is not None and ref.manual_update is None
    assert ours.updates == ref.updates == gradient_steps
    _assert_same_state(ref, ours)
    for key in ("train/critic_loss", "train/actor_loss", "train/n_updates"):
        if key in ref.logger.name_to_value:
            assert ours.logger.name_to_value[key] == pytest.approx(ref.logger.name_to_value[key], rel=1e-5)
    # the critic learnt something (the comparison above is not one of two untouched networks)
    assert not th.allclose(ref.critic.weights[1], _model("autograd", buffer).critic.weights[1])


@pytest.mark.parametrize("arch, n_critics", [((16,), 2), ((32, 16, 8), 3), ((128, 128), 1)])
def test_manual_update_matches_for_other_depths_and_critic_counts(arch, n_critics):
    kw = {"policy_kwargs": {"n_critics": n_critics}, "policy_delay": 3}
    ref, ours = _model("autograd", arch=arch, **copy.deepcopy(kw)), _model("manual", arch=arch, **copy.deepcopy(kw))
    for _ in range(3):  # several train() calls: the step counts and buffers carry over
        _train(ref, 4)
        _train(ours, 4)
    _assert_same_state(ref, ours, rtol=1e-4)


def test_manual_update_matches_with_n_step_discounts():
    ref, ours = _model("autograd", "sb3", n_steps=3), _model("manual", "sb3", n_steps=3)
    _train(ref, 4)
    _train(ours, 4)
    _assert_same_state(ref, ours)


def test_auto_is_manual_for_the_shipped_networks_and_autograd_otherwise():
    model = _model("auto")
    _train(model, 2)
    assert model.manual_update is not None
    assert len(vars(model.manual_update)) <= 25, sorted(vars(model.manual_update))  # the API issue's bound
    decay = {"policy_kwargs": {"optimizer_kwargs": {"weight_decay": 1e-4}}}
    model = _model("auto", **copy.deepcopy(decay))
    _train(model, 2)
    assert model.manual_update is None and model.updates == 2
    with pytest.raises(ValueError, match="update_impl='manual' cannot run this model: .*weight decay"):
        _train(_model("manual", **copy.deepcopy(decay)), 1)
    with pytest.raises(ValueError, match="update_impl must be one of"):
        FastTD3("MlpPolicy", _Spaces(), update_impl="fast")


def test_switching_to_autograd_and_back_continues_the_same_run():
    """The flat buffers alias the modules' parameters and the optimizers' state: the autograd update
    (optimizer.step()) continues from them, and the manual update from what it left."""
    ref, ours = _model("autograd"), _model("manual")
    for k, impl in enumerate(["manual", "autograd", "manual"]):
        ours.update_impl = impl
        _train(ref, 3, seed=k)
        _train(ours, 3, seed=k)
    _assert_same_state(ref, ours, rtol=1e-4)


def test_save_load_resumes_the_manual_update_exactly(tmp_path):
    """A checkpoint (model zip) written after manual updates loads into a fresh FastTD3 (same parameter
    names and shapes as before), and training on from it is the run that was never interrupted."""
    model = _model("auto")
    _train(model, 4)
    model.save(tmp_path / "model.zip")
    fresh_sd = FastTD3("MlpPolicy", _Spaces(), policy_kwargs={"net_arch": [128, 128]}, device="cpu").policy.state_dict()
    saved_sd = model.policy.state_dict()
    assert {k: v.shape for k, v in saved_sd.items()} == {k: v.shape for k, v in fresh_sd.items()}
    loaded = FastTD3.load(tmp_path / "model.zip", env=_Spaces(), device="cpu")
    loaded.set_logger(configure(None, []))
    loaded.replay_buffer = copy.deepcopy(model.replay_buffer)
    assert loaded.update_impl == "auto" and loaded.manual_update is None
    _assert_same_state(model, loaded, rtol=0.0)
    _train(model, 4, seed=8)
    _train(loaded, 4, seed=8)
    assert loaded.manual_update is not None
    _assert_same_state(model, loaded, rtol=0.0)
    # and set_parameters (SB3's in-place load) on a model that has run manual updates
    back = _model("auto")
    _train(back, 2)
    back.set_parameters(str(tmp_path / "model.zip"), device="cpu")
    _train(back, 1)  # rebuilds its flat buffers from the loaded optimizer state
    assert back.manual_update is not None and back.manual_update.valid(back)


def test_policy_export_after_manual_updates(tmp_path):
    model = _model("auto", arch=(16, 16))
    _train(model, 6)
    assert model.manual_update is not None
    policy = Policy.from_sb3(model, {"name": "x", "env_config": {}})
    obs = np.random.default_rng(1).uniform(-1, 1, (10, 18)).astype(np.float32)
    expected, _ = model.predict(obs, deterministic=True)
    np.testing.assert_allclose(policy(obs), expected, atol=1e-5)
    loaded = Policy.load(policy.save(tmp_path / "p"))
    np.testing.assert_allclose(loaded(obs), expected, atol=1e-5)


def test_sample_rows_many_draws_what_successive_samples_draw():
    model = _model("auto")
    buf = model.replay_buffer
    twin = copy.deepcopy(buf)
    many = buf.sample_rows_many(64, 5)
    one_by_one = np.stack([twin.sample_rows(64) for _ in range(5)])
    np.testing.assert_array_equal(many, one_by_one)
    np.testing.assert_array_equal(buf.sample_rows(64), twin.sample_rows(64))  # the generators agree after
    # a wrapped ring (the oldest row not at index 0) is indexed as before
    pool = _Pool(width=3, capacity=5, initial=5)
    rows = np.arange(21, dtype=np.float32).reshape(7, 3)
    pool.extend(rows[:4])
    pool.extend(rows[4:])
    assert pool.start == 2
    idx = np.array([[0, 4, 1], [3, 3, 2]])
    out = np.empty((2, 3, 3), np.float32)
    pool.take(idx, out=out)
    np.testing.assert_array_equal(out, pool.ordered()[idx])
    np.testing.assert_array_equal(pool.take(idx[0]), pool.ordered()[idx[0]])


@pytest.mark.parametrize("impl", ["manual", "autograd"])
def test_the_update_flushes_subnormal_adam_moments_and_nothing_outside_it(impl):
    # subnormal floats are ~10x slower on x86; Adam moments of dead units decay into them.
    # The flush is the calling thread's (FastTD3's docstring): on one torch thread, as training runs by
    # default. With more, an intra-op thread that an earlier test created outside train() does not
    # flush its share of a tensor (CI saw 666 of 926 left subnormal when the pool came first).
    threads = th.get_num_threads()
    th.set_num_threads(1)
    try:
        fast, ieee = _model(impl), _model(impl, flush_denormals=False)
        for model in (fast, ieee):
            _train(model, 1)
            for st in model.critic.optimizer.state.values():
                st["exp_avg_sq"].fill_(1e-40)  # subnormal: 0.999 * 1e-40 stays subnormal under IEEE arithmetic
            _train(model, 2)
    finally:
        th.set_num_threads(threads)
    tiny = 1.0e-40  # a subnormal's product; both arrays below would be 0 if flushing leaked out of train()
    assert float(th.tensor([tiny]) * 1.0) != 0.0 and float(np.float32(tiny) * np.float32(1.0)) != 0.0

    def subnormal(model):
        return sum(int(((v != 0) & (v.abs() < 1.1754944e-38)).sum())
                   for v in (st["exp_avg_sq"] for st in model.critic.optimizer.state.values()))

    assert subnormal(ieee) > 0 and subnormal(fast) == 0
