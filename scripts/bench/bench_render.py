"""Rendering speed at 640 x 480 with the overlays on, and what recording costs an evaluation.

    MUJOCO_GL=osmesa .venv/bin/python scripts/bench/bench_render.py [--seed 1000] [--fps 10] [--no-hud]

Records one seeded DenseDynamic episode of the main policy through ``lidar-cbf`` (10 Hz decisions)
with :class:`uavnav_mj.eval.video.EpisodeRecorder` in the top view and in the chase view, the way
``python -m uavnav_mj.eval --video`` does (trail, LiDAR ring with the active returns, the filter's
circles, the UAV and target markers, the heads-up line and the legend drawn), and prints, side by
side in one run:

* frames per second of the renderer alone (scene update, overlay, GL render and read-back),
* frames per second of the whole recorder (rendering plus H.264 encoding),
* the episode's wall time with no recorder, with each recorder, and the result of each run (a
  recorded episode must give the same result as an unrecorded one).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seed", type=int, default=1000)
    p.add_argument("--fps", type=float, default=10.0, help="frames per simulated second")
    p.add_argument("--policy", default="mptd3-pbrs-random")
    p.add_argument("--no-hud", action="store_true", help="without the heads-up line, legend and outcome")
    args = p.parse_args()
    from uavnav_mj.eval.video import EpisodeRecorder
    from uavnav_mj.policies.methods import method, run_episode
    from uavnav_mj.policies.policy import Policy
    from uavnav_mj.sim.render import SceneRenderer
    from uavnav_mj.task.env import UavNavEnv

    policy = Policy.load(args.policy)
    m = method("lidar-cbf")

    def fresh_env():
        return UavNavEnv("DenseDynamic", decision_hz=m.decision_hz, velocity_filter=m.make_filter())

    t = time.perf_counter()
    base = run_episode(fresh_env(), policy, args.seed)
    t_base = time.perf_counter() - t
    key = ("outcome", "mission_time", "decisions", "qp_solves")
    print(f"640 x 480, overlays on, heads-up text {'off' if args.no_hud else 'on'}; DenseDynamic lidar-cbf seed "
          f"{args.seed}, {args.fps:g} frames per simulated s")
    print(f"  no recorder : episode {t_base:6.2f} s wall, result {[base[k] for k in key]}")

    render = SceneRenderer.render
    for camera in ("top", "chase"):
        spent = [0.0, 0]  # seconds in SceneRenderer.render, frames it rendered

        def timed(self, *a, _spent=spent, **kw):
            t0 = time.perf_counter()
            out = render(self, *a, **kw)
            _spent[0] += time.perf_counter() - t0
            _spent[1] += 1
            return out

        SceneRenderer.render = timed
        try:
            with tempfile.TemporaryDirectory() as tmp:
                rec = EpisodeRecorder(Path(tmp) / f"{camera}.mp4", fps=args.fps, camera=camera, hud=not args.no_hud)
                t = time.perf_counter()
                try:
                    row = run_episode(fresh_env(), policy, args.seed, frame_hook=rec)
                finally:
                    rec.finish()
                t_rec = time.perf_counter() - t
        finally:
            SceneRenderer.render = render
        rendered = spent[1]  # the held last frame is rendered once and written rec.hold_frames times
        same = all(row[k] == base[k] for k in key)
        print(f"  {camera:<6}: {rendered} frames rendered (+{rec.hold_frames} held) with {rec.backend}; renderer "
              f"{rendered / spent[0]:6.1f} frames/s; recorder (render + encode) "
              f"{rendered / max(t_rec - t_base, 1e-9):6.1f} frames/s; episode {t_rec:6.2f} s wall; same result: {same}")
        if not same:
            raise SystemExit(f"recording changed the result: {[row[k] for k in key]} vs {[base[k] for k in key]}")


if __name__ == "__main__":
    main()
