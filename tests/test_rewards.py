"""Reward = sum of logged terms; the shaping terms are exact potential differences."""

import numpy as np
import pytest

from uavnav_mj.core.config import PBRSReward
from uavnav_mj.core.geometry import wrap_angle
from uavnav_mj.task.env import UavNavEnv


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


def test_stopping_overlap_against_hand_computed_distances():
    """One decision's flight plus braking at a_max: at 5 m/s head-on with tau = 1 s and 2 m/s^2 the
    UAV needs 5 + 25 / 4 = 11.25 m; a return 5 m away (4.65 m beyond r_uav) overlaps by 0.5867."""
    from uavnav_mj.task.rewards import stopping_overlap

    r_uav, a_max = 0.35, 2.0
    assert stopping_overlap(np.array([5.0]), np.array([5.0]), r_uav, a_max, 1.0) == pytest.approx(1 - 4.65 / 11.25)
    # room to stop, receding, or passing abeam (no closing speed): no penalty
    assert stopping_overlap(np.array([12.0]), np.array([5.0]), r_uav, a_max, 1.0) == 0.0
    assert stopping_overlap(np.array([1.0, 2.0]), np.array([-3.0, 0.0]), r_uav, a_max, 1.0) == 0.0
    # contact while closing is the full penalty, and the largest ray wins
    assert stopping_overlap(np.array([0.3, 50.0]), np.array([0.1, 5.0]), r_uav, a_max, 1.0) == 1.0
    ranges, closing = np.array([3.0, 8.0, 20.0]), np.array([2.0, 4.0, 5.0])
    need = closing * 1.0 + closing**2 / (2 * a_max)
    expected = max(0.0, *(1 - (ranges - r_uav) / need))
    assert stopping_overlap(ranges, closing, r_uav, a_max, 1.0) == pytest.approx(expected)
    # tau = 0: braking alone (1 m/s closing needs 0.25 m)
    assert stopping_overlap(np.array([0.45]), np.array([1.0]), r_uav, a_max, 0.0) == pytest.approx(1 - 0.1 / 0.25)
    with pytest.raises(ValueError, match="one entry a ray"):
        stopping_overlap(np.zeros(9), np.zeros(8), r_uav, a_max, 1.0)
    with pytest.raises(ValueError, match="a_max=0.0"):
        stopping_overlap(np.zeros(2), np.zeros(2), r_uav, 0.0, 1.0)


def test_brake_reward_adds_the_stopping_penalty_only():
    """Same seeded flight under "pbrs" and "pbrs-brake": the paper's six terms equal, and one more,
    reward_B = -stopping_overlap of the sensing the UAV arrived at, recomputed here from the fan
    ranges, the fan's world azimuths and the velocity; the paper's reward has no reward_B. A steady
    speed with small turns flies seed 4 into a cylinder, so the penalty rises before the contact."""
    from uavnav_mj.task.rewards import stopping_overlap

    def steady(env, seed, steps=300):
        rng = np.random.default_rng(seed)
        env.reset(seed=seed)
        for _ in range(steps):
            _, r, term, trunc, info = env.step(np.array([0.2, rng.uniform(-0.3, 0.3)]))
            yield r, info, term or trunc, env
            if term or trunc:
                return

    plain = list(steady(UavNavEnv("DenseStatic", reward="pbrs", action="speed"), 4))
    penalties = []
    for (r0, a, _, _), (r1, b, end, env) in zip(plain, steady(UavNavEnv("DenseStatic", reward="pbrs-brake",
                                                                          action="speed"), 4)):
        assert "reward_B" not in a
        assert all(a[k] == b[k] for k in a if k.startswith("reward_"))
        sim, cfg = env.unwrapped.sim, env.unwrapped.config
        az, v = sim.fan_azimuths, sim.velocity
        expected = stopping_overlap(sim.fan_ranges, v[0] * np.cos(az) + v[1] * np.sin(az), cfg.r_uav, cfg.a_max, 1.0)
        assert b["reward_B"] == pytest.approx(-expected, abs=1e-12)
        assert r1 - r0 == pytest.approx(b["reward_B"], abs=1e-9)
        penalties.append(b["reward_B"])
        if end:
            break
    assert b["outcome"] == "collision"
    assert min(penalties) < -0.5 and max(penalties) == 0.0  # both cases were flown


