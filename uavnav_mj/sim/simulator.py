"""The physics of one world: a MuJoCo quadrotor at fixed altitude among cylinders, and its LiDAR.

:class:`Simulator` owns the model and the data for its whole life (a new obstacle layout is
written into the existing ``MjModel``, see :meth:`Simulator.load`), runs the low-level controller
and the obstacle and target motion every physics step, stops at the first terminal event, and
senses once per call of :meth:`Simulator.sense`. It knows nothing of actions, rewards or filters:
that is the task's job (``uavnav_mj.task.env``).

Terminal events (``Simulator.event``, checked before every physics step and after the last):
``"collision"`` (a contact of the UAV's collision sphere with a cylinder, or a crash:
|z - altitude| > crash_altitude_error, then ``crash`` is set), ``"out_of_bounds"`` (the UAV left
the arena) and ``"success"`` (the UAV within ``success_radius`` of the target).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from uavnav_mj.core import names
from uavnav_mj.core.config import FAN_ANGLES, RING_ANGLES, EnvConfig
from uavnav_mj.sim import fastloop
from uavnav_mj.sim.controller import QuadrotorParams, VelocityController, yaw_from_quat
from uavnav_mj.sim.scene import Scene
from uavnav_mj.worlds.layout import Layout, StartTarget
from uavnav_mj.worlds.motion import ObstacleMotion, TargetMotion

_SENSOR_OFF = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)

LAYOUT_FIELDS = ("body_pos", "geom_pos", "geom_sameframe", "geom_size", "geom_rbound", "geom_aabb", "bvh_aabb",
                 "bvh_nodeid", "light_poscom0")
"""The ``MjModel`` arrays that depend on the obstacle layout: :meth:`Simulator.load` copies them
from the compiled layout into the model it keeps (a test checks every other array is unchanged)."""


def _as_index(ids: list[int]) -> slice | np.ndarray:
    """A slice where the ids are contiguous (a cheaper gather), else an index array."""
    if ids == list(range(ids[0], ids[0] + len(ids))):
        return slice(ids[0], ids[0] + len(ids))
    return np.array(ids, dtype=int)


@dataclass(frozen=True)
class _Bindings:
    """Addresses into one ``MjModel``/``MjData`` pair, and views of the data (rebuilt after a copy)."""

    qpos_uav: np.ndarray
    qvel_uav: np.ndarray
    ctrl_rotors: np.ndarray
    dyn_qpos: np.ndarray  # (n, 2) qpos addresses of the moving cylinders' x and y slides
    dyn_qvel: np.ndarray  # (n, 2) their dof addresses
    dyn_ctrl: np.ndarray  # (n, 2) their velocity servos
    dyn_body: np.ndarray  # (n,) their body ids
    target_mocap: int
    ray_sensors: slice | np.ndarray  # fan rays first, then ring rays: one gather per sensing
    ray_sites: slice | np.ndarray


def _bind(m: mujoco.MjModel, d: mujoco.MjData, ndyn: int) -> _Bindings:
    free = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
    if len(free) != 1:
        raise RuntimeError(f"expected exactly one free joint in the scene, found {len(free)}")
    qadr, vadr = int(m.jnt_qposadr[free[0]]), int(m.jnt_dofadr[free[0]])
    acts = [m.actuator(n).id for n in names.ROTOR_ACTUATORS]
    if acts != list(range(acts[0], acts[0] + 4)):
        raise RuntimeError(f"rotor actuators are not contiguous: {acts}")
    joints = [[m.joint(j.format(i)).id for j in (names.DYNAMIC_JOINT_X, names.DYNAMIC_JOINT_Y)] for i in range(ndyn)]
    sensors = [m.sensor(names.QUAD_PREFIX + names.FAN_SENSOR.format(i)).adr[0] for i in range(len(FAN_ANGLES))]
    sensors += [m.sensor(names.QUAD_PREFIX + names.RING_SENSOR.format(i)).adr[0] for i in range(len(RING_ANGLES))]
    sites = [m.site(names.QUAD_PREFIX + names.FAN_SITE.format(i)).id for i in range(len(FAN_ANGLES))]
    sites += [m.site(names.QUAD_PREFIX + names.RING_SITE.format(i)).id for i in range(len(RING_ANGLES))]
    return _Bindings(
        qpos_uav=d.qpos[qadr:qadr + 7], qvel_uav=d.qvel[vadr:vadr + 6], ctrl_rotors=d.ctrl[acts[0]:acts[0] + 4],
        dyn_qpos=np.array([[m.jnt_qposadr[j] for j in js] for js in joints], dtype=int).reshape(ndyn, 2),
        dyn_qvel=np.array([[m.jnt_dofadr[j] for j in js] for js in joints], dtype=int).reshape(ndyn, 2),
        dyn_ctrl=np.array([[m.actuator(a.format(i)).id for a in (names.DYNAMIC_ACTUATOR_X, names.DYNAMIC_ACTUATOR_Y)]
                           for i in range(ndyn)], dtype=int).reshape(ndyn, 2),
        dyn_body=np.array([m.body(names.DYNAMIC_OBSTACLE_BODY.format(i)).id for i in range(ndyn)], dtype=int),
        target_mocap=int(m.body_mocapid[m.body(names.TARGET_BODY).id]),
        ray_sensors=_as_index(sensors), ray_sites=_as_index(sites),
    )


def quadrotor_params(m: mujoco.MjModel) -> QuadrotorParams:
    """The quadrotor's mass, inertia, rotor geometry and limits, read off the compiled model."""
    body = m.body(names.QUAD_BODY).id
    acts = [m.actuator(n).id for n in names.ROTOR_ACTUATORS]
    return QuadrotorParams(
        mass=float(m.body_subtreemass[m.body_parentid[body]]),
        inertia=tuple(float(v) for v in m.body_inertia[body]),
        rotor_xy=tuple((float(m.site(s).pos[0]), float(m.site(s).pos[1])) for s in names.ROTOR_SITES),
        yaw_coef=tuple(float(m.actuator_gear[a, 5]) for a in acts),
        thrust_max=float(m.actuator_ctrlrange[acts[0], 1]),
        gravity=float(-m.opt.gravity[2]),
    )


