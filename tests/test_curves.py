"""Safety curves (``python -m uavnav_mj.eval.curves``): the plan, the rates with their intervals and
the rule of three, the figure, and a real (tiny) run."""

import json

import pytest

from uavnav_mj.core.stats import rate, rule_of_three, wilson
from uavnav_mj.eval import curves


def test_points_share_one_nominal_run_and_plan_every_method_on_the_same_seeds():
    pts = curves.points(["range_noise", "obstacle_speed_max", "attacker"])
    assert pts[0] == ("nominal", None) and ("obstacle_speed_max", 2.0) not in pts  # 2 m/s is the worlds' own
    assert ("range_noise", 0.0) not in pts and ("attacker", None) not in pts
    jobs = curves.plan_jobs(["attacker"], ["lidar-cbf", "goal-cbf"], ["DenseStatic"], 3, 5000)
    attacked = {j[3] for j in jobs if j[0] == "attacker"}
    assert attacked == {"lidar-cbf"}  # goal-cbf meets the same filter under an attacker
    seeds = {m: sorted(j[4] for j in jobs if j[0] == "nominal" and j[3] == m) for m in ("lidar-cbf", "goal-cbf")}
    assert seeds["lidar-cbf"] == seeds["goal-cbf"] == [5000, 5001, 5002]


def test_rates_carry_wilson_intervals_and_a_zero_its_rule_of_three_bound():
    assert rule_of_three(300) == pytest.approx(0.01) and rule_of_three(1) == 1.0
    zero, some = rate(0, 100), rate(3, 100)
    assert zero["upper95"] == 0.03 and "upper95" not in some
    assert some["ci95"] == [round(x, 5) for x in wilson(3, 100)]
    assert curves.format_rate(zero) == "0/100 (<= 3.0 %)" and curves.format_rate(some).startswith("3/100 (1.0-")
    with pytest.raises(ValueError, match="n >= 1"):
        rule_of_three(0)


def _row(axis, value, method, world, seed, outcome):
    return {"axis": axis, "value": value, "method": method, "world": world, "seed": seed, "outcome": outcome,
            "mission_time": 30.0}


def test_summarise_reads_the_nominal_run_for_every_axis_nominal_point(tmp_path):
    rows = [_row("nominal", None, "lidar-cbf", "DenseStatic", s, "success") for s in range(4)]
    rows += [_row("range_noise", 0.05, "lidar-cbf", "DenseStatic", s, o)
             for s, o in enumerate(["collision", "success", "success", "error"])]
    entries = curves.summarise(rows, ["range_noise", "obstacle_speed_max"], ["lidar-cbf"], ["DenseStatic"])
    by = {(e["axis"], e["value"]): e for e in entries}
    assert by[("range_noise", 0.0)]["collision"]["upper95"] == 0.75 and by[("obstacle_speed_max", 2.0)]
    noisy = by[("range_noise", 0.05)]
    assert noisy["collision"]["k"] == 1 and noisy["collision"]["n"] == 4 and noisy["errors"] == 1  # errors count
    png = curves.plot(entries, ["range_noise", "obstacle_speed_max"], ["lidar-cbf"], tmp_path / "c.png", "t")
    assert png.stat().st_size > 5000


def test_a_tiny_run_writes_its_json_and_resumes(tmp_path):
    out = tmp_path / "c.json"
    args = ["--axis", "sensing_latency", "--method", "goal-cbf", "--world", "DenseStatic", "--episodes", "1",
            "--seed", "5003", "--out", str(out), "--no-figure", "--no-progress"]
    assert curves.main(args) == 0
    doc = json.loads(out.read_text())
    assert doc["meta"]["episodes_done"] == doc["meta"]["episodes_planned"] == 3  # nominal, latency 1 and 2
    assert {(e["axis"], e["value"]) for e in doc["curves"]} == {("sensing_latency", v) for v in (0, 1, 2)}
    first = out.read_text()
    assert curves.main([*args, "--resume"]) == 0  # nothing left to run: the same curves
    assert json.loads(first)["curves"] == json.loads(out.read_text())["curves"]
    assert curves.main(["--figure-from", str(out)]) == 0 and out.with_suffix(".png").stat().st_size > 5000


def test_bad_arguments_are_one_line_errors(capsys):
    with pytest.raises(SystemExit):
        curves.main(["--method", "nope"])
    assert "--method: method='nope' is not one of" in capsys.readouterr().err
