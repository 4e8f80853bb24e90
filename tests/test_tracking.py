"""The obstacle tracker (``uavnav_mj.safety.tracking``) on analytic ring scans of cylinders.

Every scan here is exact ray-circle geometry (24 rays, 15 degrees apart, as the benchmark's ring),
with Gaussian range noise from a seeded generator where a test says so."""

from __future__ import annotations

import math
from dataclasses import replace as dataclasses_replace

import numpy as np
import pytest

from uavnav_mj.safety import trackloop
from uavnav_mj.safety.cbf import SafetyFilter, fit_circle
from uavnav_mj.safety.params import LIDAR_PARAMS, SHIELD_PARAMS, TrackerParams
from uavnav_mj.safety.shield import Shield
from uavnav_mj.safety.tracking import Measurement, Tracker, fit_covariance, partial_centre
from uavnav_mj.task.filters import FilterInput

ANGLES = np.radians(15.0 * np.arange(24))


def ring_scan(position, centres, radii, r_cap=50.0, noise=0.0, rng=None):
    """Ranges of the 24 ring rays from ``position`` to the nearest of the circles (r_cap: no hit)."""
    p = np.asarray(position, float)
    out = np.full(24, r_cap)
    for c, r in zip(np.atleast_2d(centres), np.atleast_1d(radii)):
        d = np.asarray(c, float) - p
        for i, a in enumerate(ANGLES):
            u = np.array([math.cos(a), math.sin(a)])
            b = float(u @ d)
            disc = b * b - (float(d @ d) - r * r)
            if disc >= 0 and b - math.sqrt(disc) > 0:
                out[i] = min(out[i], b - math.sqrt(disc))
    if noise:
        hit = out < r_cap
        out[hit] = out[hit] + rng.normal(0.0, noise, int(hit.sum()))
    return out


def filter_input(position, ranges, time, velocity=(0.0, 0.0)) -> FilterInput:
    return FilterInput(
        time=time, period=0.1, position=np.asarray(position, float), velocity=np.asarray(velocity, float), yaw=0.0,
        v_des=np.zeros(2), ring_ranges=ranges, ring_angles=ANGLES, r_cap=50.0, v_max=5.0,
        target=np.array([90.0, 90.0]), target_velocity=np.zeros(2), target_speed_max=1.0, arena=(100.0, 100.0),
        r_uav=0.35, oracle_obstacle_xy=np.zeros((0, 2)), oracle_obstacle_r=np.zeros(0),
        oracle_obstacle_vel=np.zeros((0, 2)))


def tracked_filter(**changes) -> SafetyFilter:
    return SafetyFilter(LIDAR_PARAMS, source="clusters", fallback="shield", shield=Shield(SHIELD_PARAMS),
                        tracker=TrackerParams(**changes))


def test_fit_covariance_matches_the_scatter_of_noisy_fits():
    rng = np.random.default_rng(5000)
    centre, radius, sigma = np.array([3.0, 0.0]), 1.5, 0.05
    ang = np.linspace(math.pi - 0.9, math.pi + 0.9, 7)  # the arc a UAV at the origin sees
    clean = centre + radius * np.column_stack([np.cos(ang), np.sin(ang)])
    normals = np.column_stack([np.cos(ang), np.sin(ang)])
    fits = []
    for _ in range(2000):
        pts = clean + normals * rng.normal(0.0, sigma, (7, 1))
        c, r, _ = fit_circle(pts)
        fits.append([c[0], c[1], r])
    empirical = np.cov(np.array(fits).T)
    predicted = fit_covariance(clean, centre, radius, sigma)
    for k in range(3):  # within 25 % on every variance: the linearisation is good at this noise
        assert predicted[k, k] == pytest.approx(empirical[k, k], rel=0.25)
    assert predicted[0, 2] > 0  # the centre along the ray and the radius go together


def test_a_chord_places_the_centre_exactly_for_the_true_radius():
    centre, radius = np.array([6.0, 2.0]), 2.0
    for uav in (np.array([0.0, 0.0]), np.array([1.0, -3.0]), np.array([2.0, 4.5])):
        rel = uav - centre
        base = math.atan2(rel[1], rel[0])
        q = centre + radius * np.array([[math.cos(base + s), math.sin(base + s)] for s in (-0.4, 0.3)])
        est, cov = partial_centre(q, uav, radius, 0.0, TrackerParams())
        np.testing.assert_allclose(est, centre, atol=1e-9)
        assert np.all(np.linalg.eigvalsh(cov) > 0)


