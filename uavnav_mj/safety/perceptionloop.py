"""The tracked filter's perception compiled with numba: a ring scan's returns to this decision's
fits and partial views in one call, instead of some two hundred small NumPy calls.

:meth:`uavnav_mj.safety.cbf.SafetyFilter._tracked_circles` splits the returns into clusters
(:func:`~uavnav_mj.safety.cbf.cluster_returns`), fits each with circles, splitting at the largest
gap where a fit is poor (:func:`~uavnav_mj.safety.cbf.circles_from_cluster`), and keeps a circle as a
fit with its covariance (:func:`~uavnav_mj.safety.tracking.fit_covariance`) or as a partial view
between its end returns. :func:`perceive` does the same, with the same floating-point operations in
the same order, so that its answers are *equal*, bit for bit, to the NumPy reference's:

* the least-squares solves call the same LAPACK routines as NumPy (``lstsq`` with NumPy's ``rcond``;
  the covariance's inverse as ``solve(M, I)``, the ``gesv`` that ``numpy.linalg.inv`` calls);
* a mean is summed as NumPy sums it (:func:`_pairwise`, NumPy's pairwise summation);
* a norm is ``sqrt(x * x + y * y)`` (NumPy's ``norm`` along an axis), or ``sqrt(dot)`` where NumPy
  takes the norm of one vector, and a ``hypot`` is libm's in both.

One product is not the same routine: NumPy computes the covariance's J^T J with BLAS ``syrk`` (it
sees one buffer and its transpose), numba with ``gemm``, each from its own OpenBLAS build. They give
the same bits where both use the same kernel family, as on AVX2 and AVX-512 machines (every check
here: this machine's SkylakeX, and Haswell and Sandybridge forced by ``OPENBLAS_CORETYPE``); on
OpenBLAS's pre-AVX kernel (Nehalem), or for more than 256 returns on one circle (the ring has 24
rays), they differ by a few ulps (5e-16 measured), and a decision at a threshold could then differ.

The points themselves (``range_points``: NumPy's vectorised sine and cosine) are computed by NumPy
and passed in. ``tests/test_perception.py`` checks that whole episodes fly the same, bit for bit, with
and without it, and the circles of synthetic scans (their covariances to 1e-12). Without numba, or
with ``UAVNAV_MJ_COMPILED=0``, ``AVAILABLE`` is false and the filter uses the NumPy reference.
"""

from __future__ import annotations

import math

import numpy as np

from uavnav_mj.core import jit

AVAILABLE, REASON = jit.AVAILABLE, jit.REASON
if AVAILABLE:
    from numba import njit

EPS = float(np.finfo(np.float64).eps)
FIT, PARTIAL = 1, 0
"""``perceive``'s kinds: a fit (centre, radius and covariance measured) or a partial view (its end returns)."""


def _block(a, lo, n):
    """NumPy's pairwise sum of ``a[lo:lo + n]`` for n <= 128: eight running sums, then the rest."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - (n % 8):
        r0 += a[lo + i]
        r1 += a[lo + i + 1]
        r2 += a[lo + i + 2]
        r3 += a[lo + i + 3]
        r4 += a[lo + i + 4]
        r5 += a[lo + i + 5]
        r6 += a[lo + i + 6]
        r7 += a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


def _pairwise(a, n):
    """NumPy's pairwise sum of ``a[:n]`` (``add.reduce`` of a contiguous float64 array): above 128
    entries, the sum of the two halves (the first a multiple of 8), each summed so. Without recursion:
    numba's cache cannot load a recursive function that another one calls."""
    if n <= 128:
        return _block(a, 0, n)
    f_lo, f_n, f_state = np.zeros(64, np.int64), np.zeros(64, np.int64), np.zeros(64, np.int64)
    vals = np.zeros(64)
    top, nv = 0, 0
    f_n[0] = n
    while top >= 0:
        lo, m = f_lo[top], f_n[top]
        if m <= 128:
            vals[nv] = _block(a, lo, m)
            nv += 1
            top -= 1
            continue
        half = m // 2
        half -= half % 8
        if f_state[top] == 0:  # the first half, then ...
            f_state[top] = 1
            top += 1
            f_lo[top], f_n[top], f_state[top] = lo, half, 0
        elif f_state[top] == 1:  # ... the second, then their sum
            f_state[top] = 2
            top += 1
            f_lo[top], f_n[top], f_state[top] = lo + half, m - half, 0
        else:
            vals[nv - 2] = vals[nv - 2] + vals[nv - 1]
            nv -= 1
            top -= 1
    return vals[0]


