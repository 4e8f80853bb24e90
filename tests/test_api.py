"""The public API at the top level, the tags of worlds and methods, and the names kept from before 1.0."""

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import uavnav_mj
from uavnav_mj.policies import methods
from uavnav_mj.policies.policy import POLICY_ALIASES, Policy, shipped_policies
from uavnav_mj.worlds.catalog import TAGS, WORLD_TAGS, WORLDS, world_names


def test_every_name_in_all_resolves_to_the_object_of_its_module():
    from uavnav_mj.eval.api import benchmark
    from uavnav_mj.policies.methods import register_method
    from uavnav_mj.safety.cbf import SafetyFilter
    from uavnav_mj.task.env import UavNavEnv

    for name in uavnav_mj.__all__:
        assert getattr(uavnav_mj, name) is not None, name
        assert getattr(uavnav_mj, name).__doc__ or name.isupper() or name == "__version__", name
    assert uavnav_mj.benchmark is benchmark and uavnav_mj.SafetyFilter is SafetyFilter
    assert uavnav_mj.UavNavEnv is UavNavEnv and uavnav_mj.register_method is register_method
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        uavnav_mj.nope  # noqa: B018


def test_importing_the_package_loads_neither_mujoco_nor_the_filters():
    code = ("import sys, uavnav_mj, gymnasium\n"
            "assert 'uavnav_mj/DenseStatic-v0' in gymnasium.registry\n"
            "heavy = ('mujoco', 'torch', 'uavnav_mj.safety.cbf', 'uavnav_mj.task.env')\n"
            "print(sorted(m for m in heavy if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_world_tags_cover_every_world_and_the_benchmark_is_train_and_the_dense_worlds():
    assert uavnav_mj.TAGS == TAGS == methods.TAGS
    assert set(WORLD_TAGS) == set(WORLDS) and all(set(t) <= set(TAGS) and t for t in WORLD_TAGS.values())
    assert uavnav_mj.world_ids("benchmark") == ("uavnav_mj/Train-v0", "uavnav_mj/DenseStatic-v0",
                                                "uavnav_mj/DenseDynamic-v0")
    assert world_names("ours") == ("TrainCorners",)
    assert len(world_names("experimental")) == 9 and len(uavnav_mj.world_ids()) == len(WORLDS) == 14
    for env_id in uavnav_mj.world_ids("experimental"):  # kept registered, as Gymnasium keeps old versions
        assert env_id in gym.registry
    with pytest.raises(ValueError, match="tag 'fast' is not one of"):
        uavnav_mj.world_ids("fast")


def test_method_tags_the_default_run_and_the_experimental_methods():
    assert set(methods.method_names("benchmark")) == set(methods.DEFAULT_METHODS)
    assert set(methods.method_names("paper")) == set(methods.PAPER_METHODS)
    assert set(methods.method_names("experimental")) == {
        "lidar-cbf-v1", "path-cbf", "rl-1hz-lidar-cbf", "rl-2hz", "intervention-lidar-cbf-tracked-r6",
        "ensemble-lidar-cbf-tracked-r6"}
    for name in methods.METHODS:  # every built-in method is tagged, and none is both experimental and default
        tags = methods.method(name).tags
        assert tags and not ({"experimental", "benchmark"} <= set(tags)), (name, tags)
    with pytest.raises(ValueError, match="tags="):
        methods.register_method("tag-test", lambda solver: None, "s", tags=("fast",))
    with pytest.raises(ValueError, match="experimental method is neither"):
        methods.register_method("tag-test", lambda solver: None, "s", default=True, tags=("experimental",))
    assert "tag-test" not in methods.method_names()


def test_old_method_and_policy_names_still_resolve():
    for old, new in methods.METHOD_ALIASES.items():
        assert methods.method(old) is methods.method(new)
        assert old not in methods.method_names()
    assert methods.method("ours-lidar-cbf").policy == methods.OURS_POLICY == "mptd3-corners-ensemble"
    for old, new in POLICY_ALIASES.items():
        assert new in shipped_policies() and old not in shipped_policies()
        assert Policy.load(old).digest() == Policy.load(new).digest() and Policy.load(old).name == new
    with pytest.raises(ValueError, match="old name of 'ensemble-lidar-cbf'"):
        methods.register_method("ours-lidar-cbf", lambda solver: None, "s")


def test_the_readme_snippet_runs():
    """The few lines a newcomer copies: their own policy through a filter, from the top-level API."""
    def straight_ahead(obs):
        return np.array([1.0, 0.0])

    res = uavnav_mj.benchmark(policy=straight_ahead, filter="lidar-cbf", worlds=["DenseStatic"], episodes=1)
    assert len(res.rows) == 1 and res.summaries[0]["method"] == "lidar-cbf" and not res.interrupted
    assert res.rows[0]["outcome"] in ("success", "collision", "out_of_bounds", "timeout")
