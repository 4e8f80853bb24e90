"""Kinematics of the dynamic obstacles and of the moving target (pure numpy, no simulator).

Both move in straight lines at constant speed, so the next event (a circle touching a wall of its
region, a static obstacle or another moving circle) can be predicted exactly. The environment asks
``due(t)`` every world tick (a float comparison) and calls ``update`` only in the tick before an
event: there the velocities are mirrored about the contact normal of every contact that would occur
within the tick, and the next event time is recomputed. Mirroring keeps each speed exactly and
turns an approach into a separation whose distance then grows monotonically, so circles never
overlap; a reflection happens at most one tick early (<= 2 m/s * 0.1 s = 0.2 m before contact at
the default settings).

The moving cylinders' reflection step runs compiled (:mod:`uavnav_mj.worlds.motionloop`) where numba is
available; :meth:`ObstacleMotion.update_reference` is the NumPy reference it is tested against, bit
for bit.
"""

from __future__ import annotations

import math

import numpy as np

from uavnav_mj.core.config import Rect
from uavnav_mj.worlds import motionloop

_PASSES = 8


def time_to_contact(rel: np.ndarray, relvel: np.ndarray, rsum: np.ndarray) -> np.ndarray:
    """Earliest t >= 0 with |rel + relvel t| = rsum for approaching pairs, else inf.

    ``rel`` and ``relvel`` are (..., 2) (the other circle relative to this one), ``rsum`` (...).
    Pairs already in contact and approaching give 0.
    """
    rx, ry, ux, uy = rel[..., 0], rel[..., 1], relvel[..., 0], relvel[..., 1]
    a = ux * ux + uy * uy
    b = rx * ux + ry * uy
    c = rx * rx + ry * ry - rsum * rsum
    disc = b * b - a * c
    approaching = (b < 0) & (disc >= 0) & (a > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = (-b - np.sqrt(np.maximum(disc, 0.0))) / np.where(a > 0, a, 1.0)
    t = np.where(approaching, np.maximum(t, 0.0), np.inf)
    return t


def time_to_walls(xy: np.ndarray, vel: np.ndarray, radii: np.ndarray | float,
                  region: Rect | np.ndarray) -> np.ndarray:
    """Earliest time each circle (n, 2) reaches a wall of ``region`` moving with ``vel``; ``region``
    is one rectangle (x0, y0, x1, y1) for all, or (n, 4), one per circle."""
    box = np.asarray(region, dtype=float)
    lo = box[..., :2] + np.asarray(radii)[..., None]
    hi = box[..., 2:] - np.asarray(radii)[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(vel < 0, (xy - lo) / np.where(vel < 0, -vel, 1.0),
                     np.where(vel > 0, (hi - xy) / np.where(vel > 0, vel, 1.0), np.inf))
    return np.maximum(t, 0.0).min(axis=-1)


def _dot(u: np.ndarray, v: np.ndarray) -> float:
    # NumPy's ``@`` calls BLAS, whose 2-vector dot may fuse the second product into its sum (it does
    # on x86-64 with FMA); the compiled step rounds the same way (``motionloop.FUSED_DOT``)
    return float(u @ v)


def _mirror(v: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Reflect v about the line whose unit normal is n."""
    return v - 2.0 * _dot(v, n) * n


def _unit(v: np.ndarray) -> np.ndarray:
    return v / max(float(np.hypot(v[0], v[1])), 1e-12)


def _compiled(requested: bool | None) -> bool:
    if requested and not motionloop.AVAILABLE:
        raise RuntimeError(f"compiled=True, but the compiled motion is not available: {motionloop.REASON}")
    return motionloop.AVAILABLE if requested is None else bool(requested)


class ObstacleMotion:
    """Velocities of the moving cylinders; positions live in the simulator (slide joints).

    Args:
      vel: (n, 2) initial velocities, m/s. radii: (n,) m.
      static_xy, static_r: fixed cylinders that the moving ones reflect off.
      region: rectangle (x0, y0, x1, y1) the moving cylinders stay inside, or (n, 4), one per
        cylinder (a dense patch's keep to their patch). tick: world tick period, s.
      compiled: use :func:`uavnav_mj.worlds.motionloop.reflect` (default: where numba is available);
        False: the NumPy reference.
    """

    def __init__(self, vel: np.ndarray, radii: np.ndarray, static_xy: np.ndarray, static_r: np.ndarray,
                 region: Rect | np.ndarray, tick: float, compiled: bool | None = None) -> None:
        self.compiled = _compiled(compiled)
        self.vel = np.array(vel, dtype=float).reshape(-1, 2)
        self.radii = np.asarray(radii, dtype=float)
        self.static_xy = np.ascontiguousarray(np.asarray(static_xy, dtype=float).reshape(-1, 2))
        self.static_r = np.ascontiguousarray(static_r, dtype=float)
        box = np.asarray(region, dtype=float)
        if box.shape not in ((4,), (len(self.radii), 4)):
            raise ValueError(f"region has shape {box.shape}, expected (4,) or ({len(self.radii)}, 4)")
        self.regions = np.array(np.broadcast_to(box, (len(self.radii), 4)), order="C")  # a writable copy
        """(n, 4): the rectangle each moving cylinder reflects inside."""
        self.tick = tick
        self.next_event = 0.0 if len(self.radii) else math.inf
        self.reflections = 0

    def due(self, t: float) -> bool:
        return t + self.tick >= self.next_event

    def update(self, t: float, xy: np.ndarray) -> bool:
        """Reflect what would touch within one tick, reschedule; returns whether any velocity
        changed. ``xy`` (n, 2) are the moving cylinders' positions at ``t``."""
        if not self.compiled:
            return self.update_reference(t, xy)
        changed, self.next_event, passes = motionloop.reflect(
            t, np.ascontiguousarray(xy, dtype=float), self.vel, self.radii, self.static_xy, self.static_r,
            self.regions, self.tick, _PASSES)
        self.reflections += passes
        return changed

    def update_reference(self, t: float, xy: np.ndarray) -> bool:
        """:meth:`update` in NumPy (the reference the compiled step is tested against)."""
        vel, r, h = self.vel, self.radii, self.tick
        changed_any = False
        for _ in range(_PASSES):
            changed = False
            t_walls = time_to_walls(xy, vel, r, self.regions)
            for i in np.flatnonzero(t_walls <= h):
                x0, y0, x1, y1 = self.regions[i]
                nxt = xy[i] + vel[i] * h
                if (nxt[0] - r[i] <= x0 and vel[i, 0] < 0) or (nxt[0] + r[i] >= x1 and vel[i, 0] > 0):
                    vel[i, 0] = -vel[i, 0]
                    changed = True
                if (nxt[1] - r[i] <= y0 and vel[i, 1] < 0) or (nxt[1] + r[i] >= y1 and vel[i, 1] > 0):
                    vel[i, 1] = -vel[i, 1]
                    changed = True
            t_next = float(t_walls.min()) if len(r) else math.inf
            if len(self.static_r):
                rel = self.static_xy[None, :, :] - xy[:, None, :]
                tc = time_to_contact(rel, -vel[:, None, :], r[:, None] + self.static_r[None, :])
                for i, j in zip(*np.nonzero(tc <= h)):
                    nrm = _unit(rel[i, j])
                    if _dot(vel[i], nrm) > 0:
                        vel[i] = _mirror(vel[i], nrm)
                        changed = True
                t_next = min(t_next, float(tc.min()))
            if len(r) > 1:
                rel = xy[None, :, :] - xy[:, None, :]
                tc = time_to_contact(rel, vel[None, :, :] - vel[:, None, :], r[:, None] + r[None, :])
                tc[np.tril_indices(len(r))] = np.inf
                for i, j in zip(*np.nonzero(tc <= h)):
                    nrm = _unit(rel[i, j])
                    if _dot(vel[j] - vel[i], nrm) < 0:
                        vel[i] = _mirror(vel[i], nrm)
                        vel[j] = _mirror(vel[j], nrm)
                        changed = True
                t_next = min(t_next, float(tc.min()))
            if not changed:
                # velocities did not change in this pass, so its contact times are the schedule;
                # anything within the tick was resolved (it is separating now), never schedule
                # into the past
                self.next_event = t + max(t_next, h)
                break
            self.reflections += 1
            changed_any = True
        else:
            self.next_event = t + h  # still unresolved after all passes: look again next tick
        return changed_any


class TargetMotion:
    """A point moving at constant speed inside a rectangle, turning at Poisson-distributed times.

    A turn happens with probability ``turn_prob`` within any one second (rate
    ``-ln(1 - turn_prob)`` per second), so the trajectory does not depend on the decision rate.
    The target reflects off the rectangle's edges and off obstacle circles inflated by
    ``clearance``, so it never enters a static cylinder; a moving cylinder faster than the target
    can pass over it briefly (the obstacles never react to the target).
    Between events its position is ``xy0 + vel (t - t0)``. All draws come from
    ``rng``.
    """

    def __init__(self, xy: np.ndarray, vel: np.ndarray, region: Rect, turn_prob: float, clearance: float,
                 tick: float, rng: np.random.Generator, compiled: bool | None = None) -> None:
        self.compiled = _compiled(compiled)
        """Reflect with :func:`uavnav_mj.worlds.motionloop.target_step`; False: the NumPy reference."""
        self.xy0 = np.array(xy, dtype=float)
        self.vel = np.array(vel, dtype=float)
        self.t0 = 0.0
        self.speed = float(np.hypot(*self.vel))
        self.region = region
        self._region = np.array(region, dtype=float)
        self.clearance = clearance
        self.tick = tick
        self._rng = rng
        self._rate = -math.log1p(-turn_prob) if (turn_prob > 0 and self.speed > 0) else 0.0
        self.next_turn = self._rng.exponential(1.0 / self._rate) if self._rate > 0 else math.inf
        self.next_event = 0.0 if self.speed > 0 else math.inf
        self.turns = 0

    @property
    def moving(self) -> bool:
        return self.speed > 0.0

    def position(self, t: float) -> tuple[float, float]:
        dt = t - self.t0
        return (self.xy0[0] + self.vel[0] * dt, self.xy0[1] + self.vel[1] * dt)

    def due(self, t: float) -> bool:
        return t + self.tick >= self.next_event

    def update(self, t: float, obstacle_xy: np.ndarray, obstacle_r: np.ndarray,
               obstacle_vel: np.ndarray) -> None:
        """Turn and reflect as needed for the tick starting at ``t``; reschedule."""
        if not self.moving:
            return
        self.xy0 = np.array(self.position(t))
        self.t0 = t
        h = self.tick
        while self.next_turn <= t + h:
            self.turns += 1
            heading = self._rng.uniform(-np.pi, np.pi)
            self.vel = self.speed * np.array([math.cos(heading), math.sin(heading)])
            self.next_turn += self._rng.exponential(1.0 / self._rate)
        rsum = obstacle_r + self.clearance
        if self.compiled:
            t_next = motionloop.target_step(float(self.xy0[0]), float(self.xy0[1]), self.vel, self._region, h,
                                            np.ascontiguousarray(obstacle_xy, dtype=float).reshape(-1, 2),
                                            np.ascontiguousarray(rsum, dtype=float).reshape(-1),
                                            np.ascontiguousarray(obstacle_vel, dtype=float).reshape(-1, 2))
        else:
            t_next = self._reflect_reference(obstacle_xy, rsum, obstacle_vel)
        self.next_event = min(t + max(t_next, h), self.next_turn)

    def _reflect_reference(self, obstacle_xy: np.ndarray, rsum: np.ndarray, obstacle_vel: np.ndarray) -> float:
        """The reflections of the tick from ``xy0`` in NumPy; returns the time to the next contact."""
        h = self.tick
        x0, y0, x1, y1 = self.region
        nxt = self.xy0 + self.vel * h
        if (nxt[0] <= x0 and self.vel[0] < 0) or (nxt[0] >= x1 and self.vel[0] > 0):
            self.vel[0] = -self.vel[0]
        if (nxt[1] <= y0 and self.vel[1] < 0) or (nxt[1] >= y1 and self.vel[1] > 0):
            self.vel[1] = -self.vel[1]
        if len(rsum):
            rel = obstacle_xy - self.xy0
            tc = time_to_contact(rel, obstacle_vel - self.vel, rsum)
            for j in np.flatnonzero(tc <= h):
                nrm = _unit(rel[j])
                if _dot(self.vel - obstacle_vel[j], nrm) > 0:
                    self.vel = _mirror(self.vel, nrm)
        t_next = float(time_to_walls(self.xy0, self.vel, 0.0, self.region))
        if len(rsum):
            rel = obstacle_xy - self.xy0
            t_next = min(t_next, float(time_to_contact(rel, obstacle_vel - self.vel, rsum).min()))
        return t_next