def _fit(pts):
    """``cbf.fit_circle``: (centre x, centre y, radius, RMS radial residual)."""
    n = pts.shape[0]
    A = np.empty((n, 3))
    rhs = np.empty(n)
    for i in range(n):
        x, y = pts[i, 0], pts[i, 1]
        A[i, 0] = x
        A[i, 1] = y
        A[i, 2] = 1.0
        rhs[i] = -(x * x + y * y)
    sol = np.linalg.lstsq(A, rhs, EPS * max(n, 3))[0]
    c = np.empty(2)
    c[0] = -sol[0] / 2
    c[1] = -sol[1] / 2
    r2 = np.dot(c, c) - sol[2]
    if not math.isfinite(r2) or r2 <= 0:
        return c[0], c[1], math.inf, math.inf
    r = math.sqrt(r2)
    sq = np.empty(n)
    for i in range(n):
        dx, dy = pts[i, 0] - c[0], pts[i, 1] - c[1]
        e = math.sqrt(dx * dx + dy * dy) - r
        sq[i] = e * e
    return c[0], c[1], r, math.sqrt(_pairwise(sq, n) / n)


def _covariance(pts, cx, cy, sigma, out):
    """``tracking.fit_covariance`` into ``out`` (3, 3); False where it is infinite."""
    n = pts.shape[0]
    J = np.empty((n, 3))
    for i in range(n):
        dx, dy = pts[i, 0] - cx, pts[i, 1] - cy
        norm = math.sqrt(dx * dx + dy * dy)
        if norm < 1e-9:
            return False
        J[i, 0] = -dx / norm
        J[i, 1] = -dy / norm
        J[i, 2] = -1.0
    JTJ = J.T @ J
    try:
        inv = np.linalg.solve(JTJ, np.eye(3))
    except Exception:  # a singular J: numpy.linalg.inv raises, the reference returns inf
        return False
    for i in range(3):
        for j in range(3):
            v = inv[i, j] * sigma * sigma
            if not math.isfinite(v):
                return False
            out[i, j] = v
    return out[0, 0] >= 0 and out[1, 1] >= 0 and out[2, 2] >= 0


def _leaves(cluster, ox, oy, tol, max_radius, leaves):
    """``cbf.circles_from_cluster`` without recursion: ``leaves`` (k, 5) gets (lo, hi, cx, cy, r) of
    each circle, in the reference's order (a stack that visits the left part of a split first)."""
    origin = np.empty(2)
    origin[0], origin[1] = ox, oy
    stack = [(0, cluster.shape[0])]
    k = 0
    while stack:
        lo, hi = stack.pop()
        pts = cluster[lo:hi]
        m = hi - lo
        if m == 1:
            leaves[k, 0], leaves[k, 1], leaves[k, 2], leaves[k, 3], leaves[k, 4] = lo, hi, pts[0, 0], pts[0, 1], 0.0
            k += 1
            continue
        if m == 2:
            d = pts[1] - pts[0]
            leaves[k, 0], leaves[k, 1] = lo, hi
            leaves[k, 2], leaves[k, 3] = (pts[0, 0] + pts[1, 0]) / 2, (pts[0, 1] + pts[1, 1]) / 2
            leaves[k, 4] = math.sqrt(np.dot(d, d)) / 2
            k += 1
            continue
        cx, cy, r, rms = _fit(pts)
        near = math.inf
        for i in range(m):
            dx, dy = pts[i, 0] - ox, pts[i, 1] - oy
            near = min(near, math.sqrt(dx * dx + dy * dy))
        rel = np.empty(2)
        rel[0], rel[1] = cx - ox, cy - oy
        centre_dist = math.sqrt(np.dot(rel, rel))
        if rms <= tol and r <= max_radius and centre_dist > near and centre_dist > r:
            leaves[k, 0], leaves[k, 1], leaves[k, 2], leaves[k, 3], leaves[k, 4] = lo, hi, cx, cy, r
            k += 1
            continue
        split, widest = 0, -1.0
        for i in range(m - 1):
            dx, dy = pts[i + 1, 0] - pts[i, 0], pts[i + 1, 1] - pts[i, 1]
            g = math.sqrt(dx * dx + dy * dy)
            if g > widest:
                split, widest = i, g
        stack.append((lo + split + 1, hi))
        stack.append((lo, lo + split + 1))
    return k