def test_a_static_cylinder_passed_by_a_moving_uav_converges_to_a_small_speed_bound():
    rng = np.random.default_rng(5001)
    filt = tracked_filter()
    filt.reset()
    bounds = []
    for k in range(40):  # 4 s past the cylinder at 2.5 m/s, 5 cm of range noise
        t = 0.1 * k
        pos = np.array([40.0 + 2.5 * t, 50.0])
        inp = filter_input(pos, ring_scan(pos, [[46.0, 53.5]], [1.5], noise=0.05, rng=rng), t, (2.5, 0.0))
        filt(inp)
        near = [c for c in filt.last_circles if np.hypot(*(c.centre - [46.0, 53.5])) < 3.0]
        assert near, f"the cylinder was lost at t = {t}"
        bounds.append(max(c.speed_bound for c in near))
    assert bounds[0] == pytest.approx(TrackerParams().speed_prior)  # unknown: the prior, never 0 m/s
    assert max(bounds[25:]) < 0.8, bounds  # known static by then
    assert filt.tracker.born <= 3  # one track, not a new one every time the view changes


def fly_past_moving(filt: SafetyFilter, start, velocity, seed: int, pos=(40.0, 50.0), radius=2.0, steps=25):
    """2.5 s of a hovering UAV at ``pos`` watching a cylinder move from ``start`` at ``velocity``
    (2 cm of range noise); returns the circle of it at the end, the UAV position and the last time."""
    rng = np.random.default_rng(seed)
    filt.reset()
    pos, v_true = np.asarray(pos, float), np.asarray(velocity, float)
    for k in range(steps):
        t = 0.1 * k
        centre = np.asarray(start, float) + v_true * t
        filt(filter_input(pos, ring_scan(pos, [centre], [radius], noise=0.02, rng=rng), t))
    (circle,) = [c for c in filt.last_circles if np.hypot(*(c.centre - centre)) < 3.0]
    return circle, pos, t


def test_a_cylinder_at_3_mps_is_tracked_unclipped_and_bounded_above_its_speed():
    filt = tracked_filter()
    v_true = np.array([-3.0, 0.0])  # faster than LIDAR_PARAMS.c_dot_max = 2 m/s
    circle, pos, t = fly_past_moving(filt, [52.0, 50.0], v_true, 5002)
    np.testing.assert_allclose(circle.track_velocity, v_true, atol=0.35)
    assert np.hypot(*circle.velocity) <= LIDAR_PARAMS.c_dot_max + 1e-9  # the QP's copy stays feasible
    sets = filt.shield_obstacles(filter_input(pos, np.full(24, 50.0), t), filt.last_circles)
    assert sets.speeds.max() >= 3.0


def test_an_unseen_track_coasts_with_a_growing_set_then_ends():
    filt = tracked_filter()
    filt.reset()
    pos = np.array([40.0, 50.0])
    for k in range(10):
        filt(filter_input(pos, ring_scan(pos, [[45.0, 50.0]], [1.5]), 0.1 * k))
    radii = []
    for k in range(10, 17):  # every return lost (a dark surface): 0.1 ... 0.7 s unseen
        inp = filter_input(pos, np.full(24, 50.0), 0.1 * k)
        filt(inp)
        sets = filt.shield_obstacles(inp, filt.last_circles)
        radii.append(sets.radii.max() if len(sets.radii) else None)
    assert radii[0] is not None and all(r is not None for r in radii[:5])
    assert radii[1] > radii[0]  # grown by the speed bound over the time unseen
    assert radii[-1] is None  # gone after coast = 0.5 s


def test_the_tracker_keeps_one_track_per_cylinder_and_separates_two():
    tr = Tracker(TrackerParams())
    cov = np.eye(2) * 0.01
    for k in range(10):
        t = 0.1 * k
        tracks, coasting = tr.step(t, [Measurement(np.array([10.0, 0.0]), 1.0, 5, cov, 0.001),
                                       Measurement(np.array([10.0, 6.0]) + [0.2 * t, 0.0], 1.0, 5, cov, 0.001)])
    assert tr.born == 2 and len({id(x) for x in tracks}) == 2 and not coasting
    np.testing.assert_allclose(tracks[1].velocity, [0.2, 0.0], atol=0.15)


