"""The model-predictive shield: admissible commands keep their clearance on the model (checked
by a brute-force rollout), unsafe nominals are replaced, moving obstacles are bounded-speed sets,
and a decision without an admissible command is counted."""

from __future__ import annotations

import numpy as np
import pytest

from uavnav_mj.safety import shieldloop
from uavnav_mj.safety.shield import Obstacles, Shield, ShieldParams, oracle_obstacles
from uavnav_mj.safety.vehicle import IDENTIFIED

ARENA = (100.0, 100.0)


def _brute_margin(shield: Shield, p, v, u, obs: Obstacles, backup) -> float:
    """The margin of command u then ``backup`` from the model and explicit loops (no vectorisation)."""
    m, prm = shield.model, shield.params
    t = shield.times
    u, backup = np.asarray(u, float), np.asarray(backup, float)
    pos = m.rollout_switch(p, v, shield.command, u[None], backup[None, None], 0.1, t)[0, 0]
    change = max(np.hypot(*(u - v)), np.hypot(*(backup - v)))
    worst = np.inf
    for k in range(len(t)):
        err = (m.error_rate + m.error_per_change * change) * t[k]
        x, y = pos[k]
        worst = min(worst, min(x, ARENA[0] - x, y, ARENA[1] - y) - prm.wall_clearance - err)
        for c, r, s in zip(obs.centres, obs.radii, obs.speeds):
            d = np.hypot(x - c[0], y - c[1]) - (r + 0.35 + prm.clearance + s * t[k]) - err
            worst = min(worst, d)
    return worst


def test_safe_nominal_is_kept_and_margin_matches_brute_force():
    sh = Shield()
    obs = Obstacles(np.array([[60.0, 50.0]]), np.array([2.0]), np.array([0.0]))
    d = sh(np.array([0.0, 3.0]), np.array([50.0, 50.0]), np.zeros(2), obs, ARENA, 0.35, 5.0)
    assert not d.overridden and d.safe
    sh.reset()
    assert d.margin == pytest.approx(_brute_margin(sh, [50.0, 50.0], [0.0, 0.0], [0.0, 3.0], obs, d.backup), abs=1e-9)


def test_command_into_an_obstacle_is_replaced_by_an_admissible_one():
    sh = Shield()
    p, v = np.array([50.0, 50.0]), np.array([4.0, 0.0])
    sh.reset(velocity=v)
    obs = Obstacles(np.array([[55.0, 50.0]]), np.array([1.5]), np.array([0.0]))
    d = sh(np.array([5.0, 0.0]), p, v, obs, ARENA, 0.35, 5.0)
    assert d.overridden and d.safe and d.nominal_margin < 0 <= d.margin
    sh2 = Shield()
    sh2.reset(velocity=v)
    assert _brute_margin(sh2, p, v, d.command, obs, d.backup) >= -1e-9
    # and it really misses the cylinder on the model, over the whole horizon
    pos = IDENTIFIED.rollout_switch(p, v, v, d.command[None], d.backup[None, None], 0.1,
                                    np.linspace(0.01, 2.0, 400))[0, 0]
    assert np.min(np.hypot(*(pos - obs.centres[0]).T)) > 1.5 + 0.35


def test_moving_obstacle_is_a_growing_disc():
    sh = Shield()
    p = np.array([50.0, 50.0])
    still = oracle_obstacles(np.array([[50.0, 54.0]]), np.array([1.0]), np.zeros((1, 2)))
    moving = oracle_obstacles(np.array([[50.0, 54.0]]), np.array([1.0]), np.array([[2.0, 0.0]]))
    hover = np.zeros((1, 2))
    m_still = sh.margins(p, np.zeros(2), hover, still, ARENA, 0.35)[0]
    m_moving = sh.margins(p, np.zeros(2), hover, moving, ARENA, 0.35)[0]
    assert m_still > 0 > m_moving  # a cylinder moving sideways could still turn toward a hovering UAV
    blind = Obstacles(moving.centres, moving.radii, moving.speeds)  # the same set, its velocity unknown
    assert sh.margins(p, np.zeros(2), hover, blind, ARENA, 0.35)[0] == m_moving  # a set, not a line
    d = sh(np.zeros(2), p, np.zeros(2), moving, ARENA, 0.35, 5.0)
    assert d.safe and d.backup[1] < 0  # certified only by fleeing, away from the cylinder


