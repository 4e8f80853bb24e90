"""A ground-truth path reference: how fast could any nominal command fly a dense world through the filter?

``goal-cbf`` flies straight at the target and lets ``lidar-cbf`` turn it around the cylinders; in
DenseStatic-v0 it takes 1.77x the straight line at v_max. Part of that is its path (it meets the
cylinders head-on and the filter slows it there), part is the filter's own cost near any cylinder.
A learned policy can only win back the first part. :class:`PathPlanner` measures how much of it
there is: it knows the map (the static cylinders, from ground truth) and asks, at each decision,
for v_max along the shortest path around them (inflated by ``margin``) to the target. Through the
same ``lidar-cbf`` (the method ``path-cbf``, :mod:`uavnav_mj.policies.methods`), its mission time against
``goal-cbf``'s is what a better path is worth to this filter. The moving cylinders are left to the
filter, as they are for ``goal-cbf``. It is a reference, not a deployable method: a policy sees 24
LiDAR rays, never the map.

The path: a cost-to-go field on a grid of ``resolution`` m (8-connected, computed by vectorized
Bellman sweeps from the target's cell, again whenever the target has moved by ``replan_distance``), then an
any-angle choice at the decision: among the free cells within ``lookahead`` m whose straight segment
from the UAV misses every inflated cylinder, the one with the least (distance to it + its cost to
go). Where the segment to the target itself is clear, the command is ``goal-cbf``'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

_STEPS = ((1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0),
          (1, 1, math.sqrt(2)), (1, -1, math.sqrt(2)), (-1, 1, math.sqrt(2)), (-1, -1, math.sqrt(2)))


@dataclass(frozen=True)
class PlannerParams:
    margin: float = 2.0
    """Added to each static cylinder's radius, and kept from the walls, in the plan, m (the filter keeps
    its own ``d_safe``; a margin beyond it keeps the filter from slowing the UAV along the path). Chosen
    on dense-world tuning seeds 5000-5099 among 0.6, 1.2, 2 and 3 m (``scripts/research/path_margin.py``)."""
    resolution: float = 0.5
    """Grid cell, m; raised where the arena would need more than about ``max_cells`` cells."""
    lookahead: float = 20.0
    """The farthest cell the any-angle choice considers, m (at least one cell)."""
    replan_distance: float = 1.0
    """The field is computed again when the target has moved by this much since the last one, m."""
    max_cells: int = 250_000

    def __post_init__(self) -> None:
        for name in ("margin", "resolution", "lookahead", "replan_distance"):
            value = getattr(self, name)
            if isinstance(value, bool) or not (isinstance(value, (int, float)) and math.isfinite(value)
                                               and value >= 0):
                raise ValueError(f"PlannerParams.{name}={value!r} must be a finite number >= 0")
        if self.resolution <= 0:
            raise ValueError(f"PlannerParams.resolution={self.resolution!r} must be > 0")
        if self.lookahead < self.resolution:
            raise ValueError(f"PlannerParams.lookahead={self.lookahead!r} must be at least one cell "
                             f"(resolution={self.resolution!r})")
        if isinstance(self.max_cells, bool) or not (isinstance(self.max_cells, (int, np.integer))
                                                    and self.max_cells >= 4):
            raise ValueError(f"PlannerParams.max_cells={self.max_cells!r} must be an integer >= 4")


def segment_clear(a: np.ndarray, b: np.ndarray, centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """For segments from ``a`` (2,) to each of ``b`` (k, 2): whether each stays outside every disc
    (``centres`` (n, 2), ``radii`` (n,)). A disc that contains ``a`` shrinks to the circle through ``a``:
    a segment may leave it or run along it, not go further in."""
    b = np.atleast_2d(np.asarray(b, float))
    a = np.asarray(a, float)
    if len(centres) == 0:
        return np.ones(len(b), dtype=bool)
    r = np.minimum(radii, np.hypot(*(centres - a).T) - 1e-9)
    d = b - a  # (k, 2)
    f = centres - a  # (n, 2)
    dd = np.maximum(np.einsum("ij,ij->i", d, d), 1e-12)
    t = np.clip((d @ f.T) / dd[:, None], 0.0, 1.0)  # (k, n): the segment's point nearest each centre
    near = a + t[..., None] * d[:, None, :]
    gap = np.hypot(near[..., 0] - centres[:, 0], near[..., 1] - centres[:, 1])
    return np.all(gap > r, axis=1)


class PathPlanner:
    """v_des at v_max along the shortest path around the static cylinders (see the module's text).

    ``__call__(position, target, v_max, centres, radii, arena)``: ``centres``/``radii`` are the static
    cylinders, ``arena`` (width, height) m. The field is computed on the first call after :meth:`reset`
    that needs it, and again when the target has moved by ``replan_distance`` or the cylinders differ."""

    def __init__(self, params: PlannerParams | None = None) -> None:
        self.params = params or PlannerParams()
        self.reset()

    def reset(self) -> None:
        self._key: tuple | None = None
        self._planned_for = np.full(2, np.inf)
        self._cost: np.ndarray | None = None
        self.plans = 0
        """Cost-to-go fields computed since :meth:`reset`."""
        self.fallbacks = 0
        """Waypoints since :meth:`reset` that fell back to the target with no clear segment to it
        (no visible cell with a finite cost within the lookahead)."""

    # ---------------------------------------------------------------------------------- the field
    def _grid(self, arena: tuple[float, float]) -> tuple[float, int, int]:
        w, h = arena
        if not (math.isfinite(w) and math.isfinite(h) and w > 0 and h > 0):
            raise ValueError(f"arena={arena!r} must be (width, height) with finite sizes > 0, m")
        res = max(self.params.resolution, math.sqrt(w * h / self.params.max_cells))
        return res, max(1, math.ceil(w / res)), max(1, math.ceil(h / res))

    def _cells(self, arena: tuple[float, float]) -> tuple[float, np.ndarray, np.ndarray]:
        """The cell size and the cells' centre coordinates along x and y, m."""
        res, nx, ny = self._grid(arena)
        return res, (np.arange(nx) + 0.5) * res, (np.arange(ny) + 0.5) * res

    def _free(self, arena, res, x, y, centres, radii) -> np.ndarray:
        nx, ny = len(x), len(y)
        m = self.params.margin
        free = ((x[:, None] > m) & (x[:, None] < arena[0] - m)) & ((y[None, :] > m) & (y[None, :] < arena[1] - m))
        for (cx, cy), r in zip(centres, radii, strict=True):
            reach = r + m
            i0, i1 = max(0, int((cx - reach) / res)), min(nx, int((cx + reach) / res) + 2)
            j0, j1 = max(0, int((cy - reach) / res)), min(ny, int((cy + reach) / res) + 2)
            if i0 >= i1 or j0 >= j1:
                continue
            inside = np.hypot(x[i0:i1, None] - cx, y[None, j0:j1] - cy) <= reach
            free[i0:i1, j0:j1] &= ~inside
        return free

    def cost_to_go(self, target: np.ndarray, arena: tuple[float, float], centres: np.ndarray,
                   radii: np.ndarray) -> np.ndarray:
        """The cost-to-go field (nx, ny), m, from each free cell's centre to ``target`` (inf: blocked or
        unreachable). A cost passes only between free cells. Within ``margin`` + one cell of the target the
        cells outside the cylinders themselves are free too, so that a target near a cylinder or a wall
        can be reached."""
        res, x, y = self._cells(arena)
        nx, ny = len(x), len(y)
        free = self._free(arena, res, x, y, centres, radii)
        target = np.asarray(target, float)
        near = np.hypot(x[:, None] - target[0], y[None, :] - target[1]) <= self.params.margin + res
        near &= (x[:, None] > 0) & (x[:, None] < arena[0]) & (y[None, :] > 0) & (y[None, :] < arena[1])
        for (cx, cy), r in zip(centres, radii, strict=True):
            near &= np.hypot(x[:, None] - cx, y[None, :] - cy) > r
        free |= near
        ti = min(nx - 1, max(0, int(target[0] / res)))
        tj = min(ny - 1, max(0, int(target[1] / res)))
        free[ti, tj] = True
        cost = np.full((nx, ny), np.inf)
        cost[ti, tj] = 0.0
        moves = []
        for di, dj, w in _STEPS:
            src = (slice(max(0, -di), nx - max(0, di)), slice(max(0, -dj), ny - max(0, dj)))
            dst = (slice(max(0, di), nx - max(0, -di)), slice(max(0, dj), ny - max(0, -dj)))
            both = free[dst] & free[src]
            if di and dj:  # a diagonal step needs both cells beside it free: no cutting a corner of a seam
                both &= free[dst[0], src[1]] & free[src[0], dst[1]]
            moves.append((src, dst, w * res, both))
        while True:  # costs only fall, by at least one positive step: the sweeps end
            before = cost.copy()
            for src, dst, step, both in moves:
                view = cost[dst]
                np.minimum(view, np.where(both, cost[src] + step, np.inf), out=view)
            if np.array_equal(cost, before):
                return cost

    # ---------------------------------------------------------------------------------- the command
    def waypoint(self, position: np.ndarray, target: np.ndarray, centres: np.ndarray, radii: np.ndarray,
                 arena: tuple[float, float]) -> np.ndarray:
        """Where the UAV heads now: the target where the segment to it is clear, else the any-angle choice
        (the target too where no cell within the lookahead is both visible and reachable)."""
        position, target = np.array(position, float), np.array(target, float)
        radii = np.asarray(radii, float)
        centres = np.asarray(centres, float).reshape(-1, 2)
        inflated = radii + self.params.margin
        # a disc whose margin holds the target shrinks to the circle through it (not below the cylinder)
        to_target = np.maximum(radii, np.minimum(inflated, np.hypot(*(centres - target).T) - 1e-9))
        if segment_clear(position, target[None], centres, to_target)[0]:
            return target
        res, nx, ny = self._grid(arena)
        key = (centres.tobytes(), inflated.tobytes(), tuple(arena))
        if key != self._key or np.hypot(*(target - self._planned_for)) > self.params.replan_distance:
            self._cost, self._key = self.cost_to_go(target, arena, centres, radii), key
            self._planned_for = target.copy()
            self.plans += 1
        reach = math.ceil(self.params.lookahead / res) + 1
        i, j = int(position[0] / res), int(position[1] / res)
        ii, jj = np.meshgrid(np.arange(max(0, i - reach), min(nx, i + reach + 1)),
                             np.arange(max(0, j - reach), min(ny, j + reach + 1)), indexing="ij")
        ii, jj = ii.ravel(), jj.ravel()
        cells = np.stack([(ii + 0.5) * res, (jj + 0.5) * res], axis=1)
        dist = np.hypot(*(cells - position).T)
        go = self._cost[ii, jj]
        keep = np.isfinite(go) & (dist <= self.params.lookahead) & (dist > 1e-9)
        if not keep.any():
            self.fallbacks += 1
            return target
        cells, score = cells[keep], (dist + go)[keep]
        order = np.argsort(score, kind="stable")
        for start in range(0, len(order), 256):  # best first, in batches: the best visible one is usually early
            batch = order[start:start + 256]
            clear = segment_clear(position, cells[batch], centres, to_target)
            if clear.any():
                return cells[batch[int(np.argmax(clear))]]
        self.fallbacks += 1
        return target

    def __call__(self, position: np.ndarray, target: np.ndarray, v_max: float, centres: np.ndarray,
                 radii: np.ndarray, arena: tuple[float, float]) -> np.ndarray:
        e = self.waypoint(position, target, centres, radii, arena) - np.asarray(position, float)
        n = float(np.hypot(*e))
        return e * (v_max / n) if n > 1e-9 else np.zeros(2)


__all__ = ["PathPlanner", "PlannerParams", "segment_clear"]
