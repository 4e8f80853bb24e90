"""Scene composition with ``dm_control.mjcf``: arena, obstacles, target, quadrotor and its LiDAR.

``Scene.compile`` gives the model of one obstacle layout; the simulator (``uavnav_mj.sim.simulator``)
copies its layout-dependent fields into the one model it keeps, and sets the state.

Collision filtering: the UAV's collision sphere has ``contype=1, conaffinity=0`` and every
obstacle ``contype=0, conaffinity=1``, so the only pairs MuJoCo ever checks are UAV-vs-obstacle
(obstacles never collide with each other; their motion is kinematic, see ``uavnav_mj.worlds.motion``).

There is no ground geom in the physics: the flight is at a fixed altitude, a loss of altitude is
detected from the state, and a tilted LiDAR ray must never report the ground. The renderer draws
a floor for the eye only. Cylinders reach from ``-obstacle_half_height`` to
``+obstacle_half_height`` so that a tilted ray still meets them.
"""

from __future__ import annotations

import math
import os
from functools import lru_cache

import mujoco
import numpy as np

from uavnav_mj.core import names
from uavnav_mj.core.config import FAN_ANGLES, RING_ANGLES, EnvConfig
from uavnav_mj.core.paths import asset_path
from uavnav_mj.sim.render import MOVING_RGBA, STATIC_RGBA, TARGET_RGBA
from uavnav_mj.worlds.layout import Layout

# dm_control.mjcf imports dm_control's renderer, which reads MUJOCO_GL: with egl or osmesa it loads
# that GL library (and raises where it is missing), and it fixes PyOpenGL's platform for the whole
# process; unset, it tries GLFW, which warns headless. Composing a scene needs no rendering, so
# import it with dm_control's rendering off and put MUJOCO_GL back: the physics never depends on a
# GL library, and uavnav_mj.sim.render (which reads MUJOCO_GL when it opens a context) is free to pick.
_MUJOCO_GL = os.environ.get("MUJOCO_GL")
os.environ["MUJOCO_GL"] = "disable"
try:
    from dm_control import mjcf
finally:
    if _MUJOCO_GL is None:
        os.environ.pop("MUJOCO_GL", None)
    else:
        os.environ["MUJOCO_GL"] = _MUJOCO_GL

DYNAMIC_MASS = 1000.0  # kg; the obstacles' motion is prescribed, the mass only scales the servo
DYNAMIC_KV = 1.0e4  # N s / m velocity servo gain (kv dt / m = 0.1: stable with explicit Euler)


@lru_cache(maxsize=1)
def _quadrotor_xml() -> str:
    return asset_path("quadrotor.xml").read_text()


def build_mjcf(cfg: EnvConfig, layout: Layout) -> mjcf.RootElement:
    """Compose the scene for one obstacle layout; returns the mjcf root (not compiled)."""
    world = cfg.world
    root = mjcf.RootElement(model=f"uavnav_{world.name}")
    root.option.timestep = cfg.dt
    root.option.integrator = "Euler"
    root.visual.quality.shadowsize = 0
    root.visual.map.znear = 0.01
    root.visual.map.zfar = 4.0 * max(world.width, world.height)
    getattr(root.visual, "global").offwidth = 1280
    getattr(root.visual, "global").offheight = 960
    root.statistic.center = (world.width / 2, world.height / 2, 0.0)
    root.statistic.extent = max(world.width, world.height)

    root.asset.add("material", name="static_obstacle", rgba=STATIC_RGBA)
    root.asset.add("material", name="dynamic_obstacle", rgba=MOVING_RGBA)
    root.worldbody.add("light", name="sun", directional=True, castshadow=False,
                       pos=(world.width / 2, world.height / 2, 100.0), dir=(0.0, 0.0, -1.0))

    hh = world.obstacle_half_height
    for i, (xy, r) in enumerate(zip(layout.static_xy, layout.static_r)):
        root.worldbody.add("geom", name=names.STATIC_OBSTACLE_GEOM.format(i), type="cylinder",
                           size=(float(r), hh), pos=(float(xy[0]), float(xy[1]), 0.0),
                           contype=0, conaffinity=1, material="static_obstacle")
    for i, (xy, r) in enumerate(zip(layout.dynamic_xy, layout.dynamic_r)):
        body = root.worldbody.add("body", name=names.DYNAMIC_OBSTACLE_BODY.format(i),
                                  pos=(float(xy[0]), float(xy[1]), 0.0))
        body.add("inertial", pos=(0, 0, 0), mass=DYNAMIC_MASS, diaginertia=(1.0, 1.0, 1.0))
        body.add("joint", name=names.DYNAMIC_JOINT_X.format(i), type="slide", axis=(1, 0, 0))
        body.add("joint", name=names.DYNAMIC_JOINT_Y.format(i), type="slide", axis=(0, 1, 0))
        body.add("geom", name=names.DYNAMIC_OBSTACLE_GEOM.format(i), type="cylinder",
                 size=(float(r), hh), contype=0, conaffinity=1, density=0,
                 material="dynamic_obstacle")
        for jname, aname in ((names.DYNAMIC_JOINT_X, names.DYNAMIC_ACTUATOR_X),
                             (names.DYNAMIC_JOINT_Y, names.DYNAMIC_ACTUATOR_Y)):
            root.actuator.add("velocity", name=aname.format(i), joint=jname.format(i),
                              kv=DYNAMIC_KV, ctrllimited=False, forcelimited=False)

    target = root.worldbody.add("body", name=names.TARGET_BODY, mocap=True,
                                pos=(world.width / 2, world.height / 2, cfg.altitude))
    target.add("site", name=names.TARGET_SITE, type="sphere",
               size=(max(0.5, 0.25 * world.success_radius),), rgba=(*TARGET_RGBA[:3], 0.8))

    quad = mjcf.from_xml_string(_quadrotor_xml(), escape_separators=True)
    body = quad.find("body", names.QUAD_BODY.removeprefix(names.QUAD_PREFIX))
    for i, ang in enumerate(FAN_ANGLES):
        _add_ray(quad, body, names.FAN_SITE.format(i), names.FAN_SENSOR.format(i), ang, cfg.r_cap)
    for i, ang in enumerate(RING_ANGLES):
        _add_ray(quad, body, names.RING_SITE.format(i), names.RING_SENSOR.format(i), ang, cfg.r_cap)
    # mjcf allows a free joint only on a top-level body: move it onto the attachment frame, which
    # then carries the quadrotor body welded to it (same pose, no extra degrees of freedom).
    freejoint = quad.find("joint", names.QUAD_FREEJOINT.removeprefix(names.QUAD_PREFIX))
    freejoint.remove()
    frame = root.worldbody.attach(quad)
    frame.pos = (world.width / 2, world.height / 2, cfg.altitude)
    frame.add("freejoint", name=names.QUAD_FREEJOINT.removeprefix(names.QUAD_PREFIX))
    return root


