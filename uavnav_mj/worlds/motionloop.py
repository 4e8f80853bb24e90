"""The moving cylinders' and the moving target's reflection steps compiled with numba: one call per
event tick instead of NumPy's (n, m) temporaries and Python loops.

:meth:`uavnav_mj.worlds.motion.ObstacleMotion.update` is the reference: per pass, the walls, then the
static cylinders, then the pairs of moving ones, each time computing every contact time first and
then mirroring in row-major order. :func:`reflect` does the same operations in the same order on
scalars, so its velocities and schedule are bit-identical to the reference's; :func:`target_step`
likewise for :meth:`uavnav_mj.worlds.motion.TargetMotion.update` (its turns, drawn from the target's
generator, stay in Python)
(``tests/test_motion.py`` checks it on random scenes and whole dynamic episodes). In a dense world
with moving cylinders the reference cost about a quarter of a 1 s decision.

One operation is not plain IEEE arithmetic in the reference: NumPy's ``@`` of two 2-vectors calls
BLAS, which on x86-64 with FMA rounds ``x0 y0`` and then fuses ``x1 y1`` into the sum. Which way
this machine's NumPy rounds is probed at import (``FUSED_DOT``), and the compiled dot does the
same; if neither form matches, the compiled steps are disabled (``AVAILABLE`` false, ``REASON``
says why). The benchmark's dynamic-world rows therefore depend on the BLAS NumPy uses, as they did
before this module: one ulp in a reflected velocity changes later episodes.

Without numba, or with ``UAVNAV_MJ_COMPILED=0`` in the environment, ``AVAILABLE`` is false and
:class:`~uavnav_mj.worlds.motion.ObstacleMotion` uses the reference.
"""

from __future__ import annotations

import math

import numpy as np

from uavnav_mj.core import jit

AVAILABLE, REASON = jit.AVAILABLE, jit.REASON  # else the NumPy reference serves


def _probe_dot() -> bool | None:
    """True if NumPy's 2-vector ``@`` is fma(x1, y1, x0 y0), False if it is x0 y0 + x1 y1, None if
    neither (the two probes tell the forms apart: their products round differently)."""
    inexact_second = float(np.array([1.0, 1 + 2**-30]) @ np.array([-1.0, 1 - 2**-30]))  # -2^-60 if fused
    inexact_first = float(np.array([1 + 2**-30, 1.0]) @ np.array([1 - 2**-30, -1.0]))  # 0 unless the first is fused
    if inexact_first != 0.0:
        return None
    return {-(2.0**-60): True, 0.0: False}.get(inexact_second)


FUSED_DOT = _probe_dot()
"""How NumPy's 2-vector dot rounds here (see the module docstring)."""
if AVAILABLE and FUSED_DOT is None:
    AVAILABLE, REASON = False, "NumPy's 2-vector dot rounds neither as x0*y0 + x1*y1 nor as fma(x1, y1, x0*y0)"


def _contact_time(rx, ry, ux, uy, rsum):
    """``motion.time_to_contact`` for one pair."""
    a = ux * ux + uy * uy
    b = rx * ux + ry * uy
    c = rx * rx + ry * ry - rsum * rsum
    disc = b * b - a * c
    if b < 0 and disc >= 0 and a > 0:
        return max((-b - math.sqrt(max(disc, 0.0))) / a, 0.0)
    return math.inf


def _wall_time(p, v, lo, hi):
    """``motion.time_to_walls`` along one axis."""
    if v < 0:
        return max((p - lo) / -v, 0.0)
    if v > 0:
        return max((hi - p) / v, 0.0)
    return math.inf


def _dot(ax, ay, bx, by, fused):
    """NumPy's ``@`` of (ax, ay) and (bx, by) as it rounds here (``FUSED_DOT``). BLAS starts its sum
    at +0.0, which turns a first product of -0.0 into +0.0: so does the ``+ 0.0`` (not folded away:
    numba compiles without fast-math)."""
    if fused:
        return _fma(ay, by, ax * bx + 0.0)
    return (ax * bx + 0.0) + ay * by


def _unit(x, y):
    """``motion._unit`` of (x, y)."""
    norm = max(math.hypot(x, y), 1e-12)
    return x / norm, y / norm


