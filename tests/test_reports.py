"""The report helpers (uavnav_mj.eval.reports): paired mission-time ratios, the straight-line ratio, success
counts, the episodes of a result file or folder; and result files stored compressed (uavnav_mj.core.resultfiles)."""

import gzip
import json

import pytest

from uavnav_mj.core import resultfiles
from uavnav_mj.core.stats import sum_ratio
from uavnav_mj.eval.reports import over_straight_line, paired_ratios, ratio_text, read_episodes, successes


def _ep(method, seed, time, outcome="success", world="W"):
    return {"world": world, "method": method, "seed": seed, "mission_time": time, "outcome": outcome}


def test_ratio_pairs_the_seeds_both_reached_and_divides_the_sums():
    episodes = [_ep("a", 1, 10.0), _ep("a", 2, 30.0), _ep("a", 3, 99.0, "collision"),
                _ep("b", 1, 20.0), _ep("b", 2, 20.0), _ep("b", 3, 5.0), _ep("b", 4, 7.0)]
    r = paired_ratios(episodes, "a", "b")["W"]
    assert r["seeds"] == 2 and r["ratio"] == pytest.approx(40.0 / 40.0)
    assert (r["mean_a"], r["mean_b"]) == (20.0, 20.0)
    assert r["ci95"] == pytest.approx((0.5, 1.5))  # resamples of the pairs (10, 20) and (30, 20)
    assert r["a_faster"] == 0.5 and r["median_episode_ratio"] == pytest.approx((0.5 + 1.5) / 2)
    assert ratio_text("a / b", r) == "a / b 1.000 (0.500-1.500, 2 ep.)"
    assert ratio_text("a / b", None) == "a / b: none paired"


def test_ratio_takes_the_second_side_from_another_json():
    mine = [_ep("m", s, 9.0) for s in range(20)] + [_ep("m", 0, 1.0, world="V")]
    control = [_ep("m", s, 10.0) for s in range(20)]
    out = paired_ratios(mine, "m", "m", control)
    assert list(out) == ["W"]  # V has no control episodes
    assert out["W"]["ratio"] == pytest.approx(0.9) and out["W"]["ci95"] == pytest.approx((0.9, 0.9))


def test_straight_line_divides_summed_times_by_summed_distances_over_v_max_for_successes_only():
    def ep(method, seed, time, distance, outcome="success"):
        return {**_ep(method, seed, time, outcome), "start_distance": distance}

    episodes = [ep("g", 1, 30.0, 100.0), ep("g", 2, 10.0, 50.0), ep("g", 3, 1.0, 500.0, "collision"),
                ep("o", 1, 99.0, 10.0)]
    r = over_straight_line(episodes, "g", v_max=5.0)["W"]
    assert r["seeds"] == 2 and r["ratio"] == pytest.approx(40.0 / 30.0)  # (30 + 10) s over (100 + 50) m / 5 m/s
    assert r["ci95"] == pytest.approx((1.0, 1.5))  # resamples of the episodes 30 s / 20 s and 10 s / 10 s
    assert over_straight_line(episodes, "g")["W"]["ratio"] == pytest.approx(r["ratio"])  # v_max 5 m/s
    assert over_straight_line([ep("g", 1, 5.0, 1.0, "timeout")], "g") == {}


def test_sum_ratio_resamples_the_pairs():
    r = sum_ratio([10.0, 30.0], [20.0, 20.0])
    assert r == {"ratio": 1.0, "ci95": pytest.approx((0.5, 1.5)), "seeds": 2}


def test_successes_count_one_method_in_one_world():
    episodes = [_ep("m", 1, 1.0), _ep("m", 2, 1.0, "collision"), _ep("m", 3, 1.0, world="V"), _ep("x", 4, 1.0)]
    assert successes(episodes, "m", "W") == (1, 2)
    assert successes(episodes, "m", "U") == (0, 0)


def test_a_compressed_result_file_reads_as_the_plain_one(tmp_path):
    doc = {"meta": {}, "episodes": [_ep("m", s, 9.0) for s in range(3)]}
    plain = tmp_path / "run.json"
    plain.write_text(json.dumps(doc))
    text = plain.read_text()
    packed = resultfiles.compress(plain)
    assert packed == tmp_path / "run.json.gz" and not plain.exists()
    assert gzip.decompress(packed.read_bytes()).decode() == text
    first = packed.read_bytes()
    assert resultfiles.exists(plain) and resultfiles.stored(plain) == packed
    assert resultfiles.read_text(plain) == text and resultfiles.read_json(plain) == doc
    assert resultfiles.read_json(packed) == doc  # the .gz may be named as well
    plain.write_text(text)
    assert resultfiles.compress(plain).read_bytes() == first  # deterministic: no name, no time in the header
    plain.write_text(json.dumps({"episodes": []}))  # written since: the plain file wins
    assert resultfiles.read_json(plain) == {"episodes": []}


def test_a_missing_result_file_is_named(tmp_path):
    assert not resultfiles.exists(tmp_path / "none.json") and resultfiles.stored(tmp_path / "none.json") is None
    with pytest.raises(FileNotFoundError, match="none.json: no such file"):
        resultfiles.read_json(tmp_path / "none.json")
    with pytest.raises(FileNotFoundError, match="nowhere: no such file, nor a folder"):
        read_episodes(tmp_path / "nowhere")


def test_a_folder_of_chunks_plain_and_compressed_reads_as_one_run(tmp_path):
    for first in (0, 5, 10):
        (tmp_path / f"W-m-{first}.json").write_text(json.dumps({"episodes": [_ep("m", s, 8.0)
                                                                              for s in range(first, first + 5)]}))
    resultfiles.compress(tmp_path / "W-m-5.json")
    (tmp_path / "notes.txt").write_text("not a result")
    assert [p.name for p in resultfiles.files(tmp_path)] == ["W-m-0.json", "W-m-10.json", "W-m-5.json"]
    assert sorted(e["seed"] for e in read_episodes(tmp_path)) == list(range(15))
    assert [e["seed"] for e in read_episodes(tmp_path / "W-m-5.json")] == list(range(5, 10))


def test_a_collision_is_summarised_in_one_line_from_its_report():
    from uavnav_mj.eval.reports import collision_summary, collision_text

    row = {"world": "DenseStatic", "seed": 5000, "outcome": "collision", "mission_time": 22.65, "shield_unsafe": 9,
           "collision_report": {"obstacle_moving": True, "obstacle_speed": 1.874, "obstacle_radius": 2.0,
                                "last_2s_shield_unsafe": 4, "last_2s_tracking_error_mean": 2.2,
                                "hindsight": {"avoidable": True, "tried": 30,
                                              "escape": {"manoeuvre": "left", "seconds_before_impact": 0.5,
                                                         "command": [0.0, 5.0]}}}}
    c = collision_summary(row)
    assert c["escape"] == {"manoeuvre": "left", "seconds_before_impact": 0.5} and c["mission_time"] == 22.65
    assert collision_text(c) == ("a cylinder moving at 1.87 m/s; no admissible command in 4 decisions of the last 2 s; "
                                 "v* tracking error 2.2 m/s; avoidable in hindsight: left 0.5 s before")
    static = collision_summary({"outcome": "collision", "mission_time": 3.0,
                                "collision_report": {"obstacle_moving": False, "hindsight": {"avoidable": False}}})
    assert collision_text(static).startswith("a static cylinder;") and collision_text(static).endswith(
        "not avoidable in hindsight")
    assert collision_text(collision_summary({"outcome": "collision", "mission_time": 3.0})).endswith("no hindsight")
