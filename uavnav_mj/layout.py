"""Random obstacle layouts, start and target placement (pure numpy, no simulator).

Placement is random sequential addition, largest obstacles first, with a bounded number of
attempts per obstacle: a world that cannot be filled fails with a ``ValueError`` that names the
world and the obstacle, instead of looping forever.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uavnav_mj.config import WorldConfig

MAX_ATTEMPTS = 5000
# Random sequential addition of disks jams at ~0.547 of the area; past this (counting each disk
# inflated by half the gap) a world cannot be filled and we refuse before trying.
JAMMING_DENSITY = 0.5


@dataclass(frozen=True)
class Layout:
    """Obstacle circles of one world. Arrays are read-only; positions in m, velocities in m/s."""

    static_xy: np.ndarray
    static_r: np.ndarray
    dynamic_xy: np.ndarray
    dynamic_r: np.ndarray
    dynamic_vel: np.ndarray

    def __post_init__(self) -> None:
        for name in ("static_xy", "static_r", "dynamic_xy", "dynamic_r", "dynamic_vel"):
            getattr(self, name).setflags(write=False)

    @property
    def all_xy(self) -> np.ndarray:
        return np.concatenate([self.static_xy, self.dynamic_xy])

    @property
    def all_r(self) -> np.ndarray:
        return np.concatenate([self.static_r, self.dynamic_r])


@dataclass(frozen=True)
class StartTarget:
    start_xy: np.ndarray
    start_yaw: float
    target_xy: np.ndarray
    target_vel: np.ndarray


def _centre_bounds(world: WorldConfig, r: float) -> tuple[float, float, float, float]:
    """Bounds on a centre so that the disk lies in the region and min_gap from the arena walls."""
    x0, y0, x1, y1 = world.obstacle_region
    g = world.min_gap
    return (max(x0 + r, r + g), max(y0 + r, r + g),
            min(x1 - r, world.width - r - g), min(y1 - r, world.height - r - g))


def sample_layout(world: WorldConfig, rng: np.random.Generator) -> Layout:
    """Draw ``n_static + n_dynamic`` non-overlapping cylinders with surface gaps >= ``min_gap``."""
    n = world.n_static + world.n_dynamic
    radii = rng.uniform(*world.radius_range, size=n)
    x0, y0, x1, y1 = world.obstacle_region
    inflated = float(np.sum(np.pi * (radii + world.min_gap / 2) ** 2))
    region_area = (x1 - x0 + world.min_gap) * (y1 - y0 + world.min_gap)
    if inflated > JAMMING_DENSITY * region_area:
        raise ValueError(
            f"world {world.name!r}: {n} obstacles of radius {world.radius_range} m with "
            f"min_gap={world.min_gap} m need {inflated:.0f} m^2, more than fit in "
            f"obstacle_region={world.obstacle_region} ({JAMMING_DENSITY:.0%} of "
            f"{region_area:.0f} m^2)"
        )
    order = np.argsort(-radii, kind="stable")
    xy = np.zeros((n, 2))
    placed = np.zeros(n, dtype=bool)
    for rank, i in enumerate(order):
        r = radii[i]
        bx0, by0, bx1, by1 = _centre_bounds(world, r)
        if bx0 > bx1 or by0 > by1:
            raise ValueError(
                f"world {world.name!r}: an obstacle of radius {r:.2f} m does not fit in "
                f"obstacle_region={world.obstacle_region} with min_gap={world.min_gap} m"
            )
        others_xy, others_r = xy[placed], radii[placed]
        for _ in range(MAX_ATTEMPTS):
            c = np.array([rng.uniform(bx0, bx1), rng.uniform(by0, by1)])
            if others_r.size == 0 or np.all(
                np.hypot(*(others_xy - c).T) - others_r - r >= world.min_gap
            ):
                xy[i] = c
                placed[i] = True
                break
        else:
            raise ValueError(
                f"world {world.name!r}: could not place obstacle {rank + 1} of {n} (radius "
                f"{r:.2f} m) after {MAX_ATTEMPTS} attempts; the obstacle_region "
                f"{world.obstacle_region} is too crowded for min_gap={world.min_gap} m"
            )
    # The first n_static draws are static, the rest dynamic (independent of placement order).
    speeds = rng.uniform(*world.dynamic_speed_range, size=world.n_dynamic)
    headings = rng.uniform(-np.pi, np.pi, size=world.n_dynamic)
    vel = np.stack([speeds * np.cos(headings), speeds * np.sin(headings)], axis=1)
    s = world.n_static
    return Layout(static_xy=xy[:s].copy(), static_r=radii[:s].copy(),
                  dynamic_xy=xy[s:].copy(), dynamic_r=radii[s:].copy(),
                  dynamic_vel=vel.reshape(world.n_dynamic, 2))


def _clear_of(layout: Layout, p: np.ndarray, clearance: float) -> bool:
    r = layout.all_r
    return r.size == 0 or bool(np.all(np.hypot(*(layout.all_xy - p).T) - r >= clearance))


def sample_start_target(world: WorldConfig, layout: Layout, rng: np.random.Generator) -> StartTarget:
    """Start and target, each at least ``start_clearance`` from every obstacle surface."""

    def draw(region: tuple[float, float, float, float], what: str, avoid: np.ndarray | None):
        x0, y0, x1, y1 = region
        for _ in range(MAX_ATTEMPTS):
            p = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1)])
            if not _clear_of(layout, p, world.start_clearance):
                continue
            if avoid is not None and np.hypot(*(p - avoid)) < world.min_start_target_distance:
                continue
            return p
        raise ValueError(
            f"world {world.name!r}: no {what} in region {region} keeps start_clearance="
            f"{world.start_clearance} m from the obstacles after {MAX_ATTEMPTS} attempts"
        )

    start = draw(world.start_region, "start", None)
    yaw = float(rng.uniform(-np.pi, np.pi))
    target = draw(world.target_region, "target", start)
    if world.target_speed > 0:
        heading = rng.uniform(-np.pi, np.pi)
        tvel = world.target_speed * np.array([math.cos(heading), math.sin(heading)])
    else:
        tvel = np.zeros(2)
    return StartTarget(start_xy=start, start_yaw=yaw, target_xy=target, target_vel=tvel)
