"""scripts/research/recheck_hindsight.py: which rows it flies again, and that it says when a stored collision does not
reproduce (a file made by older code than today's)."""

import json
import subprocess
import sys

from helpers import load_script

recheck = load_script("research/recheck_hindsight")
_SCRIPT = recheck.__file__

HINDSIGHT = {"hindsight": {"escape": {"manoeuvre": "brake", "seconds_before_impact": 0.5}, "tried": 25}}


def _row(method, seed, outcome="collision", report=HINDSIGHT):
    row = {"world": "DenseStatic", "method": method, "seed": seed, "outcome": outcome, "mission_time": 1.0}
    return row | ({"collision_report": report} if report is not None else {})


def test_only_policy_driven_collisions_with_a_search_are_flown_again(tmp_path):
    rows = [_row("lidar-cbf", 1), _row("ours-lidar-cbf", 2), _row("goal-cbf", 3), _row("oracle-cbf", 4),
            _row("lidar-cbf", 5, report={"hindsight": None}), _row("lidar-cbf", 6, "success", report=None)]
    (tmp_path / "a.json").write_text(json.dumps({"meta": {"policy": "mptd3-pbrs-random"}, "episodes": rows}))
    (tmp_path / "table.json").write_text(json.dumps([1, 2]))  # not a result file: skipped
    found = recheck.collisions([tmp_path])
    assert [(f.name, policy, row["seed"]) for f, policy, row in found] == [("a.json", "mptd3-pbrs-random", 1),
                                                                          ("a.json", "mptd3-pbrs-random", 2),
                                                                          ("a.json", "mptd3-pbrs-random", 4)]


def test_a_collision_the_code_no_longer_makes_is_reported_not_reproduced(tmp_path):
    # seed 1000 of ours through lidar-cbf does not collide at 1.0 s: as a stored row from other code would say
    f = tmp_path / "old.json"
    f.write_text(json.dumps({"meta": {}, "episodes": [_row("ours-lidar-cbf", 1000)]}))
    out = subprocess.run([sys.executable, str(_SCRIPT), str(f)], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert "seed 1000 (old.json): collision at 1.0 s NOT reproduced" in out.stdout
    assert "stored: brake 0.5 s before (25 tried)" in out.stdout


def _run(*args, timeout=60):
    return subprocess.run([sys.executable, str(_SCRIPT), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


def test_bad_input_is_a_one_line_error(tmp_path):
    none = tmp_path / "none.json"
    none.write_text(json.dumps({"meta": {}, "episodes": [_row("goal-cbf", 3)]}))
    nameless = tmp_path / "nameless.json"
    nameless.write_text(json.dumps({"meta": {}, "episodes": [_row("lidar-cbf", 3)]}))
    unknown = tmp_path / "unknown.json"
    unknown.write_text(json.dumps({"meta": {}, "episodes": [_row("path-cbf-m3", 3)]}))
    for args, needle in [((none, tmp_path / "missing.json"), "missing.json: no such file or folder"),
                         ((none,), "no policy-driven collision with a hindsight search in"),
                         ((nameless,), "the file names no policy; give one with --policy"),
                         ((unknown,), "method='path-cbf-m3' is not one of")]:
        out = _run(*args)
        assert out.returncode == 2 and needle in out.stderr, (args, out.stderr)
        assert "Traceback" not in out.stderr
