"""Round 9's rule: two seeds faster than the control both ways, none slower, success not lower."""

import json
import subprocess
import sys

import pytest
from helpers import load_script

from uavnav_mj.core import resultfiles

filter_rule = load_script("research/filter_rule")
_SCRIPT = filter_rule.__file__

N = 40


def _episodes(method_scales, failures=0, world="TrainCorners", seed0=5500):
    out = []
    for method, scale in method_scales.items():
        for s in range(N):
            outcome = "collision" if s < failures else "success"
            out.append({"world": world, "method": method, "seed": seed0 + s, "outcome": outcome,
                        "mission_time": scale * (50.0 + s)})
    return out


CONTROL = _episodes({"lidar-cbf": 1.0})
RAW_OK = (495, 500)
ALL_OK = dict.fromkeys(range(3), RAW_OK)


def _seed(trained, at_10hz=None, failures=0):
    return _episodes({"rl-1hz-lidar-cbf": trained, "lidar-cbf": trained if at_10hz is None else at_10hz}, failures)


def test_two_faster_seeds_and_none_slower_adopt_and_ship_the_fastest_eligible_at_10hz():
    v = filter_rule.verdict({0: _seed(0.7, 0.9), 1: _seed(0.9, 0.8), 2: _seed(1.0)}, CONTROL, ALL_OK)
    assert v["a"] and v["b"] and v["adopted"] and v["ship"] == 1  # seed 0 is faster as trained, seed 1 at 10 Hz
    v = filter_rule.verdict({0: _seed(0.9), 1: _seed(0.8), 2: _seed(1.0)}, CONTROL,
                            {0: RAW_OK, 1: (480, 500), 2: RAW_OK})
    assert v["ship"] == 0  # seed 1 is faster but below the raw floor of 97 %


def test_the_raw_floor_is_97_percent_inclusive():
    for raw, ship in (((485, 500), 0), ((484, 500), None)):
        v = filter_rule.verdict({0: _seed(0.8), 1: _seed(0.9), 2: _seed(1.0)}, CONTROL,
                                {0: raw, 1: (480, 500), 2: RAW_OK})
        assert v["adopted"] and v["ship"] == ship


def test_a_slower_seed_or_one_faster_seed_does_not_adopt():
    slower = filter_rule.verdict({0: _seed(0.9), 1: _seed(0.9), 2: _seed(0.9, 1.1)}, CONTROL, ALL_OK)
    assert not slower["a"] and slower["ship"] is None
    one = filter_rule.verdict({0: _seed(0.9), 1: _seed(1.0), 2: _seed(0.9, 1.0)}, CONTROL, ALL_OK)
    assert not one["a"] and not one["adopted"]


def test_success_through_the_filter_fails_only_when_lower_with_the_intervals_apart():
    apart = filter_rule.verdict({s: _seed(0.9, failures=10) for s in range(3)}, CONTROL, ALL_OK)
    assert apart["a"] and not apart["b"] and not apart["adopted"] and apart["success"] == (180, 240)
    overlapping = filter_rule.verdict({s: _seed(0.9, failures=1) for s in range(3)}, CONTROL, ALL_OK)
    assert overlapping["b"] and overlapping["adopted"] and overlapping["success"] == (234, 240)


def test_a_seed_with_nothing_paired_is_neither_faster_nor_slower():
    elsewhere = _episodes({"rl-1hz-lidar-cbf": 0.5, "lidar-cbf": 0.5}, seed0=9000)
    v = filter_rule.verdict({0: _seed(0.9), 1: _seed(0.9), 2: elsewhere}, CONTROL, ALL_OK)
    assert v["per_seed"][2]["ratios"]["lidar-cbf"] is None
    assert not v["per_seed"][2]["below"] and not v["per_seed"][2]["above"] and v["adopted"]


def _write(tmp_path, name, episodes):
    (tmp_path / name).write_text(json.dumps({"episodes": episodes}))


def _run(tmp_path, *seeds):
    return subprocess.run([sys.executable, str(_SCRIPT), "--dir", str(tmp_path), "--seeds", *map(str, seeds)],
                          capture_output=True, text=True)


def test_the_script_reads_the_round_files_and_prints_the_verdict(tmp_path):
    raw = {"Train": (495, 5), "TrainCorners": (400, 100)}

    def raw_eps(world):
        k, bad = raw[world]
        return [{"world": world, "method": "rl-1hz", "seed": 5000 + i, "outcome": "collision" if i < bad else "success",
                 "mission_time": 1.0} for i in range(k + bad)]

    _write(tmp_path, "corners-seed0-corners-5500.json", CONTROL + _episodes({"goal-cbf": 0.95}))
    _write(tmp_path, "corners-seed0.json", raw_eps("Train"))
    _write(tmp_path, "corners-seed0-corners.json", raw_eps("TrainCorners"))
    for s, scale in ((0, 0.9), (1, 0.8), (2, 1.0)):
        _write(tmp_path, f"filter-seed{s}-corners-5500.json", _seed(scale))
        _write(tmp_path, f"filter-seed{s}.json", raw_eps("Train"))  # raw success is read in Train-v0
        _write(tmp_path, f"filter-seed{s}-corners.json", raw_eps("TrainCorners"))
    done = _run(tmp_path, 0, 1, 2)
    assert done.returncode == 0, done.stderr
    assert "raw Train-v0 495/500" in done.stdout and "verdict: adopted; ship seed 1" in done.stdout
    for f in tmp_path.glob("*.json"):  # the round's files committed compressed: the same report
        resultfiles.compress(f)
    packed = _run(tmp_path, 0, 1, 2)
    assert packed.returncode == 0 and packed.stdout == done.stdout, packed.stderr
    partial = _run(tmp_path, 0, 1)
    assert partial.returncode == 0 and "partial report" in partial.stdout and "verdict:" not in partial.stdout
    _write(tmp_path, "filter-seed2.json", raw_eps("TrainCorners"))  # no Train-v0 episode in it
    wrong = _run(tmp_path, 0, 1, 2)
    assert wrong.returncode == 2 and "filter-seed2.json: no raw rl-1hz episode in Train" in wrong.stderr
    assert "Traceback" not in wrong.stderr


def test_a_missing_file_names_the_command_that_makes_it(tmp_path):
    r = _run(tmp_path, 0)
    assert r.returncode == 2 and "corners-seed0-corners-5500.json: no such file" in r.stderr
    assert "ours_report.sh filter3" in r.stderr


def test_verdict_refuses_a_seed_without_raw_episodes():
    with pytest.raises(ValueError, match="seed 0: no raw Train-v0 episode"):
        filter_rule.verdict({0: _seed(0.9)}, CONTROL, {0: (0, 0)})
