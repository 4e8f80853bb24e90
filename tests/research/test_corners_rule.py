"""Round 12's rule: both seeds above the control in TrainCorners-v0 (one with the intervals apart),
neither worse with the intervals apart in TrainConfined-v0 or Train-v0, the 97 % floor kept."""

import json
import subprocess
import sys

import pytest
from helpers import load_script

corners_rule = load_script("research/corners_rule")
_SCRIPT = corners_rule.__file__

CONTROL = {"TrainCorners": (374, 500), "TrainConfined": (373, 500), "Train": (499, 500)}


def _seed(corners, confined=373, train=499):
    return {"TrainCorners": (corners, 500), "TrainConfined": (confined, 500), "Train": (train, 500)}


def test_wilson_apart_both_ways_and_overlap():
    from uavnav_mj.core.stats import wilson_apart

    assert wilson_apart(430, 500, 374, 500) == 1
    assert wilson_apart(374, 500, 430, 500) == -1
    assert wilson_apart(390, 500, 374, 500) == 0  # higher, but the intervals overlap


def test_one_seed_apart_and_both_above_adopts():
    v = corners_rule.verdict({0: _seed(430), 1: _seed(380)}, CONTROL)
    assert v["a"] and v["b"] and v["adopted"]


def test_a_seed_at_or_below_the_control_rejects():
    assert not corners_rule.verdict({0: _seed(440), 1: _seed(374)}, CONTROL)["a"]
    assert not corners_rule.verdict({0: _seed(440), 1: _seed(360)}, CONTROL)["adopted"]


def test_above_but_never_apart_rejects():
    v = corners_rule.verdict({0: _seed(395), 1: _seed(390)}, CONTROL)
    assert not v["a"] and v["b"] and not v["adopted"]


def test_a_loss_elsewhere_or_below_the_floor_rejects():
    v = corners_rule.verdict({0: _seed(440, confined=320), 1: _seed(440)}, CONTROL)
    assert v["a"] and not v["b"] and v["per_seed"][0]["worse"] == ["TrainConfined"]
    v = corners_rule.verdict({0: _seed(440), 1: _seed(440, train=484)}, CONTROL)  # 96.8 %: below the floor
    assert not v["b"] and v["per_seed"][1]["floor"] is False


def test_no_episodes_is_an_error():
    with pytest.raises(ValueError, match="seed 0: no Train-v0 episode"):
        corners_rule.verdict({0: {**_seed(440), "Train": (0, 0)}}, CONTROL)
    with pytest.raises(ValueError, match="the control has no TrainConfined-v0 episode"):
        corners_rule.verdict({0: _seed(440)}, {**CONTROL, "TrainConfined": (0, 0)})