def horizontal_ranges(ranges: np.ndarray, xmat: np.ndarray, r_cap: float) -> tuple[np.ndarray, np.ndarray]:
    """Rangefinder slant ranges (k,) along their sites' z axes (site_xmat (k, 9)) as horizontal
    ranges, r_cap where nothing is hit, and the world azimuth of each ray (with the body tilted it
    differs from yaw + the ray's body angle)."""
    ez = xmat[:, 8]  # the world z component of a ray's direction
    horiz = ranges * np.sqrt(np.maximum(0.0, 1.0 - ez * ez))
    # no hit reads -1, and the sensor clamps slant ranges at its cutoff r_cap: both are no return
    horiz[(ranges < 0) | (ranges >= r_cap)] = r_cap
    return horiz, np.arctan2(xmat[:, 5], xmat[:, 2])


class Simulator:
    """The physics of one world configuration (``EnvConfig``), one model for its whole life.

    Args:
      config: the environment configuration (world, dt, altitude, controller gains, LiDAR cap, ...).
      track_clearance: compute the ground-truth clearance (UAV sphere to the nearest cylinder
        surface) after every physics step; ``min_clearance`` is the minimum since ``reset``.
    """

    def __init__(self, config: EnvConfig, *, track_clearance: bool = False) -> None:
        self.config = config
        self.track_clearance = bool(track_clearance)
        self.substep_callback = None
        """Optional ``callable()`` run after every physics step (video recording)."""
        self._scene: Scene | None = Scene(config)
        self.model: mujoco.MjModel = self._scene.spec.compile()
        self.model.opt.disableflags |= _SENSOR_OFF  # the rangefinders run in sense() only
        self.data = mujoco.MjData(self.model)
        self._b = _bind(self.model, self.data, self.config.world.dynamic_count)
        self.controller = VelocityController(quadrotor_params(self.model), config.gains)
        self.compiled = fastloop.AVAILABLE
        """Run the substeps compiled (``uavnav_mj.sim.fastloop``); False: the reference loop only."""
        self._law = self.controller.law_constants()
        self._chunks = fastloop.Chunks(config, self._b.target_mocap)
        self.layout: Layout | None = None
        self.obstacle_motion: ObstacleMotion | None = None
        self.target_motion: TargetMotion | None = None
        self._target_xy = (0.0, 0.0)
        self._step_count = 0
        self.event: str | None = None
        self.crash = False
        self.min_clearance = math.inf
        self._fan = self._fan_azimuth = self._ring = self._ring_azimuth = np.zeros(0)
        self._yaw = 0.0

    # ------------------------------------------------------------------ copy and pickle
    def __getstate__(self) -> dict[str, Any]:
        # MjSpec cannot be pickled and views of the data would come back as copies: both are rebuilt
        state = self.__dict__.copy()
        state["_scene"] = None
        del state["_b"]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._b = _bind(self.model, self.data, self.config.world.dynamic_count)

    # ------------------------------------------------------------------ episode start
    def load(self, layout: Layout) -> None:
        """Write ``layout``'s obstacles into the model: the layout-dependent fields (``LAYOUT_FIELDS``)
        of a freshly compiled model are copied into this one, so ``model`` and ``data`` keep their
        identity and the physics and LiDAR equal a fresh compile's."""
        if layout is self.layout:
            return
        if self._scene is None:  # after unpickling
            self._scene = Scene(self.config)
        fresh = self._scene.compile(layout)
        for name in LAYOUT_FIELDS:
            getattr(self.model, name)[...] = getattr(fresh, name)
        self.model.stat.meansize = fresh.stat.meansize  # visual scale only
        self.layout = layout

    def reset(self, layout: Layout, start: StartTarget, target_rng: np.random.Generator) -> None:
        """Start an episode: the layout, the UAV at rest at the start, hover thrust, obstacle and
        target motion, then one sensing pass."""
        cfg, world = self.config, self.config.world
        self.load(layout)
        m, d, b = self.model, self.data, self._b
        mujoco.mj_resetData(m, d)
        b.qpos_uav[:3] = (start.start_xy[0], start.start_xy[1], cfg.altitude)
        b.qpos_uav[3:] = (math.cos(start.start_yaw / 2), 0.0, 0.0, math.sin(start.start_yaw / 2))
        tick = 1.0 / cfg.tick_hz
        self.obstacle_motion = ObstacleMotion(layout.dynamic_vel, layout.dynamic_r, layout.static_xy,
                                              layout.static_r,
                                              world.obstacle_region if layout.dynamic_region is None
                                              else layout.dynamic_region, tick)
        self._set_dynamic_velocity(self.obstacle_motion.vel)
        self._chunks.load(layout.static_xy, layout.static_r, b.dyn_qpos, m.body_pos[b.dyn_body, :2], layout.dynamic_r)
        self.target_motion = TargetMotion(start.target_xy, start.target_vel, world.target_region,
                                          world.target_turn_prob, world.target_clearance, tick, target_rng)
        d.mocap_pos[b.target_mocap] = (start.target_xy[0], start.target_xy[1], cfg.altitude)
        self._target_xy = (float(start.target_xy[0]), float(start.target_xy[1]))
        self._step_count = 0
        self.event, self.crash, self.min_clearance = None, False, math.inf
        if self.track_clearance:
            self._update_clearance()
        b.ctrl_rotors[:] = self.controller.hover_thrust / 4
        self.sense()

    def _set_dynamic_velocity(self, vel: np.ndarray) -> None:
        # An elastic reflection is an impulse: the velocity changes at once, and the velocity
        # servo then holds the new value (no other force acts along the slide joints).
        d, b = self.data, self._b
        d.qvel[b.dyn_qvel] = vel
        d.ctrl[b.dyn_ctrl] = vel

    # ------------------------------------------------------------------ physics
    def fly(self, vx: float, vy: float, yaw: float, nsteps: int | None = None) -> str | None:
        """Run ``nsteps`` physics steps (default: one decision period) tracking the setpoint (vx, vy),
        yaw and the altitude; stops at the first terminal event and returns ``event``; no sensing.
        Chunks between world ticks run compiled (``uavnav_mj.sim.fastloop``) unless ``compiled`` is off or
        a ``substep_callback`` is set; where that stops early, the reference loop (:meth:`_steps`)
        goes on from the same state: both give the same episode bit for bit."""
        cfg = self.config
        tick_sub, dt = cfg.tick_substeps, cfg.dt
        end = self._step_count + (cfg.substeps if nsteps is None else int(nsteps))
        omotion, target = self.obstacle_motion, self.target_motion
        fast = self.compiled and self.substep_callback is None
        while self._step_count < end:
            n = self._step_count
            if n % tick_sub == 0:
                self._tick(n * dt)
            stop = min(end, (n // tick_sub + 1) * tick_sub)
            if fast:
                # chunks span the ticks at which nothing is due (a moving target's position aside)
                while stop < end and not (omotion.due(stop * dt) or (target.moving and target.due(stop * dt))):
                    stop = min(end, stop + tick_sub)
                b = self._b
                done, self._target_xy, clearance = self._chunks.run(
                    self.model, self.data, (b.qpos_uav, b.qvel_uav, b.ctrl_rotors), self._law, (vx, vy, yaw), n, stop,
                    self._target_xy, self.min_clearance, target, self.track_clearance)
                self._step_count = n + done
                if self.track_clearance:
                    self.min_clearance = clearance
                if done == stop - n:
                    continue
                n = self._step_count  # stopped early: the reference loop goes on, to the next tick
                if done and n % tick_sub == 0:
                    self._tick(n * dt)  # as the compiled loop did it: only the target's position
                stop = min(end, (n // tick_sub + 1) * tick_sub)
            if self._steps(vx, vy, yaw, stop):
                return self.event
        # mj_step finds the contacts of the state it starts from, so the last step's are those of the
        # state before it, which no loop has read (the loops read them before the next step); those of
        # the state after it are the sensing pass's
        if target.moving:
            self._move_target(self._step_count * dt)
        if self.data.ncon:
            self.event = "collision"
        else:
            self._check(*self._b.qpos_uav[:3].tolist())
        return self.event

    def _tick(self, t: float) -> None:
        omotion, target = self.obstacle_motion, self.target_motion
        if omotion.due(t) and omotion.update(t, self.dynamic_xy()):
            self._set_dynamic_velocity(omotion.vel)
            target.next_event = t
        if target.moving:
            if target.due(t):
                target.update(t, *self.obstacles())
            self._move_target(t)

    def _move_target(self, t: float) -> None:
        xt, yt = self.target_motion.position(t)
        self.data.mocap_pos[self._b.target_mocap, :2] = (xt, yt)
        self._target_xy = (xt, yt)

    def _check(self, x: float, y: float, z: float) -> bool:
        """Set ``event`` if the UAV at (x, y, z) is out of the arena, crashed or at the target."""
        cfg, world = self.config, self.config.world
        xt, yt = self._target_xy
        if not (0.0 <= x <= world.width and 0.0 <= y <= world.height):
            self.event = "out_of_bounds"
        elif abs(z - cfg.altitude) > cfg.crash_altitude_error:
            self.event, self.crash = "collision", True
        elif (x - xt) ** 2 + (y - yt) ** 2 <= world.success_radius**2:
            self.event = "success"
        return self.event is not None

    def _steps(self, vx: float, vy: float, yaw: float, stop: int) -> bool:
        """The reference loop: physics steps up to step ``stop`` (no world tick falls inside), the
        terminal checks before each; True if the episode ended."""
        m, d, b = self.model, self.data, self._b
        qpos, qvel, ctrl = b.qpos_uav, b.qvel_uav, b.ctrl_rotors
        thrusts, z_ref, callback = self.controller.thrusts, self.config.altitude, self.substep_callback
        for n in range(self._step_count, stop):
            p = qpos.tolist()
            if d.ncon:
                self.event = "collision"
                return True
            if self._check(p[0], p[1], p[2]):
                return True
            ctrl[0], ctrl[1], ctrl[2], ctrl[3] = thrusts(p, qvel.tolist(), vx, vy, yaw, z_ref)
            mujoco.mj_step(m, d)
            self._step_count = n + 1
            if self.track_clearance:
                self._update_clearance()
            if callback is not None:
                callback()
        return False

    def _update_clearance(self) -> None:
        # cylinders are vertical and span every altitude the UAV can reach: the clearance is the
        # horizontal centre distance minus both radii
        q = self._b.qpos_uav
        xy, r, _ = self.obstacles()
        if len(r):
            gap = np.hypot(xy[:, 0] - q[0], xy[:, 1] - q[1]) - r - self.config.r_uav
            self.min_clearance = min(self.min_clearance, float(gap.min()))

    def sense(self) -> None:
        """Kinematics, contacts and the rangefinders for the current state; a contact sets ``event``."""
        m, d, b = self.model, self.data, self._b
        m.opt.disableflags &= ~_SENSOR_OFF
        mujoco.mj_kinematics(m, d)
        mujoco.mj_sensorPos(m, d)
        m.opt.disableflags |= _SENSOR_OFF
        if self.event is None:
            mujoco.mj_collision(m, d)
            if d.ncon:
                self.event = "collision"
        nfan = len(FAN_ANGLES)
        horiz, azimuth = horizontal_ranges(d.sensordata[b.ray_sensors], d.site_xmat[b.ray_sites], self.config.r_cap)
        self._fan, self._fan_azimuth = horiz[:nfan], azimuth[:nfan]
        self._ring, self._ring_azimuth = horiz[nfan:], azimuth[nfan:]
        self._yaw = yaw_from_quat(*b.qpos_uav[3:7].tolist())

    def set_velocity(self, vx: float, vy: float) -> None:
        """Give the UAV a horizontal velocity (m/s), e.g. a flying start right after ``reset``."""
        self._b.qvel_uav[0], self._b.qvel_uav[1] = vx, vy

    def set_pose(self, position: tuple[float, float, float], quaternion: tuple[float, float, float, float]) -> None:
        """Place the UAV (x, y, z and attitude w, x, y, z) and sense again (for sensor tests)."""
        self._b.qpos_uav[:3] = position
        self._b.qpos_uav[3:] = quaternion
        self.sense()

    # ------------------------------------------------------------------ read-only state
    def dynamic_xy(self) -> np.ndarray:
        """Current centres of the moving cylinders, (n, 2), m."""
        return self.model.body_pos[self._b.dyn_body, :2] + self.data.qpos[self._b.dyn_qpos]

    def dynamic_joint_velocities(self) -> np.ndarray:
        """The moving cylinders' slide-joint velocities in the physics, (n, 2), m/s."""
        return self.data.qvel[self._b.dyn_qvel]

    def obstacles(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ground truth: (centres (n, 2), radii (n,), velocities (n, 2)), static ones first."""
        lay = self.layout
        xy = np.concatenate([lay.static_xy, self.dynamic_xy()])
        vel = np.concatenate([np.zeros_like(lay.static_xy), self.obstacle_motion.vel])
        return xy, lay.all_r, vel

    step_count = property(lambda self: self._step_count, doc="Physics steps since reset.")
    time = property(lambda self: self._step_count * self.config.dt, doc="Mission time, s.")
    position = property(lambda self: np.array(self._b.qpos_uav[:3]), doc="The UAV's position (x, y, z), m.")
    velocity = property(lambda self: np.array(self._b.qvel_uav[:2]), doc="The UAV's velocity (vx, vy), m/s.")
    quaternion = property(lambda self: np.array(self._b.qpos_uav[3:7]), doc="The UAV's attitude (w, x, y, z).")
    yaw = property(lambda self: self._yaw, doc="The UAV's yaw at the latest sensing, rad.")
    rotor_thrusts = property(lambda self: np.array(self._b.ctrl_rotors), doc="Rotor thrusts of the last step, N.")
    target = property(lambda self: np.array(self._target_xy), doc="The target's position (x, y) now, m.")
    fan_ranges = property(lambda self: self._fan.copy(), doc="Latest fan ranges (9,), m, rays at FAN_ANGLES.")
    ring_ranges = property(lambda self: self._ring.copy(), doc="Latest ring ranges (24,), m, rays at RING_ANGLES.")
    ring_azimuths = property(lambda self: self._ring_azimuth.copy(),
                             doc="World-frame azimuth of each ring ray at the latest sensing, rad.")
    fan_azimuths = property(lambda self: self._fan_azimuth.copy(),
                            doc="World-frame azimuth of each fan ray at the latest sensing, rad.")


__all__ = ["LAYOUT_FIELDS", "Simulator"]