def _mirror(vx, vy, nx, ny, fused):
    """``motion._mirror``: (vx, vy) reflected about the line whose unit normal is (nx, ny)."""
    d2 = 2.0 * _dot(vx, vy, nx, ny, fused)
    return vx - d2 * nx, vy - d2 * ny


def _reflect(t, xy, vel, r, static_xy, static_r, region, h, passes, fused):
    """Mirror, in place in ``vel`` (n, 2), what would touch within one tick ``h`` from time ``t``;
    returns (any velocity changed, the next event time, the passes that changed something)."""
    n, m = r.shape[0], static_r.shape[0]
    t_walls = np.empty(n)
    tc_static = np.empty((n, m))
    tc_pair = np.empty((n, n))
    reflections = 0
    for _ in range(passes):
        changed = False
        t_next = math.inf
        for i in range(n):
            tx = _wall_time(xy[i, 0], vel[i, 0], region[i, 0] + r[i], region[i, 2] - r[i])
            ty = _wall_time(xy[i, 1], vel[i, 1], region[i, 1] + r[i], region[i, 3] - r[i])
            t_walls[i] = min(tx, ty)
            t_next = min(t_next, t_walls[i])
        for i in range(n):
            if t_walls[i] <= h:
                x0, y0, x1, y1 = region[i, 0], region[i, 1], region[i, 2], region[i, 3]
                nx = xy[i, 0] + vel[i, 0] * h
                ny = xy[i, 1] + vel[i, 1] * h
                if (nx - r[i] <= x0 and vel[i, 0] < 0) or (nx + r[i] >= x1 and vel[i, 0] > 0):
                    vel[i, 0] = -vel[i, 0]
                    changed = True
                if (ny - r[i] <= y0 and vel[i, 1] < 0) or (ny + r[i] >= y1 and vel[i, 1] > 0):
                    vel[i, 1] = -vel[i, 1]
                    changed = True
        if m:
            for i in range(n):
                for j in range(m):
                    tc_static[i, j] = _contact_time(static_xy[j, 0] - xy[i, 0], static_xy[j, 1] - xy[i, 1],
                                                    -vel[i, 0], -vel[i, 1], r[i] + static_r[j])
                    t_next = min(t_next, tc_static[i, j])
            for i in range(n):
                for j in range(m):
                    if tc_static[i, j] <= h:
                        ux, uy = _unit(static_xy[j, 0] - xy[i, 0], static_xy[j, 1] - xy[i, 1])
                        if _dot(vel[i, 0], vel[i, 1], ux, uy, fused) > 0:
                            vel[i, 0], vel[i, 1] = _mirror(vel[i, 0], vel[i, 1], ux, uy, fused)
                            changed = True
        if n > 1:
            for i in range(n):  # the upper triangle only: each pair once
                for j in range(i + 1, n):
                    tc_pair[i, j] = _contact_time(xy[j, 0] - xy[i, 0], xy[j, 1] - xy[i, 1],
                                                  vel[j, 0] - vel[i, 0], vel[j, 1] - vel[i, 1], r[i] + r[j])
                    t_next = min(t_next, tc_pair[i, j])
            for i in range(n):
                for j in range(i + 1, n):
                    if tc_pair[i, j] <= h:
                        ux, uy = _unit(xy[j, 0] - xy[i, 0], xy[j, 1] - xy[i, 1])
                        if _dot(vel[j, 0] - vel[i, 0], vel[j, 1] - vel[i, 1], ux, uy, fused) < 0:
                            vel[i, 0], vel[i, 1] = _mirror(vel[i, 0], vel[i, 1], ux, uy, fused)
                            vel[j, 0], vel[j, 1] = _mirror(vel[j, 0], vel[j, 1], ux, uy, fused)
                            changed = True
        if not changed:
            return reflections > 0, t + max(t_next, h), reflections
        reflections += 1
    return True, t + h, reflections