def test_no_admissible_command_is_counted_and_the_least_unsafe_is_flown():
    sh = Shield(ShieldParams(clearance=0.25))
    ring = np.array([[50 + 2.2 * np.cos(a), 50 + 2.2 * np.sin(a)] for a in np.linspace(0, 2 * np.pi, 12, False)])
    obs = Obstacles(ring, np.full(12, 1.0), np.full(12, 1.0))  # a closing ring of moving cylinders
    d = sh(np.array([5.0, 0.0]), np.array([50.0, 50.0]), np.zeros(2), obs, ARENA, 0.35, 5.0)
    assert not d.safe and sh.stats.unsafe == 1
    sh.reset()
    cands = sh.candidates(np.array([5.0, 0.0]), 5.0)
    assert len(cands) == 3 + 24 * 4 + 1 + 2  # scaled nominals, grid, zero, current command and its backup
    prof = sh.margin_profile(np.array([50.0, 50.0]), np.zeros(2), cands, obs, ARENA, 0.35)  # (C, B, T)
    w = np.exp(-sh.times / sh.params.urgency)
    score = ((np.minimum(prof, 0) * w).sum(axis=2) + 1e-3 * prof.min(axis=2)).max(axis=1)
    j = int(np.argmin(np.hypot(*(cands - d.command).T)))
    assert score[j] == pytest.approx(score.max())  # the least and latest violation


def test_walls_are_kept():
    sh = Shield()
    d = sh(np.array([-5.0, 0.0]), np.array([2.0, 50.0]), np.array([-3.0, 0.0]), Obstacles.empty(), ARENA, 0.35, 5.0)
    assert d.overridden and d.safe and d.command[0] > -5.0


def compiled_and_reference(rng, low, high):
    """A compiled shield and a NumPy one flying the same random command, and a random UAV position
    in [low, high]^2 and velocity."""
    fast, ref = Shield(compiled=True), Shield(compiled=False)
    u_now = rng.uniform(-5, 5, 2)
    fast.reset(u_now), ref.reset(u_now)
    return fast, ref, rng.uniform(low, high, 2), rng.uniform(-5, 5, 2)


@pytest.mark.skipif(not shieldloop.AVAILABLE, reason=f"no compiled shield: {shieldloop.REASON}")
@pytest.mark.parametrize("moving", [False, True])
def test_compiled_profile_equals_the_numpy_reference(moving):
    rng = np.random.default_rng(3)
    for _ in range(50):
        fast, ref, p, v = compiled_and_reference(rng, 5, 95)
        n = int(rng.integers(0, 25))
        obs = Obstacles(rng.uniform(0, 100, (n, 2)), rng.uniform(1, 3, n), rng.uniform(0, 2, n) * (rng.random(n) < .3),
                        drift=rng.uniform(-2, 2, (n, 2)) if moving else None)
        cands = np.concatenate([rng.uniform(-5, 5, (30, 2)), np.zeros((1, 2))])
        bk = fast.backups_for(cands, rng.uniform(-5, 5, (3, 2)))
        for buffers in (True, False):
            a = fast.margin_profile(p, v, cands, obs, ARENA, 0.35, 0.1, bk, buffers=buffers)
            b = ref.margin_profile(p, v, cands, obs, ARENA, 0.35, 0.1, bk, buffers=buffers)
            assert a.shape == b.shape == (31, 5, len(fast.times))
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)  # a few ulps: vectorised and libm exp
        full = fast.margin_profile(p, v, cands, obs, ARENA, 0.35, 0.1, bk)
        assert (a >= full).all()  # the buffers only take margin away


