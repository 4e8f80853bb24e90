"""The hook through which a velocity filter (e.g. a CLF-CBF-QP safety filter) replaces v_des.

A filter is any object with ``reset()`` and ``__call__(inp: FilterInput) -> v*`` (an array of
shape (2,), m/s, world frame). The environment calls ``reset`` at every episode start and the
filter once per decision, after the policy's action has produced v_des and before the
low-level controller runs. Everything a filter may use is in ``FilterInput``; the ground-truth
obstacle fields exist for oracle baselines only and must not be read by a LiDAR-based filter.

What the benchmark uses of a filter, exactly (``UavNavEnv``, ``uavnav_mj.policies.methods.run_episode``,
``uavnav_mj.eval``):

* required: ``reset()`` and ``__call__(FilterInput)`` (``UavNavEnv(velocity_filter=...)`` checks
  both exist, :class:`VelocityFilter`); the answer goes through ``np.asarray(..., float64)`` and
  must be finite with shape (2,), else the step raises ``ValueError`` (an error row in ``eval``).
* optional, ``stats``: read once, after the episode, with ``getattr(filter, "stats", None)``. Only
  a :class:`uavnav_mj.safety.cbf.FilterStats` adds anything to the row (QP solves, infeasible QPs,
  fallbacks, escapes, shield overrides, mean intervention and the per-decision ``qp_times_us`` /
  ``filter_times_us``); of any other object nothing is read, and a filter without ``stats`` gives
  a row with the episode's outcome, mission time, decisions, start distance and ground-truth
  clearance only. On a collision, ``stats.events`` (when it is a list of the ``FilterStats.events``
  tuples) fills the collision record's last-2-s fields; without it the record names only what was
  hit. Nothing else of the filter is read and it is never copied, pickled or re-created during
  an episode (``eval`` builds one per worker process, world and method, from the factory).
* optional, ``episode_counts``: read once, after the episode, with ``getattr(filter,
  "episode_counts", None)``; a ``dict`` of named counts (str: int) is added to the row as it is
  (``path-cbf``: its planner's ``planner_plans`` and ``planner_fallbacks``). A wrapper passes its
  inner filter's on, and adds its own.
* optional, for video overlays only (``uavnav_mj.eval.video``): ``inner`` (a wrapper's filter), and on
  that ``params.d_act``, ``params.d_safe`` and ``last_circles``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from uavnav_mj.core.geometry import range_points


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
    scan_time: float | None = None
    """when the ring scan was measured, s (None: now, at ``time``; with ``sensing_latency`` the
    delivered scan is older)"""
    scan_origin: np.ndarray | None = None
    """the UAV's (x, y) the ring scan was measured from, m (None: ``position``)"""

    @property
    def ring_points(self) -> np.ndarray:
        """World-frame points of the ring's returns that hit something, (k, 2)."""
        return range_points(self.position, self.ring_ranges, self.ring_angles, self.r_cap)


class FilterWrapper:
    """A velocity filter that changes what ``inner`` sees (``transform``) and returns its answer:
    the goal seeker of ``goal-cbf``, the stress suite's attackers and sensor faults."""

    def __init__(self, inner) -> None:
        self.inner = inner

    @property
    def stats(self):
        """The inner filter's counters (``None`` if it keeps none)."""
        return getattr(self.inner, "stats", None)

    @property
    def episode_counts(self) -> dict[str, int] | None:
        """The inner filter's named counts of the episode (``None`` if it keeps none)."""
        return getattr(self.inner, "episode_counts", None)

    def reset(self) -> None:
        self.inner.reset()

    def transform(self, inp: FilterInput) -> FilterInput:
        return inp

    def __call__(self, inp: FilterInput) -> np.ndarray:
        return self.inner(self.transform(inp))


@runtime_checkable
class VelocityFilter(Protocol):
    """What the environment needs of a safety filter: ``reset()`` at the start of an episode, and
    ``__call__(FilterInput) -> v*`` (shape (2,), m/s) once a decision (or at ``filter_hz``)."""

    def reset(self) -> None: ...

    def __call__(self, inp: FilterInput) -> np.ndarray: ...
