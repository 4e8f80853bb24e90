"""Gymnasium environment: a MuJoCo quadrotor navigating among cylinders at fixed altitude."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from uavnav_mj import names
from uavnav_mj.config import WORLDS, BaselineReward, EnvConfig, PBRSReward, WorldConfig
from uavnav_mj.controller import QuadrotorParams, VelocityController, yaw_from_quat
from uavnav_mj.filters import FilterInput, VelocityFilter
from uavnav_mj.layout import Layout, sample_layout, sample_start_target
from uavnav_mj.motion import ObstacleMotion, TargetMotion
from uavnav_mj.observation import OBS_HIGH, OBS_LOW, observation, target_geometry
from uavnav_mj.rewards import RewardState, baseline_terms, pbrs_terms, potential_terms
from uavnav_mj.scene import FAN_ANGLES, RING_ANGLES, Scene

_SENSOR_OFF = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
_TWO_PI = 2.0 * math.pi
OUTCOMES = ("success", "collision", "out_of_bounds", "timeout")


def _as_index(ids: list[int]) -> slice | np.ndarray:
    """A slice where the ids are contiguous (a cheaper gather), else an index array."""
    if ids == list(range(ids[0], ids[0] + len(ids))):
        return slice(ids[0], ids[0] + len(ids))
    return np.array(ids, dtype=int)


def _wrap(a: float) -> float:
    return (a + math.pi) % _TWO_PI - math.pi


class UavNavEnv(gym.Env):
    """Quadrotor navigation to a target among static and moving cylinders (MuJoCo physics).

    **Dynamics.** A 1.2 kg X quadrotor (``assets/quadrotor.xml``) flies at ``altitude`` under a
    low-level controller (``uavnav_mj.controller``) that runs every physics step (``dt``) and
    tracks the velocity setpoint v* and the commanded heading theta_A. Obstacles are vertical
    cylinders, static ones and ones moving on slide joints (``uavnav_mj.motion``). LiDAR comes from
    MuJoCo rangefinders on the quadrotor body: a 9-ray forward fan (policy) and a 24-ray ring
    (safety filter), evaluated once per decision and projected onto the horizontal plane.

    **Action** (2,) in [-1, 1], rate semantics, per decision of period dt_d = 1 / decision_hz:
    ``v_A <- clip(v_A + a[0] a_max dt_d, 0, v_max)``, ``theta_A <- wrap(theta_A + a[1] omega_max
    dt_d)``, ``v_des = v_A (cos theta_A, sin theta_A)``. Out-of-range actions are clipped; a wrong
    shape or a non-finite entry raises ``ValueError``. With a ``velocity_filter``, v* = filter(v_des)
    is applied and (v_A, theta_A) re-synchronised to v* (theta_A kept when |v*| < 1e-3 m/s).

    **Observation** (18,) float32, see ``uavnav_mj.observation`` for the table and bounds.

    **Reward** ``"pbrs"`` (default, the paper's) or ``"baseline"`` (heuristic); every term is in
    ``info["reward_*"]`` and the reward is their sum. See ``uavnav_mj.rewards``.

    **Episode end.** Terminated on success (|p_A - p_T| <= success_radius), collision (a contact of
    the UAV's collision sphere with an obstacle, or a crash: |z - altitude| > crash_altitude_error),
    or out of bounds (checked every physics step). Truncated when the mission time reaches
    ``world.mission_time``. ``info``: ``outcome`` ("running" until the end, then one of
    ``OUTCOMES``), ``is_success``, ``mission_time`` (s), ``decisions``, ``crash``, ``v_des``,
    ``v_star``, ``target``, and every reward term.

    Args:
      world: a world name from ``uavnav_mj.config.WORLDS`` or a ``WorldConfig``.
      decision_hz: decisions per second (1 for training, 10 for deployment).
      reward: "pbrs", "baseline", or a ``PBRSReward`` / ``BaselineReward``.
      velocity_filter: optional ``VelocityFilter`` that replaces v_des.
      render_mode: None or "rgb_array". render_size: (width, height) px. camera: "top" or "chase".
      track_clearance: compute the ground-truth clearance (UAV sphere to the nearest cylinder
        surface) at every physics step; ``info["min_clearance"]`` is the episode's minimum so far.
      **overrides: any other ``EnvConfig`` field (dt, v_max, a_max, omega_max, r_cap, ...).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        world: str | WorldConfig = "Train",
        *,
        decision_hz: float = 1.0,
        reward: str | PBRSReward | BaselineReward = "pbrs",
        velocity_filter: VelocityFilter | None = None,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (640, 480),
        camera: str = "top",
        track_clearance: bool = False,
        **overrides: Any,
    ) -> None:
        if isinstance(world, str):
            if world not in WORLDS:
                raise ValueError(f"world={world!r} is not one of {sorted(WORLDS)}")
            world = WORLDS[world]
        if isinstance(reward, str):
            rewards = {"pbrs": PBRSReward(), "pbrs-exact": PBRSReward(gamma=0.99), "baseline": BaselineReward()}
            if reward not in rewards:
                raise ValueError(f"reward={reward!r} must be one of {sorted(rewards)} (or a reward config)")
            reward = rewards[reward]
        unknown = set(overrides) - {f.name for f in dataclasses.fields(EnvConfig)}
        if unknown:
            raise ValueError(f"unknown EnvConfig fields {sorted(unknown)}")
        self.config = EnvConfig(world=world, decision_hz=decision_hz, reward=reward, **overrides)
        if velocity_filter is not None and not isinstance(velocity_filter, VelocityFilter):
            raise ValueError(f"velocity_filter={velocity_filter!r} must have reset() and __call__(FilterInput)")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r} must be None or 'rgb_array'")
        if camera not in ("top", "chase"):
            raise ValueError(f"camera={camera!r} must be 'top' or 'chase'")
        if len(render_size) != 2 or min(render_size) <= 0:
            raise ValueError(f"render_size={render_size!r} must be (width, height) > 0")
        self.velocity_filter = velocity_filter
        self.track_clearance = bool(track_clearance)
        self.substep_callback = None
        """Optional ``callable(env)`` run after every physics step (video recording)."""
        self.render_mode = render_mode
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self.camera = camera
        self.observation_space = gym.spaces.Box(OBS_LOW, OBS_HIGH, dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.model: mujoco.MjModel | None = None
        self.data: mujoco.MjData | None = None
        self.layout: Layout | None = None
        self._renderer = None
        self._scene: Scene | None = None
        self._fixed_layout = (
            sample_layout(world, np.random.default_rng(world.fixed_layout_seed))
            if world.fixed_layout_seed is not None else None
        )

    # ------------------------------------------------------------------ model and state
    def _load(self, layout: Layout) -> None:
        """Compile the scene for ``layout`` and cache element ids (a new layout is a new model)."""
        cfg = self.config
        if self.model is not None and layout is self.layout:
            return
        if self._scene is None:
            self._scene = Scene(cfg)
        m = self._scene.compile(layout)
        d = mujoco.MjData(m)
        self.model, self.data, self.layout = m, d, layout
        free = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
        if len(free) != 1:
            raise RuntimeError(f"expected exactly one free joint in the scene, found {len(free)}")
        qadr, vadr = int(m.jnt_qposadr[free[0]]), int(m.jnt_dofadr[free[0]])
        self._qpos_uav = d.qpos[qadr:qadr + 7]
        self._qvel_uav = d.qvel[vadr:vadr + 6]
        acts = [m.actuator(n).id for n in names.ROTOR_ACTUATORS]
        if acts != list(range(acts[0], acts[0] + 4)):
            raise RuntimeError(f"rotor actuators are not contiguous: {acts}")
        self._ctrl_rotors = d.ctrl[acts[0]:acts[0] + 4]
        body = m.body(names.QUAD_BODY).id
        params = QuadrotorParams(
            mass=float(m.body_subtreemass[m.body_parentid[body]]),
            inertia=tuple(float(v) for v in m.body_inertia[body]),
            rotor_xy=tuple((float(m.site(s).pos[0]), float(m.site(s).pos[1])) for s in names.ROTOR_SITES),
            yaw_coef=tuple(float(m.actuator_gear[a, 5]) for a in acts),
            thrust_max=float(m.actuator_ctrlrange[acts[0], 1]),
            gravity=float(-m.opt.gravity[2]),
        )
        self.controller = VelocityController(params, cfg.gains)
        self._thrusts = self.controller.thrusts
        ndyn = len(layout.dynamic_r)
        jx = [m.joint(names.DYNAMIC_JOINT_X.format(i)).id for i in range(ndyn)]
        jy = [m.joint(names.DYNAMIC_JOINT_Y.format(i)).id for i in range(ndyn)]
        self._dyn_qx = np.array([m.jnt_qposadr[j] for j in jx], dtype=int)
        self._dyn_qy = np.array([m.jnt_qposadr[j] for j in jy], dtype=int)
        self._dyn_vx = np.array([m.jnt_dofadr[j] for j in jx], dtype=int)
        self._dyn_vy = np.array([m.jnt_dofadr[j] for j in jy], dtype=int)
        self._dyn_ax = np.array([m.actuator(names.DYNAMIC_ACTUATOR_X.format(i)).id for i in range(ndyn)], dtype=int)
        self._dyn_ay = np.array([m.actuator(names.DYNAMIC_ACTUATOR_Y.format(i)).id for i in range(ndyn)], dtype=int)
        self._dyn_body0 = np.array([m.body(names.DYNAMIC_OBSTACLE_BODY.format(i)).pos[:2]
                                    for i in range(ndyn)]).reshape(ndyn, 2)
        self._target_mocap = int(m.body_mocapid[m.body(names.TARGET_BODY).id])
        # fan rays first, then ring rays: one gather per decision
        sensors = [m.sensor(names.QUAD_PREFIX + names.FAN_SENSOR.format(i)).adr[0] for i in range(len(FAN_ANGLES))]
        sensors += [m.sensor(names.QUAD_PREFIX + names.RING_SENSOR.format(i)).adr[0]
                    for i in range(len(RING_ANGLES))]
        sites = [m.site(names.QUAD_PREFIX + names.FAN_SITE.format(i)).id for i in range(len(FAN_ANGLES))]
        sites += [m.site(names.QUAD_PREFIX + names.RING_SITE.format(i)).id for i in range(len(RING_ANGLES))]
        self._ray_sensors = _as_index(sensors)
        self._ray_sites = _as_index(sites)
        m.opt.disableflags |= _SENSOR_OFF
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def dynamic_xy(self) -> np.ndarray:
        """Current centres of the moving cylinders, (n, 2), m."""
        q = self.data.qpos
        return self._dyn_body0 + np.stack([q[self._dyn_qx], q[self._dyn_qy]], axis=1)

    def obstacles(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ground truth: (centres (n, 2), radii (n,), velocities (n, 2)), static ones first."""
        lay = self.layout
        xy = np.concatenate([lay.static_xy, self.dynamic_xy()])
        vel = np.concatenate([np.zeros_like(lay.static_xy), self._obstacle_motion.vel])
        return xy, lay.all_r, vel

    def _set_dynamic_velocity(self, vel: np.ndarray) -> None:
        # An elastic reflection is an impulse: the velocity changes at once, and the velocity
        # servo then holds the new value (no other force acts along the slide joints).
        d = self.data
        d.qvel[self._dyn_vx] = vel[:, 0]
        d.qvel[self._dyn_vy] = vel[:, 1]
        d.ctrl[self._dyn_ax] = vel[:, 0]
        d.ctrl[self._dyn_ay] = vel[:, 1]

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        cfg, world = self.config, self.config.world
        layout = self._fixed_layout if self._fixed_layout is not None else sample_layout(world, self.np_random)
        st = sample_start_target(world, layout, self.np_random)
        target_rng = np.random.default_rng(self.np_random.integers(2**63))
        self._load(layout)
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        self._qpos_uav[:3] = (st.start_xy[0], st.start_xy[1], cfg.altitude)
        self._qpos_uav[3:] = (math.cos(st.start_yaw / 2), 0.0, 0.0, math.sin(st.start_yaw / 2))
        tick = 1.0 / cfg.tick_hz
        self._obstacle_motion = ObstacleMotion(layout.dynamic_vel, layout.dynamic_r, layout.static_xy,
                                               layout.static_r, world.obstacle_region, tick)
        self._set_dynamic_velocity(self._obstacle_motion.vel)
        self._target = TargetMotion(st.target_xy, st.target_vel, world.target_region, world.target_turn_prob,
                                    world.target_clearance, tick, target_rng)
        d.mocap_pos[self._target_mocap] = (st.target_xy[0], st.target_xy[1], cfg.altitude)
        self._target_xy = (float(st.target_xy[0]), float(st.target_xy[1]))
        self._step_count = 0  # physics steps
        self._decisions = 0
        self._v_cmd = 0.0
        self._theta_cmd = float(st.start_yaw)
        self._v_star = np.zeros(2)
        self._outcome: str | None = None
        self._crash = False
        self.min_clearance = math.inf
        if self.track_clearance:
            self._update_clearance()
        if self.velocity_filter is not None:
            self.velocity_filter.reset()
        hover = self.controller.hover_thrust / 4
        self._ctrl_rotors[:] = hover
        self._sense()
        self._prev_reward_state = self._reward_state()
        info = self._info(0.0, {})
        if isinstance(cfg.reward, PBRSReward):
            info["potential"] = potential_terms(cfg.reward, self._prev_reward_state)
        return self._observation(), info

    def step(self, action):
        if self._outcome is not None:
            raise RuntimeError("step() called after the episode ended; call reset()")
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (2,):
            raise ValueError(f"action must have shape (2,), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite, got {a.tolist()}")
        cfg = self.config
        period = 1.0 / cfg.decision_hz
        lam_v, lam_th = float(min(1.0, max(-1.0, a[0]))), float(min(1.0, max(-1.0, a[1])))
        self._v_cmd = min(cfg.v_max, max(0.0, self._v_cmd + lam_v * cfg.a_max * period))
        self._theta_cmd = _wrap(self._theta_cmd + lam_th * cfg.omega_max * period)
        v_des = np.array([self._v_cmd * math.cos(self._theta_cmd), self._v_cmd * math.sin(self._theta_cmd)])
        v_star = v_des
        if self.velocity_filter is not None:
            v_star = np.asarray(self.velocity_filter(self._filter_input(v_des)), dtype=np.float64)
            if v_star.shape != (2,) or not np.all(np.isfinite(v_star)):
                raise ValueError(f"velocity_filter returned {v_star!r}; expected a finite array of shape (2,)")
            speed = float(np.hypot(*v_star))
            self._v_cmd = min(cfg.v_max, speed)
            if speed > 1e-3:
                self._theta_cmd = math.atan2(v_star[1], v_star[0])
        self._v_star = v_star
        self._simulate(float(v_star[0]), float(v_star[1]), self._theta_cmd)
        self._decisions += 1
        self._sense()
        terminated = self._outcome is not None
        truncated = not terminated and self._decisions >= cfg.max_decisions
        if truncated:
            self._outcome = "timeout"
        cur = self._reward_state()
        outcome = self._outcome
        if isinstance(cfg.reward, PBRSReward):
            terms = pbrs_terms(cfg.reward, self._prev_reward_state, cur, outcome, self._v_cmd)
        else:
            terms = baseline_terms(cfg.reward, cur, outcome, self._v_cmd, cfg.world.diagonal, cfg.r_cap)
        self._prev_reward_state = cur
        reward = float(sum(terms.values()))
        info = self._info(reward, terms)
        info["v_des"] = v_des
        if isinstance(cfg.reward, PBRSReward):
            info["potential"] = potential_terms(cfg.reward, cur)
        return self._observation(), reward, terminated, truncated, info

    # ------------------------------------------------------------------ simulation
    def _simulate(self, vx: float, vy: float, yaw: float) -> None:
        """Run one decision period of physics; sets ``self._outcome`` on termination."""
        cfg, world = self.config, self.config.world
        m, d = self.model, self.data
        qpos, qvel, ctrl = self._qpos_uav, self._qvel_uav, self._ctrl_rotors
        thrusts, step = self._thrusts, mujoco.mj_step
        tick_sub, dt = cfg.tick_substeps, cfg.dt
        z_ref, zmax_err = cfg.altitude, cfg.crash_altitude_error
        w, h, r2 = world.width, world.height, world.success_radius**2
        omotion, target = self._obstacle_motion, self._target
        xt, yt = self._target_xy
        callback = self.substep_callback
        for _ in range(cfg.substeps):
            n = self._step_count
            if n % tick_sub == 0:
                t = n * dt
                if omotion.due(t) and omotion.update(t, self.dynamic_xy()):
                    self._set_dynamic_velocity(omotion.vel)
                    target.next_event = t
                if target.moving:
                    if target.due(t):
                        target.update(t, *self.obstacles())
                    xt, yt = target.position(t)
                    d.mocap_pos[self._target_mocap, :2] = (xt, yt)
                    self._target_xy = (xt, yt)
            p = qpos.tolist()
            x, y, z = p[0], p[1], p[2]
            if d.ncon:
                self._outcome = "collision"
                return
            if not (0.0 <= x <= w and 0.0 <= y <= h):
                self._outcome = "out_of_bounds"
                return
            if abs(z - z_ref) > zmax_err:
                self._outcome, self._crash = "collision", True
                return
            if (x - xt) ** 2 + (y - yt) ** 2 <= r2:
                self._outcome = "success"
                return
            f = thrusts(p, qvel.tolist(), vx, vy, yaw, z_ref)
            ctrl[0], ctrl[1], ctrl[2], ctrl[3] = f
            step(m, d)
            self._step_count = n + 1
            if self.track_clearance:
                self._update_clearance()
            if callback is not None:
                callback(self)
        # the state after the last step: contacts are evaluated by the sensing pass below
        if target.moving:
            xt, yt = target.position(self._step_count * dt)
            d.mocap_pos[self._target_mocap, :2] = (xt, yt)
            self._target_xy = (xt, yt)
        p = qpos.tolist()
        x, y, z = p[0], p[1], p[2]
        if not (0.0 <= x <= w and 0.0 <= y <= h):
            self._outcome = "out_of_bounds"
        elif abs(z - z_ref) > zmax_err:
            self._outcome, self._crash = "collision", True
        elif (x - xt) ** 2 + (y - yt) ** 2 <= r2:
            self._outcome = "success"

    def _update_clearance(self) -> None:
        """Ground-truth clearance from the physics state: the smallest distance between the UAV's
        collision sphere and any cylinder surface (cylinders are vertical and span every altitude
        the UAV can reach, so it is the horizontal centre distance minus both radii)."""
        q = self._qpos_uav
        xy, r, _ = self.obstacles()
        if len(r):
            gap = np.hypot(xy[:, 0] - q[0], xy[:, 1] - q[1]) - r - self.config.r_uav
            self.min_clearance = min(self.min_clearance, float(gap.min()))

    def _sense(self) -> None:
        """Kinematics, collision and the rangefinders for the current state (once per decision)."""
        m, d = self.model, self.data
        m.opt.disableflags &= ~_SENSOR_OFF
        mujoco.mj_kinematics(m, d)
        mujoco.mj_sensorPos(m, d)
        m.opt.disableflags |= _SENSOR_OFF
        if self._outcome is None:
            mujoco.mj_collision(m, d)
            if d.ncon:
                self._outcome = "collision"
        # Slant range -> horizontal range: a ray runs along its site's z axis, whose world z
        # component is site_xmat[..., 8]. No hit (-1) reads r_cap.
        r_cap = self.config.r_cap
        ranges = d.sensordata[self._ray_sensors]
        xmat = d.site_xmat[self._ray_sites]
        ez = xmat[:, 8]
        horiz = ranges * np.sqrt(np.maximum(0.0, 1.0 - ez * ez))
        # the sensor clamps slant ranges at its cutoff r_cap: a clamped reading is no return
        horiz[(ranges < 0) | (ranges >= r_cap)] = r_cap
        nfan = len(FAN_ANGLES)
        self._fan, self._ring = horiz[:nfan], horiz[nfan:]
        # world azimuth of each ring ray: with the body tilted it differs from yaw + body angle
        self._ring_azimuth = np.arctan2(xmat[nfan:, 5], xmat[nfan:, 2])
        q = self._qpos_uav
        self._yaw = yaw_from_quat(*q[3:7].tolist())

    def _reward_state(self) -> RewardState:
        x, y = float(self._qpos_uav[0]), float(self._qpos_uav[1])
        _, d_t, alpha = target_geometry(x, y, self._yaw, *self._target_xy)
        return RewardState(d_t=d_t, alpha=alpha, fan=self._fan / self.config.r_cap)

    def _observation(self) -> np.ndarray:
        cfg = self.config
        q, v = self._qpos_uav, self._qvel_uav
        speed = math.hypot(v[0], v[1])
        return observation(float(q[0]), float(q[1]), self._yaw, speed, *self._target_xy, self._fan,
                           cfg.world.width, cfg.world.height, cfg.v_max, cfg.r_cap)

    def _filter_input(self, v_des: np.ndarray) -> FilterInput:
        cfg = self.config
        q, v = self._qpos_uav, self._qvel_uav
        xy, r, vel = self.obstacles()
        return FilterInput(
            time=self._step_count * cfg.dt, period=1.0 / cfg.decision_hz,
            position=np.array(q[:2]), velocity=np.array(v[:2]), yaw=self._yaw, v_des=v_des.copy(),
            ring_ranges=self._ring.copy(), ring_angles=self._ring_azimuth.copy(),
            r_cap=cfg.r_cap, v_max=cfg.v_max, target=np.array(self._target_xy),
            target_velocity=self._target.vel.copy() if self._target.moving else np.zeros(2),
            target_speed_max=cfg.world.target_speed, arena=(cfg.world.width, cfg.world.height),
            r_uav=cfg.r_uav, oracle_obstacle_xy=xy, oracle_obstacle_r=r, oracle_obstacle_vel=vel,
        )

    def _info(self, reward: float, terms: dict[str, float]) -> dict[str, Any]:
        outcome = self._outcome
        return {
            **terms,
            "outcome": outcome if outcome is not None else "running",
            "is_success": outcome == "success",
            "crash": self._crash,
            "mission_time": self._step_count * self.config.dt,
            "decisions": self._decisions,
            "v_star": self._v_star.copy(),
            "target": np.array(self._target_xy),
            "position": np.array(self._qpos_uav[:3]),
            **({"min_clearance": self.min_clearance} if self.track_clearance else {}),
        }

    # ------------------------------------------------------------------ public read-only state
    @property
    def step_count(self) -> int:
        """Physics steps since reset."""
        return self._step_count

    @property
    def time(self) -> float:
        """Mission time, s."""
        return self._step_count * self.config.dt

    @property
    def quaternion(self) -> np.ndarray:
        """The UAV's attitude (w, x, y, z), body to world."""
        return np.array(self._qpos_uav[3:7])

    @property
    def rotor_thrusts(self) -> np.ndarray:
        """The four rotor thrusts applied in the last physics step, N."""
        return np.array(self._ctrl_rotors)

    @property
    def ring_azimuths(self) -> np.ndarray:
        """World-frame azimuth of each ring ray at the latest sensing, rad."""
        return self._ring_azimuth.copy()

    @property
    def target(self) -> np.ndarray:
        """The target's position (x, y) now, m."""
        return np.array(self._target_xy)

    @property
    def heading_command(self) -> float:
        """theta_A, the commanded heading the next action changes, rad."""
        return self._theta_cmd

    @heading_command.setter
    def heading_command(self, theta: float) -> None:
        if not math.isfinite(theta):
            raise ValueError(f"heading_command must be finite, got {theta!r}")
        self._theta_cmd = _wrap(float(theta))

    @property
    def speed_command(self) -> float:
        """v_A, the commanded speed the next action changes, m/s."""
        return self._v_cmd

    @property
    def obstacle_motion(self) -> ObstacleMotion:
        """The moving cylinders' kinematics (velocities, reflection count); read it, do not change it."""
        return self._obstacle_motion

    @property
    def target_motion(self) -> TargetMotion:
        """The target's kinematics (velocity, turn count); read it, do not change it."""
        return self._target

    def dynamic_joint_velocities(self) -> np.ndarray:
        """The moving cylinders' slide-joint velocities in the physics, (n, 2), m/s."""
        qv = self.data.qvel
        return np.stack([qv[self._dyn_vx], qv[self._dyn_vy]], axis=1)

    def fly_setpoint(self, vx: float, vy: float, yaw: float) -> None:
        """Run one decision period of physics at a fixed setpoint (the controller tracks (vx, vy),
        yaw and the altitude), with every per-step check. Not a Gymnasium step: no action
        semantics, filter, sensing or reward (for controller studies and benchmarks)."""
        self._simulate(float(vx), float(vy), float(yaw))

    def set_pose(self, position: tuple[float, float, float], quaternion: tuple[float, float, float, float]) -> None:
        """Place the UAV (x, y, z and attitude w, x, y, z) and sense again (for sensor tests)."""
        self._qpos_uav[:3] = position
        self._qpos_uav[3:] = quaternion
        self._sense()

    @property
    def position(self) -> np.ndarray:
        """The UAV's position (x, y, z) now, m (ground truth)."""
        return np.array(self._qpos_uav[:3])

    @property
    def velocity(self) -> np.ndarray:
        """The UAV's horizontal velocity (vx, vy) now, m/s (ground truth)."""
        return np.array(self._qvel_uav[:2])

    @property
    def ring_ranges(self) -> np.ndarray:
        """Latest horizontal ring ranges (24,), m, ray k at body angle 15 k deg."""
        return self._ring.copy()

    @property
    def fan_ranges(self) -> np.ndarray:
        return self._fan.copy()

    # ------------------------------------------------------------------ rendering
    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            from uavnav_mj.render import SceneRenderer

            self._renderer = SceneRenderer(self.model, *self.render_size)
        return self._renderer.render(self.data, self.camera, self.config)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


__all__ = ["UavNavEnv", "OUTCOMES"]