def test_a_tracker_needs_the_clusters_source_and_sane_parameters():
    with pytest.raises(ValueError, match="source='clusters'"):
        SafetyFilter(LIDAR_PARAMS, source="paper", tracker=TrackerParams())
    with pytest.raises(ValueError, match="speed_prior"):
        TrackerParams(speed_prior=0.0)
    with pytest.raises(ValueError, match="range_sigma"):
        TrackerParams(range_sigma=-0.01)


@pytest.mark.parametrize("cap", [3.0, None])
def test_the_speed_cap_is_the_only_design_bound_on_a_tracked_speed(cap):
    v_true = np.array([0.0, 4.0])
    circle, _, _ = fly_past_moving(tracked_filter(speed_cap=cap), [50.0, 42.0], v_true, 5004)
    np.testing.assert_allclose(circle.track_velocity, v_true, atol=0.4)
    if cap is None:
        assert circle.speed_bound >= 4.0
    else:
        assert circle.speed_bound == pytest.approx(cap)


def test_a_view_the_gate_leaves_over_but_that_overlaps_a_track_is_no_new_obstacle():
    tr = Tracker(TrackerParams())
    fit = np.eye(2) * 1e-4
    for k in range(10):  # a static cylinder of radius 2 at (10, 0), well fitted
        tracks, _ = tr.step(0.1 * k, [Measurement(np.array([10.0, 0.0]), 2.0, 6, fit, 1e-4)])
    assert tr.born == 1
    # the same cylinder seen as a chord whose placed centre is 1 m off (outside the gate at this covariance)
    chord = Measurement(np.array([10.8, 0.6]), 0.6, 2, np.eye(2) * 1e-3)
    tracks, coasting = tr.step(1.0, [chord])
    assert tr.born == 1 and tr.reacquired == 1 and tracks[0] is tr.tracks[0] and not coasting
    # a circle clear of it is a new obstacle, at the prior
    tracks, _ = tr.step(1.1, [Measurement(np.array([10.0, 0.0]), 2.0, 6, fit, 1e-4),
                              Measurement(np.array([10.0, 6.0]), 1.0, 5, fit, 1e-4)])
    assert tr.born == 2 and tracks[1].speed_bound(tr.params) == pytest.approx(TrackerParams().speed_prior)


def reflecting_track(params: TrackerParams, speed: float = 2.0, sigma: float = 0.03, seed: int = 5000):
    """A cylinder at ``speed`` along +x that reflects at t = 2 s, seen as a fit (centre noise
    ``sigma``) every 0.1 s for 4 s: per decision after the reflection, (speed bound, centre error)."""
    rng = np.random.default_rng(seed)
    tr = Tracker(params)
    after = []
    for k in range(41):
        t = 0.1 * k
        x = speed * t if t <= 2.0 else speed * (4.0 - t)
        centre = np.array([x, 0.0]) + rng.normal(0.0, sigma, 2)
        tracks, _ = tr.step(t, [Measurement(centre, 2.0, 6, np.eye(2) * sigma**2, 1e-4)])
        if t > 2.0:
            after.append((tracks[0].speed_bound(params), float(np.hypot(*(tracks[0].centre - [x, 0.0])))))
    return tr, np.array(after)


def test_a_reflection_is_a_manoeuvre_the_speed_bound_and_the_centre_keep_up():
    tr, after = reflecting_track(TrackerParams())
    assert tr.born == 1 and tr.tracks[0].manoeuvres >= 1
    assert after[:, 0].min() >= 2.0 * 0.9  # never below the true speed by more than 10 %
    assert after[3:, 1].max() < 0.3  # within three decisions the centre is back on the cylinder
    # the constant-velocity track alone (round 3): the velocity turns through zero and the bound with it
    _, stiff = reflecting_track(TrackerParams(manoeuvre_gate=None, speed_memory=0.0))
    assert stiff[:, 0].min() < 1.0 and stiff[:, 1].max() > 0.5


