"""Step response and altitude hold of the low-level controller on the MuJoCo quadrotor.

    python scripts/controller_report.py

Prints: hover thrust vs m g; the 0 -> 5 m/s velocity step (time to 90 %, overshoot, altitude
error); a full-rate turn at v_max with the heading jumping by omega_max every second (1 Hz
decisions) and a smooth one (altitude error, heading error at the end of each second).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from uavnav_mj.core.geometry import wrap_angle
from uavnav_mj.sim.controller import yaw_from_quat
from uavnav_mj.task.env import UavNavEnv
from uavnav_mj.worlds.catalog import DENSE_STATIC


def main() -> None:
    world = dataclasses.replace(
        DENSE_STATIC, name="Empty", n_static=0, n_dynamic=0, width=2000.0, height=2000.0,
        obstacle_region=(0.0, 0.0, 2000.0, 2000.0), start_region=(999.0, 999.0, 1001.0, 1001.0),
        target_region=(10.0, 10.0, 20.0, 20.0))
    env = UavNavEnv(world, decision_hz=100.0)  # one physics step per fly() call
    env.reset(seed=0)
    dt, z_ref = env.config.dt, env.config.altitude

    def fly(vx, vy, yaw, seconds):
        v, z, yaws = [], [], []
        for _ in range(round(seconds / dt)):
            env.sim.fly(vx, vy, yaw)
            v.append(env.velocity)
            z.append(float(env.position[2]))
            yaws.append(yaw_from_quat(*env.sim.quaternion.tolist()))
        return np.array(v), np.array(z), np.array(yaws)

    fly(0.0, 0.0, 0.0, 3.0)
    total = float(np.sum(env.sim.rotor_thrusts))
    mg = env.sim.controller.hover_thrust
    print(f"hover: sum of thrusts {total:.4f} N, m g {mg:.4f} N, error {100 * (total - mg) / mg:+.3f} %")
    v, z, _ = fly(5.0, 0.0, 0.0, 4.0)
    t = np.arange(1, len(v) + 1) * dt
    t90 = t[np.argmax(v[:, 0] >= 4.5)]
    print(f"0 -> 5 m/s step: t90 {t90:.2f} s, overshoot {100 * max(0.0, v[:, 0].max() - 5) / 5:.2f} %, "
          f"max |z - z_ref| {np.abs(z - z_ref).max() * 100:.2f} cm")
    for name, jumps in (("1 Hz full-rate turn (45 deg jumps)", True), ("smooth full-rate turn", False)):
        yaw, zs, errs = 0.0, [], []
        for _ in range(8):
            if jumps:
                yaw += env.config.omega_max
                _, zz, yy = fly(5 * math.cos(yaw), 5 * math.sin(yaw), yaw, 1.0)
            else:
                zz, yy = [], []
                for _ in range(100):
                    yaw += env.config.omega_max * dt
                    _, z1, y1 = fly(5 * math.cos(yaw), 5 * math.sin(yaw), yaw, dt)
                    zz.append(z1[0])
                    yy.append(y1[0])
                zz, yy = np.array(zz), np.array(yy)
            zs.append(zz)
            errs.append(abs(wrap_angle(yy[-1] - yaw)))
        print(f"{name} at v_max: max |z - z_ref| {np.abs(np.concatenate(zs) - z_ref).max() * 100:.2f} cm, "
              f"heading error after each second <= {math.degrees(max(errs)):.2f} deg")


if __name__ == "__main__":
    main()
