"""scripts/research/rotation_probe.py: a policy that reads the world frame acts otherwise in a turned
situation, an ego policy cannot; the command line refuses what it cannot probe in one line."""

import json
import subprocess
import sys

import numpy as np
from helpers import load_script

from uavnav_mj.core.config import EnvConfig
from uavnav_mj.policies.policy import Policy, config_to_dict
from uavnav_mj.worlds.catalog import WORLDS

rotation_probe = load_script("research/rotation_probe")
_SCRIPT = rotation_probe.__file__


def _policy(observation: str) -> Policy:
    rng = np.random.default_rng(0)
    shapes = [(18, 16), (16, 16), (16, 2)]
    env = EnvConfig(world=WORLDS["DenseStatic"], observation=observation, action="speed")
    return Policy([rng.normal(scale=0.5, size=s) for s in shapes], [rng.normal(scale=0.1, size=s[1]) for s in shapes],
                  {"name": f"toy-{observation}", "env_config": config_to_dict(env)})


def test_a_world_frame_policy_changes_its_action_and_an_ego_one_cannot():
    metric = rotation_probe.probe(_policy("metric"), "DenseStatic", episodes=1, seed=5000)
    ego = rotation_probe.probe(_policy("ego"), "DenseStatic", episodes=1, seed=5000)
    assert metric["observation"] == "metric" and ego["observation"] == "ego" and metric["decisions"] >= 1
    assert all(t["mean_abs_dlambda_th"] > 0.01 for t in metric["turns"].values())
    assert all(t["mean_abs_dlambda_v"] == t["mean_abs_dlambda_th"] == 0.0 for t in ego["turns"].values())


def test_the_command_line_writes_json_and_refuses_the_paper_observation(tmp_path):
    out = tmp_path / "probe.json"
    done = subprocess.run([sys.executable, str(_SCRIPT), "--world", "DenseStatic", "--episodes", "1", "--json",
                           str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert set(json.loads(out.read_text())["turns"]) == {"90", "180", "270"}
    paper = subprocess.run([sys.executable, str(_SCRIPT), "--policy", "mptd3-pbrs-random", "--world", "DenseStatic",
                            "--episodes", "1"], capture_output=True, text=True)
    assert paper.returncode == 2 and "Traceback" not in paper.stderr
    assert "turned: observation='paper'" in paper.stderr.strip().splitlines()[-1]
