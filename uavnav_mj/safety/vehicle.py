"""The closed-loop vehicle model the safety filters rely on, identified from the MuJoCo quadrotor.

From the velocity setpoint v* to the flown horizontal velocity v, the quadrotor under
``uavnav_mj.sim.controller`` behaves as a first-order lag with an acceleration limit, after a short
delay (the attitude loop has to tilt the vehicle before the thrust vector points the new way)::

    dv/dt (t) = clip_norm( k (u(t - delay) - v(t)), accel_max )

``scripts/identify_vehicle.py`` flies step responses in an empty arena (from rest, braking,
reversal and 90-degree turns at 1-5 m/s), fits (k, delay, accel_max) by least squares on the
flown velocity, and writes the figures to ``docs/results/vehicle_model.json``; ``IDENTIFIED`` below
holds them, and ``tests/test_vehicle.py`` checks that the model predicts the real response within
``IDENTIFIED.position_error`` over the filter's horizon.

For a command ``u`` held constant, the error ``e = u - v`` keeps its direction and its norm ``g``
falls at ``accel_max`` while ``k g > accel_max``, then exponentially at rate ``k``. So the whole
trajectory has a closed form, evaluated for many candidate commands at once (``rollout``): this is
what makes a model-predictive check of ~100 commands over a 2 s horizon cost well under a
millisecond.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class VehicleModel:
    """dv/dt = clip_norm(k (u(t - delay) - v), accel_max); see the module docstring."""

    k: float
    """velocity-loop bandwidth, 1/s (time constant 1/k)"""
    delay: float
    """dead time from a new setpoint to the acceleration turning, s"""
    accel_max: float
    """horizontal acceleration limit, m/s^2"""
    position_error: float = 0.0
    """the largest position prediction error measured over a 2 s horizon (identification), m"""
    error_rate: float = 0.0
    """with ``error_per_change``, the bound on the position prediction error over every
    identification window: |p - p_model|(t) <= (error_rate + error_per_change |u - v0|) t, m/s"""
    error_per_change: float = 0.0
    """growth of that bound with the velocity change a command demands, 1 (m/s per m/s)"""

    def __post_init__(self) -> None:
        for name in ("k", "accel_max"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        for name in ("delay", "position_error", "error_rate", "error_per_change"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")

    def braking_distance(self, speed: float) -> float:
        """Distance flown from ``speed`` after a zero command until at rest (delay included), m."""
        _, _, g_int = self._norm_profile(np.array([speed]), np.array([60.0]))
        return float(speed * self.delay + g_int[0])

    def _norm_profile(self, g0: np.ndarray, t: np.ndarray):
        """Error norm g(t) and its integral G(t) for a held command; broadcasts g0 against t."""
        k, a = self.k, self.accel_max
        g_knee = a / k
        t1 = np.maximum(0.0, (g0 - g_knee) / a)  # end of the saturated phase
        g1 = np.minimum(g0, g_knee)
        sat = t <= t1
        tau = np.maximum(t - t1, 0.0)
        decay = np.exp(-k * tau)
        g = np.where(sat, g0 - a * t, g1 * decay)
        g_int = np.where(sat, g0 * t - 0.5 * a * t * t, g0 * t1 - 0.5 * a * t1 * t1 + g1 * (1.0 - decay) / k)
        return g, t1, g_int

    def hold(self, p0: np.ndarray, v0: np.ndarray, u: np.ndarray, t: np.ndarray):
        """Positions and velocities at times ``t`` (T,) after holding command ``u`` from (p0, v0).

        ``p0``, ``v0`` are (..., 2) and ``u`` (..., 2), broadcast together; returns (..., T, 2) arrays.
        No delay: the command acts from t = 0 (see ``rollout`` for the delay)."""
        e0 = np.asarray(u, float) - np.asarray(v0, float)
        g0 = np.hypot(e0[..., 0], e0[..., 1])
        unit = e0 / np.maximum(g0, 1e-12)[..., None]
        g, _, g_int = self._norm_profile(g0[..., None], np.asarray(t, float))
        u_ = np.asarray(u, float)[..., None, :]
        t_ = np.asarray(t, float)[:, None]
        pos = np.asarray(p0, float)[..., None, :] + u_ * t_ - unit[..., None, :] * g_int[..., None]
        vel = u_ - unit[..., None, :] * g[..., None]
        return pos, vel

    def rollout(self, p0: np.ndarray, v0: np.ndarray, u_now: np.ndarray, candidates: np.ndarray,
                t: np.ndarray) -> np.ndarray:
        """Positions (C, T, 2) at times ``t`` (T,) > 0 for each of ``candidates`` (C, 2) held from
        now, while the command being executed, ``u_now``, still acts for ``delay``."""
        t = np.asarray(t, float)
        d = self.delay
        cands = np.asarray(candidates, float)
        if d <= 0.0:
            pos, _ = self.hold(p0, v0, cands, t)
            return pos
        pd, vd = self.hold(np.asarray(p0, float), np.asarray(v0, float), np.asarray(u_now, float), np.array([d]))
        pd, vd = pd[0], vd[0]
        early = t <= d
        pos, _ = self.hold(pd, vd, cands, np.maximum(t - d, 0.0))
        if early.any():
            pe, _ = self.hold(np.asarray(p0, float), np.asarray(v0, float), np.asarray(u_now, float), t[early])
            pos[:, early] = pe
        return pos

    def rollout_switch(self, p0: np.ndarray, v0: np.ndarray, u_now: np.ndarray, candidates: np.ndarray,
                       backups: np.ndarray, switch: float, t: np.ndarray) -> np.ndarray:
        """Positions (C, B, T, 2) at times ``t`` (T,) > 0 when ``u_now`` acts for the delay, each of
        ``candidates`` (C, 2) for the next ``switch`` s, then each of ``backups`` (C, B, 2) or (B, 2)."""
        t = np.asarray(t, float)
        d = self.delay
        cands = np.asarray(candidates, float)
        backups = np.broadcast_to(np.asarray(backups, float), (len(cands),) + np.shape(backups)[-2:])
        p0, v0, u_now = (np.asarray(a, float) for a in (p0, v0, u_now))
        early = t <= d
        mid = (t > d) & (t <= d + switch)
        pe, ve = self.hold(p0, v0, u_now, np.concatenate([[d], t[early]]))  # one call: delay end + early times
        pd, vd = pe[0], ve[0]
        p1, v1 = self.hold(pd, vd, cands, np.concatenate([[switch], t[mid] - d]))  # (C, 1 + Tm, 2)
        pos, _ = self.hold(p1[:, None, 0], v1[:, None, 0], backups, np.maximum(t - d - switch, 0.0))  # (C, B, T, 2)
        if mid.any():
            pos[:, :, mid] = p1[:, None, 1:]
        if early.any():
            pos[:, :, early] = pe[1:]
        return pos

    def error_bound(self, v0: np.ndarray, candidates: np.ndarray, t: np.ndarray) -> np.ndarray:
        """The identified bound on the prediction error (C, T) of each candidate held from ``v0``, m."""
        change = np.hypot(*(np.asarray(candidates, float) - np.asarray(v0, float)).T)
        return (self.error_rate + self.error_per_change * change)[:, None] * np.asarray(t, float)[None, :]


IDENTIFIED = VehicleModel(k=3.3, delay=0.14, accel_max=4.5, position_error=0.552, error_rate=0.215,
                          error_per_change=0.024)
"""The default quadrotor (``EnvConfig()`` gains), identified by ``scripts/identify_vehicle.py``
(figures in ``docs/results/vehicle_model.json``)."""


# ---------------------------------------------------------------------------------- measurement
def empty_world(name: str = "Empty"):
    """A 100 x 100 m arena with no obstacles, start at its centre, the target far in a corner."""
    from uavnav_mj.core.config import WorldConfig

    return WorldConfig(name=name, width=100.0, height=100.0, n_static=0, n_dynamic=0, radius_range=(1.0, 3.0),
                       obstacle_region=(10.0, 10.0, 90.0, 90.0), start_region=(49.0, 49.0, 51.0, 51.0),
                       target_region=(96.0, 96.0, 99.0, 99.0), min_gap=2.5, mission_time=60.0,
                       success_radius=0.5)


class _Schedule:
    """A velocity filter that ignores the policy and commands ``schedule(t)``, logging the state."""

    def __init__(self, schedule) -> None:
        self.schedule = schedule
        self.reset()

    def reset(self) -> None:
        self.log: list[tuple[float, float, float, float, float, float, float]] = []

    def __call__(self, inp) -> np.ndarray:
        u = np.asarray(self.schedule(inp.time), float)
        self.log.append((inp.time, *inp.position, *inp.velocity, *u))
        return u


def fly(schedule, duration: float, seed: int = 0, **env_overrides) -> dict[str, np.ndarray]:
    """Fly the MuJoCo quadrotor on velocity setpoints ``schedule(t) -> (vx, vy)`` for ``duration`` s
    in :func:`empty_world`, reading the state every physics step.

    Returns ``{"t": (n,), "p": (n, 2), "v": (n, 2), "u": (n, 2)}``: time, position, velocity and the
    setpoint applied from that time on."""
    from uavnav_mj.task.env import UavNavEnv

    sched = _Schedule(schedule)
    env = UavNavEnv(empty_world(), decision_hz=100.0, velocity_filter=sched, **env_overrides)
    env.reset(seed=seed)
    n = round(duration * 100.0)
    for _ in range(n):
        _, _, terminated, truncated, info = env.step(np.zeros(2))
        if terminated or truncated:
            raise RuntimeError(f"identification flight ended early: {info['outcome']} at t = {info['mission_time']} s")
    env.close()
    log = np.array(sched.log)
    return {"t": log[:, 0], "p": log[:, 1:3], "v": log[:, 3:5], "u": log[:, 5:7]}


def simulate_log(model: VehicleModel, p0: np.ndarray, v0: np.ndarray, u: np.ndarray, dt: float = 0.01,
                 u_before: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The model's (p, v) along a logged setpoint sequence ``u`` (n, 2), one sample every ``dt``
    (forward Euler on v, trapezoid on p). ``u_before`` (m, 2): the setpoints of the samples before
    the log, oldest first (the delay reads them); missing ones are taken as the oldest given, or 0."""
    n = len(u)
    lag = round(model.delay / dt)
    before = np.zeros((1, 2)) if u_before is None or len(u_before) == 0 else np.asarray(u_before, float)
    p, v = np.zeros((n, 2)), np.zeros((n, 2))
    p[0], v[0] = p0, v0
    for i in range(n - 1):
        j = i - lag
        cmd = u[j] if j >= 0 else before[max(0, len(before) + j)]
        acc = model.k * (cmd - v[i])
        na = math.hypot(acc[0], acc[1])
        if na > model.accel_max:
            acc = acc * (model.accel_max / na)
        v[i + 1] = v[i] + acc * dt
        p[i + 1] = p[i] + 0.5 * (v[i] + v[i + 1]) * dt
    return p, v
