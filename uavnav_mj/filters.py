"""The hook through which a velocity filter (e.g. a CLF-CBF-QP safety filter) replaces v_des.

A filter is any object with ``reset()`` and ``__call__(inp: FilterInput) -> v*`` (an array of
shape (2,), m/s, world frame). The environment calls ``reset`` at every episode start and the
filter once per decision, after the policy's action has produced v_des and before the
low-level controller runs. Everything a filter may use is in ``FilterInput``; the ground-truth
obstacle fields exist for oracle baselines only and must not be read by a LiDAR-based filter.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np


@dataclass(frozen=True)
class FilterInput:
    time: float
    """mission time at the decision, s"""
    period: float
    """decision period, s"""
    position: np.ndarray
    """UAV position (x, y), m"""
    velocity: np.ndarray
    """measured UAV horizontal velocity, m/s"""
    yaw: float
    """measured yaw, rad"""
    v_des: np.ndarray
    """velocity the policy asks for, m/s"""
    ring_ranges: np.ndarray
    """24 horizontal ring ranges, m (r_cap where nothing is hit)"""
    ring_angles: np.ndarray
    """world-frame azimuth of each ring ray's horizontal projection, rad (measured from the
    rangefinder sites, so it includes the effect of the body's tilt)"""
    r_cap: float
    v_max: float
    target: np.ndarray
    """target position, m"""
    target_velocity: np.ndarray
    """target velocity, m/s"""
    target_speed_max: float
    arena: tuple[float, float]
    """(width, height), m"""
    r_uav: float
    oracle_obstacle_xy: np.ndarray
    """ground truth, oracle baselines only: obstacle centres (n, 2), m"""
    oracle_obstacle_r: np.ndarray
    oracle_obstacle_vel: np.ndarray

    @property
    def ring_points(self) -> np.ndarray:
        """World-frame points of the ring's returns that hit something, (k, 2)."""
        hit = self.ring_ranges < self.r_cap
        r, a = self.ring_ranges[hit], self.ring_angles[hit]
        return self.position + np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


class FilterWrapper:
    """A velocity filter that changes what ``inner`` sees (``transform``) and returns its answer:
    the goal seeker of ``goal-cbf``, the stress suite's attackers and sensor faults."""

    def __init__(self, inner) -> None:
        self.inner = inner

    @property
    def stats(self):
        """The inner filter's counters (``None`` if it keeps none)."""
        return getattr(self.inner, "stats", None)

    def reset(self) -> None:
        self.inner.reset()

    def transform(self, inp: FilterInput) -> FilterInput:
        return inp

    def __call__(self, inp: FilterInput) -> np.ndarray:
        return self.inner(self.transform(inp))


@runtime_checkable
class VelocityFilter(Protocol):
    def reset(self) -> None: ...

    def __call__(self, inp: FilterInput) -> np.ndarray: ...