def test_with_consistency_an_inconsistent_track_widens_its_bound_and_a_consistent_one_does_not():
    stiff = dict(manoeuvre_gate=None, speed_memory=0.0)  # no manoeuvre rule: the model breaks at the reflection
    _, plain = reflecting_track(TrackerParams(**stiff))
    tr, wide = reflecting_track(TrackerParams(consistency=0.3, **stiff))
    assert tr.tracks[0].nis > 2.0 and (wide[:, 0] >= plain[:, 0]).all()
    assert plain[:, 0].min() < 0.2 and wide[:, 0].min() > 1.2  # through the turn: 0.15 m/s against 1.32 (2 m/s)
    bounds = []
    for weight in (0.0, 0.3):  # a static cylinder's fits, noise as modelled: still a small bound
        rng = np.random.default_rng(5001)
        tr = Tracker(TrackerParams(consistency=weight))
        for k in range(100):
            centre = np.array([10.0, 0.0]) + rng.normal(0.0, 0.03, 2)
            tracks, _ = tr.step(0.1 * k, [Measurement(centre, 2.0, 6, np.eye(2) * 0.03**2, 1e-4)])
        bounds.append(tracks[0].speed_bound(tr.params))
    # (the running mean of a chi-square's draws strays above 2 by chance, so it widens a little)
    assert bounds[1] < 0.3 and bounds[0] <= bounds[1] <= 2.0 * bounds[0]
    with pytest.raises(ValueError, match="consistency"):
        TrackerParams(consistency=1.5)


def test_a_static_cylinder_is_no_manoeuvre():
    rng = np.random.default_rng(5001)
    tr = Tracker(TrackerParams())
    for k in range(100):
        centre = np.array([10.0, 0.0]) + rng.normal(0.0, 0.03, 2)
        tracks, _ = tr.step(0.1 * k, [Measurement(centre, 2.0, 6, np.eye(2) * 0.03**2, 1e-4)])
    assert tracks[0].manoeuvres == 0 and tracks[0].speed_bound(tr.params) < 0.3


@pytest.mark.parametrize("stamped", [True, False])
def test_a_late_scan_is_placed_by_its_stamp(stamped):
    """A UAV flying 5 m/s past a static cylinder, every scan delivered one decision late: placed
    where it was measured from (its stamp), the cylinder stays put and static; read at the position
    now (no stamp), it sits 0.5 m off and the set is what the filter has to fly around."""
    import dataclasses

    filt = tracked_filter()
    filt.reset()
    cyl = np.array([52.0, 54.0])
    errors = []
    prev = None
    for k in range(30):
        t = 0.1 * k
        pos = np.array([40.0 + 5.0 * t, 50.0])
        scan = ring_scan(pos, [cyl], [2.0])
        if prev is not None:
            inp = filter_input(pos, prev[1], t, (5.0, 0.0))
            if stamped:
                inp = dataclasses.replace(inp, scan_time=prev[0], scan_origin=prev[2])
            filt(inp)
            near = [c for c in filt.last_circles if c.points >= 3 and np.hypot(*(c.centre - cyl)) < 3.0]
            errors += [float(np.hypot(*(c.centre - cyl))) for c in near]
            sets = filt.shield_obstacles(inp, filt.last_circles)
        prev = (t, scan, pos.copy())
    assert errors
    if stamped:
        assert max(errors) < 0.05
        (i,) = np.flatnonzero(np.hypot(*(sets.centres - cyl).T) < 3.0)[:1]
        assert sets.speeds[i] < 0.5  # known static, its set grown over the scan's age only
    else:
        assert max(errors) > 0.4


def test_a_chord_of_a_fitted_cylinder_is_flown_around_as_the_whole_cylinder():
    """Fitted up close, then seen as a chord or a point from farther off: the shield's set is the
    cylinder the track measured (radius 2.8 m), not the chord's small circle."""
    filt = tracked_filter()
    filt.reset()
    cyl, radius = np.array([50.0, 50.0]), 2.8
    partial_sets = []
    for k in range(40):
        t = 0.1 * k
        pos = np.array([45.0 - 0.2 * k, 50.0])  # 5 m from the centre, backing away to 12.8 m
        inp = filter_input(pos, ring_scan(pos, [cyl], [radius]), t, (-2.0, 0.0))
        filt(inp)
        (view,) = [c for c in filt.last_circles if np.hypot(*(c.centre - cyl)) < radius + 1.0]
        if view.points <= 2:
            sets = filt.shield_obstacles(inp, filt.last_circles)
            partial_sets.append((view, sets))
    assert partial_sets, "the cylinder was never a partial view"
    for view, sets in partial_sets:
        assert view.extent is not None and view.extent[2]
        # one set holds the whole cylinder: its disc contains the true one
        assert np.any(np.hypot(*(sets.centres - cyl).T) + radius <= sets.radii + 0.1)


