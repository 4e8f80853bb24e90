"""The CLF-CBF-QP filters: QP answers against the constraints and a second solver, the obstacle
estimates on hand-made point clouds, the configuration checks, and a hostile rollout."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from uavnav_mj.policies.methods import LIDAR_PARAMS
from uavnav_mj.safety.cbf import (
    CBFParams,
    Circle,
    SafetyFilter,
    circles_from_cluster,
    cluster_returns,
    fit_circle,
    paper_circle,
    solve_qp,
)
from uavnav_mj.task.filters import FilterInput


def _inp(position, v_des, target=(50.0, 95.0), target_velocity=(0.0, 0.0), ranges=None, angles=None,
         time=0.0, v_max=5.0) -> FilterInput:
    ranges = np.full(24, 50.0) if ranges is None else np.asarray(ranges, float)
    angles = np.radians(15.0 * np.arange(24)) if angles is None else np.asarray(angles, float)
    return FilterInput(
        time=time, period=0.1, position=np.asarray(position, float), velocity=np.zeros(2), yaw=0.0,
        v_des=np.asarray(v_des, float), ring_ranges=ranges, ring_angles=angles, r_cap=50.0, v_max=v_max,
        target=np.asarray(target, float), target_velocity=np.asarray(target_velocity, float),
        target_speed_max=1.0, arena=(100.0, 100.0), r_uav=0.35, oracle_obstacle_xy=np.zeros((0, 2)),
        oracle_obstacle_r=np.zeros(0), oracle_obstacle_vel=np.zeros((0, 2)),
    )


coord = st.floats(2.0, 98.0)
vel = st.floats(-5.0, 5.0)


@st.composite
def qp_instances(draw):
    pos = np.array([draw(coord), draw(coord)])
    target = np.array([draw(coord), draw(coord)])
    v_des = np.array([draw(vel), draw(vel)])
    circles = []
    for _ in range(draw(st.integers(0, 4))):
        ang, dist = draw(st.floats(0, 2 * math.pi)), draw(st.floats(0.3, 8.0))
        centre = pos + dist * np.array([math.cos(ang), math.sin(ang)])
        circles.append(Circle(centre, draw(st.floats(0.0, 3.0)), np.array([draw(st.floats(-2, 2)),
                                                                            draw(st.floats(-2, 2))]),
                              draw(st.floats(-1.0, 1.0))))
    params = CBFParams(speed_polygon=draw(st.booleans()), lambda_slack=draw(st.sampled_from([10.0, 1e3])))
    return _inp(pos, v_des, target=target, target_velocity=(draw(st.floats(-1, 1)), 0.0)), circles, params


_ZERO = np.zeros(2)
_FAR_ONLY = (  # found by CI: feasible only with |v| ~ 250 m/s and a CLF slack ~ 1e4 (no speed polygon)
    _inp((2.0, 54.0), (0.0, 0.0), target=(2.0, 2.0)),
    [Circle(np.array([1.00744242, 53.87822378]), 0.0, _ZERO, 0.0), Circle(np.array([3.0, 54.0]), 0.0, _ZERO, 0.0),
     Circle(np.array([2.99267711, 54.12079802]), 1.0, _ZERO, 0.0)],
    CBFParams(speed_polygon=False, lambda_slack=10.0))
REACH = 1e3
"""A QP whose every feasible point has an entry beyond this (a speed of 200 v_max, a slack of 1e3) is
feasible only in exact arithmetic: a solver may call it infeasible, and the filter then falls back."""


@settings(max_examples=300, deadline=None)
@given(qp_instances())
@example(_FAR_ONLY)
def test_qp_meets_constraints_and_matches_second_solver(instance):
    inp, circles, params = instance
    filt = SafetyFilter(params, source="paper")
    H, f, A, b, kinds, _ = filt.qp(inp, inp.v_des, circles)
    a = solve_qp(H, f, A, b, "daqp")
    p = solve_qp(H, f, A, b, "proxsuite")
    if not _feasible(A, b):  # an LP (HiGHS) is the referee on feasibility
        assert a.status == "infeasible", a.status
        assert not p.ok, p.status
        return
    if not _feasible(A, b, bound=REACH):  # feasible only far out: any answer given must be the optimum
        if a.ok:
            _assert_kkt(H, f, A, b, a.x)
        return
    assert a.ok, a.status
    _assert_kkt(H, f, A, b, a.x)
    # proxsuite (ALM) sometimes stalls on badly scaled instances (CLF slack ~ 1e2, iteration
    # limit): never a wrong answer, and when it certifies one it matches daqp.
    assert p.ok or p.status == "iteration_limit", p.status
    if p.ok:
        np.testing.assert_allclose(a.x, p.x, atol=1e-4)


def _feasible(A, b, bound: float | None = None) -> bool:
    """Whether some x has A x <= b (with every |x_i| <= bound, if given)."""
    from scipy.optimize import linprog

    box = (None, None) if bound is None else (-bound, bound)
    res = linprog(np.zeros(A.shape[1]), A_ub=A, b_ub=b, bounds=[box] * A.shape[1], method="highs")
    return res.status == 0


def _assert_kkt(H, f, A, b, x, tol=1e-6):
    """x is the optimum: feasible, and H x + f = -A_act^T mu with mu >= 0 on the active rows."""
    from scipy.optimize import nnls

    slack = b - A @ x
    assert np.all(slack >= -tol * (1 + np.abs(b)))
    active = slack <= 1e-7 * (1 + np.abs(b))
    grad = H @ x + f
    if not active.any():
        np.testing.assert_allclose(grad, 0.0, atol=tol * (1 + np.abs(f).max()))
        return
    mu, resid = nnls(A[active].T, -grad)
    assert resid <= tol * (1 + np.abs(grad).max() + np.abs(A).max()), resid


@st.composite
def safe_instances(draw):
    """v_des toward the target, every circle behind the UAV, away from the walls."""
    pos = np.array([draw(st.floats(30, 70)), draw(st.floats(30, 70))])
    th = draw(st.floats(0, 2 * math.pi))
    u = np.array([math.cos(th), math.sin(th)])
    target = pos + draw(st.floats(3.0, 25.0)) * u
    v_des = draw(st.floats(2.0, 4.5)) * u
    circles = []
    for _ in range(draw(st.integers(0, 4))):
        phi = th + math.pi + draw(st.floats(-0.8, 0.8))
        r = draw(st.floats(0.0, 3.0))
        dist = r + 0.5 + draw(st.floats(0.5, 5.0))
        circles.append(Circle(pos + dist * np.array([math.cos(phi), math.sin(phi)]), r))
    return _inp(pos, v_des, target=target), circles


@settings(max_examples=200, deadline=None)
@given(safe_instances())
def test_safe_v_des_is_left_unchanged(instance):
    inp, circles = instance
    filt = SafetyFilter(CBFParams(), source="paper")
    H, f, A, b, kinds, _ = filt.qp(inp, inp.v_des, circles)
    z = np.concatenate([inp.v_des, [0.0, 0.0]])
    assert np.all(A @ z <= b)  # v_des meets every constraint with zero slack ...
    sol = solve_qp(H, f, A, b, "daqp")
    assert sol.ok
    np.testing.assert_allclose(sol.x[:2], inp.v_des, atol=1e-9)  # ... so the filter leaves it alone
    # through the filter's own call (its ring sees nothing here): the same answer, no intervention
    np.testing.assert_allclose(filt(inp), inp.v_des, atol=1e-9)
    assert filt.stats.interventions[-1] < 1e-9


def test_infeasible_qp_is_flagged_and_handled_by_the_fallback():
    # the UAV deep inside a large circle that rushes at it: no |v| <= v_max satisfies the CBF
    inp = _inp((50.0, 50.0), (5.0, 0.0))
    circles = [Circle(np.array([50.5, 50.0]), 2.5, np.array([-2.0, 0.0]), 2.0)]
    filt = SafetyFilter(CBFParams(), source="paper")
    H, f, A, b, _, _ = filt.qp(inp, inp.v_des, circles)
    assert not _feasible(A, b)
    assert solve_qp(H, f, A, b, "daqp").status == "infeasible"
    assert not solve_qp(H, f, A, b, "proxsuite").ok  # proxsuite: infeasible or iteration limit, never "solved"
    soft = SafetyFilter(CBFParams(), source="paper", fallback="soften")
    H, f, A, b, _, _ = soft.qp(inp, inp.v_des, circles, soften=True)
    sol = solve_qp(H, f, A, b)
    assert sol.ok and sol.x[0] < 0  # the least violation flies away from the circle
    assert np.linalg.norm(sol.x[:2]) <= 5.0 + 1e-6


def test_hover_fallback_is_counted():
    ranges = np.full(24, 50.0)
    ranges[[0, 1, 23]] = 0.6  # returns all around the front, UAV inside the paper's circle + d_safe
    ranges[[11, 12, 13]] = 0.6
    filt = SafetyFilter(dataclasses.replace(CBFParams(), k_cbf=50.0), source="paper", fallback="hover")
    v = filt(_inp((50.0, 50.0), (5.0, 0.0), ranges=ranges))
    assert filt.stats.formed_inside == 1 and filt.stats.constraints_formed == 1
    if filt.stats.infeasible:
        assert filt.stats.fallback_hover == 1 and np.all(v == 0.0)


def test_paper_circle_on_hand_made_clouds():
    square = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
    c, r = paper_circle(square + 3.0)
    np.testing.assert_allclose(c, [3.0, 3.0])
    assert r == pytest.approx(math.sqrt(2))
    c, r = paper_circle(np.array([[2.0, 5.0]]))
    np.testing.assert_allclose(c, [2.0, 5.0]) and r == 0.0
    # Two cylinders on either side of the UAV: the one circle contains the UAV (the paper's failure mode).
    pts = np.array([[-1.0, 0.0], [-1.0, 0.3], [1.0, 0.0], [1.0, 0.3]])
    c, r = paper_circle(pts)
    assert np.linalg.norm(c - np.zeros(2)) < r


def test_paper_filter_rates_use_the_jump_guard():
    ranges = np.full(24, 50.0)
    ranges[[0, 1]] = 3.0
    filt = SafetyFilter(CBFParams(), source="paper")
    filt(_inp((50.0, 50.0), (1.0, 0.0), ranges=ranges, time=0.0))
    filt(_inp((50.1, 50.0), (1.0, 0.0), ranges=ranges, time=0.1))  # same rays: rates from differences
    c1 = filt.last_circles[0]
    assert np.linalg.norm(c1.velocity) == pytest.approx(1.0, rel=1e-6)
    ranges2 = ranges.copy()
    ranges2[2] = 3.0  # a ray joins: the centroid jumps, the guard zeroes the rates
    filt(_inp((50.2, 50.0), (1.0, 0.0), ranges=ranges2, time=0.2))
    c2 = filt.last_circles[0]
    assert np.all(c2.velocity == 0.0) and c2.r_dot == 0.0


def test_circle_fit_is_exact_on_an_arc_and_clusters_split_cylinders():
    ang = np.radians([200, 215, 230, 245])
    arc = np.array([7.0, -2.0]) + 2.5 * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    c, r, rms = fit_circle(arc)
    np.testing.assert_allclose(c, [7.0, -2.0], atol=1e-9)
    assert r == pytest.approx(2.5) and rms < 1e-9
    fitted = circles_from_cluster(arc, np.zeros(2), CBFParams())
    assert len(fitted) == 1 and fitted[0][1] == pytest.approx(2.5)
    # two groups far apart -> two clusters; points ordered as ring rays
    a = np.array([[5.0, 0.0], [5.0, 1.2], [4.8, 2.3]])
    b = np.array([[-4.0, 3.0], [-4.5, 1.5]])
    pts = np.concatenate([a, b])
    groups = cluster_returns(pts, np.linalg.norm(pts, axis=1), gap=1.2)
    assert sorted(len(g) for g in groups) == [2, 3]
    # a poor fit (points of two cylinders) splits at the largest gap
    two = np.concatenate([arc, arc + [0.0, 6.5]])
    assert len(circles_from_cluster(two, np.zeros(2), CBFParams())) >= 2


def test_feasibility_conditions_are_checked_with_both_sides():
    filt = SafetyFilter(CBFParams(c_dot_max=3.0, r_dot_max=2.5), source="paper")
    with pytest.raises(ValueError, match=r"v_max = 5.0 m/s must be >= c_dot_max \+ R_dot_max = 3.0 \+ 2.5"):
        filt(_inp((50.0, 50.0), (1.0, 0.0)))
    filt = SafetyFilter(CBFParams(k_clf=6.0), source="none")
    bound = r"k_clf = 6.0 must be <= sqrt\(2\) \(v_max - v_T,max\) = sqrt\(2\) \(5.0 - 1.0\)"
    with pytest.raises(ValueError, match=bound):
        filt(_inp((50.0, 50.0), (1.0, 0.0)))
    with pytest.raises(ValueError, match="source="):
        SafetyFilter(source="magic")
    with pytest.raises(ValueError, match="k_cbf must be"):
        CBFParams(k_cbf=-1.0)


class _Hostile:
    """A scripted attacker as the 'policy': v_des at full speed toward the nearest obstacle centre
    (ground truth, read by the attacker only); the filter under test sees only the LiDAR."""

    def __init__(self, inner: SafetyFilter) -> None:
        self.inner, self.stats = inner, inner.stats

    def reset(self) -> None:
        self.inner.reset()
        self.stats = self.inner.stats

    def __call__(self, inp: FilterInput) -> np.ndarray:
        d = inp.oracle_obstacle_xy - inp.position
        gap = np.linalg.norm(d, axis=1) - inp.oracle_obstacle_r
        k = int(np.argmin(gap))
        v = d[k] / np.linalg.norm(d[k]) * inp.v_max
        return self.inner(dataclasses.replace(inp, v_des=v))


@pytest.mark.parametrize("world", ["DenseStatic", "DenseDynamic"])
def test_lidar_cbf_survives_a_hostile_policy(world):
    from uavnav_mj.task.env import UavNavEnv

    filt = _Hostile(SafetyFilter(LIDAR_PARAMS, source="clusters", fallback="soften", escape=True))
    env = UavNavEnv(world, decision_hz=10.0, velocity_filter=filt, track_clearance=True)
    for seed in range(2):
        env.reset(seed=seed)
        for _ in range(250):  # 25 s of attack
            _, _, terminated, truncated, info = env.step(np.zeros(2))
            assert info["outcome"] != "collision", (seed, info["mission_time"], info["min_clearance"])
            if terminated or truncated:
                break
        assert info["min_clearance"] > 0.0
