"""CLF-CBF-QP safety filters (paper section III-E) and our LiDAR filter: pure NumPy, no MuJoCo.

The QP, in ``z = (v_x, v_y, d1, d2[, s])``::

    min 1/2 |v - v_des|^2 + lambda/2 d1^2 + lambda_b/2 d2^2  [+ mu/2 s^2 in the softened fallback]
    CLF (soft):       e^T (v - v_T) + k_clf sqrt(V) <= d1,            e = p - p_T, V = |e|^2 / 2
    obstacle j (hard): 2 (p - c_j)^T (v - c_dot_j) - 2 R_j R_dot_j + k_cbf h_j >= 0 [- s],
                                                                       h_j = |p - c_j|^2 - R_j^2
    boundaries (soft): v_x + a_b (x - m) >= d2, -v_x + a_b (w - m - x) >= d2, same in y
    speed polygon:     n_k^T v <= v_max cos(pi / N), N inscribed facets (optional)

Obstacle circles come from one of three sources:

* ``"paper"``: the paper as written: one circle around every ring return closer than the
  activation distance (centre = mean, radius = max distance + d_safe); c_dot and R_dot by finite
  differences between filter steps, zeroed when the set of active rays changes (jump guard) and
  clipped to c_dot_max and R_dot_max.
* ``"clusters"`` (ours): the active returns are split into clusters of angularly adjacent,
  spatially close points; each cluster gets a circle fitted to its points (algebraic Kasa fit,
  exact for noise-free hits on a cylinder; split at the largest gap when the fit is poor; the
  chord's circle for two points; a point for one), and a velocity from the matched centre of
  the previous step.
* ``"oracle"``: ground-truth circles and velocities of every obstacle within the activation
  distance (upper bound for any LiDAR filter).

Solvers: ``daqp`` (default: exact active-set, ~10 us here) and ``proxsuite`` (configured against the
traps in SPEC section 6: cold start, eps_primal_inf 1e-10, max_iter 200, status always checked);
``scripts/bench/bench_qp.py`` measures both. An infeasible QP is counted and handled by the filter's
``fallback``: ``"hover"`` (v* = 0, the paper's variants), ``"soften"`` (re-solve with one slack on
every obstacle constraint at a penalty of 1e6 and without the CLF, i.e. the least violation;
``lidar-cbf-v1``) or ``"shield"`` (the model-predictive shield answers from the command being
flown; ours).

Ours end in a :class:`uavnav_mj.safety.shield.Shield`: every command, the QP's or its fallback's, is
checked on the identified vehicle model against bounded-speed obstacle sets, and replaced by the
nearest admissible one when it fails (see ``uavnav_mj.safety.shield``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from uavnav_mj.core.geometry import range_points
from uavnav_mj.safety import perceptionloop, shieldloop, trackloop
from uavnav_mj.safety.params import CBFParams
from uavnav_mj.safety.shield import Obstacles, Shield, oracle_obstacles
from uavnav_mj.safety.tracking import Measurement, Tracker, TrackerParams, fit_covariance
from uavnav_mj.task.filters import FilterInput

SOLVERS = ("daqp", "proxsuite")
BACKENDS = SOLVERS
"""The name of :data:`SOLVERS` before 1.0."""
SOURCES = ("none", "paper", "clusters", "oracle")
FALLBACKS = ("hover", "soften", "shield")


# ---------------------------------------------------------------------------------- solvers
@dataclass
class QPSolution:
    x: np.ndarray | None
    ok: bool
    status: str
    seconds: float


def solve_qp(H: np.ndarray, f: np.ndarray, A: np.ndarray, b: np.ndarray, solver: str = "daqp") -> QPSolution:
    """min 1/2 x^T H x + f^T x  s.t.  A x <= b. ``ok`` only for a certified optimum."""
    if solver == "daqp":
        import daqp

        A = np.ascontiguousarray(A, dtype=np.float64)
        blower = np.full(len(b), -1e30)
        sense = np.zeros(len(b), dtype=np.int32)
        t = time.perf_counter()
        x, _, flag, _ = daqp.solve(np.ascontiguousarray(H, dtype=np.float64), np.ascontiguousarray(f, dtype=np.float64),
                                   A, np.ascontiguousarray(b, dtype=np.float64), blower, sense)
        dt = time.perf_counter() - t
        status = {1: "optimal", 2: "soft_optimal", -1: "infeasible", -2: "cycling", -3: "unbounded",
                  -4: "iteration_limit", -5: "nonconvex", -6: "overdetermined"}.get(int(flag), f"flag {flag}")
        ok = flag in (1, 2)
        return QPSolution(np.asarray(x, dtype=np.float64) if ok else None, ok, status, dt)
    if solver == "proxsuite":
        import proxsuite

        n, m = H.shape[0], A.shape[0]
        t = time.perf_counter()
        qp = proxsuite.proxqp.dense.QP(n, 0, m)
        s = qp.settings
        s.eps_abs = 1e-9
        s.eps_rel = 0.0
        s.eps_primal_inf = 1e-10
        s.eps_dual_inf = 1e-10
        s.max_iter = 200
        s.initial_guess = proxsuite.proxqp.InitialGuess.NO_INITIAL_GUESS
        qp.init(H, f, None, None, A, np.full(m, -1e20), b)
        qp.solve()
        dt = time.perf_counter() - t
        st = qp.results.info.status
        names = proxsuite.proxqp.QPSolverOutput
        ok = st == names.PROXQP_SOLVED
        status = {names.PROXQP_SOLVED: "optimal", names.PROXQP_PRIMAL_INFEASIBLE: "infeasible",
                  names.PROXQP_MAX_ITER_REACHED: "iteration_limit"}.get(st, str(st))
        return QPSolution(np.array(qp.results.x, dtype=np.float64) if ok else None, ok, status, dt)
    raise ValueError(f"solver={solver!r} must be one of {SOLVERS}")


# ---------------------------------------------------------------------------------- geometry
@dataclass
class Circle:
    centre: np.ndarray
    radius: float
    """Obstacle radius as estimated (without d_safe), m."""
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    r_dot: float = 0.0
    key: tuple = ()
    age: int = 0
    """clusters source: consecutive decisions this circle was matched to the previous step's"""
    points: int = 0
    """clusters source: ring returns on the circle (1: a point, 2: a chord, >= 3: a fit)"""
    speed_bound: float | None = None
    """with a tracker: the track's speed bound (``Track.speed_bound``: speed + confidence sigmas, never
    below the speed's recent lower bound, at most ``speed_cap``), m/s"""
    unseen: float = 0.0
    """with a tracker: how long ago the obstacle was last measured, s (a coasting track's time
    unseen; for one seen now, the age of the scan: 0 unless it came late)"""
    track_velocity: np.ndarray | None = None
    """with a tracker: the track's velocity estimate, not clipped (``velocity`` is, for the QP), m/s"""
    extent: tuple[np.ndarray, float, bool] | None = None
    """with a tracker, for a point or a chord whose track a fit has measured: the cylinder as the
    track knows it, (centre, radius + ``confidence`` sigmas, m; whether it covers the view's
    returns). The shield's set is that cylinder, and the partial view's own circle beside it where
    the cylinder misses a return. The view's circle alone is not enough: a chord's circle of 1 m
    lies inside a cylinder of 2.8 m, whose flank the UAV was steered into (tuning seed 5207 of
    DenseStatic, all four faults)"""