def test_one_stray_fit_is_no_manoeuvre_but_two_in_a_row_are():
    fit = np.eye(2) * 1e-4
    for strays, expected in ((1, 0), (2, 1)):
        tr = Tracker(TrackerParams())
        for k in range(10):  # a static cylinder, well fitted
            tr.step(0.1 * k, [Measurement(np.array([10.0, 0.0]), 2.0, 6, fit, 1e-4)])
        for k in range(10, 10 + strays):  # fits 0.6 m off: past the gate, taken back by the overlap rule
            tr.step(0.1 * k, [Measurement(np.array([10.6, 0.0]), 2.0, 6, fit, 1e-4)])
        assert tr.born == 1 and tr.tracks[0].manoeuvres == expected, (strays, tr.tracks[0].manoeuvres)


@pytest.mark.parametrize("compiled", [True, False])
def test_across_views_a_chord_between_two_stray_fits_leaves_the_manoeuvre_to_them(compiled):
    fit = np.eye(2) * 1e-4
    found = {}
    for across in (False, True):
        params = TrackerParams(manoeuvre_across_views=across)
        tr = Tracker(params, compiled=compiled)
        for k in range(10):  # a static cylinder, well fitted
            tr.step(0.1 * k, [Measurement(np.array([10.0, 0.0]), 2.0, 6, fit, 1e-4)])
        tr.step(1.0, [Measurement(np.array([10.6, 0.0]), 2.0, 6, fit, 1e-4)])  # a stray fit: a jump
        ends = np.array([[10.0, -2.0], [10.0, 2.0]]) + np.array([0.6, 0.0])  # a chord of it, moved on
        tr.step(1.1, [Measurement.partial(ends - np.array([2.0, 0.0]), np.zeros(2), params)])
        assert tr.tracks[0].jumped == across  # shipped: the chord ended the run
        tr.step(1.2, [Measurement(np.array([11.2, 0.0]), 2.0, 6, fit, 1e-4)])  # a second stray fit
        found[across] = tr.tracks[0].manoeuvres
        assert tr.born == 1
    assert found == {False: 0, True: 1}


def test_the_speed_memory_can_hold_the_speed_estimate_itself():
    params = TrackerParams(accel_sigma=5.0)
    cov = np.eye(2) * 1e-4
    bounds = {}
    for sigmas in (None, 0.0):
        tr = Tracker(dataclasses_replace(params, floor_sigmas=sigmas))
        for k in range(36):  # 2 m/s for 2 s, then at rest for 1.5 s
            t = 0.1 * k
            tracks, _ = tr.step(t, [Measurement(np.array([2.0 * min(t, 2.0), 0.0]), 2.0, 6, cov, 1e-4)])
        held = max(f for _, f in tracks[0].speed_floor)
        bounds[sigmas] = tracks[0].speed_bound(tr.params)
        assert bounds[sigmas] == pytest.approx(max(held, float(np.hypot(*tracks[0].velocity))
                                                   + params.confidence * tracks[0].velocity_sigma()))
    # stopped 1.5 s ago: the memory holds the speed it showed (2 m/s), not two sigmas below it
    assert bounds[0.0] == pytest.approx(2.0, abs=0.01) and bounds[0.0] > bounds[None] + 0.3
    with pytest.raises(ValueError, match="floor_sigmas"):
        TrackerParams(floor_sigmas=-1.0)


def test_the_speed_memory_holds_the_bound_then_lets_go():
    params = TrackerParams(accel_sigma=5.0)  # a track that follows a stop within a second
    tr = Tracker(params)
    cov = np.eye(2) * 1e-4
    bounds = {}
    for k in range(80):  # 2 m/s for 2 s, then at rest
        t = 0.1 * k
        x = 2.0 * min(t, 2.0)
        tracks, _ = tr.step(t, [Measurement(np.array([x, 0.0]), 2.0, 6, cov, 1e-4)])
        bounds[k] = tracks[0].speed_bound(params)
    assert bounds[35] >= 1.2  # stopped 1.5 s ago: the speed it showed (less two sigmas) still bounds it
    own = float(np.hypot(*tracks[0].velocity)) + params.confidence * tracks[0].velocity_sigma()
    assert bounds[79] == pytest.approx(own) and own < 1.0  # past speed_memory = 3 s: its own estimate again
    no_memory = Tracker(dataclasses_replace(params, speed_memory=0.0))
    for k in range(36):
        t = 0.1 * k
        tracks, _ = no_memory.step(t, [Measurement(np.array([2.0 * min(t, 2.0), 0.0]), 2.0, 6, cov, 1e-4)])
    assert tracks[0].speed_bound(params) < 1.0


