"""The shield replay benchmark: recorded calls replayed through two shields decide as the episode did."""

import sys

from helpers import load_script

from uavnav_mj.safety.shield import Shield

bench = load_script("bench/bench_shield_replay")


def test_the_replayed_calls_decide_as_the_recorded_episode_in_both_shields():
    import uavnav_mj.safety.shield as module

    calls, shield = bench.record("DenseStatic", "goal-cbf-tracked", 5000, 1)  # tuning seed: 7 unsafe decisions
    assert calls[0] is None and sum(c is not None for c in calls) > 100  # a reset, then every decision
    other = bench.load_shield_class(module.__file__)
    res = bench.replay(calls, {"this": Shield(shield.params), "other": other(shield.params)}, passes=2)
    unsafe = res["this"]["unsafe"]
    assert unsafe.sum() == 2 * shield.stats.unsafe > 0  # the same unsafe decisions as the episode's, each pass
    assert (res["other"]["unsafe"] == unsafe).all() and (res["this"]["us"] > 0).all()


def test_the_other_shield_can_run_on_another_checkouts_kernels():
    import uavnav_mj.safety.shield as module
    import uavnav_mj.safety.shieldloop as loop

    other = bench.load_shield_class(module.__file__, loop.__file__)
    assert other.__module__ == "other_shield"
    assert sys.modules["other_shield"].shieldloop is not loop
    assert sys.modules["other_shield"].shieldloop.least_unsafe.__module__ == "other_shieldloop"
