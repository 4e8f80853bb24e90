"""Obstacle tracking for the LiDAR filter: circles with a covariance, tracked across decisions.

The round-2 filter (``SafetyFilter(source="clusters")``) took a circle's velocity from the centre
of the previous decision's nearest circle, and only when the two radii agreed within 5 cm. Under
range noise the radius of a three-point fit jitters by more than that, so a moving cylinder was
never matched, and an unmatched circle was flown past as static, at 0 m/s. Speeds were also
clipped at the design bound c_dot_max = 2 m/s. This module replaces that step:

* **A least-squares circle with its covariance** (:func:`fit_covariance`): the geometric fit's
  Jacobian gives the centre's and the radius's covariance for the cluster's returns, at the
  sensor's range noise (``TrackerParams.range_sigma``, a datasheet figure the filter is designed
  for) or at the fit's own residual, whichever is larger.
* **A constant-velocity Kalman filter per obstacle** (:class:`Tracker`), with white-acceleration
  process noise. Each decision's circles are associated to the predicted tracks by Mahalanobis
  distance (chi-square gate, 2 degrees of freedom), greedily, nearest first. A point or a chord is
  a partial view: it measures the centre through the radius (``partial_centre``), the track's own
  once a fit has measured it and ``radius_prior`` before, so a static cylinder's centre stays put
  while the returns slide over its surface (the round-2 matching read that slide as motion). A fit
  whose radius is too uncertain (three noisy returns of a short arc) is taken as a partial view.
* **Cylinders do not overlap.** A circle the gate leaves over whose circle overlaps a track's by
  ``overlap`` is another view of that obstacle (a fit that became a chord as the UAV came close):
  it updates that track, or shares it with the view that did. Without this rule every such switch
  started a new track at ``speed_prior``, and in a tight spot those phantom 3 m/s sets pushed the
  shield into a real static cylinder (tuning seed 5020 of DenseStatic, nominal sensing).
* **A confidence bound, not the point estimate.** A track's speed bound is its speed plus
  ``confidence`` standard deviations of its velocity, never below the speed's lower confidence
  bound at any update of the last ``speed_memory`` seconds (a reflection turns the velocity, not
  the speed), and at most ``speed_cap``. A new track starts with the velocity covariance of
  ``speed_prior``, so it is flown past as a cylinder that may move at ``speed_prior`` in any
  direction until its own measurements say otherwise; nothing is trusted as static at 0 m/s
  because it was not matched.
* **Manoeuvres.** A fit that the gate leaves over, but that the overlap rule gives to a track, is
  far from where the track predicted it (with ``manoeuvre_gate`` equal to ``gate``, the only way
  past it); two such fits in a row are a manoeuvre, a reflection: the track's velocity
  covariance goes back to the prior and the innovation joins its position covariance before the
  update, so the centre lands near the measurement and the velocity is re-learnt from the next
  fits (the velocity estimate itself is kept until then).
* **Coasting.** A track not seen at a decision (a dropped return, an occlusion) is kept for
  ``coast`` seconds at its predicted position, its set grown by its speed bound over the time
  unseen.
* **Late scans.** The tracker steps to the time a scan was measured (its stamp, which the caller
  passes as ``time``); the filter grows the sets over the scan's age.

Pure NumPy; :mod:`uavnav_mj.safety.cbf` calls it once a decision.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from uavnav_mj.safety import trackloop
from uavnav_mj.safety.params import CHI2_2DOF_999, TrackerParams


def fit_covariance(points: np.ndarray, centre: np.ndarray, radius: float, sigma: float) -> np.ndarray:
    """Covariance (3, 3) of (centre x, centre y, radius) of the geometric least-squares circle through
    ``points`` at radial noise ``sigma``: ``sigma^2 (J^T J)^-1``, J the residuals' Jacobian. A
    short arc leaves the centre uncertain along the ray and the radius with it (their correlation
    is in the off-diagonal terms); a singular J gives an infinite covariance."""
    d = points - centre
    n = np.linalg.norm(d, axis=1)
    if np.any(n < 1e-9):
        return np.full((3, 3), np.inf)
    J = np.column_stack([-d / n[:, None], -np.ones(len(points))])
    JTJ = J.T @ J
    try:
        cov = np.linalg.inv(JTJ) * sigma * sigma
    except np.linalg.LinAlgError:
        return np.full((3, 3), np.inf)
    if not np.all(np.isfinite(cov)) or np.any(np.diag(cov) < 0):
        return np.full((3, 3), np.inf)
    return cov


def _inv2(S: np.ndarray) -> np.ndarray:
    """The inverse of a symmetric 2 x 2 matrix, in closed form (``np.linalg.inv`` costs ~10x more)."""
    a, b, d = float(S[0, 0]), float(S[0, 1]), float(S[1, 1])
    det = a * d - b * b
    if not det > 0:
        raise np.linalg.LinAlgError(f"innovation covariance is not positive definite: {S.tolist()}")
    return np.array([[d, -b], [-b, a]]) / det


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.hypot(*v))
    return v / n if n > 1e-9 else np.array([1.0, 0.0])


def partial_centre(returns: np.ndarray, origin: np.ndarray, radius: float, radius_var: float,
                   params: TrackerParams) -> tuple[np.ndarray, np.ndarray]:
    """(centre, its (2, 2) covariance) that a partial view implies for a cylinder of ``radius``
    (variance ``radius_var``), seen from ``origin``.

    * One return q on the ray u: the centre is q + R u if the ray went through it; where on the
      surface it hit is unknown, so ``across_sigma`` across the ray.
    * Two returns (a chord of half-length a, midpoint m, normal n pointing away from the UAV): the
      centre is m + sqrt(R^2 - a^2) n, exactly, whatever the UAV's position; its error is the
      radius's, through d depth / dR = R / depth, along n.

    The radius of the track (from its fits) makes the centre of a partial view stay put while the
    returns slide over a static cylinder's surface; the old matching took the chord's midpoint,
    which moves with the UAV, and read the slide as the cylinder's velocity."""
    noise = params.range_sigma**2
    if len(returns) == 1:
        u = _unit(returns[0] - origin)
        centre = returns[0] + radius * u
        along, across = radius_var + noise, params.across_sigma**2
    else:
        q1, q2 = returns[0], returns[-1]
        mid, half = (q1 + q2) / 2, float(np.hypot(*(q2 - q1))) / 2
        u = _unit(np.array([-(q2 - q1)[1], (q2 - q1)[0]]))
        if u @ (mid - origin) < 0:
            u = -u
        depth = math.sqrt(max(radius * radius - half * half, 0.0))
        centre = mid + depth * u
        gain = radius / max(depth, 0.25 * radius)
        along, across = gain * gain * radius_var + noise, noise + (0.1 * half) ** 2
    u0, u1 = float(u[0]), float(u[1])
    w0, w1 = -u1, u0  # along u u^T + across w w^T, entry by entry (np.outer's products, in scalars)
    off = along * (u0 * u1) + across * (w0 * w1)
    return centre, np.array([[along * (u0 * u0) + across * (w0 * w0), off],
                             [along * (u1 * u0) + across * (w1 * w0), along * (u1 * u1) + across * (w1 * w1)]])


