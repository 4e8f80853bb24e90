"""Reward = sum of logged terms; the shaping terms are exact potential differences."""

import numpy as np
import pytest

from uavnav_mj.config import PBRSReward
from uavnav_mj.env import UavNavEnv


def run(env, seed, steps=200):
    rng = np.random.default_rng(seed)
    _, info = env.reset(seed=seed)
    out = [(None, info)]
    for _ in range(steps):
        _, r, term, trunc, info = env.step(np.array([rng.uniform(0, 1), rng.uniform(-1, 1)]))
        out.append((r, info))
        if term or trunc:
            break
    return out


@pytest.mark.parametrize("world", ["DenseStatic", "Train"])
@pytest.mark.parametrize("reward", ["pbrs", "baseline"])
def test_reward_is_sum_of_logged_terms(world, reward):
    for seed in range(3):
        for r, info in run(UavNavEnv(world, reward=reward), seed)[1:]:
            terms = {k: v for k, v in info.items() if k.startswith("reward_")}
            assert len(terms) == 6
            assert r == pytest.approx(sum(terms.values()), abs=1e-9)


@pytest.mark.parametrize("gamma", [0.99, None])
def test_shaping_terms_are_exact_potential_differences(gamma):
    cfg = PBRSReward(gamma=gamma)
    ends = set()
    for seed in range(6):
        steps = run(UavNavEnv("DenseStatic", reward=cfg), seed)
        for (_, prev), (_, cur) in zip(steps[:-1], steps[1:]):
            terminal = cur["outcome"] in ("success", "collision", "out_of_bounds")
            for key in ("D", "Theta", "obs"):
                phi_next = 0.0 if (terminal and gamma is not None) else (gamma or 1.0) * cur["potential"][key]
                assert cur["reward_" + key] == pytest.approx(phi_next - prev["potential"][key], abs=1e-9)
            assert cur["reward_V"] == pytest.approx(cfg.k_V * (np.hypot(*cur["v_des"]) - cfg.v_c), abs=1e-9)
        ends.add(steps[-1][1]["outcome"])
    assert ends & {"collision", "out_of_bounds", "success"}  # terminal steps were exercised


def test_failure_and_success_terms():
    for _, info in run(UavNavEnv("DenseStatic"), 0, steps=400)[1:]:
        if info["outcome"] in ("collision", "out_of_bounds"):
            assert info["reward_C"] == -100.0 and info["reward_T"] == 0.0
        elif info["outcome"] == "success":
            assert info["reward_T"] == 100.0
        else:
            assert info["reward_C"] == 0.0 and info["reward_T"] == 0.0


def test_cautious_reward_changes_the_failure_penalty_only():
    """Same seeded flight under "pbrs" and "pbrs-cautious": every logged term equal but reward_C,
    which is -300 instead of -100 at the failure."""
    plain, cautious = (run(UavNavEnv("DenseStatic", reward=name), 0, steps=400) for name in ("pbrs", "pbrs-cautious"))
    assert len(plain) == len(cautious)
    assert plain[-1][1]["outcome"] in ("collision", "out_of_bounds")  # the failure was exercised
    for (r0, a), (r1, b) in zip(plain[1:], cautious[1:]):
        terms = [k for k in a if k.startswith("reward_")]
        assert all(a[k] == b[k] for k in terms if k != "reward_C")
        assert b["reward_C"] == 3.0 * a["reward_C"]
        assert r1 - r0 == pytest.approx(b["reward_C"] - a["reward_C"], abs=1e-9)
    assert cautious[-1][1]["reward_C"] == -300.0


def test_2hz_reward_halves_the_speed_term_only():
    """Same seeded flight at 2 Hz under "pbrs" and "pbrs-2hz": every logged term equal but the
    speed term reward_V, which is half (the paper's reward per second of flight at twice its rate)."""
    plain, half = (run(UavNavEnv("DenseStatic", decision_hz=2.0, reward=name), 1, steps=300)
                   for name in ("pbrs", "pbrs-2hz"))
    assert len(plain) == len(half) > 10
    assert any(info["reward_V"] != 0.0 for _, info in plain[1:])
    for (r0, a), (r1, b) in zip(plain[1:], half[1:]):
        assert all(a[k] == b[k] for k in a if k.startswith("reward_") and k != "reward_V")
        assert b["reward_V"] == pytest.approx(0.5 * a["reward_V"], rel=1e-12, abs=1e-15)
        assert r1 - r0 == pytest.approx(b["reward_V"] - a["reward_V"], abs=1e-9)


def test_wilson_interval_against_known_values():
    from uavnav_mj.stats import wilson

    lo, hi = wilson(100, 100)
    assert lo == pytest.approx(0.96300, abs=1e-4) and hi == 1.0
    lo, hi = wilson(98, 100)
    assert lo == pytest.approx(0.92997, abs=1e-4) and hi == pytest.approx(0.99449, abs=1e-4)
    assert wilson(0, 5000)[1] == pytest.approx(7.68e-4, rel=1e-2)  # zero in 5000: rate below 0.077 %
    with pytest.raises(ValueError, match="k=3, n=2"):
        wilson(3, 2)