@pytest.mark.skipif(not shieldloop.AVAILABLE, reason=f"no compiled shield: {shieldloop.REASON}")
@pytest.mark.parametrize("steps", [5, 15, 20, 128])
def test_compiled_unsafe_scores_equal_the_numpy_expressions(steps):
    """``Shield.least_unsafe``'s scores, compiled and in NumPy, bit for bit: with and without the
    likely motion, with pairs that miss it and with none (then its violation is added)."""
    rng = np.random.default_rng(steps)
    weight = np.exp(-np.arange(1, steps + 1) * 0.1)
    branches = set()
    for k in range(40):
        prof = rng.normal(-0.5, 1.0, (30, 6, steps))
        likely = rng.normal(0.3, 1.0, (30, 6, steps))
        likely[..., 0] = -np.abs(likely[..., 0]) - 0.01  # every pair meets the likely motion ...
        if k % 2:  # ... but a few, which miss it all along the horizon
            clear_pairs = rng.random((30, 6)) < 0.05
            likely[clear_pairs] = np.abs(likely[clear_pairs]) + 0.01
        ref = (np.minimum(prof, 0.0) * weight).sum(axis=2) + 1e-3 * prof.min(axis=2)
        assert np.array_equal(shieldloop.unsafe_scores(prof, None, weight, 1.0), ref)
        clear = likely.min(axis=2) >= 0.0
        with_likely = (np.where(clear, ref, -np.inf) if clear.any()
                       else ref + 1.0 * (np.minimum(likely, 0.0) * weight).sum(axis=2))
        assert np.array_equal(shieldloop.unsafe_scores(prof, likely, weight, 1.0), with_likely)
        branches.add(bool(clear.any()))
        # a buffer no pair reaches: nothing counts as missing the likely motion, so its violation is added
        added = ref + 1.0 * (np.minimum(likely, 0.0) * weight).sum(axis=2)
        assert np.array_equal(shieldloop.unsafe_scores(prof, likely, weight, 1.0, 1e6), added)
    assert branches == {True, False}


@pytest.mark.skipif(not shieldloop.AVAILABLE, reason=f"no compiled shield: {shieldloop.REASON}")
def test_compiled_first_admissible_equals_the_reference_search():
    """The compiled search cuts pairs short; its answer is the chunked reference's, to the bit: the
    same candidate, its margin and its backup, or none. States near cylinders, so both cases come."""
    rng = np.random.default_rng(8)
    answers = set()
    for _ in range(300):
        fast, ref, p, v = compiled_and_reference(rng, 30, 70)
        n = int(rng.integers(1, 20))
        speeds = rng.uniform(0, 3, n) * (rng.random(n) < .5)
        obs = Obstacles(p + rng.uniform(-8, 8, (n, 2)), rng.uniform(1, 3, n), speeds, drift=rng.uniform(-2, 2, (n, 2)))
        cands = fast.candidates(rng.uniform(-5, 5, 2), 5.0)
        eight = 5.0 * np.stack([np.cos(np.arange(8) * np.pi / 4), np.sin(np.arange(8) * np.pi / 4)], axis=1)
        for extra in (None, eight):
            bk = fast.backups_for(cands, extra)
            a = fast.first_admissible(p, v, cands, obs, ARENA, 0.35, 0.1, bk)
            b = ref.first_admissible(p, v, cands, obs, ARENA, 0.35, 0.1, bk)
            assert (a is None) == (b is None)
            if a is not None:  # the first candidate >= 0 of the compiled full profile, its margin to the bit
                assert a[0] == b[0] and a[2] == b[2] and a[1] == pytest.approx(b[1], rel=0, abs=1e-12)  # ulps: exp
                pair = fast.margin_profile(p, v, cands, obs, ARENA, 0.35, 0.1, bk).min(axis=2)
                assert a[0] == int(np.flatnonzero(pair.max(axis=1) >= 0)[0]) and a[1] == pair[a[0]].max()
                assert a[2] == int(pair[a[0]].argmax())
            answers.add(a is None)
    assert answers == {True, False}


@pytest.mark.skipif(not shieldloop.AVAILABLE, reason=f"no compiled shield: {shieldloop.REASON}")
@pytest.mark.parametrize("name", ["oracle-cbf", "lidar-cbf"])
def test_episode_with_the_compiled_shield_flies_as_the_reference(name):
    from uavnav_mj.policies.methods import method, run_episode
    from uavnav_mj.task.env import UavNavEnv

    events = []
    for compiled in (True, False):
        filt = method(name).make_filter()
        filt.shield = Shield(filt.shield.params, compiled=compiled)
        env = UavNavEnv("DenseDynamic", decision_hz=10.0, velocity_filter=filt, track_clearance=True)
        row = run_episode(env, None, 5003)  # tuning seed; hover policy: v_des = 0, the shield flees moving cylinders
        events.append((row["outcome"], np.array([e[6:8] for e in filt.stats.events])))
        env.close()
    assert events[0][0] == events[1][0]
    np.testing.assert_allclose(events[0][1], events[1][1], rtol=0, atol=1e-9)


