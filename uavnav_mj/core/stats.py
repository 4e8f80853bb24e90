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


def wilson_apart(k: int, n: int, k_c: int, n_c: int) -> int:
    """+1 if the rate k/n lies above k_c/n_c with their Wilson 95 % intervals apart, -1 if below so,
    0 where the intervals overlap (the two cannot be told apart)."""
    (lo, hi), (lo_c, hi_c) = wilson(k, n), wilson(k_c, n_c)
    return 1 if lo > hi_c else -1 if hi < lo_c else 0


def iqm(values, axis: int = -1):
    """Interquartile mean: the mean of the middle 50 % of the values (along ``axis``), the
    aggregate that Agarwal et al. (2021, rliable) recommend over seeds: robust to one bad seed,
    less noisy than the median. The empirical distribution's quantiles 0.25 to 0.75 exactly: a
    value straddling a quartile counts with the part of its 1/n mass inside, so any n works (n = 3:
    (x1 + 4 x2 + x3) / 6 of the sorted values) and n divisible by 4 gives the 25 %-trimmed mean."""
    import numpy as np

    x = np.sort(np.asarray(values, dtype=float), axis=axis)
    n = x.shape[axis]
    if n < 1:
        raise ValueError("iqm of no values")
    if not np.all(np.isfinite(x)):
        raise ValueError("iqm needs finite values")
    k = np.arange(n)
    weights = np.clip(np.minimum((k + 1) / n, 0.75) - np.maximum(k / n, 0.25), 0.0, None) / 0.5
    return np.moveaxis(x, axis, -1) @ weights


def bootstrap_ci(values, statistic=None, level: float = 0.95, reps: int = 10_000,
                 seed: int = 0) -> tuple[float, float]:
    """Percentile bootstrap interval (``level``, 95 % by default) of ``statistic`` (default
    :func:`iqm`; any ``f(array, axis=-1)``, e.g. ``numpy.mean``) over ``values`` (one per seed):
    ``reps`` resamples with replacement, drawn from ``numpy.random.default_rng(seed)``, so the
    interval is reproducible. With few values it is crude: 3 seeds have only 10 distinct
    resamples, and the interval can never reach beyond the smallest and largest value."""
    import numpy as np

    statistic = iqm if statistic is None else statistic
    x = np.asarray(values, dtype=float).ravel()
    if x.size < 1:
        raise ValueError("bootstrap_ci of no values")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level={level!r} must be in (0, 1)")
    if not isinstance(reps, int) or reps < 1:
        raise ValueError(f"reps={reps!r} must be an integer >= 1")
    rng = np.random.default_rng(seed)
    stats = np.asarray(statistic(x[rng.integers(0, x.size, size=(reps, x.size))], axis=-1), dtype=float)
    lo, hi = np.quantile(stats, [(1.0 - level) / 2.0, (1.0 + level) / 2.0])
    return float(lo), float(hi)


def sum_ratio(x, y) -> dict:
    """``{"ratio", "ci95", "seeds"}``: ``sum(x) / sum(y)`` over paired entries (``x[i]`` with ``y[i]``, e.g.
    two methods' mission times on the same seed), with a percentile-bootstrap 95 % interval
    (:func:`bootstrap_ci`) that resamples the pairs; ``seeds`` is the number of pairs."""
    import numpy as np

    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)

    def ratio(idx, axis=-1):
        idx = idx.astype(int)
        return x[idx].sum(axis=axis) / y[idx].sum(axis=axis)

    return {"ratio": float(x.sum() / y.sum()), "ci95": bootstrap_ci(np.arange(len(x)), ratio), "seeds": len(x)}


def rule_of_three(n: int) -> float:
    """The 95 % upper bound of a rate of which no event was seen in ``n`` trials: 3 / n (the rule
    of three; exact binomial: 1 - 0.05 ** (1 / n), within 4 % of it from n = 40 on)."""
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"rule_of_three needs an integer n >= 1, got {n!r}")
    return min(1.0, 3.0 / n)


def rate(k: int, n: int) -> dict:
    """A rate as the tables print it: ``{"k", "n", "rate", "ci95"}`` with the Wilson interval, and
    ``"upper95"``, the rule-of-three bound 3 / n, where ``k == 0``."""
    lo, hi = wilson(k, n)
    out = {"k": k, "n": n, "rate": k / n, "ci95": [round(lo, 5), round(hi, 5)]}
    if k == 0:
        out["upper95"] = round(rule_of_three(n), 5)
    return out

