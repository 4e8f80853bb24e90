"""Headless video of episodes: a fixed frame rate in simulated time, whatever the decision rate.

:class:`EpisodeRecorder` is a ``frame_hook`` for :func:`uavnav_mj.policies.methods.run_episode`: on the
first call (after ``reset``) it hooks the environment's ``substep_callback`` and from then on
renders a frame every ``1 / fps`` s of simulated time, with the overlay of
:class:`uavnav_mj.sim.render.Overlay` (trail, the 24-ray ring with the returns inside the filter's
activation distance in red, the filter's obstacle circles), the top view's UAV and target markers,
and a heads-up line (world, method, seed, mission time, speed, minimum clearance so far) and a
legend; when the episode has ended, the last frame, with the outcome written across it, is held
for ``hold`` s of playback. It writes an H.264 mp4 with imageio-ffmpeg. It only reads the
simulation: a recorded episode's result is the same as an unrecorded one's.

The GL backend: :class:`uavnav_mj.sim.render.SceneRenderer` picks one by itself (``MUJOCO_GL`` if it
names one, then ``osmesa``, then ``egl``). :func:`choose_backend` finds, in subprocesses, the first
that renders, for a parent that sets ``MUJOCO_GL`` before starting workers.
"""

from __future__ import annotations

from uavnav_mj.core.extras import require

require("video", __name__)  # before the imports that need it: one line naming the extra

import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

from uavnav_mj.core.geometry import range_points
from uavnav_mj.core.outcomes import RUNNING

BACKENDS = ("osmesa", "egl")
_PROBE = (
    "import sys\n"
    "from uavnav_mj.sim.render import GLBackendError, probe\n"
    "try:\n"
    "    probe(sys.argv[1])\n"
    "except GLBackendError as exc:\n"
    "    sys.exit(exc.causes.get(sys.argv[1], str(exc)))\n"
)


def choose_backend() -> str:
    """The first GL backend that renders here (``MUJOCO_GL`` if set, then :data:`BACKENDS`), each
    probed in a fresh subprocess; raises ``RuntimeError`` naming every backend tried and its cause."""
    tried, errors = [], []
    for name in dict.fromkeys([os.environ.get("MUJOCO_GL", ""), *BACKENDS]):
        if not name:
            continue
        tried.append(name)
        env = {**os.environ, "MUJOCO_GL": name, "PYOPENGL_PLATFORM": name}
        proc = subprocess.run([sys.executable, "-c", _PROBE, name], env=env, capture_output=True, text=True,
                              timeout=120)
        if proc.returncode == 0:
            return name
        errors.append(f"{name}: {(proc.stderr.strip().splitlines() or [f'exit status {proc.returncode}'])[-1]}")
    raise RuntimeError(
        f"no offscreen renderer could start; MUJOCO_GL backends tried: {', '.join(tried)} "
        f"({'; '.join(errors)}). On Debian/Ubuntu: apt-get install libosmesa6 and set MUJOCO_GL=osmesa."
    )


def _inner_filter(env):
    filt = env.velocity_filter
    return getattr(filt, "inner", filt)


def parse_video_name(path: str | Path, world: str) -> tuple[str | None, int | None]:
    """(method, seed) from a file named ``{world}-{method}-seed{seed}.mp4`` (what
    ``python -m uavnav_mj.eval --video`` writes), else (None, None)."""
    m = re.fullmatch(rf"{re.escape(world)}-(?P<method>.+)-seed(?P<seed>-?\d+)", Path(path).stem)
    return (m["method"], int(m["seed"])) if m else (None, None)


def outcome_text(outcome: str, mission_time: float, crash: bool = False) -> str:
    """The banner of an ended episode, e.g. ``SUCCESS at 16.2 s``."""
    name = "crash (altitude)" if outcome == "collision" and crash else outcome.replace("_", " ")
    return f"{name.upper()} at {mission_time:.1f} s"


