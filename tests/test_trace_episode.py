"""The episode trace: the benchmark's own episode, sampled every N decisions, in ground truth."""

import subprocess
import sys

from helpers import load_script

from uavnav_mj.eval import make_env
from uavnav_mj.policies.methods import run_episode

trace_episode = load_script("trace_episode")
_SCRIPT = trace_episode.__file__


def test_trace_is_the_benchmark_episode_sampled_to_its_end():
    records, row = trace_episode.trace("DenseStatic", "goal-cbf", 1000, every=25)
    plain = run_episode(make_env("DenseStatic", "goal-cbf"), None, 1000)
    assert (row["outcome"], row["mission_time"], row["min_clearance"]) == \
        (plain["outcome"], plain["mission_time"], plain["min_clearance"])  # tracing changes nothing
    decisions = [r["decision"] for r in records]
    assert decisions[:-1] == list(range(0, 25 * (len(decisions) - 1), 25))
    assert decisions[-1] == row["decisions"] and records[-1]["time"] == row["mission_time"]
    # the clearance over every physics step is at most any sampled gap to the nearest cylinder
    assert min(r["gap"] for r in records) >= row["min_clearance"] - 1e-9


def test_bad_arguments_are_named_without_a_traceback():
    def run(*args):
        return subprocess.run([sys.executable, str(_SCRIPT), *args], capture_output=True, text=True)

    no_policy = run("--world", "DenseStatic", "--method", "rl-1hz", "--seed", "1000")
    assert no_policy.returncode == 2 and "--method rl-1hz flies a policy" in no_policy.stderr
    bad = run("--world", "DenseStatic", "--method", "goal-cbf", "--seed", "1000", "--obstacle", "999")
    assert bad.returncode == 2 and "--obstacle 999: the world has cylinders 0-" in bad.stderr
    assert "Traceback" not in no_policy.stderr + bad.stderr


def test_conditions_reach_the_episode_and_bad_ones_are_named():
    """``--sensing-latency`` etc. fly the benchmark's episode under that condition (not the nominal one);
    a bad value is a usage error."""
    conditions = {"range_noise": 0.05, "sensing_latency": 1}
    _, row = trace_episode.trace("DenseStatic", "goal-cbf", 5000, every=50, conditions=conditions)
    plain = run_episode(make_env("DenseStatic", "goal-cbf", conditions=conditions), None, 5000)
    nominal = run_episode(make_env("DenseStatic", "goal-cbf"), None, 5000)
    assert (row["outcome"], row["mission_time"], row["min_clearance"]) == \
        (plain["outcome"], plain["mission_time"], plain["min_clearance"])
    assert row["min_clearance"] != nominal["min_clearance"]  # the faults changed the flight
    bad = subprocess.run([sys.executable, str(_SCRIPT), "--world", "DenseStatic", "--method", "goal-cbf", "--seed",
                          "5000", "--sensing-latency", "-1"], capture_output=True, text=True)
    assert bad.returncode == 2 and "sensing_latency=-1" in bad.stderr and "Traceback" not in bad.stderr
