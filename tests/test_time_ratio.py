"""scripts/time_ratio.py, the command line of the paired mission-time ratio (``uavnav_mj.eval.reports``,
tested in test_reports.py): its pairs, a method from a second JSON, a folder of chunks read as one run."""

import argparse
import json
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import load_script

time_ratio = load_script("time_ratio")
_SCRIPT = time_ratio.__file__


def _ep(method, seed, time, outcome="success", world="W"):
    return {"world": world, "method": method, "seed": seed, "mission_time": time, "outcome": outcome}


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
