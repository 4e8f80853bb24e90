"""The paired mission-time ratio: seeds both reached, ratio of sums, a method from a second JSON."""

import argparse
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

_SCRIPT = Path(__file__).parents[1] / "scripts" / "time_ratio.py"
_SPEC = importlib.util.spec_from_file_location("time_ratio", _SCRIPT)
time_ratio = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(time_ratio)


def _ep(method, seed, time, outcome="success", world="W"):
    return {"world": world, "method": method, "seed": seed, "mission_time": time, "outcome": outcome}


def test_ratio_pairs_the_seeds_both_reached_and_divides_the_sums():
    episodes = [_ep("a", 1, 10.0), _ep("a", 2, 30.0), _ep("a", 3, 99.0, "collision"),
                _ep("b", 1, 20.0), _ep("b", 2, 20.0), _ep("b", 3, 5.0), _ep("b", 4, 7.0)]
    r = time_ratio.ratios(episodes, "a", "b")["W"]
    assert r["seeds"] == 2 and r["ratio"] == pytest.approx(40.0 / 40.0)
    assert (r["mean_a"], r["mean_b"]) == (20.0, 20.0)
    assert r["ci95"] == pytest.approx((0.5, 1.5))  # resamples of the pairs (10, 20) and (30, 20)
    assert r["a_faster"] == 0.5 and r["median_episode_ratio"] == pytest.approx((0.5 + 1.5) / 2)


def test_ratio_takes_the_second_side_from_another_json():
    mine = [_ep("m", s, 9.0) for s in range(20)] + [_ep("m", 0, 1.0, world="V")]
    control = [_ep("m", s, 10.0) for s in range(20)]
    out = time_ratio.ratios(mine, "m", "m", control)
    assert list(out) == ["W"]  # V has no control episodes
    assert out["W"]["ratio"] == pytest.approx(0.9) and out["W"]["ci95"] == pytest.approx((0.9, 0.9))


def test_pair_arguments_name_a_method_or_a_method_in_a_file():
    assert time_ratio.parse_pair("a:b@x.json") == (("a", None), ("b", Path("x.json")))
    for bad in ("a", "a:", "a:@x.json", "@x.json:b"):
        with pytest.raises(argparse.ArgumentTypeError, match="expected"):
            time_ratio.parse_pair(bad)


def test_the_script_pairs_across_files_and_refuses_an_empty_pairing(tmp_path):
    mine, control = tmp_path / "mine.json", tmp_path / "control.json"
    mine.write_text(json.dumps({"episodes": [_ep("m", s, 9.0) for s in range(5)]}))
    control.write_text(json.dumps({"episodes": [_ep("m", s, 10.0) for s in range(5)]
                                   + [_ep("c", 100 + s, 10.0) for s in range(5)]}))

    def run(pair):
        return subprocess.run([sys.executable, str(_SCRIPT), "--json", str(mine), "--pair", pair],
                              capture_output=True, text=True)

    done = run(f"m:m@{control}")
    assert done.returncode == 0 and "m / m@control.json: 9.0 / 10.0 s = 0.900 (0.900-0.900) over 5" in done.stdout
    empty = run(f"m:c@{control}")
    assert empty.returncode == 2 and "nothing to pair" in empty.stderr and "Traceback" not in empty.stderr


def test_straight_line_divides_summed_times_by_summed_distances_over_v_max_for_successes_only():
    def ep(method, seed, time, distance, outcome="success"):
        return {**_ep(method, seed, time, outcome), "start_distance": distance}

    episodes = [ep("g", 1, 30.0, 100.0), ep("g", 2, 10.0, 50.0), ep("g", 3, 1.0, 500.0, "collision"),
                ep("o", 1, 99.0, 10.0)]
    r = time_ratio.over_straight_line(episodes, "g", v_max=5.0)["W"]
    assert r["seeds"] == 2 and r["ratio"] == pytest.approx(40.0 / 30.0)  # (30 + 10) s over (100 + 50) m / 5 m/s
    assert r["ci95"] == pytest.approx((1.0, 1.5))  # resamples of the episodes 30 s / 20 s and 10 s / 10 s
    assert time_ratio.over_straight_line(episodes, "g")["W"]["ratio"] == pytest.approx(r["ratio"])  # v_max 5 m/s
    assert time_ratio.over_straight_line([ep("g", 1, 5.0, 1.0, "timeout")], "g") == {}


def test_the_script_reads_a_folder_of_chunks_as_one_run_and_names_a_missing_path(tmp_path):
    chunks, control = tmp_path / "chunks", tmp_path / "control.json"
    chunks.mkdir()
    for first in (0, 5):  # two chunks of an acceptance run, seeds 0-4 and 5-9
        (chunks / f"W-m-{first}.json").write_text(json.dumps({"episodes": [_ep("m", s, 8.0) for s in
                                                                            range(first, first + 5)]}))
    control.write_text(json.dumps({"episodes": [_ep("g", s, 10.0) for s in range(10)]}))

    def run(*args):
        return subprocess.run([sys.executable, str(_SCRIPT), *args], capture_output=True, text=True)

    done = run("--json", str(chunks), "--pair", f"m:g@{control}")
    assert done.returncode == 0 and "m / g@control.json: 8.0 / 10.0 s = 0.800 (0.800-0.800) over 10" in done.stdout
    missing = run("--json", str(tmp_path / "nowhere"), "--straight-line", "m")
    assert missing.returncode == 2 and "nowhere: no such file, nor a folder" in missing.stderr
    assert "Traceback" not in missing.stderr
