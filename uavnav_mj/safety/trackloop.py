"""The tracker's Kalman arithmetic compiled with numba: the prediction of every track in one call,
and the update of a track by one measurement in one call, instead of a score of small NumPy calls.

:class:`uavnav_mj.safety.tracking.Tracker` keeps its tracks as :class:`~uavnav_mj.safety.tracking.Track`
objects and does the bookkeeping (association, radii, speed memory, partial views) in Python; the
matrix products here are the reference's, in the same order, and numba calls the same BLAS routines
for them as NumPy does, so the state is *equal*, bit for bit, to the NumPy reference's
(``tests/test_tracking.py``). Without numba, or with ``UAVNAV_MJ_COMPILED=0``, ``AVAILABLE`` is false
and the tracker uses the NumPy reference.
"""

from __future__ import annotations

import numpy as np

from uavnav_mj.core import jit

AVAILABLE, REASON = jit.AVAILABLE, jit.REASON
if AVAILABLE:
    from numba import njit


def _predict(F, FT, Q, X, P):
    """x = F x and P = F P F^T + Q for every track, in place (``X`` (n, 4), ``P`` (n, 4, 4))."""
    for i in range(X.shape[0]):
        X[i] = F @ X[i]
        P[i] = F @ P[i] @ FT + Q


def _inv2(a, b, d, out):
    """``tracking._inv2`` of [[a, b], [b, d]] into ``out``; False where it is not positive definite."""
    det = a * d - b * b
    if not det > 0:
        return False
    out[0, 0], out[0, 1], out[1, 0], out[1, 1] = d / det, -b / det, -b / det, a / det
    return True


def _update(x, P, centre, cov, fit, jumped, manoeuvre_gate, velocity_var, reset_velocity, out_x, out_P):
    """The Kalman update of a track (``x``, ``P``) by a centre measurement (``centre``, ``cov``), into
    ``out_x`` and ``out_P``: ``Tracker._update``'s arithmetic, with its manoeuvre rule (a ``fit`` whose
    squared Mahalanobis distance exceeds ``manoeuvre_gate`` (inf: never) jumps; a jump after a jump is
    a manoeuvre: the velocity covariance becomes ``velocity_var``, the innovation joins the position's,
    and with ``reset_velocity`` the velocity estimate becomes 0). Returns (1 if it jumped, 1 if a
    manoeuvre was confirmed, 0 or -1 where an innovation covariance was not positive definite)."""
    r = centre - x[:2]
    S_inv = np.empty((2, 2))
    if not _inv2(P[0, 0] + cov[0, 0], P[0, 1] + cov[0, 1], P[1, 1] + cov[1, 1], S_inv):
        return 0, 0, -1
    jump = fit and (r @ S_inv @ r) > manoeuvre_gate
    confirmed = jump and jumped
    Pk = P
    xk = x
    if confirmed:
        Pk = np.zeros((4, 4))
        for i in range(2):
            for j in range(2):
                Pk[i, j] = P[i, j] + r[i] * r[j]
        Pk[2, 2] = velocity_var
        Pk[3, 3] = velocity_var
        if reset_velocity:
            xk = np.zeros(4)
            xk[0], xk[1] = x[0], x[1]
        if not _inv2(Pk[0, 0] + cov[0, 0], Pk[0, 1] + cov[0, 1], Pk[1, 1] + cov[1, 1], S_inv):
            return int(jump), 1, -1
    K = np.ascontiguousarray(Pk[:, :2]) @ S_inv  # H = [I 0]
    out_x[:] = xk + K @ r
    Pn = Pk - K @ np.ascontiguousarray(Pk[:2, :])
    out_P[:] = (Pn + Pn.T) / 2
    return int(jump), int(confirmed), 0


if AVAILABLE:
    _predict = njit(cache=True, nogil=True)(_predict)
    _inv2 = njit(cache=True, nogil=True)(_inv2)
    _update = njit(cache=True, nogil=True)(_update)


def predict(F: np.ndarray, FT: np.ndarray, Q: np.ndarray, X: np.ndarray, P: np.ndarray) -> None:
    """Every track's prediction over one step, in place: ``X`` (n, 4) and ``P`` (n, 4, 4) stacked."""
    _predict(F, FT, Q, X, P)


def update(x: np.ndarray, P: np.ndarray, centre: np.ndarray, cov: np.ndarray, fit: bool, jumped: bool,
           manoeuvre_gate: float, velocity_var: float,
           reset_velocity: bool) -> tuple[np.ndarray, np.ndarray, bool, bool]:
    """One track's update: (x, P, whether the measurement jumped, whether a manoeuvre was confirmed).
    A covariance that is not positive definite raises ``numpy.linalg.LinAlgError``, as the reference."""
    out_x, out_P = np.empty(4), np.empty((4, 4))
    jump, confirmed, status = _update(np.ascontiguousarray(x), np.ascontiguousarray(P), np.ascontiguousarray(centre),
                                      np.ascontiguousarray(cov), bool(fit), bool(jumped), float(manoeuvre_gate),
                                      float(velocity_var), bool(reset_velocity), out_x, out_P)
    if status < 0:
        raise np.linalg.LinAlgError("innovation covariance is not positive definite")
    return out_x, out_P, bool(jump), bool(confirmed)


_WARM = [False]


def warm() -> None:
    """Compile (or load from numba's cache) before the first decision, so that no decision's
    timing carries it."""
    if AVAILABLE and not _WARM[0]:
        F = np.eye(4)
        predict(F, F.T.copy(), np.zeros((4, 4)), np.zeros((1, 4)), np.eye(4)[None].copy())
        update(np.zeros(4), np.eye(4), np.ones(2), np.eye(2), True, True, 1.0, 1.0, False)
        _WARM[0] = True


__all__ = ["AVAILABLE", "REASON", "predict", "update", "warm"]
