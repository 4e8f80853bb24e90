"""Offscreen rendering (headless: ``MUJOCO_GL=egl`` by default, ``osmesa`` where set).

The physics has no ground geom (a tilted LiDAR ray must never see the ground), so the renderer
adds a floor plane and the arena outline to the scene for the eye only.
"""

from __future__ import annotations

import mujoco
import numpy as np

from uavnav_mj import names
from uavnav_mj.config import EnvConfig
from uavnav_mj.controller import yaw_from_quat


class SceneRenderer:
    """Top-down or chase-camera RGB frames of one compiled scene. Call ``close()`` when done."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int) -> None:
        try:
            self._renderer = mujoco.Renderer(model, height=height, width=width, max_geom=4000)
        except Exception as exc:  # the GL backend failed to start
            import os

            raise RuntimeError(
                f"could not start an offscreen renderer with MUJOCO_GL={os.environ.get('MUJOCO_GL')!r}: "
                f"{exc}. Install libosmesa6 and set MUJOCO_GL=osmesa, or use MUJOCO_GL=egl."
            ) from exc
        self._model = model
        self._quad_body = model.body(names.QUAD_BODY).id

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

    def render(self, data: mujoco.MjData, camera: str, cfg: EnvConfig) -> np.ndarray:
        r = self._renderer
        r.update_scene(data, camera=self._camera(data, camera, cfg))
        scn = r.scene
        w, h = cfg.world.width, cfg.world.height
        self._add(scn, mujoco.mjtGeom.mjGEOM_PLANE, (w / 2, h / 2, 0.0), (w / 2, h / 2, 1.0),
                  (0.85, 0.87, 0.82, 1.0))
        t = 0.004 * max(w, h)
        for pos, size in (((w / 2, 0.0, 0.02), (w / 2, t, 0.01)), ((w / 2, h, 0.02), (w / 2, t, 0.01)),
                          ((0.0, h / 2, 0.02), (t, h / 2, 0.01)), ((w, h / 2, 0.02), (t, h / 2, 0.01))):
            self._add(scn, mujoco.mjtGeom.mjGEOM_BOX, pos, size, (0.1, 0.1, 0.1, 1.0))
        return r.render()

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
