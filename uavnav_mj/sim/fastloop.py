"""The substep loop compiled with numba: the control law and ``mj_step`` for many physics steps
in one call, stopping before any step at which the reference loop might end the episode.

The reference is the pure-Python loop in :meth:`uavnav_mj.sim.simulator.Simulator.fly` with
``uavnav_mj.sim.controller``'s law. :func:`run_steps` does the same arithmetic in the same order
(``tests/test_fastloop.py`` checks the law bit for bit and whole episodes against the reference)
and calls MuJoCo's C ``mj_step`` through its address, so one decision costs one call from Python.

It decides no outcome itself. Before each step it checks, with margins, every condition that
could end the episode in the reference loop: a possible contact (the UAV sphere within
``NEAR_CONTACT`` of a cylinder in the state whose contacts the reference loop reads), leaving the
arena, the altitude error, the target radius. If any might hold it returns, and the caller runs
the reference loop from exactly that state, which decides with MuJoCo's own contacts. The margins
make the stop early, never late: MuJoCo reports a sphere-cylinder contact only at negative
distance (geom margin 0), and the other checks are the reference's comparisons, loosened.

Without numba (``import numba`` fails) or with ``UAVNAV_MJ_COMPILED=0`` in the environment,
``AVAILABLE`` is false and the simulator runs the reference loop.
"""

from __future__ import annotations

import ctypes
import math
from pathlib import Path

import mujoco
import numpy as np

from uavnav_mj.core import jit

NEAR_CONTACT = 1e-3
"""m: a surface distance under this stops the compiled loop (MuJoCo's contacts need < 0)."""
SLACK = 1e-9
"""m: how much earlier than the reference the arena, altitude and target checks stop the loop."""

AVAILABLE, REASON = jit.AVAILABLE, jit.REASON  # else the reference loop serves
if AVAILABLE:
    from numba import njit, types


def _mj_step_address() -> int:
    lib = next(Path(mujoco.__file__).parent.glob("libmujoco.so*"), None)
    if lib is None:
        raise ImportError(f"no libmujoco.so next to {mujoco.__file__}")
    return ctypes.cast(ctypes.CDLL(str(lib)).mj_step, ctypes.c_void_p).value


