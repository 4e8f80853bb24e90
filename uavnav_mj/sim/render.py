"""Offscreen rendering that picks a working GL backend by itself.

The physics has no ground geom (a tilted LiDAR ray must never see the ground), so the renderer
adds a floor plane and the arena outline to the scene for the eye only; in the top view it marks
the UAV (a disc with a heading line) and the target, a few pixels wide in any arena; optionally it
draws an :class:`Overlay` (trail, LiDAR ring, the filter's obstacle circles) and a :class:`Hud` (a
heads-up line, an outcome banner, a legend). The palette gives each kind of thing its own colour
(static cylinders grey, moving ones blue, the target magenta, the UAV yellow, its trail green).

**GL backend.** MuJoCo's own ``mujoco.Renderer`` takes its GL context from the backend that
``MUJOCO_GL`` named when MuJoCo was *first imported* (GLFW by default, which needs a display).
:class:`SceneRenderer` instead opens its context itself, when it is built, trying in turn the
backend ``MUJOCO_GL`` names now (``osmesa``, ``egl`` or ``glfw``), then ``osmesa``, then ``egl``,
so that it works headless whatever imported MuJoCo first. The first that gives a GL context and a
MuJoCo render context wins; when none does, the error says why each one failed. PyOpenGL (which
the OSMesa and EGL contexts use) fixes its platform at its first import in a process, so only one
of ``osmesa`` and ``egl`` can work in a process once either has been loaded.

Rendering only reads the simulation: it writes render-only fields of the model (the offscreen
framebuffer size, the free camera's field of view), never the state. On a software rasteriser
(OSMesa, or EGL on Mesa's llvmpipe) the offscreen buffer is not multisampled, which halves the
time per frame.
"""

from __future__ import annotations

import ctypes.util
import importlib
import math
import os
import sys
import weakref
from dataclasses import dataclass, field

import mujoco
import numpy as np

from uavnav_mj.core import names
from uavnav_mj.core.config import EnvConfig
from uavnav_mj.sim.controller import yaw_from_quat


@dataclass
class Overlay:
    """What is drawn on top of the scene (world frame, m)."""

    trail: list[tuple[float, float]] = field(default_factory=list)
    ring_origin: tuple[float, float] | None = None
    ring_points: np.ndarray | None = None
    """(k, 2) returns of the ring that hit something"""
    ring_active: np.ndarray | None = None
    """(k,) bool: the return is inside the filter's activation distance"""
    circles: list[tuple[tuple[float, float], float]] = field(default_factory=list)
    """the filter's obstacle circles: (centre, radius including d_safe)"""


@dataclass
class Hud:
    """Text over the frame, drawn after the 3D scene (pixels, white on a translucent black box)."""

    line: str = ""
    """the heads-up line, top left"""
    banner: str | None = None
    """large text across the frame, a quarter of the way from the edge away from the UAV (the
    outcome, at the end of an episode)"""
    banner_rgba: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.6)
    legend: bool = True
    """draw the legend (bottom left) of what the frame shows"""


# The palette: no two things share a hue. The obstacle colours are the scene's materials
# (uavnav_mj.sim.scene), so the MuJoCo scene and the legend agree.
STATIC_RGBA = (0.32, 0.32, 0.36, 1.0)
"""static cylinders: dark grey"""
MOVING_RGBA = (0.15, 0.42, 0.92, 1.0)
"""moving cylinders: blue"""
TARGET_RGBA = (0.92, 0.08, 0.82, 1.0)
"""the target: magenta"""
UAV_RGBA = (1.0, 0.82, 0.0, 1.0)
"""the top-view UAV marker: yellow disc with a black rim and a black heading line"""
UAV_RIM_RGBA = (0.0, 0.0, 0.0, 1.0)
TRAIL_RGBA = (0.05, 0.6, 0.2, 1.0)
"""the UAV's path: green"""
RAY_RGBA = (0.45, 0.45, 0.45, 0.6)
ACTIVE_RAY_RGBA = (0.95, 0.15, 0.1, 0.9)
CIRCLE_RGBA = (1.0, 0.55, 0.0, 0.35)
FLOOR_RGBA = (0.85, 0.87, 0.82, 1.0)
OUTCOME_RGBA = {
    "success": (0.05, 0.55, 0.15, 0.85),
    "collision": (0.8, 0.05, 0.05, 0.85),
    "out_of_bounds": (0.8, 0.4, 0.0, 0.85),
    "timeout": (0.35, 0.35, 0.35, 0.85),
}
"""the banner's background for each episode outcome"""
TRAIL_PX, RAY_PX, ACTIVE_RAY_PX = 3.0, 1.0, 2.0
TRAIL_STEP = 0.003
"""a trail for :func:`extend_trail` keeps a point once the UAV has moved this fraction of the
arena size (0.3 m in a 100 m dense world, ~1.5 px in the top view)"""
UAV_MARKER = 0.015
"""the top-view UAV marker's radius, as a fraction of the arena size (1.5 m in a 100 m world,
~6.7 px at 640 x 480), and at least :data:`UAV_MARKER_MIN_PX` pixels"""
UAV_MARKER_MIN_PX = 4.0
TEXT_MIN_SIZE = (320, 240)
"""frames smaller than this (width, height) get no text (a :class:`Hud` is ignored)"""
TOP_VIEW_MARGIN = 1.08
"""the top view shows this many arena sizes vertically (a thin border around the arena)"""

