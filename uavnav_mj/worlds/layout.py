"""Random obstacle layouts, start and target placement (pure numpy, no simulator).

Placement is random sequential addition, largest obstacles first, with a bounded number of
attempts per obstacle: a world that cannot be filled fails with a ``ValueError`` that names the
world and the obstacle, instead of looping forever.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from uavnav_mj.core.config import WorldConfig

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
    patches: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 4)))
    """The dense patches (x0, y0, x1, y1) of a clustered world, (k, 4); none elsewhere."""
    dynamic_region: np.ndarray | None = None
    """The rectangle (x0, y0, x1, y1) each moving cylinder reflects inside, (n, 4); None: the world's
    ``obstacle_region`` for all (``WorldConfig.cluster_motion_in_patch`` keeps a patch's in the patch)."""

    def __post_init__(self) -> None:
        for name in ("static_xy", "static_r", "dynamic_xy", "dynamic_r", "dynamic_vel", "patches", "dynamic_region"):
            if getattr(self, name) is not None:
                getattr(self, name).setflags(write=False)
        if self.dynamic_region is not None and self.dynamic_region.shape != (len(self.dynamic_r), 4):
            raise ValueError(f"dynamic_region has shape {self.dynamic_region.shape}, expected "
                             f"({len(self.dynamic_r)}, 4): one rectangle per moving cylinder")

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
    at_wall: bool = False
    """The start was drawn in a wall strip (``WorldConfig.start_at_wall``): the UAV starts at rest."""
    mission: str = "open"
    """How the start and target were drawn (a label; no draw depends on it): one of ``MISSIONS``."""


MISSIONS = {"open": "start and target drawn in their regions or in patches",
            "at wall": "a start at a wall (beside a patch or not), the target drawn as without one",
            "crossing": "a start at a wall beside a patch, the target 3-8 m beyond the patch's far side",
            "arrival": "a crossing flown the other way: the target at the wall behind the patch"}
"""The kinds of mission ``sample_start_target`` draws (``StartTarget.mission``), with what each means."""


def _centre_bounds(world: WorldConfig, r: float) -> tuple[float, float, float, float]:
    """Bounds on a centre so that the disk lies in the region and min_gap from the arena walls."""
    x0, y0, x1, y1 = world.obstacle_region
    g = world.min_gap
    return (max(x0 + r, r + g), max(y0 + r, r + g),
            min(x1 - r, world.width - r - g), min(y1 - r, world.height - r - g))


def sample_layout(world: WorldConfig, rng: np.random.Generator) -> Layout:
    """Draw ``n_static + n_dynamic`` non-overlapping cylinders with surface gaps >= ``min_gap``
    (and, in a clustered world, the dense patches: :func:`sample_clustered_layout`)."""
    if world.clusters:
        return sample_clustered_layout(world, rng)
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
    s = world.n_static
    return Layout(static_xy=xy[:s].copy(), static_r=radii[:s].copy(),
                  dynamic_xy=xy[s:].copy(), dynamic_r=radii[s:].copy(),
                  dynamic_vel=_velocities(world, world.n_dynamic, rng))


def _velocities(world: WorldConfig, n: int, rng: np.random.Generator) -> np.ndarray:
    """(n, 2) velocities: speeds uniform in ``dynamic_speed_range``, then headings uniform."""
    speeds = rng.uniform(*world.dynamic_speed_range, size=n)
    headings = rng.uniform(-np.pi, np.pi, size=n)
    return np.stack([speeds * np.cos(headings), speeds * np.sin(headings)], axis=1).reshape(n, 2)


def sample_clustered_layout(world: WorldConfig, rng: np.random.Generator) -> Layout:
    """A world's sparse cylinders plus ``world.clusters`` dense patches.

    The patches are squares of side ``cluster_size`` that do not overlap, drawn in the obstacle
    region; each holds ``cluster_static + cluster_dynamic`` cylinders of ``cluster_radius_range``
    with gaps of ``cluster_min_gap``, as a dense test world does. The sparse cylinders are placed
    outside the patches with the world's own ``min_gap``. Moving cylinders, of either kind, move
    over the whole obstacle region. (The count is fixed: the simulator keeps one model, whose
    bodies a layout only moves.)"""
    k = world.clusters
    x0, y0, x1, y1 = world.obstacle_region
    size, margin = world.cluster_size, world.min_gap
    patches: list[tuple[float, float, float, float]] = []
    for i in range(k):
        for _ in range(MAX_ATTEMPTS):
            if world.cluster_in_corner and rng.random() < world.cluster_in_corner:
                corner = int(rng.integers(4))  # 0 south-west, 1 south-east, 2 north-west, 3 north-east
                px, py = (x0, x1 - size)[corner % 2], (y0, y1 - size)[corner // 2]
            elif world.cluster_at_wall and rng.random() < world.cluster_at_wall:
                side = int(rng.integers(4))  # 0 west, 1 east, 2 south, 3 north
                along = rng.uniform(0.0, 1.0)
                if side < 2:
                    px, py = (x0 if side == 0 else x1 - size), y0 + along * (y1 - y0 - size)
                else:
                    px, py = x0 + along * (x1 - x0 - size), (y0 if side == 2 else y1 - size)
            else:
                px = rng.uniform(x0 + margin, x1 - margin - size)
                py = rng.uniform(y0 + margin, y1 - margin - size)
            if all(px + size + margin <= a or a + size + margin <= px or py + size + margin <= b
                   or b + size + margin <= py for a, b, *_ in patches):
                patches.append((px, py, px + size, py + size))
                break
        else:
            raise ValueError(f"world {world.name!r}: no room for dense patch {i + 1} of {k} "
                             f"(side {size} m) in obstacle_region={world.obstacle_region}")
    # items: (radius, gap, bounds of the centre, dynamic?, sparse?, the region a moving one reflects inside)
    items = []
    for patch in patches:
        n_patch = world.cluster_static + world.cluster_dynamic
        motion = patch if world.cluster_motion_in_patch else world.obstacle_region
        for j, r in enumerate(rng.uniform(*world.cluster_radius_range, size=n_patch)):
            g = world.cluster_min_gap
            items.append((r, g, (patch[0] + r + g, patch[1] + r + g, patch[2] - r - g, patch[3] - r - g),
                          j >= world.cluster_static, False, motion))
    for j, r in enumerate(rng.uniform(*world.radius_range, size=world.n_static + world.n_dynamic)):
        items.append((r, world.min_gap, _centre_bounds(world, r), j >= world.n_static, True, world.obstacle_region))
    boxes = np.array(patches)
    xy = np.zeros((len(items), 2))
    radii = np.array([it[0] for it in items])
    gaps = np.array([it[1] for it in items])
    placed = np.zeros(len(items), dtype=bool)
    for rank, i in enumerate(np.argsort(-radii, kind="stable")):
        r, g, (bx0, by0, bx1, by1), _, sparse, _ = items[i]
        if bx0 > bx1 or by0 > by1:
            raise ValueError(f"world {world.name!r}: an obstacle of radius {r:.2f} m does not fit its region")
        for _ in range(MAX_ATTEMPTS):
            c = np.array([rng.uniform(bx0, bx1), rng.uniform(by0, by1)])
            if sparse:  # keep out of the patches: distance from the centre to each square
                dx = np.maximum(np.maximum(boxes[:, 0] - c[0], c[0] - boxes[:, 2]), 0.0)
                dy = np.maximum(np.maximum(boxes[:, 1] - c[1], c[1] - boxes[:, 3]), 0.0)
                if np.any(np.hypot(dx, dy) < r + g):
                    continue
            need = np.maximum(gaps[placed], g)
            if not placed.any() or np.all(np.hypot(*(xy[placed] - c).T) - radii[placed] - r >= need):
                xy[i], placed[i] = c, True
                break
        else:
            raise ValueError(f"world {world.name!r}: could not place obstacle {rank + 1} of {len(items)} "
                             f"(radius {r:.2f} m) after {MAX_ATTEMPTS} attempts")
    moving = np.array([it[3] for it in items])
    return Layout(static_xy=xy[~moving].copy(), static_r=radii[~moving].copy(), dynamic_xy=xy[moving].copy(),
                  dynamic_r=radii[moving].copy(), dynamic_vel=_velocities(world, int(moving.sum()), rng),
                  patches=np.array(patches).reshape(-1, 4),
                  dynamic_region=(np.array([it[5] for it in items if it[3]], dtype=float).reshape(-1, 4)
                                  if world.cluster_motion_in_patch else None))


def _clear_of(layout: Layout, p: np.ndarray, clearance: float) -> bool:
    r = layout.all_r
    return r.size == 0 or bool(np.all(np.hypot(*(layout.all_xy - p).T) - r >= clearance))


def _overlap(a: tuple[float, float, float, float],
             b: tuple[float, float, float, float]) -> tuple[float, float, float, float] | None:
    """The rectangle common to ``a`` and ``b`` (x0, y0, x1, y1), or None where they do not meet."""
    part = (max(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), min(a[3], b[3]))
    return None if part[0] > part[2] or part[1] > part[3] else part


def _patch_walls(patches: np.ndarray, width: float, height: float) -> list[tuple[int, float, float, float]]:
    """(wall, from, to, far) of each side of a patch that lies against a wall of the arena (wall 0
    west, 1 east, 2 south, 3 north; from / to: the patch's extent along that wall, m; far: the
    coordinate of the patch's opposite side across that wall's axis). A patch flush with the side of
    an ``obstacle_region`` inset from the walls is against no wall."""
    sides = []
    for x0, y0, x1, y1 in patches:
        for wall, flush, lo, hi, far in ((0, x0 <= 0.0, y0, y1, x1), (1, x1 >= width, y0, y1, x0),
                                         (2, y0 <= 0.0, x0, x1, y1), (3, y1 >= height, x0, x1, y0)):
            if flush:
                sides.append((wall, float(lo), float(hi), float(far)))
    return sides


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

    def in_patch(region: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
        """The part of a random patch that lies in ``region`` (the whole patch where it fits)."""
        px0, py0, px1, py1 = layout.patches[int(rng.integers(len(layout.patches)))]
        part = _overlap((px0, py0, px1, py1), region)
        if part is None:
            raise ValueError(f"world {world.name!r}: the patch {(px0, py0, px1, py1)} lies outside the region "
                             f"{region} its start or target must be drawn in")
        return part

    def at_wall(region: tuple[float, float, float, float]):
        """The strip ``wall_band`` from a random wall (beside a patch against that wall with probability
        ``wall_start_by_patch``, where one is), whole and within ``region``; and, for a start beside a
        patch, the strip ``wall_band`` beyond that patch's far side (None otherwise)."""
        (near, far), w, h = world.wall_band, world.width, world.height
        beside = _patch_walls(layout.patches, w, h) if world.wall_start_by_patch else []
        across = None
        if beside and rng.random() < world.wall_start_by_patch:
            side, lo, hi, edge = beside[int(rng.integers(len(beside)))]
            across = ((edge + near, lo, edge + far, hi), (edge - far, lo, edge - near, hi),
                      (lo, edge + near, hi, edge + far), (lo, edge - far, hi, edge - near))[side]
        else:
            side = int(rng.integers(4))  # 0 west, 1 east, 2 south, 3 north
            lo, hi = 0.0, (h if side < 2 else w)
        strip = ((near, lo, far, hi), (w - far, lo, w - near, hi),
                 (lo, near, hi, far), (lo, h - far, hi, h - near))[side]
        part = _overlap(strip, region)
        if part is None:
            raise ValueError(f"world {world.name!r}: the wall strip {strip} lies outside start_region={region}")
        return strip, part, across

    def part_of(strip: tuple[float, float, float, float], region: tuple[float, float, float, float],
                what: str, name: str) -> tuple[float, float, float, float]:
        part = _overlap(strip, region)
        if part is None:
            raise ValueError(f"world {world.name!r}: the strip {strip} {what} lies outside {name}={region}")
        return part

    wall_start = bool(world.start_at_wall and rng.random() < world.start_at_wall)
    across = arrive = None
    if wall_start:
        whole, strip, across = at_wall(world.start_region)
        if across is not None and world.arrive_across_patch and rng.random() < world.arrive_across_patch:
            # the mission the other way: from beyond the field to the wall behind it, at any speed
            arrive, wall_start = part_of(whole, world.target_region, "beside the patch", "target_region"), False
            start = draw(part_of(across, world.start_region, "across the patch", "start_region"), "start", None)
        else:
            start = draw(strip, "start", None)
    elif len(layout.patches) and world.start_in_cluster and rng.random() < world.start_in_cluster:
        start = draw(in_patch(world.start_region), "start", None)
    else:
        start = draw(world.start_region, "start", None)
    yaw = float(rng.uniform(-np.pi, np.pi))
    mission = "at wall" if wall_start else "open"
    if arrive is not None:
        target, mission = draw(arrive, "target", start), "arrival"
    elif across is not None and world.target_across_patch and rng.random() < world.target_across_patch:
        target = draw(part_of(across, world.target_region, "across the patch", "target_region"), "target", start)
        mission = "crossing"
    elif len(layout.patches) and world.target_in_cluster and rng.random() < world.target_in_cluster:
        target = draw(in_patch(world.target_region), "target", start)
    else:
        target = draw(world.target_region, "target", start)
    if world.target_speed > 0:
        heading = rng.uniform(-np.pi, np.pi)
        tvel = world.target_speed * np.array([math.cos(heading), math.sin(heading)])
    else:
        tvel = np.zeros(2)
    return StartTarget(start_xy=start, start_yaw=yaw, target_xy=target, target_vel=tvel, at_wall=wall_start,
                       mission=mission)