if AVAILABLE:
    from llvmlite import ir
    from numba.extending import intrinsic

    try:
        MJ_STEP = _mj_step_address()
        """The address of MuJoCo's C ``mj_step(const mjModel*, mjData*)``."""
    except (ImportError, OSError, AttributeError) as exc:
        AVAILABLE, REASON = False, f"mj_step not found: {exc}"

    @intrinsic
    def _call_step(typingctx, fn, m, d):
        """``fn(m, d)`` for a C function ``void(void*, void*)`` at the address ``fn`` (all three
        are integers at run time, so the compiled code caches across processes)."""
        if not all(isinstance(t, types.Integer) for t in (fn, m, d)):
            return None

        def codegen(context, builder, signature, args):
            ptr = ir.IntType(8).as_pointer()
            fnty = ir.FunctionType(ir.VoidType(), [ptr, ptr])
            f = builder.inttoptr(args[0], fnty.as_pointer())
            builder.call(f, [builder.inttoptr(args[1], ptr), builder.inttoptr(args[2], ptr)])
            return context.get_dummy_value()

        return types.void(fn, m, d), codegen

    @njit(cache=True, nogil=True)
    def thrust_law(c, qpos, qvel, vx_sp, vy_sp, yaw_sp, z_ref, out):
        """``uavnav_mj.sim.controller``'s law, the same operations in the same order; ``c`` is
        ``VelocityController.law_constants()``, the four thrusts go into ``out``."""
        k_vel, a_max, k_z, k_vz, az_max, m, grav, tan_tilt = c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]
        krx, kry, krz, kwx, kwy, kwz, tz_max, tmax, yaw_err_max = c[8], c[9], c[10], c[11], c[12], c[13], c[14], \
            c[15], c[16]
        pi = math.pi
        two_pi = 2.0 * math.pi
        z, qw, qx, qy, qz = qpos[2], qpos[3], qpos[4], qpos[5], qpos[6]
        vx, vy, vz, wx, wy, wz = qvel[0], qvel[1], qvel[2], qvel[3], qvel[4], qvel[5]
        ax = k_vel * (vx_sp - vx)
        ay = k_vel * (vy_sp - vy)
        a_xy = math.sqrt(ax * ax + ay * ay)
        if a_xy > a_max:
            s = a_max / a_xy
            ax *= s
            ay *= s
        az = k_z * (z_ref - z) - k_vz * vz
        if az > az_max:
            az = az_max
        elif az < -az_max:
            az = -az_max
        fx, fy, fz = m * ax, m * ay, m * (az + grav)
        f_xy = math.sqrt(fx * fx + fy * fy)
        f_xy_max = fz * tan_tilt
        if f_xy > f_xy_max:
            s = f_xy_max / f_xy
            fx *= s
            fy *= s
        inv = 1.0 / math.sqrt(fx * fx + fy * fy + fz * fz)
        b3x, b3y, b3z = fx * inv, fy * inv, fz * inv
        r11 = 1 - 2 * (qy * qy + qz * qz)
        r21 = 2 * (qx * qy + qw * qz)
        r31 = 2 * (qx * qz - qw * qy)
        r12 = 2 * (qx * qy - qw * qz)
        r22 = 1 - 2 * (qx * qx + qz * qz)
        r32 = 2 * (qy * qz + qw * qx)
        r13 = 2 * (qx * qz + qw * qy)
        r23 = 2 * (qy * qz - qw * qx)
        r33 = 1 - 2 * (qx * qx + qy * qy)
        thrust = fx * r13 + fy * r23 + fz * r33
        if thrust < 0.0:
            thrust = 0.0
        yaw = math.atan2(r21, r11)
        err = (yaw_sp - yaw + pi) % two_pi - pi
        if err > yaw_err_max:
            yaw_sp = yaw + yaw_err_max
        elif err < -yaw_err_max:
            yaw_sp = yaw - yaw_err_max
        cx, cy = math.cos(yaw_sp), math.sin(yaw_sp)
        b2x, b2y, b2z = -b3z * cy, b3z * cx, b3x * cy - b3y * cx
        inv = 1.0 / math.sqrt(b2x * b2x + b2y * b2y + b2z * b2z)
        b2x, b2y, b2z = b2x * inv, b2y * inv, b2z * inv
        b1x = b2y * b3z - b2z * b3y
        b1y = b2z * b3x - b2x * b3z
        b1z = b2x * b3y - b2y * b3x
        e1 = 0.5 * ((b3x * r12 + b3y * r22 + b3z * r32) - (b2x * r13 + b2y * r23 + b2z * r33))
        e2 = 0.5 * ((b1x * r13 + b1y * r23 + b1z * r33) - (b3x * r11 + b3y * r21 + b3z * r31))
        e3 = 0.5 * ((b2x * r11 + b2y * r21 + b2z * r31) - (b1x * r12 + b1y * r22 + b1z * r32))
        tx = -krx * e1 - kwx * wx
        ty = -kry * e2 - kwy * wy
        tz = -krz * e3 - kwz * wz
        if tz > tz_max:
            tz = tz_max
        elif tz < -tz_max:
            tz = -tz_max
        for i in range(4):
            a0, a1, a2, a3 = c[17 + 4 * i], c[18 + 4 * i], c[19 + 4 * i], c[20 + 4 * i]
            out[i] = a0 * thrust + a1 * tx + a2 * ty + a3 * tz
        if min(out[0], out[1], out[2], out[3]) < 0.0 or max(out[0], out[1], out[2], out[3]) > tmax:
            for i in range(4):
                out[i] = c[17 + 4 * i] * thrust + c[18 + 4 * i] * tx + c[19 + 4 * i] * ty
        for i in range(4):
            out[i] = 0.0 if out[i] < 0.0 else (tmax if out[i] > tmax else out[i])

    @njit(cache=True, nogil=True)
    def _min_gap(x, y, qpos_all, obst, dyn_q, dyn_base, dyn_r, r_uav):
        """The UAV sphere's smallest surface gap to any cylinder, as Simulator._update_clearance:
        hypot(obstacle - uav) - r - r_uav, static ones first, m (inf without cylinders)."""
        best = math.inf
        for j in range(obst.shape[0]):
            gap = math.hypot(obst[j, 0] - x, obst[j, 1] - y) - obst[j, 2] - r_uav
            if gap < best:
                best = gap
        for j in range(dyn_r.shape[0]):
            ox = dyn_base[j, 0] + qpos_all[dyn_q[j, 0]]
            oy = dyn_base[j, 1] + qpos_all[dyn_q[j, 1]]
            gap = math.hypot(ox - x, oy - y) - dyn_r[j] - r_uav
            if gap < best:
                best = gap
        return best

    @njit(cache=True, nogil=True)
    def run_steps(step, m_addr, d_addr, qpos_all, qpos, qvel, ctrl, mocap_pos, law, task, obst, dyn_q, dyn_base,
                  dyn_r, n0, nsteps, tick_sub, contact0, track):
        """Physics steps ``n0`` ... ``n0 + nsteps - 1``; returns how many ran.

        ``task`` = [vx, vy, yaw, z_ref, zmax_err, width, height, xt, yt, success_radius^2, r_uav,
        min_clearance, target_moving, x0, y0, vx_t, vy_t, t0, dt, mocap_id]: a moving target is at
        (x0, y0) + (vx_t, vy_t) (t - t0), set at every world tick inside the chunk (every
        ``tick_sub`` steps; the caller did the tick at ``n0``); entries 7, 8 (the target) and 11
        (the clearance, when ``track``) are written back. ``contact0``: MuJoCo reported a contact in
        the latest forward pass."""
        vx_sp, vy_sp, yaw_sp, z_ref, zmax_err = task[0], task[1], task[2], task[3], task[4]
        w, h, xt, yt, r2, r_uav = task[5], task[6], task[7], task[8], task[9], task[10]
        moving, dt, mocap = task[12] > 0.0, task[18], int(task[19])
        slack = SLACK
        r_stop = (math.sqrt(r2) + slack) ** 2
        f = np.empty(4)
        near_prev = contact0
        # the gap of the state now: checked before the step, and (tracked) the clearance after the last one
        gap = _min_gap(qpos[0], qpos[1], qpos_all, obst, dyn_q, dyn_base, dyn_r, r_uav)
        for i in range(nsteps):
            n = n0 + i
            if moving and i > 0 and n % tick_sub == 0:  # as Simulator._move_target(n * dt)
                t = n * dt - task[17]
                xt = task[13] + task[15] * t
                yt = task[14] + task[16] * t
                mocap_pos[mocap, 0] = xt
                mocap_pos[mocap, 1] = yt
                task[7], task[8] = xt, yt
            x, y, z = qpos[0], qpos[1], qpos[2]
            if near_prev:
                return i
            if not (slack <= x <= w - slack and slack <= y <= h - slack):
                return i
            if abs(z - z_ref) > zmax_err - slack:
                return i
            if (x - xt) ** 2 + (y - yt) ** 2 <= r_stop:
                return i
            # the contacts this step's forward pass finds are those of the state now
            near_prev = gap < NEAR_CONTACT
            thrust_law(law, qpos, qvel, vx_sp, vy_sp, yaw_sp, z_ref, f)
            ctrl[0], ctrl[1], ctrl[2], ctrl[3] = f[0], f[1], f[2], f[3]
            _call_step(step, m_addr, d_addr)
            gap = _min_gap(qpos[0], qpos[1], qpos_all, obst, dyn_q, dyn_base, dyn_r, r_uav)
            if track and gap < task[11]:
                task[11] = gap
        return nsteps