GL_BACKENDS = ("osmesa", "egl")
"""the offscreen backends tried, in this order, after the one ``MUJOCO_GL`` names"""
_KNOWN_BACKENDS = {"osmesa": "osmesa", "egl": "egl", "glfw": "glfw", "glx": "glfw"}
_GL_FAILURES: dict[str, str] = {}
"""backend -> why its GL context could not be made in this process (such a backend is not retried)"""


class _Unavailable(RuntimeError):
    """A backend ruled out by a check of ours (the message is the whole cause)."""


class GLBackendError(RuntimeError):
    """No GL backend could start; ``causes`` maps each backend tried to why it failed."""

    def __init__(self, message: str, causes: dict[str, str]) -> None:
        super().__init__(message)
        self.causes = dict(causes)


def extend_trail(trail: list[tuple[float, float]], point: tuple[float, float], step: float) -> None:
    """Append ``point`` to ``trail`` in place, thinned: the last point always follows the UAV; it
    is kept (and a new last point started) when ``point`` is ``step`` m or more from the last
    kept point, so kept points lie just under ``step`` apart."""
    if len(trail) >= 2:
        kept = trail[-2]
        if (point[0] - kept[0]) ** 2 + (point[1] - kept[1]) ** 2 < step * step:
            trail[-1] = point
            return
    trail.append(point)


# ------------------------------------------------------------------------------ GL backends
def backend_order() -> tuple[str, ...]:
    """The backends :class:`SceneRenderer` tries: the one ``MUJOCO_GL`` names (if it is one of
    osmesa, egl, glfw/glx), then :data:`GL_BACKENDS`."""
    first = _KNOWN_BACKENDS.get(os.environ.get("MUJOCO_GL", "").strip().lower())
    return tuple(dict.fromkeys([b for b in (first, *GL_BACKENDS) if b]))


def _pyopengl_platform() -> str | None:
    """The platform PyOpenGL loaded in this process ('osmesa', 'linux' for GLX/EGL, ...), or None."""
    platform = getattr(sys.modules.get("OpenGL.platform"), "PLATFORM", None)
    if platform is None:
        return None
    name = type(platform).__name__
    return {"OSMesaPlatform": "osmesa", "LinuxPlatform": "linux"}.get(name, name)


_PACKAGES = {"OSMesa": "libosmesa6", "EGL": "libegl1"}


def _library_present(lib: str) -> bool:
    """Whether the shared library ``lib`` (e.g. "OSMesa") can be found or loaded."""
    if ctypes.util.find_library(lib):
        return True
    try:
        ctypes.CDLL(f"lib{lib}.so")
    except OSError:
        return False
    return True