@dataclass
class Measurement:
    """One circle of this decision, as the tracker takes it."""

    centre: np.ndarray
    radius: float
    points: int
    """ring returns on it: 1 a point, 2 a chord, >= 3 a fit"""
    cov: np.ndarray
    """(2, 2) covariance of the centre, m^2"""
    radius_var: float = math.inf
    """variance of the radius (inf: a partial view says nothing of it), m^2"""
    returns: np.ndarray | None = None
    """a partial view's returns (1 or 2 points, m) and ..."""
    origin: np.ndarray | None = None
    """... the UAV position they were seen from: the tracker places the centre behind them by the
    radius of the track it is associated with (``partial_centre``)"""

    def extent(self, params: TrackerParams) -> float:
        """How far the obstacle reaches from the centre: the fitted radius, or for a partial view
        at least ``radius_prior`` (its returns only bound the radius from below), m."""
        return self.radius if math.isfinite(self.radius_var) else max(self.radius, params.radius_prior)

    @staticmethod
    def partial(returns: np.ndarray, origin: np.ndarray, params: TrackerParams) -> Measurement:
        """A point or chord, its centre placed for the prior radius until a track says otherwise."""
        centre, cov = partial_centre(returns, origin, params.radius_prior, params.radius_prior_sigma**2, params)
        return Measurement(centre, float(np.hypot(*(returns[-1] - returns[0]))) / 2, len(returns), cov,
                           returns=returns, origin=origin)