class Chunks:
    """A simulator's side of :func:`run_steps`: its ``task`` vector (layout in ``run_steps``) and the
    episode's obstacle arrays, packed once, and one call per chunk of steps."""

    def __init__(self, config, target_mocap: int) -> None:
        w = config.world
        self.task = np.array([0.0, 0.0, 0.0, config.altitude, config.crash_altitude_error, w.width, w.height,
                              0.0, 0.0, w.success_radius**2, config.r_uav, math.inf, 0, 0, 0, 0, 0, 0, config.dt,
                              target_mocap], dtype=np.float64)
        self.tick_substeps = config.tick_substeps
        self.obstacles: tuple[np.ndarray, ...] = ()

    def load(self, static_xy: np.ndarray, static_r: np.ndarray, dyn_qpos: np.ndarray, dyn_base: np.ndarray,
             dyn_r: np.ndarray) -> None:
        """The episode's cylinders: static centres and radii, the moving ones' slide-joint qpos
        indices (n, 2), base positions (n, 2) and radii."""
        self.obstacles = (np.column_stack([static_xy, static_r]).reshape(-1, 3), dyn_qpos.astype(np.int64),
                          np.array(dyn_base, dtype=np.float64), np.array(dyn_r, dtype=np.float64))

    def run(self, model, data, uav: tuple[np.ndarray, np.ndarray, np.ndarray], law: np.ndarray,
            setpoint: tuple[float, float, float], n: int, stop: int, target_xy: tuple[float, float],
            min_clearance: float, target, track: bool) -> tuple[int, tuple[float, float], float]:
        """Steps ``n`` ... ``stop - 1`` (``uav``: the UAV's qpos, qvel and rotor ctrl views; ``target``:
        its ``TargetMotion``); returns (steps run, the target's position, the clearance)."""
        task = self.task
        task[:3] = setpoint
        task[7:9] = target_xy
        task[11] = min_clearance
        task[12:18] = (float(target.moving), target.xy0[0], target.xy0[1], target.vel[0], target.vel[1], target.t0)
        done = run_steps(MJ_STEP, model._address, data._address, data.qpos, *uav, data.mocap_pos, law, task,
                         *self.obstacles, n, stop - n, self.tick_substeps, data.ncon > 0, track)
        return done, (float(task[7]), float(task[8])), float(task[11])


__all__ = ["AVAILABLE", "MJ_STEP", "NEAR_CONTACT", "REASON", "Chunks", "run_steps", "thrust_law"]
