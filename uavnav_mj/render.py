"""Offscreen rendering (headless: ``MUJOCO_GL=egl`` by default, ``osmesa`` where set).

The physics has no ground geom (a tilted LiDAR ray must never see the ground), so the renderer
adds a floor plane and the arena outline to the scene for the eye only, and optionally an
:class:`Overlay` (trail, LiDAR ring, the filter's obstacle circles, the target).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from uavnav_mj import names
from uavnav_mj.config import EnvConfig
from uavnav_mj.controller import yaw_from_quat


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
    target: tuple[float, float] | None = None


TRAIL_RGBA = (0.1, 0.35, 0.9, 1.0)
RAY_RGBA = (0.45, 0.45, 0.45, 0.6)
ACTIVE_RAY_RGBA = (0.95, 0.15, 0.1, 0.9)
CIRCLE_RGBA = (1.0, 0.55, 0.0, 0.35)
TARGET_RGBA = (0.1, 0.75, 0.2, 1.0)
TRAIL_PX, RAY_PX, ACTIVE_RAY_PX = 3.0, 1.0, 2.0
TRAIL_STEP = 0.003
"""a trail for :func:`extend_trail` keeps a point once the UAV has moved this fraction of the
arena size (0.3 m in a 100 m dense world, ~1.5 px in the top view)"""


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


class SceneRenderer:
    """Top-down or chase-camera RGB frames of one compiled scene. Call ``close()`` when done."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int) -> None:
        # the offscreen framebuffer must hold the frame (the scene's default is 1280 x 960)
        vis = model.vis.global_
        vis.offwidth, vis.offheight = max(int(vis.offwidth), int(width)), max(int(vis.offheight), int(height))
        try:
            self._renderer = mujoco.Renderer(model, height=height, width=width, max_geom=4000)
        except Exception as exc:  # the GL backend failed to start
            import os

            raise RuntimeError(
                f"could not start an offscreen renderer with MUJOCO_GL={os.environ.get('MUJOCO_GL')!r}: "
                f"{exc}. Install libosmesa6 and set MUJOCO_GL=osmesa, or use MUJOCO_GL=egl, before MuJoCo is "
                "first imported (it reads MUJOCO_GL at import; importing uavnav_mj first picks one for you)."
            ) from exc
        self._model = model
        self._quad_body = model.body(names.QUAD_BODY).id
        # MuJoCo's own rangefinder rays (every sensor, hit or not) would hide the overlay's ring
        self._option = mujoco.MjvOption()
        self._option.flags[mujoco.mjtVisFlag.mjVIS_RANGEFINDER] = 0

    def _camera(self, data: mujoco.MjData, camera: str, cfg: EnvConfig) -> mujoco.MjvCamera:
        w, h = cfg.world.width, cfg.world.height
        cam = mujoco.MjvCamera()
        if camera == "top":
            # orthographic, straight down on the arena centre, the whole arena in view
            cam.type = mujoco.mjtCamera.mjCAMERA_FREE
            cam.orthographic = 1
            cam.lookat[:] = (w / 2, h / 2, 0.0)
            cam.distance = 2.0 * max(w, h)
            cam.elevation, cam.azimuth = -90.0, 90.0
            # a free camera takes its field of view from the model; for an orthographic one it
            # is the visible height in m (a render-only field: physics never reads it)
            self._model.vis.global_.fovy = 1.08 * max(w, h)
        else:
            # behind and above the quadrotor, looking along its heading
            yaw = np.degrees(yaw_from_quat(*data.xquat[self._quad_body].tolist()))
            cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
            cam.trackbodyid = self._quad_body
            cam.distance, cam.elevation, cam.azimuth = 8.0, -25.0, yaw
            self._model.vis.global_.fovy = 60.0
        return cam

    def render(self, data: mujoco.MjData, camera: str, cfg: EnvConfig, overlay: Overlay | None = None) -> np.ndarray:
        r = self._renderer
        r.update_scene(data, camera=self._camera(data, camera, cfg), scene_option=self._option)
        scn = r.scene
        w, h = cfg.world.width, cfg.world.height
        self._add(scn, mujoco.mjtGeom.mjGEOM_PLANE, (w / 2, h / 2, 0.0), (w / 2, h / 2, 1.0),
                  (0.85, 0.87, 0.82, 1.0))
        t = 0.004 * max(w, h)
        for pos, size in (((w / 2, 0.0, 0.02), (w / 2, t, 0.01)), ((w / 2, h, 0.02), (w / 2, t, 0.01)),
                          ((0.0, h / 2, 0.02), (t, h / 2, 0.01)), ((w, h / 2, 0.02), (t, h / 2, 0.01))):
            self._add(scn, mujoco.mjtGeom.mjGEOM_BOX, pos, size, (0.1, 0.1, 0.1, 1.0))
        if overlay is not None:
            self._overlay(scn, overlay, cfg, camera)
        return r.render()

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
        # filled discs and the target sphere: ~2.5 px wide at least in the top view of any arena
        width = 0.0025 * max(cfg.world.width, cfg.world.height) if camera == "top" else 0.04
        for (cx, cy), rad in ov.circles:
            self._add(scn, mujoco.mjtGeom.mjGEOM_CYLINDER, (cx, cy, z - 0.05), (max(rad, width), 0.02, 0.0),
                      CIRCLE_RGBA)
        if ov.target is not None:
            rad = 4 * width if camera == "top" else 0.4
            self._add(scn, mujoco.mjtGeom.mjGEOM_SPHERE, (ov.target[0], ov.target[1], z), (rad, rad, rad),
                      TARGET_RGBA)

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

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
