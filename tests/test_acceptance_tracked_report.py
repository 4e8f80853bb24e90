"""scripts/acceptance_tracked_report.py on a small synthetic round: the seeds it names from the
round's block, the collisions it counts, and --against beside an earlier round's report."""

import json
import subprocess
import sys

from helpers import load_script

report = load_script("acceptance_tracked_report")
_SCRIPT = report.__file__


def _ep(method, world, seed, outcome="success", time=30.0):
    return {"world": world, "method": method, "seed": seed, "outcome": outcome, "mission_time": time,
            "start_distance": 100.0, "min_clearance": 0.5 if outcome == "success" else -0.01}


def _round(folder, first, collided):
    """Two methods, two worlds, two seeds from ``first``; ``collided``: the (method, world, seed) that collide."""
    folder.mkdir()
    (folder / "commit.txt").write_text("0123456789abcdef0123456789abcdef01234567\n")
    rows = [_ep(m, w, s, "collision" if (m, w, s) in collided else "success")
            for w in ("DenseStatic", "DenseDynamic") for m in ("goal-cbf-tracked", "goal-cbf")
            for s in (first, first + 1)]
    results = [{"world": w, "method": m, "filter_us_p99": 900.0}
               for w in ("DenseStatic", "DenseDynamic") for m in ("goal-cbf-tracked", "goal-cbf")]
    (folder / "nominal.json").write_text(json.dumps({"meta": {}, "results": results, "episodes": rows}))


def test_a_round_names_its_block_counts_collisions_and_sets_them_beside_an_earlier_round(tmp_path):
    _round(tmp_path / "acceptance-3", 100000, {("goal-cbf", "DenseStatic", 100000)})
    _round(tmp_path / "acceptance-4", 110000, {("goal-cbf", "DenseStatic", 110001),
                                                ("goal-cbf", "DenseDynamic", 110000)})
    run = [sys.executable, _SCRIPT, "--dir"]
    subprocess.run(run + [str(tmp_path / "acceptance-3"), "--round", "3"], check=True, capture_output=True)
    out = subprocess.run(run + [str(tmp_path / "acceptance-4"), "--round", "4", "--against", "3"], check=True,
                         capture_output=True, text=True).stdout
    doc = json.loads((tmp_path / "acceptance-4.json").read_text())
    assert doc["seeds"] == [110000, 110001] and doc["block"] == [110000, 119999]
    assert len(doc["collisions"]) == 2
    assert "seeds 110000-110001 of each dense world, commit 0123456" in out
    assert "| nominal | `goal-cbf` | 2/4 (15.0-85.0 %) | 1/4 (4.6-69.9 %) |" in out
    assert "| the conditions both ran | `goal-cbf-tracked` | 0/4 (<= 75.0 %) | 0/4 (<= 75.0 %) |" in out


def test_a_folder_without_a_round_is_named_without_a_traceback(tmp_path):
    (tmp_path / "acceptance-4").mkdir()
    done = subprocess.run([sys.executable, _SCRIPT, "--round", "4", "--dir", str(tmp_path / "acceptance-4")],
                          capture_output=True, text=True)
    assert done.returncode == 2 and "holds no round (no commit.txt)" in done.stderr
    assert "Traceback" not in done.stderr


def test_an_extension_names_its_own_seeds_and_seeds_outside_the_block_are_refused(tmp_path):
    _round(tmp_path / "acceptance-5-ext", 120200, set())
    run = [sys.executable, _SCRIPT, "--round", "5", "--dir"]
    out = subprocess.run(run + [str(tmp_path / "acceptance-5-ext")], check=True, capture_output=True, text=True).stdout
    doc = json.loads((tmp_path / "acceptance-5-ext.json").read_text())
    assert doc["seeds"] == [120200, 120201] and doc["block"] == [120000, 129999]
    assert "seeds 120200-120201 of each dense world" in out
    _round(tmp_path / "elsewhere", 110000, set())
    done = subprocess.run(run + [str(tmp_path / "elsewhere")], capture_output=True, text=True)
    assert done.returncode == 2 and "outside round 5's block 120000-129999" in done.stderr
    assert "Traceback" not in done.stderr


def test_an_extension_on_other_seeds_of_the_block_joins_the_cells(tmp_path):
    _round(tmp_path / "acceptance-7", 140000, {("goal-cbf", "DenseStatic", 140000)})
    _round(tmp_path / "acceptance-7-more", 140400, {("goal-cbf-tracked", "DenseDynamic", 140401)})
    out = subprocess.run([sys.executable, _SCRIPT, "--round", "7", "--dir", str(tmp_path / "acceptance-7"),
                          "--also", str(tmp_path / "acceptance-7-more"), "--name", "acceptance-7-all"],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    doc = json.loads((tmp_path / "acceptance-7-all.json").read_text())
    assert doc["seeds"] == [140000, 140401] and len(doc["commits"]) == 2 and len(doc["collisions"]) == 2
    cell = next(r for r in doc["rows"] if r["method"] == "goal-cbf" and r["world"] == "DenseStatic")
    assert cell["episodes"] == 4 and cell["collision"]["k"] == 1
    twice = subprocess.run([sys.executable, _SCRIPT, "--round", "7", "--dir", str(tmp_path / "acceptance-7"),
                            "--also", str(tmp_path / "acceptance-7")], capture_output=True, text=True)
    assert twice.returncode == 2 and "appears twice" in twice.stderr