def paper_circle(points: np.ndarray) -> tuple[np.ndarray, float]:
    """The paper's bounding circle of a point set: centre = mean, radius = max distance to it."""
    c = points.mean(axis=0)
    return c, float(np.max(np.linalg.norm(points - c, axis=1)))


def fit_circle(points: np.ndarray) -> tuple[np.ndarray, float, float]:
    """Algebraic (Kasa) least-squares circle: (centre, radius, RMS radial residual)."""
    x, y = points[:, 0], points[:, 1]
    A = np.stack([x, y, np.ones_like(x)], axis=1)
    rhs = -(x * x + y * y)
    sol, *_ = np.linalg.lstsq(A, rhs, rcond=None)
    c = np.array([-sol[0] / 2, -sol[1] / 2])
    r2 = c @ c - sol[2]
    if not np.isfinite(r2) or r2 <= 0:
        return c, math.inf, math.inf
    r = math.sqrt(r2)
    resid = np.linalg.norm(points - c, axis=1) - r
    return c, r, float(np.sqrt(np.mean(resid**2)))


def cluster_returns(points: np.ndarray, ranges: np.ndarray, gap: float) -> list[np.ndarray]:
    """Split ring-ordered returns (``points`` of the hit rays, angular order, circular) into
    clusters: a new cluster starts where two neighbouring returns are more than
    ``gap + 0.3 * range`` apart. Returns index arrays into ``points``."""
    n = len(points)
    if n == 0:
        return []
    if n == 1:
        return [np.array([0])]
    nxt = np.roll(np.arange(n), -1)
    dist = np.linalg.norm(points[nxt] - points, axis=1)
    breaks = dist > gap + 0.3 * np.minimum(ranges, ranges[nxt])
    if not breaks.any():
        return [np.arange(n)]
    start = int(np.argmax(breaks)) + 1  # first index after a break
    order = (start + np.arange(n)) % n
    clusters, current = [], [order[0]]
    for i in order[1:]:
        if breaks[(i - 1) % n]:
            clusters.append(np.array(current))
            current = [i]
        else:
            current.append(i)
    clusters.append(np.array(current))
    return clusters


