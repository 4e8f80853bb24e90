"""Gymnasium environment: a MuJoCo quadrotor navigating among cylinders at fixed altitude.

The task (action semantics, the velocity-filter hook, reward, ``info``) lives here; the physics
lives in ``uavnav_mj.sim.simulator``.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections import deque
from typing import Any

import gymnasium as gym
import numpy as np

from uavnav_mj.core.config import BaselineReward, EnvConfig, PBRSReward, WorldConfig
from uavnav_mj.core.geometry import wrap_angle
from uavnav_mj.core.outcomes import OUTCOMES, RUNNING
from uavnav_mj.sim.simulator import Simulator
from uavnav_mj.task.filters import FilterInput, VelocityFilter
from uavnav_mj.task.observation import MOTION_LOOKBACK, motion_entries, observe, target_geometry
from uavnav_mj.task.observation import bounds as observation_bounds
from uavnav_mj.task.rewards import (
    REWARDS,
    RewardState,
    baseline_terms,
    pbrs_terms,
    potential_terms,
    stopping_overlap,
    wall_returns,
)
from uavnav_mj.task.sensing import Scan, SensorModel
from uavnav_mj.worlds.catalog import WORLDS
from uavnav_mj.worlds.layout import sample_layout, sample_start_target


class UavNavEnv(gym.Env):
    """Quadrotor navigation to a target among static and moving cylinders (MuJoCo physics).

    **Dynamics** (``uavnav_mj.sim.simulator``, ``env.sim``). A 1.2 kg X quadrotor flies at ``altitude``
    under a low-level controller (``uavnav_mj.sim.controller``) that runs every physics step (``dt``)
    and tracks the velocity setpoint v* and the commanded heading theta_A. Obstacles are vertical
    cylinders, static ones and ones moving on slide joints (``uavnav_mj.worlds.motion``). LiDAR comes from
    MuJoCo rangefinders on the quadrotor body: a 9-ray forward fan (policy) and a 24-ray ring
    (safety filter), evaluated once per decision and projected onto the horizontal plane. One
    ``model`` and ``data`` serve the env's whole life (a new layout is written into the model).

    **Action** (2,) in [-1, 1], rate semantics, per decision of period dt_d = 1 / decision_hz:
    ``v_A <- clip(v_A + a[0] a_max dt_d, 0, v_max)``, ``theta_A <- wrap(theta_A + a[1] omega_max
    dt_d)``, ``v_des = v_A (cos theta_A, sin theta_A)``. Out-of-range actions are clipped; a wrong
    shape or a non-finite entry raises ``ValueError``. With a ``velocity_filter``, v* = filter(v_des)
    is applied and (v_A, theta_A) re-synchronised to v* (theta_A kept when |v*| < 1e-3 m/s); with
    ``filter_hz`` (an ``EnvConfig`` option, e.g. 10 at decision_hz 1) the filter runs that often
    within the decision, each time on the decision's v_des and a fresh sensing.

    **Observation** (18,) float32, see ``uavnav_mj.task.observation`` for the table and bounds: the
    paper's, or with ``observation="metric"`` the variant whose lengths are metres over r_cap;
    ``observation="metric-motion"`` (29,) adds the scan of 1 s ago and the displacement since;
    ``observation="ego"`` is the metric one in the body frame (the same at every heading).
    ``start_speed_max`` (m/s) gives the UAV a flying start along its random heading (except a start
    in a wall strip, ``WorldConfig.start_at_wall``, which is at rest as in a dense world).
    ``action="speed"``: lambda_v sets the commanded speed, (lambda_v + 1) / 2 v_max, instead of
    accelerating it (the paper's action, whose clip at v = 0 makes braking a fixed point).
    ``action="bearing"``: the speed as ``"speed"``, and theta_A = bearing to the target + lambda_th pi
    instead of the rate above, so that the zero action flies straight at the target.

    **Reward** ``"pbrs"`` (default, the paper's) or ``"baseline"`` (heuristic); every term is in
    ``info["reward_*"]`` and the reward is their sum. See ``uavnav_mj.task.rewards``.

    **Episode end.** Terminated on success (|p_A - p_T| <= success_radius), collision (a contact of
    the UAV's collision sphere with an obstacle, or a crash: |z - altitude| > crash_altitude_error),
    or out of bounds (checked every physics step). Truncated when the mission time reaches
    ``world.mission_time``. ``info``: ``outcome`` ("running" until the end, then one of
    ``OUTCOMES``), ``is_success``, ``mission_time`` (s), ``decisions``, ``crash``, ``v_des``,
    ``v_star``, ``target``, and every reward term.

    Args:
      world: a world name from ``uavnav_mj.worlds.catalog.WORLDS`` or a ``WorldConfig``.
      decision_hz: decisions per second (1 for training, 10 for deployment).
      reward: "pbrs", "baseline", or a ``PBRSReward`` / ``BaselineReward``.
      velocity_filter: optional ``VelocityFilter`` that replaces v_des.
      render_mode: None or "rgb_array". render_size: (width, height) px. camera: "top" or "chase".
      track_clearance: compute the ground-truth clearance (UAV sphere to the nearest cylinder
        surface) at every physics step; ``info["min_clearance"]`` is the episode's minimum so far.
      range_noise, range_dropout, sensing_latency: sensing faults that the policy's observation and
        the filter both see (``uavnav_mj.task.sensing``): noise std in m, a loss probability per
        return (a lost one reads r_cap), a delay in sensing updates.
      obstacle_speed_max: the moving cylinders' top speed, m/s (``None``: the world's).
      **overrides: any other ``EnvConfig`` field (dt, v_max, a_max, omega_max, r_cap, ...).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, world: str | WorldConfig = "Train", *, decision_hz: float = 1.0,
                 reward: str | PBRSReward | BaselineReward = "pbrs", velocity_filter: VelocityFilter | None = None,
                 render_mode: str | None = None, render_size: tuple[int, int] = (640, 480), camera: str = "top",
                 track_clearance: bool = False, **overrides: Any) -> None:
        self.config = make_config(world, decision_hz, reward, overrides)
        _check_options(velocity_filter, render_mode, camera, render_size)
        self.velocity_filter = velocity_filter
        if velocity_filter is None and isinstance(self.config.reward, PBRSReward) and self.config.reward.k_I > 0.0:
            raise ValueError(f"reward k_I={self.config.reward.k_I!r} penalises the velocity filter's intervention; "
                             "it needs a velocity_filter (or k_I=0)")
        # the filter's calls a decision and its period, read on every step: computed once
        self._filter_calls = self.config.filter_calls
        self._filter_period = 1.0 / (self.config.decision_hz * self._filter_calls)
        self.render_mode = render_mode
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self.camera = camera
        self.observation_space = gym.spaces.Box(*observation_bounds(self.config.observation), dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.sim = Simulator(self.config, track_clearance=track_clearance)
        self._renderer = None
        self._substep_callback = None
        self._mission: str | None = None  # set by reset
        self._fixed_layout = (
            sample_layout(self.config.world, np.random.default_rng(self.config.world.fixed_layout_seed))
            if self.config.world.fixed_layout_seed is not None else None
        )
        self._v_cmd, self._theta_cmd, self._v_star, self._decisions = 0.0, 0.0, np.zeros(2), 0
        self._outcome: str | None = None
        self._prev_reward_state: RewardState | None = None
        self._prev_potential: dict[str, float] | None = None
        # "metric-motion": the scans of the last MOTION_LOOKBACK s, (ring, ring azimuths, x, y), oldest first
        self._scans: deque[tuple[np.ndarray, np.ndarray, float, float]] = deque(
            maxlen=round(MOTION_LOOKBACK * self.config.decision_hz) + 1)
        cfg = self.config
        self._sensor = SensorModel(cfg.range_noise, cfg.range_dropout, cfg.sensing_latency, cfg.r_cap)

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        world = self.config.world
        layout = self._fixed_layout if self._fixed_layout is not None else sample_layout(world, self.np_random)
        st = sample_start_target(world, layout, self.np_random)
        self._mission = st.mission
        self.sim.reset(layout, st, np.random.default_rng(self.np_random.integers(2**63)))
        self._decisions = 0
        self._v_cmd, self._theta_cmd = 0.0, float(st.start_yaw)
        if self.config.start_speed_max > 0.0:  # a flying start along the heading (no draw otherwise)
            speed = float(self.np_random.uniform(0.0, self.config.start_speed_max))
            if not st.at_wall:  # a start at a wall is at rest, as in a dense world (drawn all the same)
                self._v_cmd = speed
                self.sim.set_velocity(speed * math.cos(st.start_yaw), speed * math.sin(st.start_yaw))
        self._v_star = np.zeros(2)
        self._outcome = None
        if self._sensor.active:  # a child of the episode's seed: the world's draws, now and later, are untouched
            self._sensor.reset(np.random.default_rng(self.np_random.bit_generator.seed_seq.spawn(1)[0]))
            self._measure()
        if self.velocity_filter is not None:
            self.velocity_filter.reset()
        self._scans.clear()
        obs, self._prev_reward_state = self._sensed()
        info = self._info(0.0, {})
        self._prev_potential = None
        if isinstance(self.config.reward, PBRSReward):
            self._prev_potential = potential_terms(self.config.reward, self._prev_reward_state)
            info["potential"] = dict(self._prev_potential)
        return obs, info

    def step(self, action):
        if self._outcome is not None:
            raise RuntimeError("step() called after the episode ended; call reset()")
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (2,):
            raise ValueError(f"action must have shape (2,), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite, got {a.tolist()}")
        cfg, sim = self.config, self.sim
        period = 1.0 / cfg.decision_hz
        lam_v, lam_th = float(min(1.0, max(-1.0, a[0]))), float(min(1.0, max(-1.0, a[1])))
        if cfg.action == "paper":  # an acceleration, clipped at 0 and v_max
            self._v_cmd = min(cfg.v_max, max(0.0, self._v_cmd + lam_v * cfg.a_max * period))
        else:  # "speed", "bearing": the speed itself, so that no speed is a fixed point of braking
            self._v_cmd = 0.5 * (lam_v + 1.0) * cfg.v_max
        if cfg.action == "bearing":  # the heading relative to the target's bearing now: 0 flies at it
            p, t = sim.position, sim.target
            bearing = math.atan2(float(t[1]) - float(p[1]), float(t[0]) - float(p[0]))
            self._theta_cmd = wrap_angle(bearing + lam_th * math.pi)
        else:
            self._theta_cmd = wrap_angle(self._theta_cmd + lam_th * cfg.omega_max * period)
        v_des = np.array([self._v_cmd * math.cos(self._theta_cmd), self._v_cmd * math.sin(self._theta_cmd)])
        cut, made = 0.0, 0  # |v* - v_des| summed over the decision's filter calls (m/s), and the calls
        if self.velocity_filter is None:
            self._v_star = v_des
            sim.fly(float(v_des[0]), float(v_des[1]), self._theta_cmd)
        else:  # the filter cfg.filter_calls times a decision, on this decision's v_des, each on a fresh sensing
            calls = self._filter_calls
            for call in range(calls):
                if call:
                    sim.sense()
                    self._measure()
                    if sim.event is not None:
                        break
                cut += self._filtered(v_des)
                made += 1
                if sim.fly(float(self._v_star[0]), float(self._v_star[1]), self._theta_cmd,
                           None if calls == 1 else cfg.substeps // calls) is not None:
                    break
        self._decisions += 1
        sim.sense()
        self._measure()
        self._outcome = sim.event
        terminated = self._outcome is not None
        truncated = not terminated and self._decisions >= cfg.max_decisions
        if truncated:
            self._outcome = "timeout"
        obs, cur = self._sensed()
        if isinstance(cfg.reward, PBRSReward) and cfg.reward.k_I > 0.0:  # the mean over the calls made
            cur = dataclasses.replace(cur, intervention=cut / (made * cfg.v_max))
        if isinstance(cfg.reward, PBRSReward):
            p_cur = potential_terms(cfg.reward, cur)
            terms = pbrs_terms(cfg.reward, self._prev_reward_state, cur, self._outcome, self._v_cmd,
                               (self._prev_potential, p_cur))
            self._prev_potential = p_cur
        else:
            terms = baseline_terms(cfg.reward, cur, self._outcome, self._v_cmd, cfg.world.diagonal, cfg.r_cap)
        self._prev_reward_state = cur
        reward = float(sum(terms.values()))
        info = self._info(reward, terms)
        info["v_des"] = v_des
        if isinstance(cfg.reward, PBRSReward):
            info["potential"] = dict(p_cur)
        return obs, reward, terminated, truncated, info

    # ------------------------------------------------------------------ task
    def _measure(self) -> None:
        """The scan delivered after a sensing, through the sensing faults (only when one is on)."""
        if self._sensor.active:
            sim = self.sim
            self._sensor.measure(Scan(sim.fan_ranges, sim.fan_azimuths, sim.ring_ranges, sim.ring_azimuths,
                                      sim.time, sim.position[:2].copy()))

    @property
    def scan(self) -> Scan:
        """The LiDAR scan the policy and the filter read now: the simulator's, through the sensing
        faults (``range_noise``, ``range_dropout``, ``sensing_latency``) when one is on."""
        if self._sensor.active and self._sensor.delivered is not None:
            return self._sensor.delivered
        sim = self.sim
        return Scan(sim.fan_ranges, sim.fan_azimuths, sim.ring_ranges, sim.ring_azimuths)

    def _sensed(self) -> tuple[np.ndarray, RewardState]:
        """The observation (from the delivered scan) and what the reward reads (ground truth), from
        the latest sensing."""
        cfg, sim = self.config, self.sim
        p, v, t, fan = sim.position, sim.velocity, sim.target, sim.fan_ranges
        seen = self._sensor.delivered if self._sensor.active else None
        x, y, xt, yt = float(p[0]), float(p[1]), float(t[0]), float(t[1])
        geometry = target_geometry(x, y, sim.yaw, xt, yt)
        motion = None
        if cfg.observation == "metric-motion":
            if seen is None:
                self._scans.append((sim.ring_ranges, sim.ring_azimuths, x, y))
            else:
                self._scans.append((seen.ring, seen.ring_azimuths, x, y))
            ring, azimuths, x0, y0 = self._scans[0]
            fan_az = sim.fan_azimuths if seen is None else seen.fan_azimuths
            motion = motion_entries(ring, azimuths, fan_az, (x - x0, y - y0), sim.yaw, cfg.v_max, cfg.r_cap)
        obs = observe(cfg.observation, x, y, sim.yaw, math.hypot(v[0], v[1]), xt, yt,
                      fan if seen is None else seen.fan, cfg.world.width,
                      cfg.world.height, cfg.v_max, cfg.r_cap, geometry, motion)
        brake = 0.0
        if isinstance(cfg.reward, PBRSReward) and cfg.reward.k_B > 0.0:
            azimuths = sim.fan_azimuths
            ranges, closing = fan, v[0] * np.cos(azimuths) + v[1] * np.sin(azimuths)
            if cfg.reward.brake_walls:
                walls, toward = wall_returns(x, y, float(v[0]), float(v[1]), cfg.world.width, cfg.world.height)
                ranges, closing = np.concatenate([ranges, walls]), np.concatenate([closing, toward])
            brake = stopping_overlap(ranges, closing, cfg.r_uav, cfg.a_max, 1.0 / cfg.decision_hz)
        return obs, RewardState(d_t=geometry[1], alpha=geometry[2], fan=fan / cfg.r_cap, brake=brake)

    def _filtered(self, v_des: np.ndarray) -> float:
        """v* = filter(v_des) as the setpoint to fly, and (v_A, theta_A) re-synchronised to it;
        returns the intervention |v* - v_des|, m/s."""
        cfg = self.config
        v_star = np.asarray(self.velocity_filter(self.filter_input(v_des)), dtype=np.float64)
        if v_star.shape != (2,) or not np.all(np.isfinite(v_star)):
            raise ValueError(f"velocity_filter returned {v_star!r}; expected a finite array of shape (2,)")
        speed = float(np.hypot(*v_star))
        self._v_cmd = min(cfg.v_max, speed)
        if speed > 1e-3:
            self._theta_cmd = math.atan2(v_star[1], v_star[0])
        self._v_star = v_star
        return math.hypot(float(v_star[0] - v_des[0]), float(v_star[1] - v_des[1]))

    def filter_input(self, v_des: np.ndarray) -> FilterInput:
        """What the velocity filter sees at this decision, for the velocity ``v_des`` (m/s)."""
        cfg, sim = self.config, self.sim
        xy, r, vel = sim.obstacles()
        target = sim.target_motion
        seen = self._sensor.delivered if self._sensor.active else None
        return FilterInput(
            time=sim.time, period=self._filter_period,
            position=sim.position[:2], velocity=sim.velocity, yaw=sim.yaw, v_des=np.array(v_des, dtype=np.float64),
            ring_ranges=sim.ring_ranges if seen is None else seen.ring.copy(),
            ring_angles=sim.ring_azimuths if seen is None else seen.ring_azimuths.copy(),
            r_cap=cfg.r_cap, v_max=cfg.v_max, target=sim.target,
            target_velocity=target.vel.copy() if target.moving else np.zeros(2),
            target_speed_max=cfg.world.target_speed, arena=(cfg.world.width, cfg.world.height),
            r_uav=cfg.r_uav, oracle_obstacle_xy=xy, oracle_obstacle_r=r, oracle_obstacle_vel=vel,
            scan_time=None if seen is None else seen.time,
            scan_origin=None if seen is None or seen.origin is None else seen.origin.copy(),
        )

    def _info(self, reward: float, terms: dict[str, float]) -> dict[str, Any]:
        outcome, sim = self._outcome, self.sim
        return {
            **terms,
            "outcome": outcome if outcome is not None else RUNNING,
            "is_success": outcome == "success",
            "crash": sim.crash,
            "mission_time": sim.time,
            "decisions": self._decisions,
            "v_star": self._v_star.copy(),
            "target": sim.target,
            "position": sim.position,
            **({"min_clearance": sim.min_clearance} if sim.track_clearance else {}),
        }

    # ------------------------------------------------------------------ public state
    model = property(lambda self: self.sim.model, doc="The ``mujoco.MjModel``, the same object for the env's life.")
    data = property(lambda self: self.sim.data, doc="The ``mujoco.MjData``, the same object for the env's life.")
    layout = property(lambda self: self.sim.layout, doc="The obstacle ``Layout`` of the episode.")
    mission = property(lambda self: self._mission,
                       doc="How the episode's start and target were drawn: a key of ``layout.MISSIONS`` "
                           "(None before the first reset).")
    position = property(lambda self: self.sim.position, doc="The UAV's position (x, y, z), m.")
    velocity = property(lambda self: self.sim.velocity, doc="The UAV's horizontal velocity (vx, vy), m/s.")
    time = property(lambda self: self.sim.time, doc="Mission time, s.")
    target = property(lambda self: self.sim.target, doc="The target's position (x, y) now, m.")
    ring_ranges = property(lambda self: self.sim.ring_ranges,
                           doc="Latest ring ranges (24,), m, as measured (no sensing fault: see ``scan``).")
    fan_ranges = property(lambda self: self.sim.fan_ranges,
                          doc="Latest fan ranges (9,), m, as measured (no sensing fault: see ``scan``).")
    ring_azimuths = property(lambda self: self.sim.ring_azimuths, doc="World azimuths of the ring rays, rad.")
    speed_command = property(lambda self: self._v_cmd, doc="v_A, the commanded speed the next action changes, m/s.")

    def obstacles(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ground truth: (centres (n, 2), radii (n,), velocities (n, 2)), static ones first."""
        return self.sim.obstacles()

    @property
    def heading_command(self) -> float:
        """theta_A, the commanded heading the next action changes, rad."""
        return self._theta_cmd

    @heading_command.setter
    def heading_command(self, theta: float) -> None:
        if not math.isfinite(theta):
            raise ValueError(f"heading_command must be finite, got {theta!r}")
        self._theta_cmd = wrap_angle(float(theta))

    @property
    def substep_callback(self):
        """Optional ``callable(env)`` run after every physics step (video recording)."""
        return self._substep_callback

    @substep_callback.setter
    def substep_callback(self, callback) -> None:
        self._substep_callback = callback
        self.sim.substep_callback = None if callback is None else functools.partial(callback, self)

    # ------------------------------------------------------------------ rendering, copy
    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            from uavnav_mj.sim.render import SceneRenderer

            self._renderer = SceneRenderer(self.model, *self.render_size)
        return self._renderer.render(self.data, self.camera, self.config)

    @property
    def render_backend(self) -> str | None:
        """The GL backend the renderer runs on ("osmesa", "egl", ...), None before the first render."""
        return None if self._renderer is None else self._renderer.backend

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_renderer"] = None  # a GL context is not copied; the copy opens its own
        return state


def make_config(world: str | WorldConfig, decision_hz: float, reward: str | PBRSReward | BaselineReward,
                overrides: dict[str, Any]) -> EnvConfig:
    """The ``EnvConfig`` of ``UavNavEnv(world, decision_hz=..., reward=..., **overrides)``."""
    if isinstance(world, str):
        if world not in WORLDS:
            raise ValueError(f"world={world!r} is not one of {sorted(WORLDS)}")
        world = WORLDS[world]
    if isinstance(reward, str):
        if reward not in REWARDS:
            raise ValueError(f"reward={reward!r} must be one of {sorted(REWARDS)} (or a reward config)")
        reward = REWARDS[reward]
    unknown = set(overrides) - {f.name for f in dataclasses.fields(EnvConfig)}
    if unknown:
        raise ValueError(f"unknown EnvConfig fields {sorted(unknown)}")
    cfg = EnvConfig(world=world, decision_hz=decision_hz, reward=reward, **overrides)  # checks every option
    speed = cfg.obstacle_speed_max
    if speed is not None:  # the world's moving cylinders up to that speed
        lo = min(world.dynamic_speed_range[0], float(speed))
        cfg = dataclasses.replace(cfg, world=dataclasses.replace(world, dynamic_speed_range=(lo, float(speed))))
    return cfg


def _check_options(velocity_filter, render_mode, camera, render_size) -> None:
    if velocity_filter is not None and not isinstance(velocity_filter, VelocityFilter):
        raise ValueError(f"velocity_filter={velocity_filter!r} must have reset() and __call__(FilterInput)")
    if render_mode not in (None, "rgb_array"):
        raise ValueError(f"render_mode={render_mode!r} must be None or 'rgb_array'")
    if camera not in ("top", "chase"):
        raise ValueError(f"camera={camera!r} must be 'top' or 'chase'")
    if len(render_size) != 2 or min(render_size) <= 0:
        raise ValueError(f"render_size={render_size!r} must be (width, height) > 0")


__all__ = ["OUTCOMES", "UavNavEnv", "make_config"]
