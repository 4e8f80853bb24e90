"""Round 9's rule: two seeds faster than the control both ways, none slower, success not lower."""

import importlib.util
from pathlib import Path

_SCRIPT = Path(__file__).parents[1] / "scripts" / "filter_rule.py"
_SPEC = importlib.util.spec_from_file_location("filter_rule", _SCRIPT)
filter_rule = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(filter_rule)

N = 40


def _episodes(method_times, failures=0):
    out = []
    for method, scale in method_times.items():
        for s in range(N):
            outcome = "collision" if s < failures else "success"
            out.append({"world": "TrainCorners", "method": method, "seed": 5500 + s, "outcome": outcome,
                        "mission_time": scale * (50.0 + s)})
    return out


CONTROL = _episodes({"lidar-cbf": 1.0})
RAW_OK = (495, 500)
ALL_OK = dict.fromkeys(range(3), RAW_OK)


def _seed(scale, failures=0):
    return _episodes({"rl-1hz-lidar-cbf": scale, "lidar-cbf": scale}, failures)


def test_two_faster_seeds_and_none_slower_adopt_and_ship_the_fastest_eligible():
    v = filter_rule.verdict({0: _seed(0.9), 1: _seed(0.8), 2: _seed(1.0)}, CONTROL,
                            {0: RAW_OK, 1: (480, 500), 2: RAW_OK})
    assert v["a"] and v["b"] and v["adopted"]
    assert v["ship"] == 0  # seed 1 is faster but below the raw floor of 97 %


def test_a_slower_seed_or_one_faster_seed_does_not_adopt():
    slower = filter_rule.verdict({0: _seed(0.9), 1: _seed(0.9), 2: _seed(1.1)}, CONTROL, ALL_OK)
    assert not slower["a"] and slower["ship"] is None
    one = filter_rule.verdict({0: _seed(0.9), 1: _seed(1.0), 2: _seed(1.0)}, CONTROL, ALL_OK)
    assert not one["a"] and not one["adopted"]


def test_lower_success_through_the_filter_does_not_adopt():
    v = filter_rule.verdict({s: _seed(0.9, failures=10) for s in range(3)}, CONTROL, ALL_OK)
    assert v["a"] and not v["b"] and not v["adopted"] and v["success"] == (180, 240)


def test_raw_success_is_counted_in_the_world_asked():
    raw = [{"world": "Train", "method": "rl-1hz", "seed": s, "outcome": "success" if s else "collision",
            "mission_time": 1.0} for s in range(10)]
    assert filter_rule.successes(raw, "rl-1hz", "Train") == (9, 10)
    assert filter_rule.successes(raw, "rl-1hz") == (0, 0)  # TrainCorners by default
