"""Small planar geometry shared by the task, the filters and the scripts (pure Python and NumPy)."""

from __future__ import annotations

import math

import numpy as np

_TWO_PI = 2.0 * math.pi


def wrap_angle(a: float) -> float:
    """``a`` wrapped into [-pi, pi), rad."""
    return (a + math.pi) % _TWO_PI - math.pi


def range_points(origin: np.ndarray, ranges: np.ndarray, azimuths: np.ndarray, r_cap: float) -> np.ndarray:
    """World points (k, 2) of the returns that hit something (range < ``r_cap``), from ``origin``
    (x, y) along world-frame ``azimuths``."""
    hit = ranges < r_cap
    r, a = ranges[hit], azimuths[hit]
    return origin + np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


def ray_circle(origin: np.ndarray, azimuths: np.ndarray, centre: np.ndarray, radius: float) -> np.ndarray:
    """Distance along each horizontal ray from ``origin`` (world ``azimuths``, rad) to the circle
    (``centre``, ``radius``), ``inf`` where the ray misses it."""
    d = np.stack([np.cos(azimuths), np.sin(azimuths)], axis=1)
    oc = centre - origin
    b = d @ oc
    disc = b * b - (oc @ oc - radius * radius)
    out = np.full(len(azimuths), np.inf)
    hit = (disc >= 0) & (b - np.sqrt(np.maximum(disc, 0.0)) > 0)
    out[hit] = b[hit] - np.sqrt(disc[hit])
    return out


__all__ = ["range_points", "ray_circle", "wrap_angle"]
