"""The paired probe: two variants on the same seeds, their collisions, squeezes and clearance change."""

import json
import subprocess
import sys

import pytest
from helpers import load_script

probe = load_script("research/paired_probe")


def _run(method, clearances, unsafe, outcomes=None):
    return [{"world": "DenseStatic", "method": method, "seed": 5000 + i, "min_clearance": c, "shield_unsafe": u,
             "outcome": (outcomes or {}).get(i, "success"), "mission_time": 30.0 + i}
            for i, (c, u) in enumerate(zip(clearances, unsafe))]


def test_the_clearance_change_counts_only_episodes_with_a_squeeze():
    base = _run("a", [0.5, 0.2, 0.3, 0.9], [0, 3, 1, 0], {1: "collision"})
    variant = _run("b", [0.5, 0.4, 0.5, 0.1], [0, 2, 0, 0])
    f = probe.paired(base, variant, "DenseStatic")
    assert f["collisions"] == [1, 0] and f["unsafe"] == [4, 2] and f["squeezed"] == 2
    assert f["clearance_change"] == pytest.approx(0.2) and f["smallest"] == [0.2, 0.1]
    # near misses: the collision and nothing else in the base; the 0.1 m pass in the variant is not one
    assert f["near_misses"] == [1, 0] and f["near_miss_mcnemar"]["a_only"] == 1
    closer = probe.paired(base, _run("b", [0.5, 0.05, 0.5, 0.09], [0, 2, 0, 0]), "DenseStatic")
    assert closer["near_misses"] == [1, 2] and closer["near_miss_mcnemar"]["b_only"] == 1
    with pytest.raises(ValueError, match="no DenseDynamic seed"):
        probe.paired(base, variant, "DenseDynamic")


def test_the_script_reads_two_files_and_names_a_missing_one(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text(json.dumps({"episodes": _run("a", [0.5, 0.2, 0.3], [0, 3, 1])}))
    b.write_text(json.dumps({"episodes": _run("b", [0.5, 0.4, 0.5], [0, 2, 0])}))
    out = subprocess.run([sys.executable, str(probe.__file__), str(a), str(b)], capture_output=True, text=True)
    assert out.returncode == 0 and "DenseStatic, 3 seeds: collisions 0 / 0" in out.stdout
    bad = subprocess.run([sys.executable, str(probe.__file__), str(a), str(tmp_path / "none.json")],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "none.json: no such results file" in bad.stderr and "Traceback" not in bad.stderr


def test_a_run_of_several_methods_is_paired_by_the_method_named(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text(json.dumps({"episodes": _run("x", [0.9, 0.9], [0, 0]) + _run("a", [0.05, 0.2], [3, 1])}))
    b.write_text(json.dumps({"episodes": _run("b", [0.5, 0.4], [0, 2])}))
    out = subprocess.run([sys.executable, str(probe.__file__), f"{a}:a", str(b)], capture_output=True, text=True)
    assert out.returncode == 0 and "near misses (< 0.1 m) 1 / 0" in out.stdout, out.stdout + out.stderr
    bad = subprocess.run([sys.executable, str(probe.__file__), f"{a}:zz", str(b)], capture_output=True, text=True)
    assert bad.returncode == 2 and "no episode of the method 'zz'" in bad.stderr


def test_pairs_of_runs_on_other_seeds_are_pooled(tmp_path):
    files = []
    blocks = (({0: "collision", 1: "collision"}, {}), ({2: "collision"}, {2: "collision"}))
    for k, (hits_a, hits_b) in enumerate(blocks):
        for name, hits in (("a", hits_a), ("b", hits_b)):
            rows = [dict(e, seed=e["seed"] + 1000 * k) for e in _run(name, [0.5] * 4, [0] * 4, hits)]
            path = tmp_path / f"{name}{k}.json"
            path.write_text(json.dumps({"episodes": rows}))
            files.append(str(path))
    def rows(path):
        with open(path) as fh:
            return json.load(fh)["episodes"]

    t = probe.pooled([(rows(files[i]), rows(files[i + 1])) for i in (0, 2)])
    assert t["episodes"] == 8 and t["collisions"] == [3, 1] and t["mcnemar"]["a_only"] == 2
    out = subprocess.run([sys.executable, str(probe.__file__), *files], capture_output=True, text=True)
    assert out.returncode == 0 and "pooled, 8 episodes: collisions 3 / 1" in out.stdout, out.stderr
    odd = subprocess.run([sys.executable, str(probe.__file__), *files[:3]], capture_output=True, text=True)
    assert odd.returncode == 2 and "expected pairs of runs" in odd.stderr
