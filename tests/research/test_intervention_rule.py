"""Round 21's rule: one seed faster than the shipped ensemble both ways, success not lower, raw floor met."""

from helpers import load_script

rule = load_script("research/intervention_rule")

N = 40


def _episodes(method_scales, failures=0, world="TrainCorners", seed0=6000):
    return [{"world": world, "method": method, "seed": seed0 + s,
             "outcome": "collision" if s < failures else "success", "mission_time": scale * (50.0 + s)}
            for method, scale in method_scales.items() for s in range(N)]


CONTROL = _episodes({"lidar-cbf": 1.0, "goal-cbf": 0.9})


def _seed(trained, at_10hz=None, failures=0):
    return _episodes({"rl-1hz-lidar-cbf": trained, "lidar-cbf": trained if at_10hz is None else at_10hz}, failures)


def test_faster_both_ways_with_the_floor_met_is_worth_three_seeds():
    v = rule.verdict(_seed(0.9, 0.8), CONTROL, (485, 500))
    assert v["a"] and v["b"] and v["c"] and v["worth_three_seeds"]
    assert v["ratios"]["lidar-cbf"]["ratio"] == 0.8


def test_each_condition_alone_can_refuse():
    assert not rule.verdict(_seed(0.9, 1.0), CONTROL, (495, 500))["a"]  # level at 10 Hz: not below 1
    assert not rule.verdict(_seed(0.9), CONTROL, (484, 500))["worth_three_seeds"]  # raw 96.8 % < 97 %
    lower = rule.verdict(_seed(0.9, failures=15), CONTROL, (495, 500))  # 50 of 80 against 40 of 40
    assert not lower["b"] and not lower["worth_three_seeds"]
    assert rule.verdict(_seed(0.9, failures=1), CONTROL, (495, 500))["b"]  # 78 of 80: the intervals overlap


def test_no_episode_through_the_filter_is_an_error_not_a_verdict():
    import pytest

    with pytest.raises(ValueError, match="no TrainCorners episode"):
        rule.verdict(_episodes({"rl-1hz": 1.0}), CONTROL, (495, 500))


def _write(directory, name, episodes):
    import json

    (directory / name).write_text(json.dumps({"episodes": episodes}))


def _raw(k, n):
    return [{"world": "Train", "method": "rl-1hz", "seed": 5000 + i, "outcome": "success" if i < k else "collision",
             "mission_time": 1.0} for i in range(n)]


def test_the_script_prints_each_stage_verdict_from_its_own_files(tmp_path):
    import subprocess
    import sys

    _write(tmp_path, "ensemble-corners-6000.json", CONTROL)
    _write(tmp_path, "intervention-seed3-corners-6000.json", _seed(0.9))
    _write(tmp_path, "intervention-seed3.json", _raw(495, 500))
    run = [sys.executable, rule.__file__, "--dir", str(tmp_path)]
    out = subprocess.run(run, capture_output=True, text=True)
    assert out.returncode == 0 and "verdict: worth three seeds" in out.stdout
    missing = subprocess.run(run + ["--ensemble"], capture_output=True, text=True)
    assert missing.returncode == 2 and "ours_report.sh intervention-ensemble" in missing.stderr
    _write(tmp_path, "ensemble-corners-6200.json", CONTROL)
    _write(tmp_path, "intervention-ensemble-corners-6200.json", _seed(1.0, 0.9))  # level as trained
    _write(tmp_path, "intervention-ensemble.json", _raw(495, 500))
    stage2 = subprocess.run(run + ["--ensemble"], capture_output=True, text=True)
    assert stage2.returncode == 0 and "verdict: not adopted" in stage2.stdout and "(a) False" in stage2.stdout


def _round6(new_scale, old_scale=1.0, new_collisions=0, old_collisions=0, four_scale=None):
    """Round 6's rows by condition: both policies through both filters on the same seeds of both worlds."""
    by = {}
    for cond in rule.CONDITIONS:
        scale = four_scale if cond == "all-four" and four_scale is not None else new_scale
        rows = []
        for world in rule.DENSE:
            for name, sc, k in (("intervention-lidar-cbf-tracked", scale, new_collisions),
                                ("ensemble-lidar-cbf-tracked", old_scale, old_collisions),
                                ("intervention-lidar-cbf", scale, 0), ("ensemble-lidar-cbf", old_scale, 0)):
                rows += [{"world": world, "method": name, "seed": 130000 + s,
                          "outcome": "collision" if cond == "nominal" and s < k else "success",
                          "mission_time": sc * (30.0 + s % 7)} for s in range(N)]
        by[cond] = rows
    return by


def test_round_6_moves_the_headline_only_when_faster_and_no_less_safe():
    v = rule.acceptance_verdict(_round6(0.9))
    assert v["a"] and v["b"] and v["c"] and v["adopted"]
    assert not rule.acceptance_verdict(_round6(1.0))["a"]  # level: not below 1
    assert not rule.acceptance_verdict(_round6(0.9, four_scale=1.1))["c"]  # slower under all four faults
    assert rule.acceptance_verdict(_round6(0.9, four_scale=1.0))["c"]  # level there is enough
    worse = rule.acceptance_verdict(_round6(0.9, new_collisions=30))  # 60 of 480 against none
    assert not worse["b"] and not worse["adopted"]
    assert rule.acceptance_verdict(_round6(0.9, new_collisions=1))["b"]  # 2 of 480: the intervals overlap


def test_round_6_needs_every_condition():
    import pytest

    by = _round6(0.9)
    del by["latency-1"]
    with pytest.raises(ValueError, match="no rows for latency-1"):
        rule.acceptance_verdict(by)


def test_the_script_prints_round_6s_verdict(tmp_path):
    import subprocess
    import sys

    for cond, rows in _round6(0.9).items():
        _write(tmp_path, f"{cond}.json", rows)
    out = subprocess.run([sys.executable, str(rule.__file__), "--acceptance", str(tmp_path)], capture_output=True,
                         text=True, check=True).stdout
    assert "verdict: the headline's filtered rows fly mptd3-corners-intervention" in out
    assert "reported, round 2's filter, nominal" in out