def circles_from_cluster(pts: np.ndarray, position: np.ndarray, params: CBFParams,
                         tolerance: float | None = None) -> list[tuple[np.ndarray, float]]:
    """Fitted circle(s) for one cluster, ordered points; splits at the largest gap when the fit is
    poor (RMS residual above ``tolerance``, default ``params.fit_tolerance``)."""
    tol = params.fit_tolerance if tolerance is None else tolerance
    if len(pts) == 1:
        return [(pts[0].copy(), 0.0)]
    if len(pts) == 2:
        return [((pts[0] + pts[1]) / 2, float(np.linalg.norm(pts[1] - pts[0]) / 2))]
    c, r, rms = fit_circle(pts)
    near = float(np.min(np.linalg.norm(pts - position, axis=1)))
    centre_dist = float(np.linalg.norm(c - position))
    good = (rms <= tol and r <= params.max_fit_radius
            and centre_dist > near  # the centre lies behind the surface
            and centre_dist > r)  # and the UAV outside the circle (points of two cylinders can fit one
    #                               big circle around the UAV)
    if good:
        return [(c, r)]
    gaps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    k = int(np.argmax(gaps)) + 1
    return (circles_from_cluster(pts[:k], position, params, tol)
            + circles_from_cluster(pts[k:], position, params, tol))


# ---------------------------------------------------------------------------------- filter
@dataclass
class FilterStats:
    """Counters of one episode (reset with the filter)."""

    solves: int = 0
    infeasible: int = 0
    fallback_hover: int = 0
    fallback_soften: int = 0
    fallback_failed: int = 0
    fallback_shield: int = 0
    constraints_formed: int = 0
    formed_inside: int = 0
    """Constraints that were formed with h < 0 (the UAV already inside the circle)."""
    steps_inside: int = 0
    escapes: int = 0
    solve_times: list[float] = field(default_factory=list)
    """QP solve time of each step, s."""
    call_times: list[float] = field(default_factory=list)
    """Time of each whole filter call (perception, QP, fallback and shield), s."""
    perception_times: list[float] = field(default_factory=list)
    """Of each call, the obstacle circles' time (clusters, fits and, with a tracker, its step), s."""
    shield_times: list[float] = field(default_factory=list)
    """Of each call, the shield's time (its obstacle sets and its decision; 0 without a shield), s."""
    interventions: list[float] = field(default_factory=list)
    h_min: list[float] = field(default_factory=list)
    """Smallest h over the obstacle constraints at each step (nan: none)."""
    shield_overrides: int = 0
    """Decisions where the shield replaced the QP's (or its fallback's) command."""
    shield_unsafe: int = 0
    """Decisions where the shield found no admissible command (it flew the least unsafe one)."""
    events: list[tuple] = field(default_factory=list)
    """Per decision: (time, QP infeasible, fallback used, shield overrode, shield safe, shield
    margin m, v* x, v* y, measured v x, measured v y): the record a collision is explained from."""


