"""Sensing faults as environment options (``range_noise``, ``range_dropout``, ``sensing_latency``,
``obstacle_speed_max``): what the policy and the filter read, against the simulator's exact scan."""

import numpy as np
import pytest

from uavnav_mj.task.env import UavNavEnv

STEP = np.array([0.6, 0.1])


def _rollout(steps: int = 12, seed: int = 5001, **faults):
    """(delivered scans, exact scans, observations, filter inputs' rings) of a short seeded flight."""
    env = UavNavEnv("DenseStatic", decision_hz=10.0, **faults)
    obs, _ = env.reset(seed=seed)
    delivered, exact, observations, filter_rings = [env.scan], [env.sim.ring_ranges], [obs], []
    for _ in range(steps):
        filter_rings.append(env.filter_input(np.zeros(2)).ring_ranges)
        obs, _, term, trunc, _ = env.step(STEP)
        delivered.append(env.scan)
        exact.append(env.sim.ring_ranges)
        observations.append(obs)
        if term or trunc:
            break
    return env, delivered, exact, observations, filter_rings


def test_without_faults_the_scan_is_the_simulators_and_the_flight_is_unchanged():
    env, delivered, exact, obs, _ = _rollout()
    assert all(np.array_equal(s.ring, e) for s, e in zip(delivered, exact))
    _, _, _, obs_zero, _ = _rollout(range_noise=0.0, range_dropout=0.0, sensing_latency=0, obstacle_speed_max=None)
    assert all(np.array_equal(a, b) for a, b in zip(obs, obs_zero))  # explicit zeros: bit for bit the same


def test_range_noise_has_the_asked_standard_deviation_and_stays_within_the_cap():
    env, delivered, exact, _, _ = _rollout(steps=40, range_noise=0.05)
    err = np.concatenate([s.ring - e for s, e in zip(delivered, exact)])
    live = np.concatenate([e < env.config.r_cap - 1.0 for e in exact])  # clipping at r_cap biases the rest
    assert 0.04 < float(np.std(err[live])) < 0.06 and abs(float(np.mean(err[live]))) < 0.01
    assert all(((s.ring >= 0) & (s.ring <= env.config.r_cap)).all() for s in delivered)


def test_dropout_loses_returns_at_the_asked_rate_and_a_lost_one_reads_r_cap():
    env, delivered, exact, _, _ = _rollout(steps=40, range_dropout=0.3)
    r_cap = env.config.r_cap
    echoes = np.concatenate([e < r_cap for e in exact])
    lost = np.concatenate([(s.ring == r_cap) & (e < r_cap) for s, e in zip(delivered, exact)])
    kept = np.concatenate([s.ring == e for s, e in zip(delivered, exact)])
    assert 0.22 < lost.sum() / echoes.sum() < 0.38
    assert np.all(kept | lost)  # a return is either exact or lost: dropout adds no noise


def test_latency_delivers_the_scan_of_earlier_updates():
    _, delivered, exact, _, _ = _rollout(sensing_latency=2)
    assert np.array_equal(delivered[0].ring, exact[0]) and np.array_equal(delivered[1].ring, exact[0])
    for k in range(2, len(delivered)):
        assert np.array_equal(delivered[k].ring, exact[k - 2]), k


def test_the_policy_and_the_filter_read_the_same_corrupted_scan():
    env, delivered, _, obs, filter_rings = _rollout(seed=5003, range_noise=0.05, range_dropout=0.1)  # fan echoes
    for k, ring in enumerate(filter_rings):
        assert np.array_equal(ring, delivered[k].ring), k
    _, _, exact, obs_nominal, _ = _rollout(seed=5003)
    assert any(not np.array_equal(d.ring, e) for d, e in zip(delivered, exact))
    assert any(not np.array_equal(a, b) for a, b in zip(obs, obs_nominal))  # the observation's fan is corrupted


def test_noise_leaves_a_ray_that_saw_nothing_at_r_cap():
    env, delivered, exact, _, _ = _rollout(steps=20, range_noise=0.1)
    r_cap = env.config.r_cap
    for s, e in zip(delivered, exact):
        assert np.array_equal(s.ring == r_cap, e == r_cap)  # no phantom returns on the 50 m circle