def _add_ray(quad: mjcf.RootElement, body: mjcf.Element, site: str, sensor: str, angle: float,
             r_cap: float) -> None:
    # A rangefinder measures along its site's +z axis.
    body.add("site", name=site, pos=(0, 0, 0), size=(0.005,), group=4,
             zaxis=(math.cos(angle), math.sin(angle), 0.0))
    quad.sensor.add("rangefinder", name=sensor, site=site, cutoff=r_cap)


class Scene:
    """The composed scene of one configuration, compiled cheaply for each obstacle layout.

    ``dm_control.mjcf`` composes the structure once (it is the slow part, ~20 ms); a new layout
    then only writes the obstacles' positions and radii into a ``mujoco.MjSpec`` and compiles it
    (~1 ms), so re-sampling the layout every training episode costs little.
    """

    def __init__(self, cfg: EnvConfig) -> None:
        w = cfg.world
        n_s, n_d = w.static_count, w.dynamic_count
        placeholder = Layout(
            static_xy=np.zeros((n_s, 2)), static_r=np.ones(n_s),
            dynamic_xy=np.zeros((n_d, 2)), dynamic_r=np.ones(n_d),
            dynamic_vel=np.zeros((n_d, 2)),
        )
        self.config = cfg
        self.spec = mujoco.MjSpec.from_string(build_mjcf(cfg, placeholder).to_xml_string())
        self._static = [self.spec.geom(names.STATIC_OBSTACLE_GEOM.format(i)) for i in range(n_s)]
        self._dyn_body = [self.spec.body(names.DYNAMIC_OBSTACLE_BODY.format(i)) for i in range(n_d)]
        self._dyn_geom = [self.spec.geom(names.DYNAMIC_OBSTACLE_GEOM.format(i)) for i in range(n_d)]

    def compile(self, layout: Layout) -> mujoco.MjModel:
        """A model with ``layout``'s obstacles (counts must match the world)."""
        if len(layout.static_r) != len(self._static) or len(layout.dynamic_r) != len(self._dyn_body):
            raise ValueError(
                f"layout has {len(layout.static_r)} static and {len(layout.dynamic_r)} dynamic "
                f"obstacles; the scene of world {self.config.world.name!r} has "
                f"{len(self._static)} and {len(self._dyn_body)}"
            )
        hh = self.config.world.obstacle_half_height
        for g, xy, r in zip(self._static, layout.static_xy, layout.static_r):
            g.pos = [float(xy[0]), float(xy[1]), 0.0]
            g.size = [float(r), hh, 0.0]
        for b, g, xy, r in zip(self._dyn_body, self._dyn_geom, layout.dynamic_xy, layout.dynamic_r):
            b.pos = [float(xy[0]), float(xy[1]), 0.0]
            g.size = [float(r), hh, 0.0]
        return self.spec.compile()

