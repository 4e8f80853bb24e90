"""The identified vehicle model: its closed form against a numerical integration, and its
predictions against the MuJoCo quadrotor within the identified error bound."""

from __future__ import annotations

import numpy as np
import pytest

from uavnav_mj.safety.vehicle import IDENTIFIED, VehicleModel, fly, simulate_log


def test_closed_form_matches_numerical_integration():
    model = VehicleModel(k=3.3, delay=0.14, accel_max=4.5)
    rng = np.random.default_rng(0)
    dt = 0.001
    for _ in range(5):
        p0, v0 = rng.uniform(-5, 5, 2), rng.uniform(-4, 4, 2)
        u_now, u = rng.uniform(-5, 5, 2), rng.uniform(-5, 5, 2)
        t = np.arange(1, 21) * 0.1
        pos = model.rollout(p0, v0, u_now, u[None], t)[0]
        n = round(2.0 / dt)
        seq = np.repeat(u[None], n + 1, axis=0)
        before = np.repeat(u_now[None], round(model.delay / dt), axis=0)
        p, _ = simulate_log(model, p0, v0, seq, dt, u_before=before)
        ref = p[np.round(t / dt).astype(int)]
        assert np.abs(pos - ref).max() < 5e-3


def test_braking_distance_is_monotone_and_matches_its_rollout():
    m = IDENTIFIED
    d = [m.braking_distance(s) for s in (1.0, 3.0, 5.0)]
    assert d[0] < d[1] < d[2]
    pos = m.rollout(np.zeros(2), np.array([5.0, 0.0]), np.array([5.0, 0.0]), np.zeros((1, 2)), np.array([30.0]))
    assert pos[0, 0, 0] == pytest.approx(d[2], abs=1e-6)


@pytest.mark.parametrize("name,schedule", [
    ("rest->5", lambda t: (5.0, 0.0) if t >= 0.5 else (0.0, 0.0)),
    ("reverse 4", lambda t: (0.0, 0.0) if t < 0.5 else ((4.0, 0.0) if t < 3.0 else (-4.0, 0.0))),
    ("turn90 3", lambda t: (0.0, 0.0) if t < 0.5 else ((3.0, 0.0) if t < 3.0 else (0.0, 3.0))),
])
def test_model_predicts_the_quadrotor_within_its_error_bound(name, schedule):
    log = fly(schedule, 5.5)
    m = IDENTIFIED
    t = np.arange(1, 21) * 0.1
    for i0 in range(0, len(log["t"]) - 201, 25):
        u = log["u"][i0 + round(m.delay / 0.01)]  # held from the end of the delay on
        if not np.allclose(log["u"][i0 + round(m.delay / 0.01):i0 + 201], u):
            continue  # the shield certifies held commands only
        u_now = log["u"][max(0, i0 - 1)]
        pos = m.rollout(log["p"][i0], log["v"][i0], u_now, u[None], t)[0]
        true = log["p"][i0 + np.round(t / 0.01).astype(int)]
        err = np.hypot(*(pos - true).T)
        bound = m.error_bound(log["v"][i0], u[None], t)[0]
        assert np.all(err <= bound + 0.02), (name, log["t"][i0], err.max(), bound.max())


def test_switched_rollout_is_the_two_holds_in_sequence():
    m = IDENTIFIED
    p0, v0, u_now = np.array([1.0, 2.0]), np.array([3.0, -1.0]), np.array([2.0, 0.0])
    u, b = np.array([[-4.0, 1.0]]), np.array([[[0.0, 3.0]]])
    t = np.arange(1, 21) * 0.1
    pos = m.rollout_switch(p0, v0, u_now, u, b, 0.1, t)[0, 0]
    pd, vd = m.hold(p0, v0, u_now, np.array([m.delay]))
    p1, v1 = m.hold(pd[0], vd[0], u[0], np.array([0.1]))
    for k, tk in enumerate(t):
        if tk <= m.delay:
            ref = m.hold(p0, v0, u_now, np.array([tk]))[0][0]
        elif tk <= m.delay + 0.1:
            ref = m.hold(pd[0], vd[0], u[0], np.array([tk - m.delay]))[0][0]
        else:
            ref = m.hold(p1[0], v1[0], b[0, 0], np.array([tk - m.delay - 0.1]))[0][0]
        assert np.allclose(pos[k], ref, atol=1e-12)