def _context_class(name: str) -> type:
    """``mujoco.<name>.GLContext``, imported with PyOpenGL set up for it, with its ``__del__``
    disabled (:class:`SceneRenderer` frees it, before the interpreter tears modules down)."""
    if name in ("osmesa", "egl"):
        lib = {"osmesa": "OSMesa", "egl": "EGL"}[name]
        if not _library_present(lib):
            # checked before PyOpenGL loads: its OSMesa platform loads without the library (and
            # then fixes the process to OSMesa), which would rule out EGL for nothing
            raise _Unavailable(f"lib{lib}.so not found (Debian/Ubuntu: apt-get install {_PACKAGES[lib]})")
        loaded = _pyopengl_platform()
        needed = "osmesa" if name == "osmesa" else "linux"
        if loaded is not None and loaded != needed:
            raise _Unavailable(
                f"PyOpenGL is already loaded in this process for its {loaded!r} platform, and {name} needs "
                f"{needed!r} (PyOpenGL reads PYOPENGL_PLATFORM once, at its first import: set MUJOCO_GL={name} "
                "before anything imports OpenGL)"
            )
        if loaded is None:
            os.environ["PYOPENGL_PLATFORM"] = name
    module = importlib.import_module(f"mujoco.{name}")
    cls = module.GLContext
    return type(f"_Owned{cls.__name__}", (cls,), {"__del__": lambda self: None})


def _describe_failure(exc: BaseException) -> str:
    """The cause of a backend's failure, in one line."""
    text = " ".join(str(exc).split()).rstrip(".") or type(exc).__name__
    return text if isinstance(exc, _Unavailable) else f"{type(exc).__name__}: {text}"


def _software_gl(backend: str) -> bool:
    """Whether the current GL context rasterises on the CPU: always for OSMesa; for EGL when the
    driver says so (Mesa's llvmpipe, softpipe or swrast)."""
    if backend == "osmesa":
        return True
    if backend != "egl":
        return False
    from OpenGL import GL

    name = (GL.glGetString(GL.GL_RENDERER) or b"").decode(errors="replace").lower()
    return any(k in name for k in ("llvmpipe", "softpipe", "swrast", "software"))


def _release(gl, con) -> None:
    """Free a MuJoCo render context and then its GL context (also run at interpreter exit)."""
    if con is not None:
        if gl is not None:
            with gl.as_current():
                con.free()
        else:
            con.free()
    if gl is not None:
        gl.free()


def _open_context(model: mujoco.MjModel, width: int, height: int, font_scale: int,
                  backends: tuple[str, ...]) -> tuple[object, mujoco.MjrContext, str]:
    """A current GL context and a MuJoCo render context on the first backend of ``backends`` that
    works; raises :class:`GLBackendError` naming each backend tried and why it failed."""
    causes: dict[str, str] = {}
    for name in backends:
        if name not in ("osmesa", "egl", "glfw"):
            causes[name] = "not a backend (expected osmesa, egl or glfw)"
            continue
        if name in _GL_FAILURES:
            causes[name] = _GL_FAILURES[name]
            continue
        gl = con = None
        try:
            try:
                if name == "glfw" and sys.platform.startswith("linux") and not (
                        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
                    raise _Unavailable("no display (DISPLAY and WAYLAND_DISPLAY are unset)")
                gl = _context_class(name)(width, height)
                gl.make_current()
                if name == "glfw":
                    import glfw

                    # GLFW only warns when it cannot make a window; MuJoCo would then abort the
                    # process on the missing context
                    if not glfw.get_current_context():
                        raise _Unavailable("GLFW could not create a window (see its warnings)")
            except Exception as exc:  # the backend itself cannot work in this process: not retried
                _GL_FAILURES[name] = _describe_failure(exc)
                raise
            quality = model.vis.quality
            samples = int(quality.offsamples)
            if _software_gl(name):
                # multisampling doubles a software rasteriser's time per frame (llvmpipe at 640 x 480:
                # ~30 -> ~15 ms of CPU); MjrContext reads this render-only field once, when it is made
                quality.offsamples = 0
            try:
                con = mujoco.MjrContext(model, font_scale)
            finally:
                quality.offsamples = samples
            mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, con)
            if con.currentBuffer != mujoco.mjtFramebuffer.mjFB_OFFSCREEN:
                raise _Unavailable("the offscreen framebuffer is not available")
            return gl, con, name
        except Exception as exc:  # a backend that fails is reported with its cause, the next one is tried
            try:
                _release(gl, con)
            except Exception:  # the context is half made; the failure to report is the first one
                pass
            causes[name] = _GL_FAILURES.get(name) or _describe_failure(exc)
    raise GLBackendError(
        f"no offscreen GL backend could start (MUJOCO_GL={os.environ.get('MUJOCO_GL')!r}; tried "
        f"{', '.join(backends)}): " + "; ".join(f"{k}: {v}" for k, v in causes.items())
        + ". Headless Linux needs libOSMesa (apt-get install libosmesa6) or a working EGL driver.",
        causes,
    )