def test_a_late_scan_grows_every_set_over_its_age():
    import dataclasses

    sizes = {}
    for age in (0.0, 0.3):
        filt = tracked_filter()
        filt.reset()
        pos = np.array([40.0, 50.0])
        for k in range(20):  # a static cylinder, hovering: its speed bound settles
            t = 0.1 * k
            inp = dataclasses.replace(filter_input(pos, ring_scan(pos, [[46.0, 50.0]], [2.0]), t + age),
                                      scan_time=t, scan_origin=pos.copy())
            filt(inp)
        sets = filt.shield_obstacles(inp, filt.last_circles)
        (i,) = np.flatnonzero(np.hypot(*(sets.centres - [46.0, 50.0]).T) < 1.0)[:1]
        sizes[age] = (sets.radii[i], sets.speeds[i])
    (r0, s0), (r3, s3) = sizes[0.0], sizes[0.3]
    assert s3 == pytest.approx(s0, abs=1e-9)
    assert r3 - r0 == pytest.approx(s3 * 0.3, abs=1e-6)


def test_a_stamp_needs_its_origin_and_cannot_be_in_the_future():
    import dataclasses

    filt = tracked_filter()
    filt.reset()
    pos = np.array([40.0, 50.0])
    inp = filter_input(pos, ring_scan(pos, [[46.0, 50.0]], [2.0]), 1.0)
    with pytest.raises(ValueError, match="scan_origin=None"):
        filt(dataclasses.replace(inp, scan_time=0.9))
    with pytest.raises(ValueError, match="no later than time"):
        filt(dataclasses.replace(inp, scan_time=1.2, scan_origin=pos))



@pytest.mark.skipif(not trackloop.AVAILABLE, reason=f"no compiled tracker: {trackloop.REASON}")
@pytest.mark.parametrize("params", [TrackerParams(), TrackerParams(manoeuvre_resets_velocity=True),
                                    TrackerParams(manoeuvre_gate=None), TrackerParams(manoeuvre_across_views=True)])
def test_the_compiled_tracker_keeps_the_reference_state_bit_for_bit(params):
    """Fits and partial views of three cylinders, one reflecting, with dropped decisions: every
    track's state and covariance equal after every step, compiled and in NumPy; manoeuvres come."""
    rng = np.random.default_rng(21)
    fast, ref = Tracker(params, compiled=True), Tracker(params, compiled=False)
    for k in range(60):
        t = 0.1 * k
        x = 2.0 * t if t <= 3.0 else 2.0 * (6.0 - t)
        truth = [np.array([x, 0.0]), np.array([20.0, 5.0]), np.array([10.0 + 0.8 * t, -8.0])]
        ms = []
        for i, c in enumerate(truth):
            if rng.random() < 0.15:
                continue  # dropped: the track coasts
            if i == 1 and k % 3:  # a chord of the static one, seen from the origin
                ends = c + 2.0 * np.array([[-0.6, -0.8], [0.6, -0.8]]) + rng.normal(0, 0.03, (2, 2))
                ms.append(Measurement.partial(ends, np.zeros(2), params))
            else:
                ms.append(Measurement(c + rng.normal(0, 0.04, 2), 2.0, 6, np.eye(2) * 0.04**2, 1e-3))
        a, _ = fast.step(t, ms)
        b, _ = ref.step(t, ms)
        assert [u.ident for u in a] == [u.ident for u in b]
        for u, w in zip(fast.tracks, ref.tracks):
            assert np.array_equal(u.x, w.x) and np.array_equal(u.P, w.P) and u.radius == w.radius
            assert u.speed_bound(params) == w.speed_bound(params) and u.jumped == w.jumped
    assert len(fast.tracks) == len(ref.tracks) == 3
    if params.manoeuvre_gate is not None:
        assert fast.tracks[0].manoeuvres == ref.tracks[0].manoeuvres >= 1
