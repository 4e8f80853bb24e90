"""RLlib as a client of the environments: PPO trains on ``uavnav_mj/Train-v0`` for two iterations,
the environment made from its Gymnasium id alone inside Ray's (remote) env runners.

``ray[rllib]==2.60.0`` pins gymnasium 1.2.2, so this runs in the second virtual environment that
``scripts/setup_rllib.sh`` builds (``.venv-rllib``: the core install, torch's CPU build and
``ray[rllib]``); ``.ci/run`` runs it there. In the main environment, without RLlib, it is skipped."""

from __future__ import annotations

import os

os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"  # before Ray is imported: every node on 127.0.0.1

import math  # noqa: E402

import pytest  # noqa: E402

pytest.importorskip("ray.rllib", reason="RLlib lives in .venv-rllib (scripts/setup_rllib.sh)")
pytest.importorskip("torch")


def _rllib_environment() -> str | None:
    """Why this is not RLlib's environment (``None`` where it is): Ray ships RLlib's code with every
    install, but ``ray[rllib]`` pins the Gymnasium it supports, and the main .venv has another."""
    from importlib.metadata import requires, version

    pins = [r.split(";")[0].strip() for r in requires("ray") or []
            if r.startswith("gymnasium==") and 'extra == "rllib"' in r]
    want = pins[0].split("==")[1] if pins else None
    have = version("gymnasium")
    return None if want in (None, have) else f"gymnasium {have} here, ray[rllib] pins {want}: run it in .venv-rllib"


if _rllib_environment() is not None:
    pytest.skip(_rllib_environment(), allow_module_level=True)

# RLlib and its dependencies warn a lot (deprecations of their own APIs); this test is about whether
# our environment trains inside RLlib, not about RLlib's warnings
pytestmark = [pytest.mark.filterwarnings("ignore::DeprecationWarning"),
              pytest.mark.filterwarnings("ignore::PendingDeprecationWarning"),
              pytest.mark.filterwarnings("ignore::FutureWarning"),
              pytest.mark.filterwarnings("ignore::UserWarning"),
              pytest.mark.filterwarnings("ignore::ResourceWarning")]

ENV_ID = "uavnav_mj:uavnav_mj/Train-v0"
"""Gymnasium's ``module:id`` form: ``gym.make`` imports ``uavnav_mj`` (which registers the ids) in
whatever process makes the environment, so the env runners need nothing else."""
BATCH = 200


def test_ppo_trains_on_train_v0_from_the_gymnasium_id_in_remote_env_runners():
    import ray
    from ray.rllib.algorithms.ppo import PPOConfig

    from uavnav_mj.scaleout.ray_executor import RayExecutor

    executor = RayExecutor(num_cpus=2)  # a local instance on 127.0.0.1, stopped below
    executor.start()
    algo = None
    try:
        assert [n["NodeManagerAddress"] for n in ray.nodes()] == ["127.0.0.1"]
        config = (PPOConfig()
                  .environment(ENV_ID)
                  .framework("torch")
                  .env_runners(num_env_runners=1, num_envs_per_env_runner=1, rollout_fragment_length=BATCH,
                               num_cpus_per_env_runner=1)
                  .learners(num_learners=0)
                  .training(train_batch_size_per_learner=BATCH, minibatch_size=50, num_epochs=2, lr=3e-4)
                  .rl_module(model_config={"fcnet_hiddens": [32, 32]})
                  .debugging(seed=0))
        algo = config.build_algo()
        assert algo.env_runner_group.num_remote_env_runners() == 1
        # the remote runner made our environment from the id: the 18-dim observation, the 2-dim action
        spaces = algo.env_runner_group.foreach_env_runner(
            lambda r: (type(r.env.unwrapped.envs[0].unwrapped).__module__, r.env.single_observation_space.shape,
                       r.env.single_action_space.shape), local_env_runner=False)
        assert spaces == [("uavnav_mj.task.env", (18,), (2,))]
        sampled = []
        for _ in range(2):
            result = algo.train()
            sampled.append(result["env_runners"]["num_env_steps_sampled_lifetime"])
            learner = result["learners"]["default_policy"]
            assert math.isfinite(learner["total_loss"]) and math.isfinite(learner["vf_loss"])
        assert sampled[0] >= BATCH and sampled[1] >= 2 * BATCH
        import numpy as np
        import torch

        module = algo.get_module()
        obs = torch.as_tensor(np.zeros((1, 18), dtype=np.float32))
        out = module.forward_inference({"obs": obs})
        assert out["action_dist_inputs"].shape == (1, 4)  # mean and log-std of the two action components
    finally:
        if algo is not None:
            algo.stop()
        executor.stop()
