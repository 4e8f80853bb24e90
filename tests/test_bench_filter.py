"""The filter benchmark's stage split: every call's perception and shield times are recorded, and the
split of the slowest calls adds up to their time."""

import numpy as np
from helpers import load_script

from uavnav_mj.policies.methods import method, run_episode
from uavnav_mj.task.env import UavNavEnv

bench = load_script("bench/bench_filter")


def test_every_call_records_its_perception_and_shield_time_within_the_call():
    m = method("goal-cbf-tracked")
    filt = m.make_filter()
    env = UavNavEnv("DenseStatic", decision_hz=m.decision_hz, velocity_filter=filt)
    row = run_episode(env, None, 5000)  # a tuning seed
    st = bench.safety_filter(filt).stats
    calls = np.asarray(row["filter_times_us"])
    per, shield = np.asarray(st.perception_times) * 1e6, np.asarray(st.shield_times) * 1e6
    assert len(per) == len(shield) == len(calls) > 100
    assert (per > 0).all() and (shield > 0).all() and (per + shield <= calls + 0.2).all()  # rows round to 0.1 us


def test_the_stage_means_of_the_slowest_calls_add_up_to_their_time():
    rng = np.random.default_rng(0)
    per, shield = rng.uniform(100, 300, 1000), rng.uniform(50, 150, 1000)
    shield[:10] += 1000  # ten slow decisions: the shield's
    call = per + shield + 40.0
    out = bench.stage_means(call, per, shield)
    slow = out["slowest_1pct"]
    assert slow["shield"] > 1000 and slow["rest"] == 40.0
    assert abs(sum(slow.values()) - call[call >= np.percentile(call, 99)].mean()) < 0.5
    assert abs(out["all"]["perception"] - per.mean()) < 0.1