def test_faults_leave_later_unseeded_episodes_worlds_alone():
    a, b = UavNavEnv("DenseStatic", decision_hz=10.0, range_noise=0.05), UavNavEnv("DenseStatic", decision_hz=10.0)
    a.reset(seed=7)
    b.reset(seed=7)
    a.reset()
    b.reset()  # the second episode draws from the generator the first left
    assert np.array_equal(a.layout.static_xy, b.layout.static_xy) and np.array_equal(a.target, b.target)


def test_faults_are_seeded_and_leave_the_world_as_it_was():
    a, da, _, oa, _ = _rollout(range_noise=0.03, range_dropout=0.1)
    b, db, _, ob, _ = _rollout(range_noise=0.03, range_dropout=0.1)
    assert all(np.array_equal(x.ring, y.ring) for x, y in zip(da, db))
    assert all(np.array_equal(x, y) for x, y in zip(oa, ob))
    c = UavNavEnv("DenseStatic", decision_hz=10.0)
    c.reset(seed=5001)
    a.reset(seed=5001)
    assert np.array_equal(a.layout.static_xy, c.layout.static_xy) and np.array_equal(a.position, c.position)
    assert np.array_equal(a.target, c.target)


def test_obstacle_speed_max_sets_the_cylinders_top_speed():
    speeds = []
    for seed in range(5000, 5010):
        env = UavNavEnv("DenseDynamic", obstacle_speed_max=3.0)
        env.reset(seed=seed)
        _, _, vel = env.obstacles()
        speeds.append(np.hypot(vel[:, 0], vel[:, 1]))
    speeds = np.concatenate(speeds)
    assert env.config.world.dynamic_speed_range == (0.5, 3.0)
    assert speeds.max() <= 3.0 + 1e-9 and speeds.max() > 2.0


@pytest.mark.parametrize("faults, message", [
    ({"range_noise": -0.1}, "range_noise=-0.1 must be a standard deviation >= 0, in m"),
    ({"range_dropout": 1.5}, r"range_dropout=1.5 must be a probability per return in \[0, 1\]"),
    ({"sensing_latency": 0.5}, "sensing_latency=0.5 must be a whole number"),
    ({"obstacle_speed_max": -1.0}, "obstacle_speed_max=-1.0 must be a speed >= 0"),
])
def test_bad_fault_values_are_named(faults, message):
    with pytest.raises(ValueError, match=message):
        UavNavEnv("DenseStatic", **faults)


def test_the_benchmark_records_the_conditions_in_every_row(tmp_path):
    from uavnav_mj.eval import benchmark

    res = benchmark(filter="goal-cbf", worlds=["DenseStatic"], episodes=1, seed=5002,
                    conditions={"range_noise": 0.02, "range_dropout": 0.0})
    assert res.rows[0]["conditions"] == {"range_noise": 0.02}
    nominal = benchmark(filter="goal-cbf", worlds=["DenseStatic"], episodes=1, seed=5002)
    assert "conditions" not in nominal.rows[0]
    with pytest.raises(ValueError, match="condition 'noise' is not one of"):
        benchmark(filter="goal-cbf", worlds=["DenseStatic"], episodes=1, conditions={"noise": 0.1})


def test_the_command_line_conditions_parse_to_the_checked_ones():
    """``add_condition_arguments`` / ``conditions_of``: the benchmark's flags, shared by the tracing
    scripts; nominal values drop out and a bad one is named."""
    import argparse

    import pytest

    from uavnav_mj.eval.episodes import add_condition_arguments, conditions_of

    p = argparse.ArgumentParser()
    add_condition_arguments(p)
    assert conditions_of(p.parse_args([])) == {}
    assert conditions_of(p.parse_args(["--range-noise", "0.05", "--sensing-latency", "1"])) == \
        {"range_noise": 0.05, "sensing_latency": 1}
    with pytest.raises(ValueError, match="range_dropout"):
        conditions_of(p.parse_args(["--range-dropout", "1.5"]))