def _target_step(px, py, vel, region, h, obstacle_xy, rsum, obstacle_vel, fused):
    """The moving target's reflections for the tick from (px, py) (``TargetMotion.update`` after
    its turns), in place in ``vel`` (2,); returns the time to its next contact or wall."""
    x0, y0, x1, y1 = region[0], region[1], region[2], region[3]
    nx = px + vel[0] * h
    ny = py + vel[1] * h
    if (nx <= x0 and vel[0] < 0) or (nx >= x1 and vel[0] > 0):
        vel[0] = -vel[0]
    if (ny <= y0 and vel[1] < 0) or (ny >= y1 and vel[1] > 0):
        vel[1] = -vel[1]
    k = rsum.shape[0]
    tc = np.empty(k)
    for j in range(k):
        tc[j] = _contact_time(obstacle_xy[j, 0] - px, obstacle_xy[j, 1] - py, obstacle_vel[j, 0] - vel[0],
                              obstacle_vel[j, 1] - vel[1], rsum[j])
    for j in range(k):
        if tc[j] <= h:
            ux, uy = _unit(obstacle_xy[j, 0] - px, obstacle_xy[j, 1] - py)
            if _dot(vel[0] - obstacle_vel[j, 0], vel[1] - obstacle_vel[j, 1], ux, uy, fused) > 0:
                vel[0], vel[1] = _mirror(vel[0], vel[1], ux, uy, fused)
    t_next = min(_wall_time(px, vel[0], x0, x1), _wall_time(py, vel[1], y0, y1))
    for j in range(k):
        t_next = min(t_next, _contact_time(obstacle_xy[j, 0] - px, obstacle_xy[j, 1] - py,
                                           obstacle_vel[j, 0] - vel[0], obstacle_vel[j, 1] - vel[1], rsum[j]))
    return t_next


if AVAILABLE:
    from llvmlite import ir
    from numba import njit, types
    from numba.extending import intrinsic

    @intrinsic
    def _fma(typingctx, x, y, z):
        """LLVM's fused multiply-add, x y + z rounded once."""
        def codegen(context, builder, signature, args):
            d = ir.DoubleType()
            fma = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
            return builder.call(fma, args)
        return types.float64(types.float64, types.float64, types.float64), codegen

    _contact_time = njit(cache=True, nogil=True)(_contact_time)
    _wall_time = njit(cache=True, nogil=True)(_wall_time)
    _dot = njit(cache=True, nogil=True)(_dot)
    _unit = njit(cache=True, nogil=True)(_unit)
    _mirror = njit(cache=True, nogil=True)(_mirror)
    _reflect = njit(cache=True, nogil=True)(_reflect)
    _target_step = njit(cache=True, nogil=True)(_target_step)


def reflect(t: float, xy: np.ndarray, vel: np.ndarray, r: np.ndarray, static_xy: np.ndarray,
            static_r: np.ndarray, region: np.ndarray, h: float, passes: int) -> tuple[bool, float, int]:
    """``ObstacleMotion.update``'s step: mirrors ``vel`` (n, 2) in place, each cylinder inside its
    rectangle ``region[i]`` ((n, 4), x0, y0, x1, y1); returns (any velocity changed, the next event
    time, the passes that changed something)."""
    if not AVAILABLE:
        raise RuntimeError(f"the compiled motion is not available: {REASON}")
    return _reflect(t, xy, vel, r, static_xy, static_r, region, h, passes, FUSED_DOT)


def dot(ax: float, ay: float, bx: float, by: float) -> float:
    """``np.array([ax, ay]) @ np.array([bx, by])`` as the compiled steps compute it (to the bit,
    signed zeros included, on a machine where ``AVAILABLE``)."""
    if not AVAILABLE:
        raise RuntimeError(f"the compiled motion is not available: {REASON}")
    return _dot(float(ax), float(ay), float(bx), float(by), FUSED_DOT)


def target_step(px: float, py: float, vel: np.ndarray, region: np.ndarray, h: float, obstacle_xy: np.ndarray,
                rsum: np.ndarray, obstacle_vel: np.ndarray) -> float:
    """``TargetMotion.update``'s reflections from (px, py): mirrors ``vel`` (2,) in place; returns
    the time to the next contact or wall."""
    if not AVAILABLE:
        raise RuntimeError(f"the compiled motion is not available: {REASON}")
    return _target_step(px, py, vel, region, h, obstacle_xy, rsum, obstacle_vel, FUSED_DOT)


__all__ = ["AVAILABLE", "FUSED_DOT", "REASON", "dot", "reflect", "target_step"]