def test_cli_reads_the_result_files_and_names_a_missing_one(tmp_path):
    def write(name, world, k, n=20):
        episodes = [{"world": world, "method": "rl-1hz", "seed": 5000 + i,
                     "outcome": "success" if i < k else "collision"} for i in range(n)]
        (tmp_path / name).write_text(json.dumps({"episodes": episodes}))

    for run, ks in (("corners-seed0", (10, 10, 19)), ("brake-seed0", (19, 10, 20)), ("brake-seed1", (12, 10, 20))):
        for (world, suffix), k in zip(corners_rule.WORLDS.items(), ks):
            write(f"{run}{suffix}.json", world, k)
    out = subprocess.run([sys.executable, str(_SCRIPT), "--dir", str(tmp_path)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "verdict: adopted" in out.stdout and "TrainCorners-v0 19/20" in out.stdout
    (tmp_path / "brake-seed1.json").unlink()
    out = subprocess.run([sys.executable, str(_SCRIPT), "--dir", str(tmp_path)], capture_output=True, text=True)
    assert out.returncode == 2
    assert "brake-seed1.json: no such file (run: bash scripts/research/ours_report.sh brake)" in out.stderr
    assert "Traceback" not in out.stderr
    out = subprocess.run([sys.executable, str(_SCRIPT), "--dir", str(tmp_path), "--run", "brake-walls"],
                         capture_output=True, text=True)
    assert out.returncode == 2
    assert ("brake-walls-seed0-corners.json: no such file (run: bash scripts/research/ours_report.sh brake-walls)"
            in out.stderr)


def test_round_16_confirms_on_fresh_episodes_pooled():
    raw = {s: _seed(400) for s in (0, 1, 2)}
    # each above the control, pooled 2430 / 3000 (79.8-82.4 %) against 750 / 1000 (72.2-77.6 %): adopted
    v = corners_rule.confirm_verdict({0: (800, 1000), 1: (820, 1000), 2: (810, 1000)}, (750, 1000), raw, CONTROL)
    assert v["a"] and v["b"] and v["adopted"] and v["pooled"] == (2430, 3000)
    # one seed below the control: (a) fails however far apart the pool is
    v = corners_rule.confirm_verdict({0: (900, 1000), 1: (900, 1000), 2: (749, 1000)}, (750, 1000), raw, CONTROL)
    assert v["pooled_apart"] and not v["above"][2] and not v["adopted"]
    # all above, the pool within the control's interval
    v = corners_rule.confirm_verdict({0: (760, 1000), 1: (770, 1000), 2: (765, 1000)}, (750, 1000), raw, CONTROL)
    assert all(v["above"].values()) and not v["pooled_apart"] and not v["adopted"]
    # (b): a seed below the control in Train-v0 with the intervals apart
    worse = {**raw, 2: _seed(400, train=470)}
    v = corners_rule.confirm_verdict({0: (800, 1000), 1: (820, 1000), 2: (810, 1000)}, (750, 1000), worse, CONTROL)
    assert v["a"] and not v["b"] and not v["adopted"]
    with pytest.raises(ValueError, match="no fresh"):
        corners_rule.confirm_verdict({0: (0, 0)}, (750, 1000), raw, CONTROL)


def test_round_17_judges_its_own_world_against_the_ego_control():
    control_name, worlds = corners_rule.SPECS["precise"]
    assert control_name == "ego-seed2" and list(worlds)[0] == "TrainCornersPrecise" and "TrainCorners" in worlds

    def cells(precise, corners=427, confined=418, train=500):
        return {"TrainCornersPrecise": (precise, 500), "TrainCorners": (corners, 500), "TrainConfined": (confined, 500),
                "Train": (train, 500)}

    control = cells(300)
    assert corners_rule.verdict({0: cells(360), 1: cells(340)}, control, worlds)["adopted"]
    # above in its own world, but worse in TrainCorners-v0 with the intervals apart: (b) fails
    v = corners_rule.verdict({0: cells(360), 1: cells(340, corners=380)}, control, worlds)
    assert v["a"] and not v["b"] and v["per_seed"][1]["worse"] == ["TrainCorners"]


def test_round_18_judges_in_the_arrival_world_and_ships_the_most_tuning_successes():
    control_name, worlds = corners_rule.SPECS["arrival"]
    assert control_name == "ego-seed2" and list(worlds) == ["TrainArrival", "TrainCorners", "TrainConfined", "Train"]

    def cells(arrival, corners=427, train=500):
        return {"TrainArrival": (arrival, 500), "TrainCorners": (corners, 500), "TrainConfined": (418, 500),
                "Train": (train, 500)}

    control = cells(300)
    assert corners_rule.verdict({0: cells(360), 1: cells(320)}, control, worlds)["adopted"]
    assert not corners_rule.verdict({0: cells(360), 1: cells(299)}, control, worlds)["a"]  # one seed below
    assert not corners_rule.verdict({0: cells(360), 1: cells(340, train=480)}, control, worlds)["b"]  # 96 % in Train
    # the shipping rule sums every world: seed 1 is second in TrainArrival-v0 but first over all four
    assert corners_rule.select({0: cells(400, corners=400), 1: cells(390, corners=420), 2: cells(380)}) == 1
    assert corners_rule.select({0: cells(400), 1: cells(400)}) == 0  # a tie: the lower seed
    with pytest.raises(ValueError, match="no seed"):
        corners_rule.select({})


def test_round_19_is_round_16_with_the_ensemble_as_its_one_seed():
    raw = {0: _seed(400)}
    assert corners_rule.confirm_verdict({0: (880, 1000)}, (833, 1000), raw, CONTROL)["adopted"]
    assert not corners_rule.confirm_verdict({0: (850, 1000)}, (833, 1000), raw, CONTROL)["a"]  # above, not apart
    assert corners_rule.ENSEMBLE_SUFFIX == "-corners-8000"


def test_cli_judges_the_ensemble_from_its_files_and_refuses_two_rules_at_once(tmp_path):
    def write(name, world, k, n=40):
        episodes = [{"world": world, "method": "rl-1hz", "seed": 5000 + i,
                     "outcome": "success" if i < k else "collision"} for i in range(n)]
        (tmp_path / name).write_text(json.dumps({"episodes": episodes}))

    for run, fresh, ks in (("ego-seed2", 20, (30, 30, 40)), ("ego-ensemble", 38, (30, 30, 40))):
        write(f"{run}{corners_rule.ENSEMBLE_SUFFIX}.json", "TrainCorners", fresh)
        for (world, suffix), k in zip(corners_rule.WORLDS.items(), ks):
            write(f"{run}{suffix}.json", world, k)
    args = [sys.executable, str(_SCRIPT), "--dir", str(tmp_path), "--ensemble"]
    out = subprocess.run(args, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "8000-8999: 20/40" in out.stdout and "ego seeds 0-2: 38/40" in out.stdout
    assert "verdict: adopted" in out.stdout
    write(f"ego-ensemble{corners_rule.ENSEMBLE_SUFFIX}.json", "TrainCorners", 24)  # above, the intervals overlap
    assert "verdict: not adopted" in subprocess.run(args, capture_output=True, text=True).stdout
    for extra, message in ((["--confirm"], "give one of --confirm, --select, --ensemble and --ensemble-new"),
                           (["--seeds", "0"], "judges one ensemble: it takes no --seeds or --run")):
        out = subprocess.run(args + extra, capture_output=True, text=True)
        assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr
    (tmp_path / "ego-ensemble-confined.json").unlink()
    out = subprocess.run(args, capture_output=True, text=True)
    assert out.returncode == 2 and "(run: bash scripts/research/ours_report.sh ensemble)" in out.stderr
    out = subprocess.run([sys.executable, str(_SCRIPT), "--dir", str(tmp_path), "--select", "--run", "ego"],
                         capture_output=True, text=True)
    assert out.returncode == 2 and "--select is round 18's shipping rule" in out.stderr


def test_round_20_pools_three_fresh_worlds_and_refuses_a_loss_in_any():
    control = {w: (850, 1000) for w in corners_rule.NEW_FRESH}
    better = {w: (880, 1000) for w in corners_rule.NEW_FRESH}  # pooled 2640 / 3000 against 2550 / 3000
    v = corners_rule.pooled_verdict(better, control, (500, 500), (500, 500))
    assert v["pooled_apart"] and not v["worse"] and v["adopted"]
    # pooled apart, yet below with the intervals apart in one world: (a) fails
    uneven = {"TrainCorners": (950, 1000), "TrainConfined": (950, 1000), "TrainArrival": (800, 1000)}
    v = corners_rule.pooled_verdict(uneven, control, (500, 500), (500, 500))
    assert v["pooled_apart"] and v["worse"] == ["TrainArrival"] and not v["a"]
    # above in every world, the pool within the control's interval: (a) fails
    assert not corners_rule.pooled_verdict({w: (860, 1000) for w in control}, control, (500, 500), (500, 500))["a"]
    # Train-v0 below the floor: (b) fails
    assert not corners_rule.pooled_verdict(better, control, (480, 500), (500, 500))["b"]
    with pytest.raises(ValueError, match="lacks fresh episodes"):
        corners_rule.pooled_verdict({"TrainCorners": (1, 1)}, control, (500, 500), (500, 500))