def _perceive(pts, ranges, ox, oy, gap, tol, max_radius, on_tol, range_sigma, fit_radius_var,
              kind, circle, cov, ends, n_ends):
    """Fills one row of ``kind``, ``circle`` (cx, cy, r, points on it), ``cov`` (3, 3) and ``ends``
    (2, 2, with ``n_ends`` of them) for each circle of the scan's returns ``pts`` (k, 2, ring order)
    with their ``ranges``; returns how many."""
    n = pts.shape[0]
    if n == 0:
        return 0
    # cbf.cluster_returns: a break after i where the next return is too far
    breaks = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        j = (i + 1) % n
        dx, dy = pts[j, 0] - pts[i, 0], pts[j, 1] - pts[i, 1]
        breaks[i] = math.sqrt(dx * dx + dy * dy) > gap + 0.3 * min(ranges[i], ranges[j])
    start = 0
    if n > 1:
        for i in range(n):
            if breaks[i]:
                start = i + 1
                break
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        order[i] = (start + i) % n
    out = 0
    leaves = np.empty((n, 5))
    first = 0
    for pos in range(1, n + 1):
        if pos < n and not (n > 1 and breaks[(order[pos] - 1) % n]):
            continue
        cluster = np.empty((pos - first, 2))
        for i in range(pos - first):
            cluster[i, 0], cluster[i, 1] = pts[order[first + i], 0], pts[order[first + i], 1]
        first = pos
        for leaf in range(_leaves(cluster, ox, oy, tol, max_radius, leaves)):
            cx, cy, rad = leaves[leaf, 2], leaves[leaf, 3], leaves[leaf, 4]
            m = cluster.shape[0]
            on = np.empty(m, dtype=np.bool_)
            n_on = 0
            for i in range(m):
                on[i] = abs(math.hypot(cluster[i, 0] - cx, cluster[i, 1] - cy) - rad) < on_tol
                n_on += on[i]
            kept = np.empty((n_on, 2))
            q = 0
            for i in range(m):
                if on[i]:
                    kept[q, 0], kept[q, 1] = cluster[i, 0], cluster[i, 1]
                    q += 1
            circle[out, 0], circle[out, 1], circle[out, 2], circle[out, 3] = cx, cy, rad, n_on
            if n_on >= 3:
                rms = _fit(kept)[3]
                if _covariance(kept, cx, cy, max(rms, range_sigma), cov[out]) and cov[out, 2, 2] <= fit_radius_var:
                    kind[out] = FIT
                    out += 1
                    continue
            kind[out] = PARTIAL
            view = kept if n_on >= 1 else cluster
            ends[out, 0, 0], ends[out, 0, 1] = view[0, 0], view[0, 1]
            if view.shape[0] >= 2:
                ends[out, 1, 0], ends[out, 1, 1] = view[-1, 0], view[-1, 1]
                n_ends[out] = 2
            else:
                n_ends[out] = 1
            out += 1
    return out


if AVAILABLE:
    _block = njit(cache=True, nogil=True)(_block)
    _pairwise = njit(cache=True, nogil=True)(_pairwise)
    _fit = njit(cache=True, nogil=True)(_fit)
    _covariance = njit(cache=True, nogil=True)(_covariance)
    _leaves = njit(cache=True, nogil=True)(_leaves)
    _perceive = njit(cache=True, nogil=True)(_perceive)


def perceive(pts: np.ndarray, ranges: np.ndarray, origin: np.ndarray, gap: float, tol: float, max_radius: float,
             on_tol: float, range_sigma: float, fit_radius_sigma: float):
    """This scan's circles: ``(kind, circle, cov, ends, n_ends)``, one row per circle in the
    reference's order. ``kind`` is :data:`FIT` or :data:`PARTIAL`; ``circle`` (k, 4) holds the centre,
    the radius and the returns on the circle; a fit's ``cov`` (k, 3, 3) is its covariance; a partial
    view's ``ends`` (k, 2, 2) are its first ``n_ends`` end returns."""
    n = len(pts)
    kind = np.zeros(n, dtype=np.int64)
    circle, cov = np.zeros((n, 4)), np.zeros((n, 3, 3))
    ends, n_ends = np.zeros((n, 2, 2)), np.zeros(n, dtype=np.int64)
    k = _perceive(np.ascontiguousarray(pts, dtype=np.float64), np.ascontiguousarray(ranges, dtype=np.float64),
                  float(origin[0]), float(origin[1]), float(gap), float(tol), float(max_radius), float(on_tol),
                  float(range_sigma), float(fit_radius_sigma) ** 2, kind, circle, cov, ends, n_ends)
    return kind[:k], circle[:k], cov[:k], ends[:k], n_ends[:k]


_WARM = [False]


def warm() -> None:
    """Compile (or load from numba's cache) before the first decision, so that no decision's
    timing carries it."""
    if AVAILABLE and not _WARM[0]:
        a = np.linspace(0.0, 1.0, 5)
        pts = np.stack([10.0 + 2.0 * np.cos(a), 2.0 * np.sin(a)], axis=1)
        perceive(pts, np.full(5, 8.0), np.zeros(2), 1.2, 0.125, 20.0, 0.375, 0.05, 0.5)
        _WARM[0] = True


__all__ = ["AVAILABLE", "FIT", "PARTIAL", "REASON", "perceive", "warm"]
