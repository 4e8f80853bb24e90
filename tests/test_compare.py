"""Paired comparison (``uavnav-compare``): McNemar on paired successes, the paired bootstrap of the
time ratio, and the verdict, against hand counts and scipy."""

import json

import numpy as np
import pytest
from scipy.stats import binomtest

from uavnav_mj.eval import compare


def test_mcnemar_counts_the_discordant_pairs_and_tests_them_exactly():
    a = [True] * 10 + [True] * 8 + [False] * 2
    b = [True] * 10 + [False] * 8 + [True] * 2
    m = compare.mcnemar(a, b)
    assert (m["a_only"], m["b_only"]) == (8, 2)
    assert m["p"] == pytest.approx(binomtest(8, 10, 0.5).pvalue) and m["p"] > 0.05  # 8 vs 2 is not enough
    assert compare.mcnemar([True, False], [True, False])["p"] == 1.0
    with pytest.raises(ValueError, match="paired"):
        compare.mcnemar([True], [True, False])


def test_the_time_ratio_interval_is_paired_and_reproducible():
    rng = np.random.default_rng(1)
    base = rng.uniform(20, 60, 200)  # seeds differ a lot; the pairing removes that
    a, b = base * 1.1 + rng.normal(0, 0.5, 200), base
    t = compare.time_ratio(a, b)
    assert t["ci95"][0] < t["ratio"] < t["ci95"][1] and t["ci95"][0] > 1.05 and t["ci95"][1] < 1.15
    assert compare.time_ratio(a, b) == t


def _rows(outcomes, times, world="DenseStatic"):
    return [{"world": world, "seed": s, "outcome": o, "mission_time": t}
            for s, (o, t) in enumerate(zip(outcomes, times))]


def test_the_verdict_reads_success_first_then_time(tmp_path):
    n = 60
    a = _rows(["success"] * n, [30.0 + (s % 7) for s in range(n)])
    b = _rows(["success"] * 40 + ["collision"] * 20, [36.0 + (s % 7) for s in range(n)])
    (res,) = compare.compare_rows(a, b)
    assert res["mcnemar"]["a_only"] == 20 and res["verdict"].startswith("better: A succeeds more often")
    (same,) = compare.compare_rows(a, a)
    assert same["verdict"].startswith("not distinguishable")
    path = tmp_path / "r.json"
    path.write_text(json.dumps({"episodes": [{**r, "method": "x"} for r in a] + [{**r, "method": "y"} for r in b]}))
    assert compare.main([str(path), "--methods", "x", "y", "--json", str(tmp_path / "c.json")]) == 0
    assert json.loads((tmp_path / "c.json").read_text())["worlds"][0]["success_a"] == n


def test_bad_input_is_a_one_line_error_naming_the_file(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    with pytest.raises(SystemExit):
        compare.main([str(bad), "--methods", "a", "b"])
    assert f"{bad}: not a benchmark JSON" in capsys.readouterr().err
