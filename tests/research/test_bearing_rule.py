"""Round 11's rule: every seed faster than the control through the filter, none worse raw."""

import json
import subprocess
import sys

import pytest
from helpers import load_script

bearing_rule = load_script("research/bearing_rule")
_SCRIPT = bearing_rule.__file__

N = 40


def _episodes(method_scales, failures=0, seed0=5500, world="TrainCorners"):
    return [{"world": world, "method": method, "seed": seed0 + s, "mission_time": scale * (50.0 + s),
             "outcome": "collision" if s < failures else "success"}
            for method, scale in method_scales.items() for s in range(N)]


CONTROL = _episodes({"lidar-cbf": 1.0, "goal-cbf": 0.9})
CORNERS = (374, 500)
OK = {0: (370, 500), 1: (380, 500)}
TRAIN_OK = {0: (495, 500), 1: (490, 500)}


def _verdict(scales, failures=0, raw_corners=OK, raw_train=TRAIN_OK, control=CONTROL):
    filtered = {s: _episodes({"lidar-cbf": scale}, failures) for s, scale in enumerate(scales)}
    return bearing_rule.verdict(filtered, control, raw_corners, raw_train, CORNERS)


def test_both_seeds_faster_and_no_worse_raw_adopt():
    v = _verdict((0.9, 0.8))
    assert v["a"] and v["b"] and v["adopted"]
    assert v["per_seed"][1]["ratio"]["ratio"] == pytest.approx(0.8)
    assert v["per_seed"][0]["goal_ratio"]["ratio"] == pytest.approx(1.0)  # reported: 0.9 against goal-cbf's 0.9


def test_one_seed_not_faster_does_not_adopt():
    v = _verdict((0.9, 1.0))
    assert not v["a"] and not v["adopted"] and not v["per_seed"][1]["faster"]


def test_raw_success_fails_only_apart_below_the_control_or_under_the_floor():
    overlapping = _verdict((0.9, 0.9), raw_corners={0: (355, 500), 1: (380, 500)})
    assert overlapping["b"]
    apart = _verdict((0.9, 0.9), raw_corners={0: (300, 500), 1: (380, 500)})
    assert not apart["b"] and not apart["per_seed"][0]["raw_corners_ok"] and not apart["adopted"]
    for k, ok in ((485, True), (484, False)):  # the floor, 97 %, inclusive
        assert _verdict((0.9, 0.9), raw_train={0: (k, 500), 1: (490, 500)})["b"] is ok


def test_pooled_success_through_the_filter_fails_only_with_the_intervals_apart():
    assert _verdict((0.9, 0.9), failures=1)["a"]
    apart = _verdict((0.9, 0.9), failures=12)
    assert not apart["a"] and apart["success"] == (56, 80)


def test_only_the_rule_seeds_of_the_control_count():
    extra = CONTROL + _episodes({"lidar-cbf": 0.1}, seed0=5600)  # seeds 5600-5639: outside 5500-5599
    v = _verdict((0.9, 0.9), control=extra)
    assert v["control_success"] == (N, N) and v["per_seed"][0]["ratio"]["ratio"] == pytest.approx(0.9)


def test_verdict_refuses_a_seed_without_raw_episodes():
    with pytest.raises(ValueError, match="seed 0: no raw episode"):
        _verdict((0.9, 0.9), raw_train={0: (0, 0), 1: (490, 500)})


def _write(tmp_path, name, episodes):
    (tmp_path / name).write_text(json.dumps({"episodes": episodes}))


def _raw(world, k, n):
    return [{"world": world, "method": "rl-1hz", "seed": 5000 + i, "mission_time": 1.0,
             "outcome": "success" if i < k else "collision"} for i in range(n)]


def _run(tmp_path, *seeds):
    return subprocess.run([sys.executable, str(_SCRIPT), "--dir", str(tmp_path), "--seeds", *map(str, seeds)],
                          capture_output=True, text=True)


def test_the_script_reads_the_round_files_and_prints_the_verdict(tmp_path):
    _write(tmp_path, "corners-seed0-corners-5500.json", CONTROL)
    _write(tmp_path, "corners-seed0-corners.json", _raw("TrainCorners", *CORNERS))
    for s, scale in ((0, 0.9), (1, 0.8)):
        _write(tmp_path, f"bearing-seed{s}-corners-5500.json", _episodes({"lidar-cbf": scale}))
        _write(tmp_path, f"bearing-seed{s}-corners.json", _raw("TrainCorners", 370, 500))
        _write(tmp_path, f"bearing-seed{s}.json", _raw("Train", 495, 500))
    done = _run(tmp_path, 0, 1)
    assert done.returncode == 0, done.stderr
    assert "raw Train-v0 495/500" in done.stdout and "verdict: adopted" in done.stdout
    partial = _run(tmp_path, 0)
    assert partial.returncode == 0 and "partial report" in partial.stdout and "verdict:" not in partial.stdout
    (tmp_path / "bearing-seed1.json").unlink()
    missing = _run(tmp_path, 0, 1)
    assert missing.returncode == 2 and "bearing-seed1.json: no such file" in missing.stderr
    assert "ours_report.sh bearing" in missing.stderr and "Traceback" not in missing.stderr