@dataclass
class Track:
    """One tracked obstacle: state (x, y, vx, vy) with covariance, and its radius."""

    ident: int
    x: np.ndarray
    P: np.ndarray
    radius: float
    radius_var: float
    seen: float
    """time of the latest measurement, s"""
    updates: int = 0
    points: int = 0
    manoeuvres: int = 0
    """updates that confirmed a manoeuvre (the velocity was forgotten)"""
    jumped: bool = False
    """whether the latest fit's innovation exceeded ``manoeuvre_gate`` (a second in a row confirms)"""
    speed_floor: list[tuple[float, float]] = field(default_factory=list)
    """(time, |v| - confidence sigma) at the updates of the last ``speed_memory`` seconds"""
    nis: float = 2.0
    """with ``TrackerParams.consistency``: the running mean of its squared Mahalanobis innovations"""

    @property
    def centre(self) -> np.ndarray:
        return self.x[:2].copy()

    @property
    def velocity(self) -> np.ndarray:
        return self.x[2:].copy()

    def velocity_sigma(self) -> float:
        """The largest standard deviation of the velocity, m/s (the 2 x 2 eigenvalue in closed form)."""
        a, b, d = float(self.P[2, 2]), float(self.P[2, 3]), float(self.P[3, 3])
        top = 0.5 * (a + d) + math.sqrt(0.25 * (a - d) ** 2 + b * b)
        return math.sqrt(max(top, 0.0))

    def speed_bound(self, params: TrackerParams) -> float:
        """max(|v| + confidence * sigma_v, the largest ``speed_floor`` of the last ``speed_memory``
        seconds), at most ``speed_cap`` where one is set, m/s."""
        sigma = self.velocity_sigma()
        if params.consistency and self.nis > 2.0:  # the model does not hold: its sigma is too small
            sigma *= math.sqrt(self.nis / 2.0)
        bound = math.hypot(float(self.x[2]), float(self.x[3])) + params.confidence * sigma
        for _, floor in self.speed_floor:
            bound = max(bound, floor)
        if params.prior_until_fit and not math.isfinite(self.radius_var):
            bound = max(bound, params.speed_prior)  # seen only as points and chords so far
        return bound if params.speed_cap is None else min(params.speed_cap, bound)