class SafetyFilter:
    """A CLF(-CBF)-QP velocity filter; plugs into ``UavNavEnv(velocity_filter=...)``.

    Args:
      params: gains and limits (``CBFParams``).
      source: where obstacle circles come from (``SOURCES``).
      fallback: the answer to an infeasible QP (``FALLBACKS``); ``"shield"`` needs ``shield``.
      solver: the QP solver (``SOLVERS``).
      escape: the deadlock escape (a tangential velocity once stuck in front of an obstacle; its
        thresholds are the ``escape_*`` fields of ``params``).
      use_clf: the tracking CLF row.
      shield: optional :class:`uavnav_mj.safety.shield.Shield` that checks every command last.
      lidar_speed_margin: added to a fitted LiDAR circle's speed once it is seen moving, in the
        shield's obstacle sets, m/s.
      v_still: a fitted circle at least this fast counts as moving (its set then grows at its
        speed plus ``lidar_speed_margin``), m/s.
      widen_partial: widen a point or chord circle to the next ray for the shield.
      snap_speed: commands slower than this fly as hover, m/s.
      tracker: with ``source="clusters"``, track the circles with covariance
        (:mod:`uavnav_mj.safety.tracking`): velocities come from the tracks, not clipped, and the
        shield's sets use each track's confidence bounds, coasting tracks included, instead of
        ``lidar_speed_margin`` and ``v_still``.
      compiled: the tracker's perception (clusters, fits, covariances) and Kalman arithmetic
        compiled with numba (:mod:`uavnav_mj.safety.perceptionloop`, :mod:`uavnav_mj.safety.trackloop`:
        the same answers, bit for bit); ``None``: where numba is available; ``False``: the NumPy
        reference. The shield has its own (``Shield(compiled=...)``); :meth:`use_compiled` sets all.
    """

    def __init__(self, params: CBFParams | None = None, *, source: str = "paper", fallback: str = "hover",
                 solver: str = "daqp", escape: bool = False, use_clf: bool = True, shield: Shield | None = None,
                 lidar_speed_margin: float = 0.5, v_still: float = 0.25,
                 widen_partial: bool = True, snap_speed: float = 0.0,
                 tracker: TrackerParams | None = None, compiled: bool | None = None) -> None:
        if compiled and not perceptionloop.AVAILABLE:
            raise RuntimeError(f"compiled=True, but the compiled perception is not available: "
                               f"{perceptionloop.REASON}")
        if source not in SOURCES:
            raise ValueError(f"source={source!r} must be one of {SOURCES}")
        if fallback not in FALLBACKS:
            raise ValueError(f"fallback={fallback!r} must be one of {FALLBACKS}")
        if solver not in SOLVERS:
            raise ValueError(f"solver={solver!r} must be one of {SOLVERS}")
        if fallback == "shield" and shield is None:
            raise ValueError("fallback='shield' needs a shield")
        if tracker is not None and source != "clusters":
            raise ValueError(f"a tracker needs source='clusters', got source={source!r}")
        self.params = params or CBFParams()
        self.source, self.fallback, self.solver = source, fallback, solver
        self.escape, self.use_clf = escape, use_clf
        self.shield = shield
        """Optional :class:`uavnav_mj.safety.shield.Shield`: the model-predictive check every command passes."""
        for name, value in (("lidar_speed_margin", lidar_speed_margin), ("v_still", v_still),
                            ("snap_speed", snap_speed)):
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        self.lidar_speed_margin = lidar_speed_margin
        self.v_still = v_still
        self.widen_partial = widen_partial
        self.snap_speed = snap_speed
        """Commands slower than this are flown as hover, m/s: the environment turns the yaw setpoint
        to the heading of v*, and the heading of a near-zero command is noise; a yaw setpoint that
        jumps with it every decision slows the attitude loop's velocity response far below the
        vehicle model's (measured)."""
        self.tracker = None if tracker is None else Tracker(tracker, compiled=compiled)
        """The obstacle tracker (None: the round-2 matching of centres between decisions)."""
        self.compiled = perceptionloop.AVAILABLE if compiled is None else bool(compiled)
        """Whether the tracker's perception runs compiled (``perceptionloop``) or in NumPy (the tracker's
        own Kalman arithmetic: ``self.tracker.compiled``)."""
        if self.compiled and self.tracker is not None:
            perceptionloop.warm()
        self._checked: tuple[float, float] | None = None
        self._polygon: dict[tuple[float, int], tuple[np.ndarray, np.ndarray]] = {}
        self.reset()

    def use_compiled(self, compiled: bool) -> None:
        """Run the compiled kernels (the tracker's perception and Kalman arithmetic, the shield's margins,
        search and scores) or their NumPy references, for benchmarks and tests. The perception, the
        tracker, the search and the scores give the reference's answers bit for bit; the margins agree to a few ulps
        (NumPy's vectorised ``exp`` and libm's), which changed no decision in the episodes checked
        (``tests/test_perception.py``). ``True`` without numba raises ``RuntimeError``."""
        if compiled and not (perceptionloop.AVAILABLE and shieldloop.AVAILABLE and trackloop.AVAILABLE):
            raise RuntimeError(f"compiled=True, but numba is not available: {perceptionloop.REASON}")
        self.compiled = bool(compiled)
        if self.shield is not None:
            self.shield.compiled = bool(compiled)
        if self.tracker is not None:
            self.tracker.compiled = bool(compiled)
        if compiled:
            perceptionloop.warm()
            shieldloop.warm()
            trackloop.warm()

    @property
    def escape_velocity(self) -> np.ndarray:
        """The velocity the latest deadlock escape adds to v_des, m/s (zero before any escape)."""
        return self._escape_dir.copy()

    def reset(self) -> None:
        self.stats = FilterStats()
        if self.shield is not None:
            self.shield.reset()
        self._prev: dict = {}
        self._prev_time: float | None = None
        self._had_obstacles = False
        self._slow_since: float | None = None
        self._escape_until = -1.0
        self._escape_dir = np.zeros(2)
        self.last_circles: list[Circle] = []
        self.last_h: list[float] = []
        self.coasting: list[Circle] = []
        """with a tracker: the tracks unseen at the latest decision (the shield's sets keep them)"""
        if self.tracker is not None:
            self.tracker.reset()

    # -- obstacle circles ------------------------------------------------------------------------
    def _circles(self, inp: FilterInput) -> list[Circle]:
        p = self.params
        if self.source == "none":
            return []
        dt = None if self._prev_time is None else inp.time - self._prev_time
        if self.source == "oracle":
            xy, r, vel = inp.oracle_obstacle_xy, inp.oracle_obstacle_r, inp.oracle_obstacle_vel
            gap = np.linalg.norm(xy - inp.position, axis=1) - r
            return [Circle(xy[i].copy(), float(r[i]), vel[i].copy(), 0.0, (int(i),))
                    for i in np.flatnonzero(gap < p.d_act)]
        reach = p.d_act if self.source == "paper" or p.d_perceive is None else max(p.d_act, p.d_perceive)
        hit = inp.ring_ranges < min(reach, inp.r_cap)
        idx = np.flatnonzero(hit)
        if self.tracker is not None:
            return self._tracked_circles(inp, idx, min(reach, inp.r_cap))
        if len(idx) == 0:
            self._prev = {}
            return []
        r = inp.ring_ranges[idx]
        pts = range_points(inp.position, inp.ring_ranges, inp.ring_angles, min(reach, inp.r_cap))
        if self.source == "paper":
            c, rad = paper_circle(pts)
            key = tuple(int(i) for i in idx)
            circle = Circle(c, rad, np.zeros(2), 0.0, key)
            prev = self._prev.get("paper")
            if prev is not None and prev.key == key and dt and dt > 0:  # jump guard: same active rays
                circle.velocity = _clip_norm((c - prev.centre) / dt, p.c_dot_max)
                circle.r_dot = float(np.clip((rad - prev.radius) / dt, -p.r_dot_max, p.r_dot_max))
            self._prev = {"paper": circle}
            return [circle]
        # clusters
        circles = []
        for members in cluster_returns(pts, r, p.cluster_gap):
            cluster = pts[members]
            for c, rad in circles_from_cluster(cluster, inp.position, p):
                on = int(np.sum(np.abs(np.hypot(cluster[:, 0] - c[0], cluster[:, 1] - c[1]) - rad) < 0.05))
                circles.append(Circle(c, rad, points=on))
        prev = self._prev.get("clusters", [])
        if prev and circles and dt and dt > 0:  # velocity from the matched centre of the previous step
            old = np.array([q.centre for q in prev])
            new = np.array([c.centre for c in circles])
            dist = np.hypot(new[:, None, 0] - old[None, :, 0], new[:, None, 1] - old[None, :, 1])
            for i, j in enumerate(dist.argmin(axis=1)):
                circle, match = circles[i], prev[j]
                if dist[i, j] > p.c_dot_max * dt + 0.05 or abs(match.radius - circle.radius) >= 0.05:
                    continue
                raw = _clip_norm((circle.centre - match.centre) / dt, p.c_dot_max)
                circle.velocity = raw if match.age == 0 else 0.5 * (raw + match.velocity)
                circle.age = match.age + 1
        self._prev = {"clusters": circles}
        return circles

    def _tracked_circles(self, inp: FilterInput, idx: np.ndarray, reach: float) -> list[Circle]:
        """This decision's circles (fitted at the tracker's noise-aware tolerance), each with its
        track's velocity and speed bound; the unseen tracks go to ``self.coasting``."""
        p, tp = self.params, self.tracker.params
        tol = max(p.fit_tolerance, tp.fit_sigmas * tp.range_sigma)
        # a late scan (``sensing_latency``) is placed where and when it was measured, by its stamp:
        # the tracker steps to the scan's time, and every set grows by its speed bound over the age
        origin, stamp = self._scan_stamp(inp)
        age = inp.time - stamp
        found, measurements = [], []
        views: dict[int, np.ndarray] = {}  # a partial view's returns, by its index in ``found``
        if len(idx) and self.compiled:
            pts = range_points(origin, inp.ring_ranges, inp.ring_angles, reach)
            kinds, circles, covs, ends_of, n_ends = perceptionloop.perceive(
                pts, inp.ring_ranges[idx], origin, p.cluster_gap, tol, p.max_fit_radius, max(0.05, 3 * tol),
                tp.range_sigma, tp.fit_radius_sigma)
            for i, kind in enumerate(kinds):
                if kind == perceptionloop.FIT:
                    c, rad, n_on = circles[i, :2].copy(), float(circles[i, 2]), int(circles[i, 3])
                    measurements.append(Measurement(c, rad, n_on, covs[i, :2, :2], float(covs[i, 2, 2])))
                    found.append(Circle(c, rad, points=n_on))
                    continue
                ends = ends_of[i, :n_ends[i]].copy()
                measurements.append(Measurement.partial(ends, origin, tp))
                found.append(Circle(ends.mean(axis=0), float(np.hypot(*(ends[-1] - ends[0]))) / 2, points=len(ends)))
                views[len(found) - 1] = ends
        elif len(idx):  # the NumPy reference
            pts = range_points(origin, inp.ring_ranges, inp.ring_angles, reach)
            for members in cluster_returns(pts, inp.ring_ranges[idx], p.cluster_gap):
                cluster = pts[members]
                for c, rad in circles_from_cluster(cluster, origin, p, tol):
                    on_circle = np.abs(np.hypot(cluster[:, 0] - c[0], cluster[:, 1] - c[1]) - rad) < max(0.05, 3 * tol)
                    n_on = int(np.sum(on_circle))
                    cov = None
                    if n_on >= 3:
                        _, _, rms = fit_circle(cluster[on_circle])
                        cov = fit_covariance(cluster[on_circle], c, rad, max(rms, tp.range_sigma))
                    if cov is not None and np.all(np.isfinite(cov)) and cov[2, 2] <= tp.fit_radius_sigma**2:
                        measurements.append(Measurement(c, rad, n_on, cov[:2, :2], float(cov[2, 2])))
                        found.append(Circle(c, rad, points=n_on))
                        continue
                    # a point or a chord, or a fit too uncertain to trust (three noisy returns of a
                    # short arc can fit a circle of 6 m): a partial view between its end returns
                    ends = cluster[on_circle] if n_on >= 1 else cluster
                    ends = ends[[0, -1]] if len(ends) >= 2 else ends[:1]
                    measurements.append(Measurement.partial(ends, origin, tp))
                    found.append(Circle(ends.mean(axis=0), float(np.hypot(*(ends[-1] - ends[0]))) / 2,
                                        points=len(ends)))
                    views[len(found) - 1] = ends
        tracks, coasting = self.tracker.step(stamp, measurements)
        for i, (circle, t) in enumerate(zip(found, tracks)):
            circle.key = (t.ident,)
            circle.age = t.updates
            circle.track_velocity = t.velocity
            circle.velocity = _clip_norm(t.velocity, p.c_dot_max)
            circle.speed_bound = t.speed_bound(tp)
            circle.unseen = age
            if tp.extents and i in views and math.isfinite(t.radius_var):
                extent = t.radius + tp.confidence * math.sqrt(t.radius_var)
                ends = views[i]
                covers = bool(np.all(np.hypot(ends[:, 0] - t.x[0], ends[:, 1] - t.x[1])
                                     <= extent + tp.confidence * tp.range_sigma))
                circle.extent = (t.centre, extent, covers)
        self.coasting = [Circle(t.centre, t.radius, _clip_norm(t.velocity, p.c_dot_max), key=(t.ident,), age=t.updates,
                                points=t.points, speed_bound=t.speed_bound(tp), unseen=inp.time - t.seen,
                                track_velocity=t.velocity)
                         for t in coasting]
        return found

    def _scan_stamp(self, inp: FilterInput) -> tuple[np.ndarray, float]:
        """Where and when the ring scan was measured: its stamp (``FilterInput.scan_origin``,
        ``scan_time``) with ``TrackerParams.stamped_scans``, else the UAV's position and time now."""
        if (inp.scan_time is None) != (inp.scan_origin is None) or (
                inp.scan_time is not None and inp.scan_time > inp.time + 1e-9):
            raise ValueError(f"FilterInput: scan_time={inp.scan_time!r} and scan_origin={inp.scan_origin!r}: a scan "
                             f"stamp needs both, and no later than time={inp.time!r}")
        if self.tracker.params.stamped_scans and inp.scan_time is not None:
            return inp.scan_origin, inp.scan_time
        return inp.position, inp.time

    # -- the QP ----------------------------------------------------------------------------------
    def _rows(self, inp: FilterInput, circles: list[Circle], v_des: np.ndarray, nvar: int, clf: bool = True):
        p = self.params
        rows, rhs, kinds = [], [], []
        e = inp.position - inp.target
        pos = inp.position + p.lag_lookahead * inp.velocity  # barriers only
        if self.use_clf and clf:
            sqrt_v = float(np.linalg.norm(e)) / math.sqrt(2.0)
            row = np.zeros(nvar)
            row[:2], row[2] = e, -1.0
            rows.append(row)
            rhs.append(float(e @ inp.target_velocity) - p.k_clf * sqrt_v)
            kinds.append("clf")
        hs = []
        for c in circles:
            big_r = c.radius + p.d_safe + p.moving_margin * float(np.hypot(*c.velocity))
            d = pos - c.centre
            h = float(d @ d - big_r * big_r)
            hs.append(h)
            row = np.zeros(nvar)
            row[:2] = -2.0 * d
            if nvar == 5:
                row[4] = -1.0
            rows.append(row)
            rhs.append(float(-2.0 * d @ c.velocity - 2.0 * big_r * c.r_dot + p.k_cbf * h))
            kinds.append("obstacle")
        w, hgt = inp.arena
        x, y = pos
        for axis, sign, hval in ((0, 1.0, x - p.margin), (0, -1.0, w - p.margin - x),
                                 (1, 1.0, y - p.margin), (1, -1.0, hgt - p.margin - y)):
            row = np.zeros(nvar)
            row[axis], row[3] = -sign, 1.0  # sign v_axis + a_b h >= d2
            rows.append(row)
            rhs.append(p.a_b * hval)
            kinds.append("boundary")
        A, b = np.array(rows), np.array(rhs)
        if p.speed_polygon:  # the same facets every step: built once per (v_max, nvar)
            key = (inp.v_max, nvar)
            if key not in self._polygon:
                ang = 2 * math.pi * np.arange(p.n_polygon) / p.n_polygon
                facets = np.zeros((p.n_polygon, nvar))
                facets[:, 0], facets[:, 1] = np.cos(ang), np.sin(ang)
                self._polygon[key] = (facets, np.full(p.n_polygon, inp.v_max * math.cos(math.pi / p.n_polygon)))
            facets, lim = self._polygon[key]
            A, b = np.vstack([A, facets]), np.concatenate([b, lim])
            kinds += ["speed"] * p.n_polygon
        return A, b, kinds, hs

    def qp(self, inp: FilterInput, v_des: np.ndarray, circles: list[Circle], soften: bool = False):
        """(H, f, A, b, kinds, h values) of the filter's QP for these circles."""
        p = self.params
        nvar = 5 if soften else 4
        lam_b = p.lambda_slack if p.lambda_boundary is None else p.lambda_boundary
        H = np.diag([1.0, 1.0, p.lambda_slack, lam_b] + ([p.soften_penalty] if soften else []))
        f = np.zeros(nvar)
        f[:2] = -v_des
        # the softened fallback is about safety only: it drops the CLF (its slack would otherwise
        # compete with the obstacle slack and keep pulling toward the target)
        A, b, kinds, hs = self._rows(inp, circles, v_des, nvar, clf=not soften)
        return H, f, A, b, kinds, hs

    def __call__(self, inp: FilterInput) -> np.ndarray:
        started = time.perf_counter()
        v = self._filter(inp)
        self.stats.call_times.append(time.perf_counter() - started)
        return v

    def _filter(self, inp: FilterInput) -> np.ndarray:
        if self._checked != (inp.v_max, inp.target_speed_max):
            self.params.check(inp.v_max, inp.target_speed_max)
            self._checked = (inp.v_max, inp.target_speed_max)
        st = self.stats
        started = time.perf_counter()
        perceived = self._circles(inp)
        st.perception_times.append(time.perf_counter() - started)
        self._prev_time = inp.time
        circles = perceived
        if self.source == "clusters" and self.params.d_perceive is not None:  # the QP's circles
            px, py = float(inp.position[0]), float(inp.position[1])
            circles = [c for c in perceived
                       if math.hypot(c.centre[0] - px, c.centre[1] - py) - c.radius < self.params.d_act]
        v_des = np.asarray(inp.v_des, dtype=np.float64)
        if self.escape:
            v_des = self._escape(inp, v_des, circles)
        H, f, A, b, kinds, hs = self.qp(inp, v_des, circles)
        self.last_circles, self.last_h = perceived, hs
        if circles:
            if not self._had_obstacles:
                st.constraints_formed += 1
                st.formed_inside += int(min(hs) < 0)
            st.steps_inside += int(min(hs) < 0)
            st.h_min.append(min(hs))
        else:
            st.h_min.append(math.nan)
        self._had_obstacles = bool(circles)
        sol = solve_qp(H, f, A, b, self.solver)
        st.solves += 1
        st.solve_times.append(sol.seconds)
        fallback = ""
        if sol.ok:
            v = sol.x[:2]
        else:
            st.infeasible += 1
            before = (st.fallback_soften, st.fallback_shield)
            v = self._fallback(inp, v_des, circles)
            fallback = ("soften" if st.fallback_soften > before[0] else
                        "shield" if st.fallback_shield > before[1] else "hover")
        overridden, safe, margin = False, True, math.nan
        if self.snap_speed and math.hypot(v[0], v[1]) < self.snap_speed:
            v = np.zeros(2)
        started = time.perf_counter()
        if self.shield is not None:
            decision = self.shield(v, inp.position, inp.velocity, self.shield_obstacles(inp, perceived), inp.arena,
                                   inp.r_uav, inp.v_max, inp.period)
            v, overridden, safe, margin = decision.command, decision.overridden, decision.safe, decision.margin
            st.shield_overrides += int(overridden)
            st.shield_unsafe += int(not safe)
        st.shield_times.append(time.perf_counter() - started)
        st.events.append((inp.time, not sol.ok, fallback, overridden, safe, margin, float(v[0]), float(v[1]),
                          float(inp.velocity[0]), float(inp.velocity[1])))
        st.interventions.append(float(np.linalg.norm(v - inp.v_des)))
        return v

    def shield_obstacles(self, inp: FilterInput, circles: list[Circle]) -> Obstacles:
        """The shield's obstacle sets: ground truth (oracle) or this step's circles, each with a
        speed bound (LiDAR: the estimated speed plus ``lidar_speed_margin``) and its velocity now
        (LiDAR: the estimate, where the speed bound trusts it)."""
        if self.source == "oracle":
            return oracle_obstacles(inp.oracle_obstacle_xy, inp.oracle_obstacle_r, inp.oracle_obstacle_vel)
        if self.tracker is not None:
            return self._tracked_obstacles(inp, circles)
        if not circles:
            return Obstacles.empty()
        cap = self.params.c_dot_max
        lateral = math.sin(2.0 * math.pi / len(inp.ring_ranges))  # the ring's angular spacing
        speeds, radii, centres, velocities = [], [], [], []
        for c in circles:
            s = float(np.hypot(*c.velocity))
            if c.points >= 3:  # a fit: its centre, and so its velocity, is measured
                speeds.append(min(cap, s + self.lidar_speed_margin) if c.age >= 1 and s >= self.v_still else s)
                velocities.append(c.velocity)
            else:  # a point or chord slides over the surface as the UAV moves: trust a steady estimate only
                speeds.append(s if c.age >= 2 else 0.0)
                velocities.append(c.velocity if c.age >= 2 else np.zeros(2))
            centre, radius = self._widened(c, inp.position, lateral)
            centres.append(centre)
            radii.append(radius)
        return Obstacles(np.array(centres).reshape(-1, 2), np.array(radii), np.array(speeds),
                         np.array(velocities, float).reshape(-1, 2))

    def _widened(self, c: Circle, origin: np.ndarray, lateral: float) -> tuple[np.ndarray, float]:
        """A point or a chord is a partial view: the cylinder may reach sideways as far as the next
        ray, which missed it, but not nearer than the return. So: the circle of that lateral radius
        whose near surface is where the return was, seen from ``origin`` (where the scan was
        measured), ``lateral`` the sine of the ring's spacing (``widen_partial``; fits are kept as
        they are)."""
        if not (self.widen_partial and c.points <= 2):
            return c.centre, c.radius
        rel = c.centre - origin
        dist = float(np.linalg.norm(rel))
        wide = lateral * (dist - c.radius)  # to the next ray
        if wide > c.radius and dist > 1e-9:
            return c.centre + (wide - c.radius) * rel / dist, wide
        return c.centre, c.radius

    def _tracked_obstacles(self, inp: FilterInput, circles: list[Circle]) -> Obstacles:
        """The shield's sets from the tracks: this decision's circles (widened where partial, and a
        partial view's track's ``extent`` beside it) and the coasting tracks, each inflated by
        ``confidence`` range sigmas and growing at its track's speed bound (also by that bound over
        the time since it was measured: a coasting track's time unseen, a late scan's age)."""
        tp = self.tracker.params
        everything = list(circles) + self.coasting
        if not everything:
            return Obstacles.empty()
        origin, _ = self._scan_stamp(inp)
        lateral = math.sin(2.0 * math.pi / len(inp.ring_ranges))
        centres, radii, speeds, velocities = [], [], [], []
        for c in everything:
            if c.extent is None:
                views = [self._widened(c, origin, lateral)]
            else:
                views = [c.extent[:2]] + ([] if c.extent[2] else [self._widened(c, origin, lateral)])
            for centre, radius in views:
                centres.append(centre)
                radii.append(radius + tp.confidence * tp.range_sigma + c.speed_bound * c.unseen)
                speeds.append(c.speed_bound)
                velocities.append(c.track_velocity)
        return Obstacles(np.array(centres).reshape(-1, 2), np.array(radii), np.array(speeds),
                         np.array(velocities, float).reshape(-1, 2))

    def _fallback(self, inp: FilterInput, v_des: np.ndarray, circles: list[Circle]) -> np.ndarray:
        st = self.stats
        if self.fallback == "shield":
            # the command being flown, certified one decision ago: the shield keeps it if it is
            # still admissible and otherwise flies the admissible command nearest to it
            st.fallback_shield += 1
            return self.shield.command.copy()
        if self.fallback == "soften":
            H, f, A, b, _, _ = self.qp(inp, v_des, circles, soften=True)
            sol = solve_qp(H, f, A, b, self.solver)
            if sol.ok:
                st.fallback_soften += 1
                return sol.x[:2]
            st.fallback_failed += 1
        st.fallback_hover += 1
        return np.zeros(2)

    def _escape(self, inp: FilterInput, v_des: np.ndarray, circles: list[Circle]) -> np.ndarray:
        """Deadlock escape: stuck (slower than ``escape_speed`` for ``escape_after`` s, farther than
        ``escape_min_distance`` from the target) in front of an obstacle -> add a tangential velocity
        of ``escape_speed_fraction * v_max`` around the nearest circle, toward the target's side, for
        ``escape_duration`` s (defaults: 0.3 m/s, 2 s, 3 m, 0.5, 2 s)."""
        p = self.params
        t = inp.time
        if t < self._escape_until:
            return v_des + self._escape_dir
        speed = float(np.linalg.norm(inp.velocity))
        far = float(np.linalg.norm(inp.target - inp.position)) > p.escape_min_distance
        if speed < p.escape_speed and far and circles:
            if self._slow_since is None:
                self._slow_since = t
            elif t - self._slow_since >= p.escape_after:
                near = min(circles, key=lambda c: np.linalg.norm(inp.position - c.centre) - c.radius)
                n = inp.position - near.centre
                n /= max(np.linalg.norm(n), 1e-9)
                tangent = np.array([-n[1], n[0]])
                if tangent @ (inp.target - inp.position) < 0:
                    tangent = -tangent
                self._escape_dir = p.escape_speed_fraction * inp.v_max * tangent
                self._escape_until = t + p.escape_duration
                self._slow_since = None
                self.stats.escapes += 1
                return v_des + self._escape_dir
        else:
            self._slow_since = None
        return v_des


def _clip_norm(v: np.ndarray, limit: float) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v * (limit / n) if n > limit else v


class GoalSeeker:
    """The non-learning baseline's desired velocity: straight at the target at v_max."""

    def __call__(self, position: np.ndarray, target: np.ndarray, v_max: float) -> np.ndarray:
        e = target - position
        n = float(np.linalg.norm(e))
        return e * (v_max / n) if n > 1e-9 else np.zeros(2)
