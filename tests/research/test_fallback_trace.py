"""The fallback trace: one record per decision with no admissible command, the episode unchanged."""

import subprocess
import sys

from helpers import load_script

from uavnav_mj.eval import make_env
from uavnav_mj.policies.methods import run_episode

fallback = load_script("research/fallback_trace")


def test_every_unsafe_decision_is_recorded_and_the_episode_is_the_benchmarks():
    records, row = fallback.trace("DenseStatic", "goal-cbf-tracked", 5000)  # tuning seed: 7 unsafe decisions
    plain = run_episode(make_env("DenseStatic", "goal-cbf-tracked"), None, 5000)
    assert (row["outcome"], row["mission_time"], row["min_clearance"], row["shield_unsafe"]) == \
        (plain["outcome"], plain["mission_time"], plain["min_clearance"], plain["shield_unsafe"])
    assert len(records) == row["shield_unsafe"] > 0
    for r in records:
        assert r["set_margin"] < 0.0 and r["pairs"] == 102 * 10 and 0 <= r["pairs_missing_likely"] <= r["pairs"]
        assert 1 <= r["decision"] <= row["decisions"]


def test_a_method_without_a_shield_is_named():
    out = subprocess.run([sys.executable, str(fallback.__file__), "--world", "DenseStatic", "--method", "clf-qp",
                          "--policy", "mptd3-pbrs-random", "--seed", "5000"], capture_output=True, text=True)
    assert out.returncode == 2 and "holds no shield" in out.stderr and "Traceback" not in out.stderr