class Tracker:
    """Constant-velocity Kalman tracks of the LiDAR circles (see the module's docstring)."""

    def __init__(self, params: TrackerParams | None = None, compiled: bool | None = None) -> None:
        if compiled and not trackloop.AVAILABLE:
            raise RuntimeError(f"compiled=True, but the compiled tracker is not available: {trackloop.REASON}")
        self.params = params or TrackerParams()
        self.compiled = trackloop.AVAILABLE if compiled is None else bool(compiled)
        """Whether the Kalman arithmetic runs compiled (``trackloop``: the same state, bit for bit) or in NumPy."""
        if self.compiled:
            trackloop.warm()
        self.reset()

    def reset(self) -> None:
        self.tracks: list[Track] = []
        self.time: float | None = None
        self._next = 0
        self.associated = 0
        """measurements associated to an existing track over the episode"""
        self.born = 0
        """tracks started over the episode"""
        self.reacquired = 0
        """measurements the gate left over that overlapped a track (updated or shared it)"""
        self._motion: tuple[float, np.ndarray, np.ndarray, np.ndarray] | None = None  # dt, F, Q, F^T

    def _predict(self, dt: float) -> None:
        if dt <= 0:
            return
        if self._motion is None or self._motion[0] != dt:  # the same dt (a decision) nearly every time
            F = np.eye(4)
            F[0, 2] = F[1, 3] = dt
            q = self.params.accel_sigma**2
            g = np.array([[dt**4 / 4, dt**3 / 2], [dt**3 / 2, dt**2]]) * q
            Q = np.zeros((4, 4))
            Q[0, 0], Q[0, 2], Q[2, 0], Q[2, 2] = g[0, 0], g[0, 1], g[1, 0], g[1, 1]
            Q[1, 1], Q[1, 3], Q[3, 1], Q[3, 3] = g[0, 0], g[0, 1], g[1, 0], g[1, 1]
            self._motion = (dt, F, Q, F.T)
        _, F, Q, FT = self._motion
        if self.compiled and self.tracks:
            X, P = np.array([t.x for t in self.tracks]), np.array([t.P for t in self.tracks])
            trackloop.predict(F, np.ascontiguousarray(FT), Q, X, P)
            for t, x, cov in zip(self.tracks, X, P):
                t.x, t.P = x, cov
            return
        for t in self.tracks:
            t.x = F @ t.x
            t.P = F @ t.P @ FT + Q

    def _update(self, t: Track, m: Measurement, time: float) -> None:
        """The Kalman update of ``t`` with ``m``, and of its radius where ``m`` is a fit."""
        p = self.params
        if m.returns is not None and math.isfinite(t.radius_var):  # a partial view, behind the track's radius
            centre, cov = partial_centre(m.returns, m.origin, t.radius, t.radius_var, p)
            m = Measurement(centre, m.radius, m.points, cov, returns=m.returns, origin=m.origin)
        if p.consistency:
            S = t.P[:2, :2] + m.cov
            a, b, d = float(S[0, 0]), float(S[0, 1]), float(S[1, 1])
            det = a * d - b * b
            rx, ry = float(m.centre[0] - t.x[0]), float(m.centre[1] - t.x[1])
            if det > 0:
                nis = (d * rx * rx - 2 * b * rx * ry + a * ry * ry) / det
                t.nis = (1.0 - p.consistency) * t.nis + p.consistency * nis
        if self.compiled:
            gate = math.inf if p.manoeuvre_gate is None else p.manoeuvre_gate
            t.x, t.P, jump, confirmed = trackloop.update(t.x, t.P, m.centre, m.cov, m.points >= 3, t.jumped, gate,
                                                         (p.speed_prior / p.confidence) ** 2,
                                                         p.manoeuvre_resets_velocity)
            if m.points >= 3 or not p.manoeuvre_across_views:
                t.jumped = jump
            t.manoeuvres += int(confirmed)
            self._after_update(t, m, time)
            return
        r = m.centre - t.x[:2]
        S = t.P[:2, :2] + m.cov
        S_inv = _inv2(S)
        jump = p.manoeuvre_gate is not None and m.points >= 3 and float(r @ S_inv @ r) > p.manoeuvre_gate
        confirmed = jump and t.jumped
        if m.points >= 3 or not p.manoeuvre_across_views:  # a partial view may leave a run of fits as it is
            t.jumped = jump
        if confirmed:
            # a manoeuvre (a reflection): the prediction is wrong, so its velocity is forgotten and
            # the innovation joins the position's uncertainty; the update lands near the measurement
            P = np.zeros((4, 4))
            P[:2, :2] = t.P[:2, :2] + np.outer(r, r)
            P[2, 2] = P[3, 3] = (p.speed_prior / p.confidence) ** 2
            t.P = P
            if p.manoeuvre_resets_velocity:
                t.x = np.concatenate([t.x[:2], np.zeros(2)])  # the prior's mean, with its covariance
            t.manoeuvres += 1
            S_inv = _inv2(t.P[:2, :2] + m.cov)
        K = t.P[:, :2] @ S_inv  # H = [I 0]
        t.x = t.x + K @ r
        t.P = t.P - K @ t.P[:2, :]
        t.P = (t.P + t.P.T) / 2
        self._after_update(t, m, time)

    def _after_update(self, t: Track, m: Measurement, time: float) -> None:
        """The radius (a fit's fused, a partial view's extent while no fit has measured it), the
        time seen and the speed memory, after the Kalman update of ``t`` by ``m``."""
        p = self.params
        if math.isfinite(m.radius_var):
            if math.isfinite(t.radius_var):
                w = t.radius_var / (t.radius_var + m.radius_var)
                t.radius, t.radius_var = t.radius + w * (m.radius - t.radius), (1 - w) * t.radius_var
            else:
                t.radius, t.radius_var = m.radius, m.radius_var
        elif not math.isfinite(t.radius_var):
            t.radius = max(t.radius, m.extent(p))
        t.seen, t.updates, t.points = time, t.updates + 1, m.points
        if p.speed_memory > 0:
            sigmas = p.confidence if p.floor_sigmas is None else p.floor_sigmas
            floor = math.hypot(float(t.x[2]), float(t.x[3])) - sigmas * t.velocity_sigma()
            t.speed_floor = [(s, f) for s, f in t.speed_floor if time - s < p.speed_memory - 1e-9]
            if floor > 0:
                t.speed_floor.append((time, floor))

    def step(self, time: float, measurements: list[Measurement]) -> tuple[list[Track], list[Track]]:
        """Predict every track to ``time``, associate and update; returns (the track of each
        measurement, in order; the tracks coasting unseen)."""
        p = self.params
        dt = 0.0 if self.time is None else time - self.time
        self.time = time
        self._predict(dt)
        self.tracks = [t for t in self.tracks if time - t.seen <= p.coast + 1e-9]
        # Mahalanobis distances of every (measurement, track) pair
        pairs = []
        if measurements and self.tracks:  # every (measurement, track) pair at once: 2 x 2 inverses in closed form
            S = np.array([m.cov for m in measurements])[:, None] + np.array([t.P[:2, :2] for t in self.tracks])[None]
            r = np.array([m.centre for m in measurements])[:, None] - np.array([t.x[:2] for t in self.tracks])[None]
            a, b, d = S[..., 0, 0], S[..., 0, 1], S[..., 1, 1]
            det = a * d - b * b
            with np.errstate(divide="ignore", invalid="ignore"):
                d2 = (d * r[..., 0] ** 2 - 2 * b * r[..., 0] * r[..., 1] + a * r[..., 1] ** 2) / det
            good = (det > 0) & np.isfinite(d2) & (d2 <= p.gate)
            pairs = [(float(d2[i, j]), int(i), int(j)) for i, j in zip(*np.nonzero(good))]
        pairs.sort()
        owner: dict[int, Track] = {}
        taken: set[int] = set()
        for _, i, j in pairs:
            if i in owner or j in taken:
                continue
            self._update(self.tracks[j], measurements[i], time)
            owner[i] = self.tracks[j]
            taken.add(j)
            self.associated += 1
        # a measurement the gate left over whose circle overlaps a track's by ``overlap`` is another
        # view of that obstacle (a fit that became a chord, two chords of one cylinder): cylinders do
        # not overlap, so it is no new obstacle at ``speed_prior``. It updates the track, or shares
        # the track another view updated at this decision.
        for i, m in enumerate(measurements):
            if i in owner:
                continue
            extent = m.extent(p)
            best, best_gap = None, -p.overlap
            for j, t in enumerate(self.tracks):
                gap = float(np.hypot(*(m.centre - t.x[:2]))) - t.radius - extent
                if gap <= best_gap:
                    best, best_gap = j, gap
            if best is None:
                continue
            t = self.tracks[best]
            if best not in taken:
                self._update(t, m, time)
                taken.add(best)
            owner[i] = t
            self.reacquired += 1
        out = []
        for i, m in enumerate(measurements):
            if i not in owner:
                P = np.zeros((4, 4))
                P[:2, :2] = m.cov
                P[2, 2] = P[3, 3] = (p.speed_prior / p.confidence) ** 2
                t = Track(self._next, np.concatenate([m.centre, np.zeros(2)]), P, m.extent(p), m.radius_var, time,
                          points=m.points)
                self._next += 1
                self.born += 1
                self.tracks.append(t)
                owner[i] = t
            out.append(owner[i])
        seen = {id(t) for t in out}
        return out, [t for t in self.tracks if id(t) not in seen]


__all__ = ["CHI2_2DOF_999", "Measurement", "Track", "Tracker", "TrackerParams", "fit_covariance",
           "partial_centre"]