def crowded(rng, p, n_min=4):
    """Cylinders close around ``p``, some moving, a few of them fast: decisions with no admissible
    command, and some with only evasive ones."""
    n = int(rng.integers(n_min, 14))
    ang = rng.uniform(0, 2 * np.pi, n)
    centres = p + rng.uniform(1.6, 7.0, n)[:, None] * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    speeds = rng.uniform(0, 3, n) * (rng.random(n) < .6)
    vel = rng.uniform(-1, 1, (n, 2)) * speeds[:, None]
    return Obstacles(centres, rng.uniform(0.5, 1.5, n), speeds, vel)


@pytest.mark.skipif(not shieldloop.AVAILABLE, reason=f"no compiled shield: {shieldloop.REASON}")
@pytest.mark.parametrize("buffer", [0.0, 0.3])
def test_compiled_fallback_scores_the_pairs_that_can_win_as_the_full_profiles(buffer):
    """``shieldloop.least_unsafe`` cuts pairs short: each pair it finishes has the score of the full
    profiles (``unsafe_scores`` of ``margin_profile``), to the bit, each pair it cuts scores below the
    best competing one, and its search answers as ``first_of`` on the full profile."""
    rng = np.random.default_rng(21)
    sh = Shield()
    weight = np.exp(-sh.times / sh.params.urgency)
    seen = {"cut": 0, "finished": 0, "found": 0, "unsafe": 0, "clear": 0, "not clear": 0}
    for k in range(200):
        p, v = rng.uniform(20, 80, 2), rng.uniform(-5, 5, 2)
        sh.reset(rng.uniform(-5, 5, 2))
        obs = crowded(rng, p)
        cands = sh.candidates(rng.uniform(-5, 5, 2), 5.0)
        bk = sh.backups_for(cands, sh.params.evasive_backups and 5.0 * np.stack(
            [np.cos(np.arange(8) * np.pi / 4), np.sin(np.arange(8) * np.pi / 4)], axis=1))
        compete, exact = rng.random(len(cands)) < 0.8, rng.random(len(cands)) < 0.05
        args = (p, v, sh.command, cands, np.ascontiguousarray(bk), 0.1, sh.times, np.array(
            [IDENTIFIED.k, IDENTIFIED.delay, IDENTIFIED.accel_max, IDENTIFIED.error_rate, IDENTIFIED.error_per_change]),
            np.array([*ARENA, sh.params.wall_clearance]), obs.centres, obs.radii + 0.35 + sh.params.clearance,
            obs.speeds, np.zeros_like(obs.centres))
        prof = shieldloop.margin_profile(*args)
        likely_args = (np.array([IDENTIFIED.k, IDENTIFIED.delay, IDENTIFIED.accel_max, 0.0, 0.0]),
                       np.array([*ARENA, 0.0]), obs.radii + 0.35, np.zeros(len(obs.radii)), obs.velocities)
        likely = shieldloop.margin_profile(*args[:7], *likely_args[:2], obs.centres, *likely_args[2:])
        for lk in (None, likely_args):
            found, score = shieldloop.least_unsafe(*args, lk, weight, 1.0, compete, exact, search=bool(k % 2),
                                                   likely_buffer=buffer)
            if found is not None:
                assert found == sh.first_of(prof.min(axis=2))
                seen["found"] += 1
                continue
            if k % 2:
                assert sh.first_of(prof.min(axis=2)) is None
            full = shieldloop.unsafe_scores(prof, None if lk is None else likely, weight, 1.0, buffer)
            if lk is not None:
                seen["clear" if (likely.min(axis=2) >= buffer).any() else "not clear"] += 1
            keep = (compete | exact)[:, None] & np.isfinite(score)
            assert np.array_equal(score[keep], full[keep])  # finished: to the bit
            best = np.where(compete[:, None], full, -np.inf).max()
            cut = (compete[:, None] & ~np.isfinite(score) & np.isfinite(full))
            assert (full[cut] < best).all()  # cut: could not have won
            assert np.array_equal(score[exact], np.where(np.isfinite(full[exact]), full[exact], -np.inf))
            if best > -np.inf:  # the winner, and the first pair to reach it
                ours = np.where(compete[:, None], score, -np.inf)
                assert ours.max() == best and np.argmax(ours) == np.argmax(np.where(compete[:, None], full, -np.inf))
            seen["cut"] += int(cut.sum())
            seen["finished"] += int(keep.sum())
            seen["unsafe"] += 1
    assert all(seen.values()), seen  # every branch came, and pairs were cut