def _font_scale(width: int, height: int) -> int:
    """MuJoCo's font scale for a frame: 100 (18 px text) at 640 x 480, in steps of 50 from 50 to 300."""
    s = 100.0 * min(width / 640.0, height / 480.0)
    return int(min(300, max(50, 50 * math.floor(s / 50.0))))


# ------------------------------------------------------------------------------ renderer
class SceneRenderer:
    """Top-down or chase-camera RGB frames of one compiled scene. Call ``close()`` when done.

    ``backend``: None tries :func:`backend_order`; a name (``"osmesa"``, ``"egl"``, ``"glfw"``)
    tries only that one. ``self.backend`` is the backend in use."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int, backend: str | None = None) -> None:
        if int(width) <= 0 or int(height) <= 0:
            raise ValueError(f"width and height must be > 0, got {width!r} x {height!r}")
        width, height = int(width), int(height)
        # the offscreen framebuffer must hold the frame (the scene's default is 1280 x 960);
        # MjrContext sizes it from these render-only fields
        vis = model.vis.global_
        vis.offwidth, vis.offheight = max(int(vis.offwidth), width), max(int(vis.offheight), height)
        backends = (backend,) if backend is not None else backend_order()
        self._gl, self._con, self.backend = _open_context(model, width, height, _font_scale(width, height), backends)
        self._finalizer = weakref.finalize(self, _release, self._gl, self._con)
        self.width, self.height = width, height
        self._model = model
        self._scene = mujoco.MjvScene(model, maxgeom=4000)
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._rgb = np.empty((height, width, 3), np.uint8)
        self._quad_body = model.body(names.QUAD_BODY).id
        self._target_mocap = int(model.body_mocapid[model.body(names.TARGET_BODY).id])
        self._uav_row = 0.5 * height
        # MuJoCo's own rangefinder rays (every sensor, hit or not) would hide the overlay's ring
        self._option = mujoco.MjvOption()
        self._option.flags[mujoco.mjtVisFlag.mjVIS_RANGEFINDER] = 0
        self._legend_colours = self._material_colours(model)
        self._legend_cache: tuple | None = None

    @staticmethod
    def _material_colours(model: mujoco.MjModel) -> dict[str, tuple[float, ...]]:
        out = {}
        for label, mat, fallback in (("static obstacle", "static_obstacle", STATIC_RGBA),
                                     ("moving obstacle", "dynamic_obstacle", MOVING_RGBA)):
            mid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_MATERIAL, mat)
            out[label] = tuple(float(v) for v in model.mat_rgba[mid]) if mid >= 0 else fallback
        return out

    def _camera(self, data: mujoco.MjData, camera: str, cfg: EnvConfig, left_px: int = 0,
                top_px: int = 0) -> mujoco.MjvCamera:
        """``left_px``, ``top_px``: in the top view, move the arena right and down (as far as the
        frame's margins allow) so that this many pixels on the left and at the top stay clear of
        it (for the legend and the heads-up line)."""
        w, h = cfg.world.width, cfg.world.height
        cam = mujoco.MjvCamera()
        if camera == "top":
            # orthographic, straight down on the arena, the whole arena in view
            cam.type = mujoco.mjtCamera.mjCAMERA_FREE
            cam.orthographic = 1
            mpp = self._metres_per_px(cfg)
            mx, my = 0.5 * (self.width - w / mpp), 0.5 * (self.height - h / mpp)  # margins of the centred arena
            sx, sy = max(0.0, min(left_px - mx, mx - 4.0)), max(0.0, min(top_px - my, my - 4.0))
            cam.lookat[:] = (w / 2 - sx * mpp, h / 2 + sy * mpp, 0.0)
            # the UAV's height in the frame, in pixels from the bottom (to keep the banner off it)
            self._uav_row = 0.5 * self.height + (float(data.xpos[self._quad_body][1]) - cam.lookat[1]) / mpp
            cam.distance = 2.0 * max(w, h)
            cam.elevation, cam.azimuth = -90.0, 90.0
            # a free camera takes its field of view from the model; for an orthographic one it
            # is the visible height in m (a render-only field: physics never reads it)
            self._model.vis.global_.fovy = TOP_VIEW_MARGIN * max(w, h)
        elif camera == "chase":
            self._uav_row = 0.5 * self.height  # the camera looks at the UAV
            # behind and above the quadrotor, looking along its heading: a free camera on the body's
            # position (a tracking camera follows the subtree's centre of mass, which MuJoCo has not
            # computed yet in a freshly reset episode)
            yaw = np.degrees(yaw_from_quat(*data.xquat[self._quad_body].tolist()))
            cam.type = mujoco.mjtCamera.mjCAMERA_FREE
            cam.lookat[:] = data.xpos[self._quad_body]
            cam.distance, cam.elevation, cam.azimuth = 8.0, -25.0, yaw
            self._model.vis.global_.fovy = 60.0
        else:
            raise ValueError(f"camera={camera!r} must be 'top' or 'chase'")
        return cam

    def render(self, data: mujoco.MjData, camera: str, cfg: EnvConfig, overlay: Overlay | None = None,
               hud: Hud | None = None) -> np.ndarray:
        """One (height, width, 3) uint8 frame. The top view always marks the UAV (a disc with a
        heading line) and the target, a few pixels wide whatever the arena size."""
        if self._con is None:
            raise RuntimeError("render() called after close()")
        scn = self._scene
        text = hud is not None and self.width >= TEXT_MIN_SIZE[0] and self.height >= TEXT_MIN_SIZE[1]
        legend = self._legend_entries(overlay, camera) if text and hud.legend else []
        left = self._legend_size(legend)[0] + 2 * self._legend_metrics()[0] if legend else 0
        line = self.wrap(hud.line) if text and hud.line else ""
        top = 11 + (line.count("\n") + 1) * (self._con.charHeight + 5) - 5 if line else 0  # mjr_overlay's box
        cam = self._camera(data, camera, cfg, left, top)
        mujoco.mjv_updateScene(self._model, data, self._option, None, cam, mujoco.mjtCatBit.mjCAT_ALL, scn)
        self._lights(scn, camera)
        w, h = cfg.world.width, cfg.world.height
        self._add(scn, mujoco.mjtGeom.mjGEOM_PLANE, (w / 2, h / 2, 0.0), (w / 2, h / 2, 1.0), FLOOR_RGBA)
        t = 0.004 * max(w, h)
        for pos, size in (((w / 2, 0.0, 0.02), (w / 2, t, 0.01)), ((w / 2, h, 0.02), (w / 2, t, 0.01)),
                          ((0.0, h / 2, 0.02), (t, h / 2, 0.01)), ((w, h / 2, 0.02), (t, h / 2, 0.01))):
            self._add(scn, mujoco.mjtGeom.mjGEOM_BOX, pos, size, (0.1, 0.1, 0.1, 1.0))
        if overlay is not None:
            self._overlay(scn, overlay, cfg, camera)
        if camera == "top":
            self._markers(scn, data, cfg)
        self._gl.make_current()
        patch = self._legend_patch(legend) if legend else None  # before the frame: it draws in the buffer
        mujoco.mjr_render(self._rect, scn, self._con)
        if text:
            self._hud(line, hud)
        mujoco.mjr_readPixels(self._rgb, None, self._rect, self._con)
        frame = self._rgb[::-1].copy()  # OpenGL's rows run bottom to top
        if patch is not None:
            on_black, keep, row, col = patch
            region = frame[row:row + on_black.shape[0], col:col + on_black.shape[1]]
            region[:] = np.clip(on_black + keep * region + 0.5, 0, 255).astype(np.uint8)
        return frame

    def _lights(self, scn: mujoco.MjvScene, camera: str) -> None:
        """Even lighting in the scene copy (the model and data are not touched). A world-fixed
        light is placed from the model, since ``data`` holds its pose only once the simulation has
        run MuJoCo's camera-and-light stage (a freshly reset episode may not have); the top view
        gets no specular highlight (it paints the middle of the arena) and no saturation (the sun
        and the headlight both shine straight down)."""
        m = self._model
        top = camera == "top"
        for i in range(scn.nlight):
            light = scn.lights[i]
            if light.headlight:
                light.ambient[:] = 0.3 if top else 0.2
                light.diffuse[:] = 0.0 if top else 0.35
                light.specular[:] = 0.0 if top else 0.1
                continue
            lid = int(light.id)
            if 0 <= lid < m.nlight and m.light_bodyid[lid] == 0:
                light.pos[:] = m.light_pos[lid]
                light.dir[:] = m.light_dir[lid]
            light.diffuse[:] = 0.6 if top else 0.5
            light.specular[:] = 0.0 if top else 0.1

    # -- the 3D overlay ---------------------------------------------------------------------------
    def _metres_per_px(self, cfg: EnvConfig) -> float:
        return TOP_VIEW_MARGIN * max(cfg.world.width, cfg.world.height) / self.height

    def _overlay(self, scn: mujoco.MjvScene, ov: Overlay, cfg: EnvConfig, camera: str) -> None:
        # The trail and the rays are GL lines (widths in pixels): a line costs the software
        # rasteriser almost nothing, where a capsule is a tessellated mesh (400 trail capsules
        # took OSMesa from ~50 to ~6 frames/s). Build the trail with extend_trail so that the
        # whole flight stays drawn at a bounded cost.
        z = cfg.altitude
        for a, b in zip(ov.trail[:-1], ov.trail[1:]):
            self._line(scn, (a[0], a[1], z), (b[0], b[1], z), TRAIL_PX, TRAIL_RGBA)
        if ov.ring_origin is not None and ov.ring_points is not None:
            o = (ov.ring_origin[0], ov.ring_origin[1], z)
            active = ov.ring_active if ov.ring_active is not None else np.zeros(len(ov.ring_points), bool)
            for q, act in zip(ov.ring_points, active):
                self._line(scn, o, (q[0], q[1], z), ACTIVE_RAY_PX if act else RAY_PX,
                           ACTIVE_RAY_RGBA if act else RAY_RGBA)
        # filled discs: ~2.5 px wide at least in the top view of any arena
        width = 0.0025 * max(cfg.world.width, cfg.world.height) if camera == "top" else 0.04
        for (cx, cy), rad in ov.circles:
            self._add(scn, mujoco.mjtGeom.mjGEOM_CYLINDER, (cx, cy, z - 0.05), (max(rad, width), 0.02, 0.0),
                      CIRCLE_RGBA)

    def _markers(self, scn: mujoco.MjvScene, data: mujoco.MjData, cfg: EnvConfig) -> None:
        """Top view: the target (a dot in its translucent success disc) and the UAV (a disc with a
        rim and a heading line), above every obstacle and at least a few pixels wide."""
        px = self._metres_per_px(cfg)
        size = max(cfg.world.width, cfg.world.height)
        z = cfg.world.obstacle_half_height + 1.0
        cyl = mujoco.mjtGeom.mjGEOM_CYLINDER
        tx, ty = (float(v) for v in data.mocap_pos[self._target_mocap][:2])
        dot = max(0.4 * UAV_MARKER * size, UAV_MARKER_MIN_PX * px)
        if cfg.world.success_radius > dot:
            self._add(scn, cyl, (tx, ty, z), (cfg.world.success_radius, 0.02, 0.0), (*TARGET_RGBA[:3], 0.3))
        self._add(scn, cyl, (tx, ty, z + 0.1), (dot, 0.02, 0.0), TARGET_RGBA)
        r = max(UAV_MARKER * size, UAV_MARKER_MIN_PX * px)
        x, y = (float(v) for v in data.xpos[self._quad_body][:2])
        yaw = yaw_from_quat(*data.xquat[self._quad_body].tolist())
        rim = max(1.5 * px, 0.25 * r)
        self._add(scn, cyl, (x, y, z + 0.5), (r + rim, 0.02, 0.0), UAV_RIM_RGBA)
        self._add(scn, cyl, (x, y, z + 0.6), (r, 0.02, 0.0), UAV_RGBA)
        tip = (x + 2.2 * r * math.cos(yaw), y + 2.2 * r * math.sin(yaw), z + 0.7)
        self._line(scn, (x, y, z + 0.7), tip, max(2.0, self.height / 200.0), UAV_RIM_RGBA)

    @staticmethod
    def _line(scn: mujoco.MjvScene, a, b, width_px: float, rgba) -> None:
        if scn.ngeom >= scn.maxgeom:
            return
        g = scn.geoms[scn.ngeom]
        mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_LINE, np.zeros(3), np.zeros(3), np.eye(3).ravel(),
                            np.asarray(rgba, np.float32))
        mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_LINE, width_px, np.asarray(a, float), np.asarray(b, float))
        scn.ngeom += 1

    @staticmethod
    def _add(scn: mujoco.MjvScene, kind: int, pos, size, rgba) -> None:
        if scn.ngeom >= scn.maxgeom:
            return
        mujoco.mjv_initGeom(scn.geoms[scn.ngeom], kind, np.asarray(size, float), np.asarray(pos, float),
                            np.eye(3).ravel(), np.asarray(rgba, np.float32))
        scn.ngeom += 1

    # -- the 2D text ------------------------------------------------------------------------------
    def _text_width(self, text: str, big: bool = False) -> int:
        widths = self._con.charWidthBig if big else self._con.charWidth
        return int(sum(widths[min(ord(c), 126)] for c in text))

    def _hud(self, line: str, hud: Hud) -> None:
        con, normal = self._con, mujoco.mjtFont.mjFONT_NORMAL
        if line:
            mujoco.mjr_overlay(normal, mujoco.mjtGridPos.mjGRID_TOPLEFT, self._rect, line, "", con)
        if hud.banner:
            big = mujoco.mjtFont.mjFONT_BIG
            tw, th = self._text_width(hud.banner, big=True), con.charHeightBig
            bw, bh = min(self.width, tw + 2 * th), min(self.height, int(1.6 * th))
            # a quarter of the way down or up the frame, whichever is farther from the UAV
            y = 0.75 * self.height if self._uav_row < 0.5 * self.height else 0.25 * self.height
            rect = mujoco.MjrRect((self.width - bw) // 2, int(y - bh / 2), bw, bh)
            mujoco.mjr_label(rect, big, hud.banner, *hud.banner_rgba, 1.0, 1.0, 1.0, con)

    def wrap(self, line: str, sep: str = " | ") -> str:
        """``line`` broken at ``sep`` into lines that fit the frame's width (in this renderer's font)."""
        room = self.width - 20  # mjr_overlay's padding
        out: list[str] = []
        for part in line.split(sep):
            if out and self._text_width(out[-1] + sep + part) <= room:
                out[-1] += sep + part
            else:
                out.append(part)
        return "\n".join(out)

    def _legend_entries(self, overlay: Overlay | None, camera: str) -> list[tuple[str, tuple[float, ...], str]]:
        """(label, colour, swatch kind) of what a frame shows; none where the legend would not fit
        in 40 % of the frame's width and 70 % of its height."""
        entries = [(label, rgba, "box") for label, rgba in self._legend_colours.items()]
        entries.append(("target", TARGET_RGBA, "box"))
        if camera == "top":
            entries.append(("UAV, heading", UAV_RGBA, "uav"))
        if overlay is not None:
            if overlay.trail:
                entries.append(("trail", TRAIL_RGBA, "line"))
            if overlay.ring_points is not None and len(overlay.ring_points):
                entries.append(("LiDAR return", RAY_RGBA, "line"))
                if overlay.ring_active is not None:
                    entries.append(("return < d_act", ACTIVE_RAY_RGBA, "line"))
            if overlay.circles:
                entries.append(("filter circle", CIRCLE_RGBA, "box"))
        w, h = self._legend_size(entries)
        return entries if w <= 0.4 * self.width and h <= 0.7 * self.height else []

    def _legend_metrics(self) -> tuple[int, int, int]:
        """(padding, row height, swatch size) in pixels."""
        ch = self._con.charHeight
        pad = max(2, ch // 4)
        return pad, ch + pad, max(6, int(0.75 * ch))

    def _legend_size(self, entries) -> tuple[int, int]:
        pad, row, sw = self._legend_metrics()
        return 3 * pad + sw + max(self._text_width(e[0]) for e in entries), 2 * pad + row * len(entries)

    def _legend_patch(self, entries) -> tuple[np.ndarray, np.ndarray, int, int]:
        """The legend, drawn once for a set of entries and kept as (its colour over black, the
        fraction of the background it lets through, top row, left column in the frame): GL text
        costs the software rasteriser ~3 ms a frame; blending the kept patch in costs ~0.1 ms."""
        key = tuple((label, kind) for label, _, kind in entries)
        if self._legend_cache is not None and self._legend_cache[0] == key:
            return self._legend_cache[1]
        pad = self._legend_metrics()[0]
        w, h = self._legend_size(entries)
        rect = mujoco.MjrRect(pad, pad, w, h)
        shots = []
        for bg in (0.0, 1.0):  # on black and on white: the difference is what shows through
            mujoco.mjr_rectangle(rect, bg, bg, bg, 1.0)
            self._legend(entries)
            buf = np.empty((h, w, 3), np.uint8)
            mujoco.mjr_readPixels(buf, None, rect, self._con)
            shots.append(buf[::-1].astype(np.float32))
        keep = np.clip((shots[1] - shots[0]) / 255.0, 0.0, 1.0)
        patch = (shots[0], keep, self.height - pad - h, pad)
        self._legend_cache = (key, patch)
        return patch

    def _legend(self, entries: list[tuple[str, tuple[float, ...], str]]) -> None:
        """The legend, bottom left: a swatch and a label for each entry on a translucent black box."""
        con = self._con
        pad, row, sw = self._legend_metrics()
        box_w, box_h = self._legend_size(entries)
        left, bottom = pad, pad
        mujoco.mjr_rectangle(mujoco.MjrRect(left, bottom, box_w, box_h), 0.0, 0.0, 0.0, 0.5)
        for i, (label, rgba, kind) in enumerate(entries):
            y = bottom + box_h - pad - (i + 1) * row
            sx, sy = left + pad, y + (row - sw) // 2
            if kind == "line":
                thick = max(2, sw // 4)
                mujoco.mjr_rectangle(mujoco.MjrRect(sx, sy + (sw - thick) // 2, sw, thick), *rgba[:3], 1.0)
            elif kind == "uav":
                mujoco.mjr_rectangle(mujoco.MjrRect(sx, sy, sw, sw), *UAV_RIM_RGBA)
                inner = max(1, sw // 5)
                mujoco.mjr_rectangle(mujoco.MjrRect(sx + inner, sy + inner, sw - 2 * inner, sw - 2 * inner), *rgba)
            else:
                # a translucent colour as it looks over the floor
                a = rgba[3]
                mixed = (a * c + (1.0 - a) * f for c, f in zip(rgba[:3], FLOOR_RGBA[:3]))
                mujoco.mjr_rectangle(mujoco.MjrRect(sx, sy, sw, sw), *mixed, 1.0)
            text_rect = mujoco.MjrRect(sx + sw + pad, y, self._text_width(label), row)
            mujoco.mjr_label(text_rect, mujoco.mjtFont.mjFONT_NORMAL, label, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, con)

    def close(self) -> None:
        if self._con is not None:
            self._finalizer()
            self._gl = self._con = None


def probe(backend: str) -> None:
    """Render one small frame with only ``backend``; raises ``RuntimeError`` naming why it cannot."""
    m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom size=".1"/></worldbody></mujoco>')
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    gl, con, _ = _open_context(m, 32, 32, 50, (backend,))
    try:
        scn, cam = mujoco.MjvScene(m, maxgeom=10), mujoco.MjvCamera()
        mujoco.mjv_defaultFreeCamera(m, cam)
        mujoco.mjv_updateScene(m, d, mujoco.MjvOption(), None, cam, mujoco.mjtCatBit.mjCAT_ALL, scn)
        mujoco.mjr_render(mujoco.MjrRect(0, 0, 32, 32), scn, con)
        rgb = np.zeros((32, 32, 3), np.uint8)
        mujoco.mjr_readPixels(rgb, None, mujoco.MjrRect(0, 0, 32, 32), con)
        if rgb.max() == rgb.min():
            raise RuntimeError(f"{backend}: the probe frame came back blank (one colour, {rgb[0, 0].tolist()})")
    finally:
        _release(gl, con)
