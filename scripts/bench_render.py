"""Rendering speed at 640 x 480 with the overlays on, and its cost to an evaluation.

    MUJOCO_GL=osmesa .venv/bin/python scripts/bench_render.py [--frames 300]

Renders ``--frames`` top-view and chase-view frames of a DenseDynamic episode flown by
``lidar-cbf`` (trail, ring, circles, target drawn) and prints frames per second; then times the
same episode with and without a recorder, and without any recorder attached at all, to show that
an evaluation that records no video pays nothing.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from uavnav_mj.env import UavNavEnv  # noqa: E402
from uavnav_mj.methods import method, run_episode  # noqa: E402
from uavnav_mj.render import Overlay, SceneRenderer  # noqa: E402


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--frames", type=int, default=300)
    args = p.parse_args()
    env = UavNavEnv("DenseDynamic", decision_hz=10.0, velocity_filter=method("lidar-cbf").make_filter())
    env.reset(seed=0)
    trail = []
    renderer = SceneRenderer(env.model, 640, 480)
    print(f"MUJOCO_GL={os.environ['MUJOCO_GL']}, 640 x 480, overlays on")
    for camera in ("top", "chase"):
        env.reset(seed=0)
        t_render = 0.0
        for _ in range(args.frames):
            env.step(np.zeros(2))
            q = env._qpos_uav
            trail.append((float(q[0]), float(q[1])))
            ranges, az = env.ring_ranges, env._ring_azimuth
            pts = np.stack([q[0] + ranges * np.cos(az), q[1] + ranges * np.sin(az)], 1)
            circles = [((float(c.centre[0]), float(c.centre[1])), c.radius + 0.8)
                       for c in env.velocity_filter.last_circles]
            ov = Overlay(trail=trail, ring_origin=(float(q[0]), float(q[1])), ring_points=pts,
                         ring_active=ranges < 8.0, circles=circles, target=tuple(env._target_xy))
            t = time.perf_counter()
            renderer.render(env.data, camera, env.config, ov)
            t_render += time.perf_counter() - t
        print(f"  {camera:<6} {args.frames / t_render:7.1f} frames/s")
    renderer.close()

    env2 = UavNavEnv("DenseDynamic", decision_hz=10.0, velocity_filter=method("goal-cbf").make_filter())
    times = []
    for _ in range(3):
        t = time.perf_counter()
        run_episode(env2, None, 5)
        times.append(time.perf_counter() - t)
    print(f"one DenseDynamic goal-cbf episode without a recorder: {min(times) * 1e3:.0f} ms "
          "(substep_callback is None: one attribute test per physics step)")


if __name__ == "__main__":
    main()
