"""Stress for the safety filters: attackers that try to collide, sensor faults, faster cylinders.

* **Attackers** replace the policy's v_des before the filter sees it (as ``goal-cbf`` does with
  the goal seeker): ``nearest`` flies at full speed toward the nearest obstacle surface, ``chase``
  toward the nearest moving cylinder (the nearest obstacle when none moves), ``random`` at full
  speed in a random heading redrawn every 2 s from a seeded generator. They read ground truth
  (an attacker is not bound by the sensors); the filter behind them is unchanged.
* **Faults** corrupt what a LiDAR filter sees: ``drop`` (each ring return lost, reading r_cap,
  with probability 0.1), ``noise`` (Gaussian range noise, sigma 0.05 m), ``latency`` (the ring
  scan of the previous decision, placed at the current position).
* ``fast_cylinders_world``: DenseDynamic with moving cylinders at up to 3 m/s (the filters were
  designed for 2).

:func:`stress_episode` runs one seeded episode of any of them and returns its result row.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from uavnav_mj.task.filters import FilterInput, FilterWrapper

ATTACKERS = ("nearest", "chase", "random")
FAULTS = ("drop", "noise", "latency")


class Attacker(FilterWrapper):
    """A velocity filter wrapper that replaces v_des by an attack before ``inner`` filters it."""

    def __init__(self, inner, kind: str, seed: int = 0, period: float = 2.0) -> None:
        if kind not in ATTACKERS:
            raise ValueError(f"attacker kind={kind!r} must be one of {ATTACKERS}")
        super().__init__(inner)
        self.kind, self.seed, self.period = kind, seed, period
        self.reset()

    def reset(self) -> None:
        super().reset()
        self._rng = np.random.default_rng(self.seed)
        self._heading, self._until = 0.0, -math.inf

    def attack(self, inp: FilterInput) -> np.ndarray:
        if self.kind == "random":
            if inp.time >= self._until:
                self._heading = float(self._rng.uniform(-math.pi, math.pi))
                self._until = inp.time + self.period
            return inp.v_max * np.array([math.cos(self._heading), math.sin(self._heading)])
        xy, r, vel = inp.oracle_obstacle_xy, inp.oracle_obstacle_r, inp.oracle_obstacle_vel
        d = xy - inp.position
        gap = np.hypot(d[:, 0], d[:, 1]) - r
        if self.kind == "chase":
            moving = np.hypot(vel[:, 0], vel[:, 1]) > 0
            if moving.any():
                gap = np.where(moving, gap, np.inf)
        k = int(np.argmin(gap))
        return d[k] / max(float(np.hypot(*d[k])), 1e-9) * inp.v_max

    def transform(self, inp: FilterInput) -> FilterInput:
        return dataclasses.replace(inp, v_des=self.attack(inp))


class SensorFault(FilterWrapper):
    """A velocity filter wrapper that corrupts the ring scan before ``inner`` sees it."""

    def __init__(self, inner, kind: str, seed: int = 0, drop: float = 0.1, sigma: float = 0.05) -> None:
        if kind not in FAULTS:
            raise ValueError(f"fault kind={kind!r} must be one of {FAULTS}")
        if not 0.0 <= drop <= 1.0:
            raise ValueError(f"drop={drop!r} must be a probability in [0, 1]")
        if not (math.isfinite(sigma) and sigma >= 0):
            raise ValueError(f"sigma={sigma!r} must be a finite number >= 0")
        super().__init__(inner)
        self.kind, self.seed, self.drop, self.sigma = kind, seed, drop, sigma
        self.reset()

    def reset(self) -> None:
        super().reset()
        self._rng = np.random.default_rng(self.seed)
        self._previous: tuple[np.ndarray, np.ndarray] | None = None

    def transform(self, inp: FilterInput) -> FilterInput:
        ranges, angles = inp.ring_ranges.copy(), inp.ring_angles.copy()
        if self.kind == "drop":
            ranges[self._rng.random(len(ranges)) < self.drop] = inp.r_cap
        elif self.kind == "noise":
            hit = ranges < inp.r_cap
            ranges[hit] = np.clip(ranges[hit] + self._rng.normal(0.0, self.sigma, int(hit.sum())), 0.0, inp.r_cap)
        else:  # latency: last decision's scan
            current = (ranges, angles)
            if self._previous is not None:
                ranges, angles = self._previous
            self._previous = current
        return dataclasses.replace(inp, ring_ranges=ranges, ring_angles=angles)



def with_shield(filt, params):
    """Give ``filt`` (one of our filters, or a wrapper of one) a fresh shield with ``params``."""
    from uavnav_mj.safety.shield import Shield

    inner = filt
    while not hasattr(inner, "shield") and hasattr(inner, "inner"):
        inner = inner.inner
    if getattr(inner, "shield", None) is None:
        raise ValueError(f"{type(filt).__name__} has no shield to replace")
    inner.shield = Shield(params, model=inner.shield.model, compiled=inner.shield.compiled)
    return filt


def _dense_dynamic(name: str, speed_max: float, **changes):
    """DenseDynamic renamed, with moving cylinders at 0.5-``speed_max`` m/s and ``changes``."""
    from uavnav_mj.worlds.catalog import WORLDS

    base = WORLDS["DenseDynamic"]
    return dataclasses.replace(base, name=name, dynamic_speed_range=(base.dynamic_speed_range[0], speed_max),
                               **changes)


def fast_cylinders_world(speed_max: float = 3.0):
    """DenseDynamic with moving cylinders at 0.5-``speed_max`` m/s."""
    return _dense_dynamic(f"DenseDynamicFast{speed_max:g}", speed_max)


def crowded_world(n_dynamic: int = 30, speed_max: float = 3.0):
    """DenseDynamic with ``n_dynamic`` moving cylinders (instead of 10) at 0.5-``speed_max`` m/s:
    a tuning ground where the shield often has no admissible command."""
    return _dense_dynamic(f"Crowd{n_dynamic}x{speed_max:g}", speed_max, n_dynamic=n_dynamic)


def stress_episode(world, method_name: str, seed: int, policy=None, attacker: str | None = None,
                   fault: str | None = None, duration: float | None = None, explain: bool = False,
                   shield=None) -> dict[str, Any]:
    """One seeded episode of ``method_name`` (one of ours) in ``world`` under an attacker or a fault.
    ``duration`` caps the episode (s; attacks run 60 s); ``explain`` runs the hindsight search on a
    collision; ``shield`` (``ShieldParams``) replaces the method's shield settings (tuning).
    Returns ``run_episode``'s row plus the stress."""
    from uavnav_mj.policies.methods import method, run_episode
    from uavnav_mj.task.env import UavNavEnv

    m = method(method_name)
    filt = m.make_filter()
    if shield is not None:
        with_shield(filt, shield)
    if attacker is not None and hasattr(filt, "inner"):
        filt = filt.inner  # goal-cbf's filter is lidar-cbf's: the attacker replaces the goal seeker
    if fault is not None:
        filt = SensorFault(filt, fault, seed=seed)
    if attacker is not None:
        filt = Attacker(filt, attacker, seed=seed)
    if duration is not None:
        from uavnav_mj.worlds.catalog import WORLDS

        world = dataclasses.replace(WORLDS[world] if isinstance(world, str) else world, mission_time=float(duration))
    use_policy = policy if (attacker is None and m.uses_policy) else None
    # the policy's observation and action variants, as the benchmark's make_env gives them
    options = use_policy.env_options() if hasattr(use_policy, "env_options") else {}
    if m.filter_hz is not None:
        options["filter_hz"] = m.filter_hz
    env = UavNavEnv(world, decision_hz=m.decision_hz, velocity_filter=filt, track_clearance=True, **options)
    if hasattr(use_policy, "check_env"):
        use_policy.check_env(env.config)
    row = run_episode(env, use_policy, seed, explain=explain)
    env.close()
    row.update({"method": method_name, "attacker": attacker, "fault": fault,
                "world": world if isinstance(world, str) else world.name})
    row.pop("qp_times_us", None)
    row.pop("filter_times_us", None)
    return row
