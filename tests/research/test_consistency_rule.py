"""Round 8's rule: collisions not above round 6's tracker over the six conditions, nominal time within 5 %."""

import json
import subprocess
import sys

import pytest
from helpers import load_script

rule = load_script("research/consistency_rule")

N = 30


def _round(new_hits=(), old_hits=(), new_scale=1.0):
    """Rows of both methods under every condition; ``*_hits``: (condition, world, seed index) that collide."""
    out = {}
    for cond in rule.CONDITIONS:
        rows = []
        for world in rule.DENSE:
            for s in range(N):
                for m, hits, scale in ((rule.NEW, new_hits, new_scale), (rule.OLD, old_hits, 1.0)):
                    hit = (cond, world, s) in hits
                    rows.append({"world": world, "method": m, "seed": 140000 + s,
                                 "outcome": "collision" if hit else "success",
                                 "mission_time": scale * (30.0 + (s % 7))})
        out[cond] = rows
    return out


def test_fewer_collisions_at_the_same_time_stays_but_is_shown_safer_only_by_mcnemar():
    old = [("all-four", "DenseDynamic", s) for s in range(7)]
    v = rule.verdict(_round(new_hits=[("all-four", "DenseDynamic", 20)], old_hits=old))
    assert v["a"] and v["b"] and v["stays"] and v["collisions"] == {rule.NEW: 1, rule.OLD: 7}
    assert v["mcnemar"]["a_only"] == 7 and v["mcnemar"]["b_only"] == 1 and v["mcnemar"]["p"] < 0.08
    assert not v["shown_safer"]  # 7 against 1 is p = 0.07
    many = rule.verdict(_round(old_hits=[("nominal", w, s) for w in rule.DENSE for s in range(5)]))
    assert many["shown_safer"] and many["cells"][("nominal", "DenseStatic")] == {rule.NEW: 0, rule.OLD: 5,
                                                                                 "episodes": N}


def test_more_collisions_or_a_slower_flight_goes_back():
    v = rule.verdict(_round(new_hits=[("latency-1", "DenseStatic", 3), ("dropout-0.1", "DenseStatic", 4)],
                            old_hits=[("latency-1", "DenseStatic", 3)]))
    assert not v["a"] and v["b"] and not v["stays"]
    slow = rule.verdict(_round(new_scale=1.08))
    assert slow["a"] and not slow["b"] and not slow["stays"]
    assert rule.verdict(_round(new_scale=1.02))["b"]  # 2 % slower: within 5 %


def test_a_missing_condition_or_unpaired_episodes_is_an_error():
    rows = _round()
    del rows["latency-1"]
    with pytest.raises(ValueError, match="no rows for latency-1"):
        rule.verdict(rows)
    rows = _round()
    rows["nominal"] = [e for e in rows["nominal"] if not (e["method"] == rule.OLD and e["seed"] == 140001)]
    with pytest.raises(ValueError, match="must run the same episodes"):
        rule.verdict(rows)


def test_the_script_reads_a_round_and_names_what_is_missing(tmp_path):
    for cond, rows in _round(old_hits=[("all-four", "DenseStatic", 0)]).items():
        (tmp_path / f"{cond}.json").write_text(json.dumps({"episodes": rows}))
    out = subprocess.run([sys.executable, str(rule.__file__), "--dir", str(tmp_path)], capture_output=True, text=True)
    assert out.returncode == 0 and "round 8's tracker stays, not shown safer" in out.stdout, out.stderr
    (tmp_path / "nominal.json").unlink()
    bad = subprocess.run([sys.executable, str(rule.__file__), "--dir", str(tmp_path)], capture_output=True, text=True)
    assert bad.returncode == 2 and "no rows for nominal" in bad.stderr and "Traceback" not in bad.stderr


def test_the_extension_reports_the_ensemble_against_round_6s_tracker(tmp_path):
    main, ext = tmp_path / "round", tmp_path / "ext"
    main.mkdir()
    ext.mkdir()
    for cond, rows in _round().items():
        ens = [dict(e, method=rule.ENSEMBLE) for e in rows if e["method"] == rule.NEW]
        if cond == "all-four":
            ens[0]["outcome"] = "collision"
        (main / f"{cond}.json").write_text(json.dumps({"episodes": rows + ens}))
        (ext / f"{cond}.json").write_text(json.dumps({"episodes": [dict(e, method=rule.ENSEMBLE + "-r6",
                                                                        outcome="success") for e in ens]}))
    out = subprocess.run([sys.executable, str(rule.__file__), "--dir", str(main), "--extension", str(ext)],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "reported, not judged: ensemble-lidar-cbf-tracked with round 8's / round 6's tracker" in out.stdout
    assert "collisions 1 / 0; only round 6's collided in 0, only round 8's in 1" in out.stdout
