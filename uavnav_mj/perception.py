"""A map of the static cylinders a LiDAR filter has seen: memory across decisions.

The 24-ray ring sees a cylinder as a point, a chord or an arc, and which one changes from
decision to decision as the UAV moves, so a circle fitted well once can be a chord the next
decision, or vanish between two rays. Static cylinders do not move: a circle that was fitted
well (three or more returns on it) and stayed still for several decisions is remembered, in
world coordinates, for the rest of the episode. A remembered circle is forgotten when the ring
sees through it: a ray that would meet it reads a longer range (free space where it was).
"""

from __future__ import annotations

import math

import numpy as np


class StaticMap:
    """Remembered static circles (centres (n, 2), radii (n,))."""

    def __init__(self, merge_distance: float = 0.3, see_through: float = 0.3) -> None:
        if not (math.isfinite(merge_distance) and merge_distance > 0):
            raise ValueError(f"merge_distance must be a finite number > 0, got {merge_distance!r}")
        if not (math.isfinite(see_through) and see_through > 0):
            raise ValueError(f"see_through must be a finite number > 0, got {see_through!r}")
        self.merge_distance, self.see_through = merge_distance, see_through
        self.reset()

    def reset(self) -> None:
        self.centres = np.zeros((0, 2))
        self.radii = np.zeros(0)
        self.forgotten = 0

    def __len__(self) -> int:
        return len(self.radii)

    def remember(self, centre: np.ndarray, radius: float) -> None:
        """Add a well-fitted still circle, or refine the remembered one it matches (running mean)."""
        if len(self.radii):
            d = np.hypot(self.centres[:, 0] - centre[0], self.centres[:, 1] - centre[1])
            j = int(np.argmin(d))
            if d[j] < self.merge_distance:
                self.centres[j] = 0.5 * (self.centres[j] + centre)
                self.radii[j] = 0.5 * (self.radii[j] + radius)
                return
        self.centres = np.vstack([self.centres, np.asarray(centre, float)[None]])
        self.radii = np.append(self.radii, float(radius))

    def forget_seen_through(self, position: np.ndarray, ranges: np.ndarray, angles: np.ndarray,
                            r_cap: float) -> None:
        """Drop every remembered circle that a ray passes into by more than ``see_through``."""
        if not len(self.radii):
            return
        rel = self.centres - position  # (n, 2)
        ux, uy = np.cos(angles), np.sin(angles)  # (k,)
        along = rel[:, 0, None] * ux + rel[:, 1, None] * uy  # (n, k) distance along the ray to the foot
        perp2 = (rel[:, 0] ** 2 + rel[:, 1] ** 2)[:, None] - along**2
        half2 = self.radii[:, None] ** 2 - perp2
        meets = (half2 > 0) & (along > 0)
        near = along - np.sqrt(np.maximum(half2, 0.0))  # where the ray would enter the circle
        through = meets & (np.minimum(ranges, r_cap)[None, :] > near + self.see_through) & (near < r_cap)
        keep = ~through.any(axis=1)
        self.forgotten += int((~keep).sum())
        self.centres, self.radii = self.centres[keep], self.radii[keep]