def test_wall_returns_name_each_wall_with_the_velocity_toward_it():
    """In a 100 x 80 m arena at (10, 70): east 90 m, north 10 m, west 10 m, south 70 m; flying at
    (3, -4) m/s closes on the east and south walls and opens from the others."""
    from uavnav_mj.task.rewards import wall_returns

    ranges, closing = wall_returns(10.0, 70.0, 3.0, -4.0, 100.0, 80.0)
    assert ranges.tolist() == [90.0, 10.0, 10.0, 70.0]
    assert closing.tolist() == [3.0, -4.0, -3.0, 4.0]


def test_brake_walls_needs_the_penalty_it_extends():
    with pytest.raises(ValueError, match="brake_walls=True needs k_B > 0.*k_B=0.0"):
        PBRSReward(brake_walls=True)
    with pytest.raises(ValueError, match="brake_walls must be True or False, got 'no'"):
        PBRSReward(k_B=1.0, brake_walls="no")


def test_brake_walls_counts_the_walls_as_returns():
    """"pbrs-brake-walls": the fan's returns and the four walls (distance to each, the velocity toward
    it). Seed 0 of TrainWalls starts at rest 4.3 m from the north wall; flown north at speed, it is
    penalised for the wall before it leaves the arena, and the penalty is the larger of the fan's and
    the walls' overlaps, where "pbrs-brake" on the same flight has the fan's alone."""
    from uavnav_mj.task.rewards import stopping_overlap, wall_returns

    env = UavNavEnv("TrainWalls", reward="pbrs-brake-walls", action="speed")
    plain = UavNavEnv("TrainWalls", reward="pbrs-brake", action="speed")
    for e in (env, plain):
        e.reset(seed=0)
    walls_seen = 0
    for _ in range(40):
        turn = float(np.clip(wrap_angle(np.pi / 2 - env.unwrapped.sim.yaw) / (np.pi / 4), -1, 1))
        (_, _, end, trunc, b), (_, _, _, _, a) = (e.step(np.array([0.0, turn])) for e in (env, plain))
        sim, cfg = env.unwrapped.sim, env.unwrapped.config
        (x, y), v, az = sim.position[:2], sim.velocity, sim.fan_azimuths
        walls = stopping_overlap(*wall_returns(x, y, v[0], v[1], cfg.world.width, cfg.world.height),
                                 cfg.r_uav, cfg.a_max, 1.0)
        fan = stopping_overlap(sim.fan_ranges, v[0] * np.cos(az) + v[1] * np.sin(az), cfg.r_uav, cfg.a_max, 1.0)
        assert b["reward_B"] == pytest.approx(-max(walls, fan), abs=1e-12)
        assert a["reward_B"] == pytest.approx(-fan, abs=1e-12)
        walls_seen += walls > fan
        if end or trunc:
            break
    assert walls_seen > 0 and b["outcome"] == "out_of_bounds"


def test_wilson_interval_against_known_values():
    from uavnav_mj.core.stats import wilson

    lo, hi = wilson(100, 100)
    assert lo == pytest.approx(0.96300, abs=1e-4) and hi == 1.0
    lo, hi = wilson(98, 100)
    assert lo == pytest.approx(0.92997, abs=1e-4) and hi == pytest.approx(0.99449, abs=1e-4)
    assert wilson(0, 5000)[1] == pytest.approx(7.68e-4, rel=1e-2)  # zero in 5000: rate below 0.077 %
    with pytest.raises(ValueError, match="k=3, n=2"):
        wilson(3, 2)
