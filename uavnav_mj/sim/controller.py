"""Low-level quadrotor controller: velocity + yaw + altitude setpoints to four rotor thrusts.

Pure Python on plain floats (it runs every physics step, and numpy costs ~8x more per call on
arrays this small). It never imports the simulator: the caller passes the state and writes the
thrusts.

Cascade, every physics step:

1. horizontal velocity loop: ``a_xy = k_vel (v_sp - v)``, clipped to ``accel_max``;
2. altitude hold: ``a_z = k_z (z_ref - z) - k_vz v_z``, clipped to ``accel_z_max``;
3. desired force ``F = m (a_xy, a_z + g)``, tilt limited to ``tilt_max``; desired body z axis
   ``b3_d = F / |F|``; collective thrust ``T = F . b3`` (tilt-compensated, so altitude is held
   through turns);
4. geometric attitude PD on SO(3) (Lee, Leok, McClamroch 2010) towards the frame with ``b3_d`` and
   the yaw setpoint, the yaw error first clipped to +-``YAW_ERROR_MAX`` (the geometric error is
   degenerate near a 180 deg yaw error: there a yaw flip stalls the tilt, and with it the
   velocity, for about a second; below 90 deg the clip changes nothing), torque
   ``tau = J (-k_R e_R - k_w w)`` with separate roll/pitch and yaw gains,
   the yaw torque limited so that yaw never steals the thrust that roll, pitch and altitude need;
5. mixer: the inverse of the X-configuration allocation, thrusts clipped to ``[0, T_max]``.

State convention (MuJoCo free joint): position and linear velocity in the world frame,
quaternion ``(w, x, y, z)`` body-to-world, angular velocity in the body frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uavnav_mj.core.config import ControllerGains

YAW_ERROR_MAX = math.pi / 2
"""The largest yaw error the attitude loop is shown, rad (see the module docstring)."""


def yaw_from_quat(qw: float, qx: float, qy: float, qz: float) -> float:
    """Heading (rad, in (-pi, pi]) (z-y-x Euler yaw) of a body-to-world quaternion (w, x, y, z)."""
    return math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


@dataclass(frozen=True)
class QuadrotorParams:
    """Physical parameters the controller needs, read from the compiled model by the caller."""

    mass: float
    """kg"""
    inertia: tuple[float, float, float]
    """principal moments about body x, y, z, kg m^2"""
    rotor_xy: tuple[tuple[float, float], ...]
    """rotor positions in the body frame, m"""
    yaw_coef: tuple[float, ...]
    """reaction torque about body z per N of thrust, signed by spin direction, m"""
    thrust_max: float
    """per-rotor thrust limit, N"""
    gravity: float = 9.81

    def __post_init__(self) -> None:
        if len(self.rotor_xy) != 4 or len(self.yaw_coef) != 4:
            raise ValueError(f"a quadrotor needs 4 rotors, got {len(self.rotor_xy)} positions "
                             f"and {len(self.yaw_coef)} yaw coefficients")
        if self.mass <= 0 or min(self.inertia) <= 0 or self.thrust_max <= 0 or self.gravity <= 0:
            raise ValueError(f"mass, inertia, thrust_max and gravity must be > 0, got {self}")
        if 4 * self.thrust_max <= self.mass * self.gravity:
            raise ValueError(f"4 * thrust_max = {4 * self.thrust_max} N cannot lift "
                             f"m g = {self.mass * self.gravity} N")

    def allocation(self) -> np.ndarray:
        """Matrix A with [T, tau_x, tau_y, tau_z] = A f for rotor thrusts f."""
        return np.array([
            [1.0, 1.0, 1.0, 1.0],
            [y for _, y in self.rotor_xy],
            [-x for x, _ in self.rotor_xy],
            list(self.yaw_coef),
        ])


class VelocityController:
    """Tracks a horizontal velocity, a yaw angle and an altitude; see the module docstring."""

    def __init__(self, params: QuadrotorParams, gains: ControllerGains) -> None:
        a = params.allocation()
        if abs(np.linalg.det(a)) < 1e-12:
            raise ValueError(f"rotor layout {params.rotor_xy} with yaw coefficients "
                             f"{params.yaw_coef} gives a singular allocation matrix")
        self.params = params
        self.gains = gains
        self._mix = tuple(tuple(float(v) for v in row) for row in np.linalg.inv(a))
        m, g = params.mass, params.gravity
        ixx, iyy, izz = params.inertia
        w, z = gains.omega_att, gains.zeta_att
        wy, zy = gains.omega_yaw, gains.zeta_yaw
        # torque = J * (-k_R e_R - k_w w): per-axis stiffness and damping, N m / rad and N m s / rad
        self._kr = (ixx * w * w, iyy * w * w, izz * wy * wy)
        self._kw = (ixx * 2 * z * w, iyy * 2 * z * w, izz * 2 * zy * wy)
        self._tau_z_max = gains.yaw_torque_frac * max(abs(c) for c in params.yaw_coef) * m * g
        self._tan_tilt = math.tan(gains.tilt_max)
        self._m, self._g = m, g
        self.thrusts = _make_thrust_law(self)
        """``thrusts(qpos, qvel, vx_sp, vy_sp, yaw_sp, z_ref) -> (f0, f1, f2, f3)``: rotor thrusts in N
        for free-joint state ``qpos`` (7) and ``qvel`` (6), setpoints in m/s (world frame), rad
        and m. A closure over plain-float constants, called every physics step."""

    @property
    def hover_thrust(self) -> float:
        return self._m * self._g

    LAW_CONSTANTS = ("k_vel", "accel_max", "k_z", "k_vz", "accel_z_max", "mass", "gravity", "tan_tilt",
                     "kr_x", "kr_y", "kr_z", "kw_x", "kw_y", "kw_z", "tau_z_max", "thrust_max", "yaw_error_max",
                     *(f"mix_{i}{j}" for i in range(4) for j in range(4)))
    """The order of :meth:`law_constants` (a compiled copy of the law reads them by position)."""

    def law_constants(self) -> np.ndarray:
        """Every constant of the control law as float64, in the order of ``LAW_CONSTANTS``."""
        g = self.gains
        values = (g.k_vel, g.accel_max, g.k_z, g.k_vz, g.accel_z_max, self._m, self._g, self._tan_tilt,
                  *self._kr, *self._kw, self._tau_z_max, self.params.thrust_max, YAW_ERROR_MAX,
                  *(v for row in self._mix for v in row))
        return np.array(values, dtype=np.float64)

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        del state["thrusts"]  # a closure: rebuilt from the constants on unpickling
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self.thrusts = _make_thrust_law(self)


def _make_thrust_law(c: VelocityController):
    """The control law as a closure over plain-float constants (local lookups are the cheapest
    in CPython; this function runs every physics step)."""
    g = c.gains
    k_vel, a_max, k_z, k_vz, az_max = g.k_vel, g.accel_max, g.k_z, g.k_vz, g.accel_z_max
    m, grav, tan_tilt = c._m, c._g, c._tan_tilt
    krx, kry, krz = c._kr
    kwx, kwy, kwz = c._kw
    tz_max = c._tau_z_max
    tmax = c.params.thrust_max
    (a0, a1, a2, a3), (b0, b1, b2, b3), (c0, c1, c2, c3), (d0, d1, d2, d3) = c._mix
    sqrt, cos, sin, atan2 = math.sqrt, math.cos, math.sin, math.atan2
    pi, two_pi, yaw_err_max = math.pi, 2.0 * math.pi, YAW_ERROR_MAX

    def thrusts(qpos, qvel, vx_sp, vy_sp, yaw_sp, z_ref):
        z, qw, qx, qy, qz = qpos[2], qpos[3], qpos[4], qpos[5], qpos[6]
        vx, vy, vz, wx, wy, wz = qvel

        # 1-2. outer loops -> desired acceleration
        ax = k_vel * (vx_sp - vx)
        ay = k_vel * (vy_sp - vy)
        a_xy = sqrt(ax * ax + ay * ay)
        if a_xy > a_max:
            s = a_max / a_xy
            ax *= s
            ay *= s
        az = k_z * (z_ref - z) - k_vz * vz
        if az > az_max:
            az = az_max
        elif az < -az_max:
            az = -az_max

        # 3. desired force, tilt limit, desired body z axis
        fx, fy, fz = m * ax, m * ay, m * (az + grav)
        f_xy = sqrt(fx * fx + fy * fy)
        f_xy_max = fz * tan_tilt
        if f_xy > f_xy_max:
            s = f_xy_max / f_xy
            fx *= s
            fy *= s
        inv = 1.0 / sqrt(fx * fx + fy * fy + fz * fz)
        b3x, b3y, b3z = fx * inv, fy * inv, fz * inv

        # current rotation matrix R = [r1 r2 r3] (body axes in the world frame)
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

        # 4. desired frame: b2_d = b3_d x c / |.|, b1_d = b2_d x b3_d, c = heading direction
        yaw = atan2(r21, r11)
        err = (yaw_sp - yaw + pi) % two_pi - pi
        if err > yaw_err_max:
            yaw_sp = yaw + yaw_err_max
        elif err < -yaw_err_max:
            yaw_sp = yaw - yaw_err_max
        cx, cy = cos(yaw_sp), sin(yaw_sp)
        b2x, b2y, b2z = -b3z * cy, b3z * cx, b3x * cy - b3y * cx
        inv = 1.0 / sqrt(b2x * b2x + b2y * b2y + b2z * b2z)
        b2x, b2y, b2z = b2x * inv, b2y * inv, b2z * inv
        b1x = b2y * b3z - b2z * b3y
        b1y = b2z * b3x - b2x * b3z
        b1z = b2x * b3y - b2y * b3x
        # e_R = 1/2 vee(Rd^T R - R^T Rd), with (Rd^T R)_ij = b_i . r_j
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

        # 5. mixer; the yaw torque is dropped first if a rotor would saturate
        f0 = a0 * thrust + a1 * tx + a2 * ty + a3 * tz
        f1 = b0 * thrust + b1 * tx + b2 * ty + b3 * tz
        f2 = c0 * thrust + c1 * tx + c2 * ty + c3 * tz
        f3 = d0 * thrust + d1 * tx + d2 * ty + d3 * tz
        if min(f0, f1, f2, f3) < 0.0 or max(f0, f1, f2, f3) > tmax:
            f0 = a0 * thrust + a1 * tx + a2 * ty
            f1 = b0 * thrust + b1 * tx + b2 * ty
            f2 = c0 * thrust + c1 * tx + c2 * ty
            f3 = d0 * thrust + d1 * tx + d2 * ty
        return (
            0.0 if f0 < 0.0 else (tmax if f0 > tmax else f0),
            0.0 if f1 < 0.0 else (tmax if f1 > tmax else f1),
            0.0 if f2 < 0.0 else (tmax if f2 > tmax else f2),
            0.0 if f3 < 0.0 else (tmax if f3 > tmax else f3),
        )

    return thrusts
