"""The fit-cap probe: the benchmark's episode with only the filter's fit cap changed; tuning seeds only."""

import subprocess
import sys

from helpers import load_script

from uavnav_mj.eval import make_env
from uavnav_mj.policies.methods import run_episode

probe = load_script("research/fit_cap_probe")


def test_the_shipped_cap_flies_the_benchmarks_episode_and_the_cap_reaches_the_filter():
    row = probe.fly("DenseStatic", "goal-cbf", None, 5000, None)
    plain = run_episode(make_env("DenseStatic", "goal-cbf"), None, 5000)
    assert (row["outcome"], row["mission_time"], row["min_clearance"]) == \
        (plain["outcome"], plain["mission_time"], plain["min_clearance"])
    tiny = probe.fly("DenseStatic", "goal-cbf", None, 5000, 0.5)  # no dense-world cylinder fits under 0.5 m
    assert (tiny["mission_time"], tiny["min_clearance"]) != (row["mission_time"], row["min_clearance"])


def test_a_seed_outside_the_tuning_seeds_is_refused_by_name():
    out = subprocess.run([sys.executable, str(probe.__file__), "--world", "DenseStatic", "--method", "goal-cbf",
                          "--seed", "130000", "--cap", "50"], capture_output=True, text=True)
    assert out.returncode == 2 and "outside the tuning seeds" in out.stderr and "Traceback" not in out.stderr