class EpisodeRecorder:
    """Records one episode to ``path`` (mp4). Use as ``run_episode(..., frame_hook=recorder)``,
    then call :meth:`finish` (also closes the renderer)."""

    def __init__(self, path: str | Path, fps: float = 10.0, camera: str = "top",
                 size: tuple[int, int] = (640, 480), crf: int = 28, playback_fps: float | None = None,
                 hold: float = 1.5, hud: bool = True, label: str | None = None, method: str | None = None,
                 seed: int | None = None) -> None:
        """``fps``: frames per second of *simulated* time; ``playback_fps`` (default ``fps``, real
        time): the file's frame rate, so the video plays ``playback_fps / fps`` times faster.
        ``hold``: seconds of playback that the last frame, with the outcome, is held at the end
        (0: not at all). ``hud``: draw the heads-up line, the legend and the outcome. ``method``
        and ``seed`` name the run on the heads-up line (by default parsed from a file name
        ``{world}-{method}-seed{seed}.mp4``); ``label`` is any further text for it."""
        if fps <= 0 or (playback_fps is not None and playback_fps <= 0):
            raise ValueError(f"fps and playback_fps must be > 0, got {fps!r} and {playback_fps!r}")
        if camera not in ("top", "chase"):
            raise ValueError(f"camera={camera!r} must be 'top' or 'chase'")
        if len(size) != 2 or min(size) <= 0 or size[0] % 16 or size[1] % 16:
            raise ValueError(f"size={size!r}: width and height must be positive multiples of 16 (H.264 macroblocks)")
        if not (hold >= 0 and math.isfinite(hold)):
            raise ValueError(f"hold={hold!r} must be a finite number of seconds >= 0")
        self.path = Path(path)
        self.fps, self.camera, self.size, self.crf = float(fps), camera, (int(size[0]), int(size[1])), crf
        self.playback_fps = float(playback_fps or fps)
        self.hold, self.hud = float(hold), bool(hud)
        self.label, self.method, self.seed = label, method, seed
        self.frames = 0
        """frames written: those in simulated time plus the held last frame"""
        self.hold_frames = 0
        self.last_frame: np.ndarray | None = None
        self.backend: str | None = None
        """the GL backend the renderer uses (after the first call)"""
        self._env = None
        self._renderer = None
        self._writer = None
        self._next = 0.0
        self._trail: list[tuple[float, float]] = []
        self._trail_step = 0.0
        self.title = ""
        """world | method | seed | label, the start of the heads-up line (set on the first call)"""
        self._info: dict = {}

    # -- hooks -----------------------------------------------------------------------------------
    def __call__(self, env, info=None) -> None:
        if info is not None:
            self._info = dict(info)
        if self._env is None:
            self._attach(env)

    def _attach(self, env) -> None:
        import imageio.v2 as imageio

        from uavnav_mj.sim.render import TRAIL_STEP, SceneRenderer

        self._env = env
        world = env.config.world.name
        method, seed = self.method, self.seed
        if method is None or seed is None:
            parsed = parse_video_name(self.path, world)
            method = method if method is not None else parsed[0]
            seed = seed if seed is not None else parsed[1]
        self.title = " | ".join(str(p) for p in (world, method, None if seed is None else f"seed {seed}", self.label)
                                 if p is not None and p != "")
        self._renderer = SceneRenderer(env.model, *self.size)
        self.backend = self._renderer.backend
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
            self._writer.append_data(self._render(env))
            self.frames += 1
            self._next += 1.0 / self.fps

    def _render(self, env, banner: str | None = None, banner_rgba=None) -> np.ndarray:
        from uavnav_mj.sim.render import Hud, Overlay, extend_trail

        pos = env.position
        extend_trail(self._trail, (float(pos[0]), float(pos[1])), self._trail_step)
        ranges, az = env.ring_ranges, env.ring_azimuths
        hit = ranges < env.config.r_cap
        origin = (float(pos[0]), float(pos[1]))
        points = range_points(np.array(origin), ranges, az, env.config.r_cap)
        filt = _inner_filter(env)
        active, circles = None, []
        params = getattr(filt, "params", None)
        if params is not None:
            active = ranges[hit] < params.d_act
            circles = [((float(c.centre[0]), float(c.centre[1])), float(c.radius + params.d_safe))
                       for c in getattr(filt, "last_circles", [])]
        overlay = Overlay(trail=self._trail, ring_origin=origin, ring_points=points, ring_active=active,
                          circles=circles)
        hud = None
        if self.hud:
            hud = Hud(line=self.hud_line(env), banner=banner)
            if banner_rgba is not None:
                hud.banner_rgba = banner_rgba
        frame = self._renderer.render(env.data, self.camera, env.config, overlay, hud)
        self.last_frame = frame
        return frame

    def hud_line(self, env) -> str:
        """The heads-up line now: the title, mission time, speed and (with the env's
        ``track_clearance``) the minimum clearance so far, as of the last decision."""
        v = env.velocity
        parts = [self.title, f"t {env.time:.1f} s", f"speed {math.hypot(float(v[0]), float(v[1])):.1f} m/s"]
        clearance = self._info.get("min_clearance")
        if clearance is not None and math.isfinite(clearance):
            parts.append(f"min clearance {clearance:.2f} m")
        return " | ".join(p for p in parts if p)

    def finish(self) -> Path:
        """Hold the last frame with the outcome (when the episode has ended), close the file and
        the renderer; returns the mp4's path."""
        try:
            outcome = self._info.get("outcome", RUNNING)
            if self._writer is not None and outcome != RUNNING and self.hold > 0:
                from uavnav_mj.sim.render import OUTCOME_RGBA

                env = self._env
                text = outcome_text(outcome, float(self._info.get("mission_time", env.time)),
                                    bool(self._info.get("crash", False)))
                frame = self._render(env, banner=text if self.hud else None, banner_rgba=OUTCOME_RGBA.get(outcome))
                self.hold_frames = max(1, round(self.hold * self.playback_fps))
                for _ in range(self.hold_frames):
                    self._writer.append_data(frame)
                self.frames += self.hold_frames
        finally:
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
    """Run and record one seeded episode; returns (result row, mp4 path, frames written). ``kwargs``
    go to :class:`EpisodeRecorder` (its ``seed`` defaults to ``seed``)."""
    from uavnav_mj.policies.methods import run_episode

    kwargs.setdefault("seed", seed)
    rec = EpisodeRecorder(path, **kwargs)
    try:
        row = run_episode(env, policy, seed, frame_hook=rec)
    finally:
        out = rec.finish()
    return row, out, rec.frames