@pytest.mark.skipif(not shieldloop.AVAILABLE, reason=f"no compiled shield: {shieldloop.REASON}")
@pytest.mark.parametrize("buffer", [0.0, 0.3])
def test_compiled_unsafe_decisions_choose_as_the_reference(buffer):
    """Decisions in crowds, three in a row (so ``commit`` holds the command flown), compiled and in
    NumPy: the same command, its safety and its margin (with the likely motion's test at bare
    distance, and with a buffer)."""
    rng = np.random.default_rng(22)
    unsafe = held = 0
    for _ in range(60):
        fast, ref, p, v = compiled_and_reference(rng, 20, 80)
        fast.params = ref.params = ShieldParams(likely_buffer=buffer)
        obs = crowded(rng, p)
        for _ in range(3):
            nominal, flown = rng.uniform(-5, 5, 2), fast.command.copy()
            a = fast(nominal, p, v, obs, ARENA, 0.35, 5.0)
            b = ref(nominal, p, v, obs, ARENA, 0.35, 5.0)
            assert np.array_equal(a.command, b.command) and a.safe == b.safe
            assert a.margin == pytest.approx(b.margin, rel=0, abs=1e-9)
            np.testing.assert_array_equal(a.backup, b.backup)
            unsafe += not a.safe
            held += (not a.safe) and fast.stats.unsafe > 1 and np.array_equal(a.command, flown)
            p, v = p + 0.1 * v, 0.8 * v + 0.2 * a.command
    assert unsafe > 20 and held > 5, (unsafe, held)  # the commit rule came too


def test_with_no_admissible_command_the_likely_motion_weighs_in():
    # six cylinders around the UAV with gaps of ~1.6 m between them, any of which could close at
    # 2 m/s: nothing is admissible against the sets, but they are at rest now
    ang = np.linspace(0, 2 * np.pi, 6, False)
    ring = 50.0 + 3.2 * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    obs = Obstacles(ring, np.full(6, 0.8), np.full(6, 2.0), np.zeros((6, 2)))
    p, v = np.array([50.0, 50.0]), np.zeros(2)
    clear = {}
    for weight in (1.0, 0.0):
        sh = Shield(ShieldParams(likely_weight=weight))
        d = sh(np.zeros(2), p, v, obs, ARENA, 0.35, 5.0)
        assert not d.safe and sh.stats.unsafe == 1 and sh.stats.likely == int(weight > 0)
        sh.reset()
        clear[weight] = sh.margins(p, v, d.command[None], obs.likely(), ARENA, 0.35)[0]
    assert clear[1.0] >= 0.0 and clear[1.0] >= clear[0.0]  # clear of the ring as it is now


def test_with_no_admissible_command_the_command_being_flown_is_not_reversed():
    sh = Shield()
    sh.reset(np.array([3.0, 0.0]))  # flying east
    cands = np.array([[-5.0, 0.0], [0.0, 5.0], [0.0, 0.0], [-0.1, 0.2]])  # reversal, turn, brake, slow
    prof = np.full((4, 2, len(sh.times)), -1.0)
    prof[0] = -0.1  # the reversal violates least
    assert sh.least_unsafe(cands, prof) != (0, 0) and sh.least_unsafe(cands, prof)[0] != 0
    off = Shield(ShieldParams(unsafe_no_reversal=False))
    off.reset(np.array([3.0, 0.0]))
    assert off.least_unsafe(cands, prof)[0] == 0
    likely = np.zeros_like(prof)
    likely[1] = -5.0  # the turn runs into what is coming now
    assert sh.least_unsafe(cands, np.full_like(prof, -1.0), likely)[0] != 1
    sh.reset()  # at rest nothing is a reversal
    assert sh.least_unsafe(cands, prof)[0] == 0
    assert sh.least_unsafe(cands, prof, velocity=np.array([2.0, 0.5]))[0] != 0  # braked, still flying east


