"""Headless video of episodes: a fixed frame rate in simulated time, whatever the decision rate.

:class:`EpisodeRecorder` is a ``frame_hook`` for :func:`uavnav_mj.methods.run_episode`: on the
first call (after ``reset``) it hooks the environment's ``substep_callback`` and from then on
renders a frame every ``1 / fps`` s of simulated time, with the overlay of
:class:`uavnav_mj.render.Overlay` (trail, the 24-ray ring with the returns inside the filter's
activation distance in red, the filter's obstacle circles, the target), and writes an H.264 mp4
with imageio-ffmpeg. It only reads the simulation: a recorded episode's result is the same as an
unrecorded one's.

The GL backend is chosen by :func:`choose_backend`: ``MUJOCO_GL`` if set, then ``osmesa``, then
``egl``, each probed in a subprocess (a backend is fixed when MuJoCo is imported).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

BACKENDS = ("osmesa", "egl")
_PROBE = (
    "import mujoco\n"
    "m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom size=\".1\"/></worldbody></mujoco>')\n"
    "r = mujoco.Renderer(m, 16, 16)\n"
    "r.update_scene(mujoco.MjData(m))\n"
    "r.render()\n"
    "r.close()\n"
)


def choose_backend() -> str:
    """The first GL backend that renders here; raises ``RuntimeError`` naming every backend tried."""
    tried, errors = [], []
    for name in dict.fromkeys([os.environ.get("MUJOCO_GL", ""), *BACKENDS]):
        if not name:
            continue
        tried.append(name)
        env = {**os.environ, "MUJOCO_GL": name, "PYOPENGL_PLATFORM": name}
        proc = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, timeout=120)
        if proc.returncode == 0:
            return name
        errors.append(f"{name}: {(proc.stderr.strip().splitlines() or ['failed'])[-1]}")
    raise RuntimeError(
        f"no offscreen renderer could start; MUJOCO_GL backends tried: {', '.join(tried)} "
        f"({'; '.join(errors)}). On Debian/Ubuntu: apt-get install libosmesa6 and set MUJOCO_GL=osmesa."
    )


def _inner_filter(env):
    filt = env.velocity_filter
    return getattr(filt, "inner", filt)


class EpisodeRecorder:
    """Records one episode to ``path`` (mp4). Use as ``run_episode(..., frame_hook=recorder)``,
    then call :meth:`finish` (also closes the renderer)."""

    def __init__(self, path: str | Path, fps: float = 10.0, camera: str = "top",
                 size: tuple[int, int] = (640, 480), crf: int = 28, playback_fps: float | None = None) -> None:
        """``fps``: frames per second of *simulated* time; ``playback_fps`` (default ``fps``, real
        time): the file's frame rate, so the video plays ``playback_fps / fps`` times faster."""
        if fps <= 0 or (playback_fps is not None and playback_fps <= 0):
            raise ValueError(f"fps and playback_fps must be > 0, got {fps!r} and {playback_fps!r}")
        if camera not in ("top", "chase"):
            raise ValueError(f"camera={camera!r} must be 'top' or 'chase'")
        if size[0] % 16 or size[1] % 16:
            raise ValueError(f"size={size!r}: width and height must be multiples of 16 (H.264 macroblocks)")
        self.path = Path(path)
        self.fps, self.camera, self.size, self.crf = float(fps), camera, size, crf
        self.playback_fps = float(playback_fps or fps)
        self.frames = 0
        self._env = None
        self._renderer = None
        self._writer = None
        self._next = 0.0
        self._trail: list[tuple[float, float]] = []
        self._trail_step = 0.0
        self._last_frame: np.ndarray | None = None

    # -- hooks -----------------------------------------------------------------------------------
    def __call__(self, env, info=None) -> None:
        if self._env is None:
            self._attach(env)

    def _attach(self, env) -> None:
        import imageio.v2 as imageio

        from uavnav_mj.render import TRAIL_STEP, SceneRenderer

        self._env = env
        self._renderer = SceneRenderer(env.model, *self.size)
        self._trail_step = TRAIL_STEP * max(env.config.world.width, env.config.world.height)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._writer = imageio.get_writer(self.path, fps=self.playback_fps, codec="libx264", pixelformat="yuv420p",
                                          macro_block_size=16, ffmpeg_params=["-crf", str(self.crf)])
        env.substep_callback = self._on_substep
        self._next = env.time
        self._on_substep(env)

    def _on_substep(self, env) -> None:
        t = env.time
        while t + 1e-9 >= self._next:
            self._frame(env)
            self._next += 1.0 / self.fps

    def _frame(self, env) -> None:
        from uavnav_mj.render import Overlay, extend_trail

        pos = env.position
        extend_trail(self._trail, (float(pos[0]), float(pos[1])), self._trail_step)
        ranges, az = env.ring_ranges, env.ring_azimuths
        hit = ranges < env.config.r_cap
        origin = (float(pos[0]), float(pos[1]))
        points = np.stack([origin[0] + ranges[hit] * np.cos(az[hit]), origin[1] + ranges[hit] * np.sin(az[hit])], 1)
        filt = _inner_filter(env)
        active, circles = None, []
        params = getattr(filt, "params", None)
        if params is not None:
            active = ranges[hit] < params.d_act
            circles = [((float(c.centre[0]), float(c.centre[1])), float(c.radius + params.d_safe))
                       for c in getattr(filt, "last_circles", [])]
        overlay = Overlay(trail=self._trail, ring_origin=origin, ring_points=points, ring_active=active,
                          circles=circles, target=(float(env.target[0]), float(env.target[1])))
        frame = self._renderer.render(env.data, self.camera, env.config, overlay)
        self._writer.append_data(frame)
        self._last_frame = frame
        self.frames += 1

    def finish(self) -> Path:
        """Close the file and the renderer; returns the mp4's path."""
        if self._env is not None:
            self._env.substep_callback = None
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        return self.path


def record_episode(env, policy, seed: int, path: str | Path, **kwargs) -> tuple[dict, Path, int]:
    """Run and record one seeded episode; returns (result row, mp4 path, frames written)."""
    from uavnav_mj.methods import run_episode

    rec = EpisodeRecorder(path, **kwargs)
    try:
        row = run_episode(env, policy, seed, frame_hook=rec)
    finally:
        out = rec.finish()
    return row, out, rec.frames
