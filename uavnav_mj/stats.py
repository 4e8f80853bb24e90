"""Interval estimates for the benchmark's tables."""

from __future__ import annotations

import math


def wilson(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """Wilson score interval (95 % by default) of a rate of ``k`` events in ``n`` trials.

    With n = 100, 100/100 gives (0.963, 1.0) and 98/100 gives (0.930, 0.994): they overlap, so
    the two cannot be told apart."""
    if not (isinstance(n, int) and n >= 1 and isinstance(k, int) and 0 <= k <= n):
        raise ValueError(f"wilson needs integers 0 <= k <= n and n >= 1, got k={k!r}, n={n!r}")
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)