def test_a_braked_reversal_is_still_a_reversal_of_the_velocity_flown_when_asked():
    p, v = np.array([50.0, 50.0]), np.array([0.0, 4.5])  # flying north, command braked to zero
    turn = np.array([4.5, -2.0])  # south-east: a reversal of the velocity
    for flag, braked in ((False, False), (True, True)):
        sh = Shield(ShieldParams(reversal_of_velocity=flag))
        sh.reset(np.zeros(2))
        d = sh(turn, p, v, Obstacles.empty(), ARENA, 0.35, 5.0)
        assert (sh.stats.reversals == 1) == braked
        assert (float(np.hypot(*d.command)) == 0.0) == braked


def test_the_tracked_shields_horizon_covers_a_full_brake_from_v_max():
    """The round-5 horizon (1.5 s) still holds the braking backup to rest: commanded at the next
    decision from 5 m/s, what is left to fly after the horizon is under 0.1 m, inside ``clearance``."""
    from uavnav_mj.safety.params import SHIELD_PARAMS, TRACKED_SHIELD_PARAMS

    v = np.array([5.0, 0.0])
    for params in (TRACKED_SHIELD_PARAMS, SHIELD_PARAMS):
        h = params.horizon
        pos = IDENTIFIED.rollout_switch(np.zeros(2), v, v, v[None], np.zeros((1, 1, 2)), params.step,
                                        np.array([h, h + 30.0]))[0, 0, :, 0]
        left = pos[1] - pos[0]
        assert 0.0 < left < 0.1 < params.clearance, (h, left)
    assert TRACKED_SHIELD_PARAMS.horizon < SHIELD_PARAMS.horizon  # the round-2 filters keep theirs


def test_turned_nominals_are_candidates_at_the_nominals_speed():
    sh = Shield(ShieldParams(turns=(15.0, 90.0)))
    nominal = np.array([3.0, 4.0])
    cands = sh.candidates(nominal, 5.0)
    turned = cands[3:7]
    assert np.allclose(np.hypot(*turned.T), 5.0)
    angles = np.degrees(np.arctan2(turned[:, 1], turned[:, 0]) - np.arctan2(4.0, 3.0))
    assert np.allclose(np.sort((angles + 180) % 360 - 180), [-90, -15, 15, 90])
    assert len(Shield(ShieldParams()).candidates(nominal, 5.0)) == len(cands) - 4  # none by default
    with pytest.raises(ValueError, match="turns"):
        ShieldParams(turns=(200.0,))


def test_likely_keep_flies_the_pair_that_keeps_most_from_the_likely_motion_then_the_sets_decide():
    from uavnav_mj.safety.params import LIKELY_KEEP_TIE

    sh = Shield(ShieldParams(likely_keep=0.5))
    cands = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, -1.0], [-1.0, 0.0]])  # at rest: no reversal
    n_t = len(sh.times)
    prof = np.full((4, 2, n_t), -1.0)
    prof[0] = -0.01  # breaks the sets least
    likely = np.full((4, 2, n_t), 0.9)
    likely[0, :, -1] = 0.005  # ... but misses the likely motion by 5 mm at the horizon's end
    likely[1, :, 3] = 0.48  # keeps 0.48 m: within the tie of the capped 0.5
    likely[2, 1] = 0.6  # keeps more than the cap: counts as the cap
    prof[1, 0] = -0.5
    prof[2, 1] = -0.9
    j, b = sh.least_unsafe(cands, prof, likely)
    assert (j, b) == (1, 0)  # among the pairs keeping >= 0.5 - tie, the one that breaks the sets least
    assert LIKELY_KEEP_TIE > 0.02
    base = Shield()  # the shipped test: 5 mm is clear, and then the sets alone decide
    assert base.least_unsafe(cands, prof, likely)[0] == 0
    none = np.full((4, 2, n_t), -0.3)  # every pair runs into the likely motion: the least deep ones compete
    none[3] = -0.1
    assert sh.least_unsafe(cands, prof, none)[0] == 3
    with pytest.raises(ValueError, match="likely_keep"):
        ShieldParams(likely_keep=-1.0)
