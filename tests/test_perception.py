"""The compiled perception of the tracked filter (``uavnav_mj.safety.perceptionloop``) gives the NumPy
reference's answers bit for bit: on synthetic scans of arcs, chords and points, and on whole episodes
under every sensing fault."""

import json

import numpy as np
import pytest

from uavnav_mj.core.geometry import range_points
from uavnav_mj.safety import perceptionloop
from uavnav_mj.safety.cbf import circles_from_cluster, cluster_returns, fit_circle
from uavnav_mj.safety.params import TRACKED_PARAMS, TRACKER_PARAMS
from uavnav_mj.safety.tracking import fit_covariance

pytestmark = pytest.mark.skipif(not perceptionloop.AVAILABLE, reason=f"no compiled perception: {perceptionloop.REASON}")


def reference(pts, ranges, origin, tol):
    """``SafetyFilter._tracked_circles``' NumPy steps from the returns to the fits and partial views,
    in public pieces: [(kind, centre, radius, points on it, covariance or end returns)]."""
    tp, out = TRACKER_PARAMS, []
    for members in cluster_returns(pts, ranges, TRACKED_PARAMS.cluster_gap):
        cluster = pts[members]
        for c, rad in circles_from_cluster(cluster, origin, TRACKED_PARAMS, tol):
            on = np.abs(np.hypot(cluster[:, 0] - c[0], cluster[:, 1] - c[1]) - rad) < max(0.05, 3 * tol)
            cov = None
            if on.sum() >= 3:
                _, _, rms = fit_circle(cluster[on])
                cov = fit_covariance(cluster[on], c, rad, max(rms, tp.range_sigma))
            if cov is not None and np.all(np.isfinite(cov)) and cov[2, 2] <= tp.fit_radius_sigma**2:
                out.append((perceptionloop.FIT, c, rad, int(on.sum()), cov))
                continue
            ends = cluster[on] if on.sum() >= 1 else cluster
            out.append((perceptionloop.PARTIAL, c, rad, int(on.sum()), ends[[0, -1]] if len(ends) >= 2 else ends[:1]))
    return out


def scan(rng, noise, dropout):
    """A 360-ray ring from a random origin among random cylinders (1-3 m), with range noise and dropped returns."""
    origin = rng.uniform(20, 80, 2)
    az = np.linspace(-np.pi, np.pi, 360, endpoint=False)
    ranges = np.full(360, 50.0)
    for _ in range(rng.integers(1, 12)):
        c, r = origin + rng.uniform(-14, 14, 2), rng.uniform(1, 3)
        oc = c - origin
        b = np.cos(az) * oc[0] + np.sin(az) * oc[1]
        disc = b * b - (oc @ oc - r * r)
        hit = (disc >= 0) & (b - np.sqrt(np.maximum(disc, 0)) > 0)
        ranges = np.where(hit, np.minimum(ranges, b - np.sqrt(np.maximum(disc, 0))), ranges)
    hit = ranges < 50.0
    ranges = np.where(hit, ranges + rng.normal(0, noise, 360), ranges)
    ranges = np.where(rng.random(360) < dropout, 50.0, ranges)
    return origin, ranges, az


@pytest.mark.parametrize("noise, dropout", [(0.0, 0.0), (0.05, 0.0), (0.1, 0.3)])
def test_perceive_equals_the_reference_bit_for_bit(noise, dropout):
    rng = np.random.default_rng(11)
    tp = TRACKER_PARAMS
    tol = max(TRACKED_PARAMS.fit_tolerance, tp.fit_sigmas * tp.range_sigma)
    kinds_seen = set()
    for _ in range(150):
        origin, ranges, az = scan(rng, noise, dropout)
        reach = 12.0
        pts = range_points(origin, ranges, az, reach)
        if not len(pts):
            continue
        ref = reference(pts, ranges[ranges < reach], origin, tol)
        kind, circle, cov, ends, n_ends = perceptionloop.perceive(
            pts, ranges[ranges < reach], origin, TRACKED_PARAMS.cluster_gap, tol, TRACKED_PARAMS.max_fit_radius,
            max(0.05, 3 * tol), tp.range_sigma, tp.fit_radius_sigma)
        assert len(kind) == len(ref)
        for i, (k, c, rad, n_on, extra) in enumerate(ref):
            assert kind[i] == k and circle[i, 3] == n_on
            assert np.array_equal(circle[i, :2], c) and circle[i, 2] == rad  # equal, not close
            if k == perceptionloop.FIT:  # J^T J: NumPy's syrk and numba's gemm, equal on AVX2/AVX-512 kernels
                np.testing.assert_allclose(cov[i], extra, rtol=1e-12, atol=0)
            else:
                assert np.array_equal(ends[i, :n_ends[i]], extra)
            kinds_seen.add((k, min(n_on, 3)))
    assert {(perceptionloop.FIT, 3), (perceptionloop.PARTIAL, 1)} <= kinds_seen  # fits and points were both seen


@pytest.mark.parametrize("faults", [{}, {"range_noise": 0.05, "range_dropout": 0.1, "sensing_latency": 1,
                                         "obstacle_speed_max": 3.0}])
def test_episode_with_the_compiled_perception_flies_as_the_reference(faults):
    from uavnav_mj.policies.methods import method, run_episode
    from uavnav_mj.task.env import UavNavEnv

    rows = []
    for compiled in (True, False):
        filt = method("goal-cbf-tracked").make_filter()
        filt.inner.use_compiled(compiled)  # the perception and the shield (goal-cbf-tracked: a GoalFilter around it)
        env = UavNavEnv("DenseDynamic", decision_hz=10.0, velocity_filter=filt, track_clearance=True, **faults)
        row = run_episode(env, None, 5004)  # a tuning seed
        for timing in ("filter_times_us", "qp_times_us"):
            row.pop(timing)
        rows.append((json.dumps(row, sort_keys=True, default=str), np.array([e[6:] for e in filt.stats.events])))
        env.close()
    assert rows[0][0] == rows[1][0]
    assert np.array_equal(rows[0][1], rows[1][1])  # every command and velocity, bit for bit


def test_compiled_true_without_numba_is_an_error(monkeypatch):
    from uavnav_mj.safety.cbf import SafetyFilter

    monkeypatch.setattr(perceptionloop, "AVAILABLE", False)
    monkeypatch.setattr(perceptionloop, "REASON", "disabled for the test")
    with pytest.raises(RuntimeError, match="compiled perception is not available: disabled for the test"):
        SafetyFilter(source="clusters", tracker=TRACKER_PARAMS, compiled=True)


def test_use_compiled_switches_the_perception_and_the_shield_together():
    from uavnav_mj.policies.methods import method

    filt = method("lidar-cbf-tracked").make_filter()
    assert filt.compiled and filt.shield.compiled
    filt.use_compiled(False)
    assert not filt.compiled and not filt.shield.compiled
    filt.use_compiled(True)
    assert filt.compiled and filt.shield.compiled
