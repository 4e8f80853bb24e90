"""The parameters of a world, the environment, the controller and the rewards, with their defaults and why.

All classes are frozen dataclasses validated in ``__post_init__``; make variants with
``dataclasses.replace``. Units are SI (m, s, rad); the arena is ``[0, width] x [0, height]``.

Choices the paper leaves open, and why:

* physics ``dt = 0.01 s``: the attitude loop (natural frequency 14 rad/s) is well resolved, and a
  1 s decision is 100 steps (what a step and a decision cost: ``docs/performance.md``).
* ``v_max = 5 m/s``, ``a_max = 2 m/s^2``, ``omega_max = 45 deg/s``: a small quadrotor's cruise
  envelope; at 1 Hz these are the paper's Delta v_max and Delta theta_max per decision.
* ``r_cap = 50 m``: long enough to see a 40 m training cylinder before it matters at 5 m/s.
* altitude 2 m; obstacles are cylinders from -30 m to +30 m and the physics has no ground geom,
  so a ray tilted by up to the controller's 0.5 rad tilt limit still meets the same cylinder at
  any range up to r_cap (50 m * sin 0.5 = 24 m < 32 m) and never reports the ground. Readings
  are projected onto the horizontal plane (the fixed-altitude problem is planar).
* dense worlds: radii 1-3 m and every surface gap >= 2.5 m when placed (UAV diameter 0.7 m plus
  margin), so every placed world is passable.
* the moving target also keeps ``target_clearance`` from obstacle surfaces (it reflects off them as
  off its sub-rectangle), so it can never sit inside a cylinder where no UAV could reach it.

The worlds themselves (``TRAIN``, ``DENSE_STATIC``, ... and their tags) are in
:mod:`uavnav_mj.worlds.catalog`; the safety filters' parameters and the presets of the benchmark's
methods in :mod:`uavnav_mj.safety.params`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

Rect = tuple[float, float, float, float]  # (x_min, y_min, x_max, y_max), m

FAN_ANGLES = tuple(math.radians(-60.0 + 15.0 * k) for k in range(9))
"""Forward fan: 9 rays over [-60, +60] deg around the body x axis (policy input), rad."""
RING_ANGLES = tuple(math.radians(15.0 * k) for k in range(24))
"""Ring: 24 rays every 15 deg (safety filter), rad."""


def _check_rect(name: str, rect: Rect, width: float, height: float) -> None:
    if len(rect) != 4:
        raise ValueError(f"{name} must be (x_min, y_min, x_max, y_max), got {rect!r}")
    x0, y0, x1, y1 = rect
    if not (0.0 <= x0 < x1 <= width and 0.0 <= y0 < y1 <= height):
        raise ValueError(
            f"{name}={rect!r} must satisfy 0 <= x_min < x_max <= {width} and "
            f"0 <= y_min < y_max <= {height}"
        )


def _check_range(name: str, rng: tuple[float, float], lo_min: float = 0.0, strict: bool = True) -> None:
    if len(rng) != 2:
        raise ValueError(f"{name} must be (min, max), got {rng!r}")
    lo, hi = rng
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f"{name}={rng!r} must be finite")
    if (lo <= lo_min if strict else lo < lo_min) or hi < lo:
        op = ">" if strict else ">="
        raise ValueError(f"{name}={rng!r} must satisfy min {op} {lo_min} and max >= min")


def filter_calls(filter_hz: float, decision_hz: float) -> int:
    """Velocity-filter calls per decision at ``filter_hz``: ``filter_hz / decision_hz``, which must
    be a whole number >= 1 (else ``ValueError`` naming both rates)."""
    calls = (filter_hz / decision_hz if isinstance(filter_hz, (int, float)) and not isinstance(filter_hz, bool)
             else math.nan)
    if not (math.isfinite(calls) and round(calls) >= 1 and abs(calls - round(calls)) <= 1e-9 * calls):
        raise ValueError(f"filter_hz={filter_hz!r} must be a whole multiple of decision_hz={decision_hz!r} "
                         "(the filter's calls within each decision)")
    return round(calls)


def _check_positive(**values: float) -> None:
    for name, value in values.items():
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a finite number > 0, got {value!r}")


def _check_nonnegative(**values: float) -> None:
    for name, value in values.items():
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")


@dataclass(frozen=True)
class WorldConfig:
    """Arena, obstacles, start and target of one world (SPEC section 3)."""

    name: str
    width: float
    height: float
    n_static: int
    n_dynamic: int
    radius_range: tuple[float, float]
    obstacle_region: Rect
    start_region: Rect
    target_region: Rect
    min_gap: float
    """Minimum surface gap between obstacles, and from obstacles to the arena walls, at placement."""
    dynamic_speed_range: tuple[float, float] = (0.5, 2.0)
    target_speed: float = 0.0
    target_turn_prob: float = 0.1
    """Probability that the moving target turns within one second (a Poisson hazard)."""
    start_clearance: float = 3.0
    """Minimum distance from the start and from the target to any obstacle surface, m."""
    target_clearance: float = 1.0
    min_start_target_distance: float = 0.0
    success_radius: float = 2.0
    mission_time: float = 1000.0
    fixed_layout_seed: int | None = None
    """If set, the obstacle layout is drawn once from this seed and kept for every episode."""
    obstacle_half_height: float = 30.0
    clusters: int = 0
    """Dense patches (0: none): every layout has this many squares of side ``cluster_size`` in the
    obstacle region, each filled like a dense test world."""
    cluster_size: float = 100.0
    cluster_static: int = 40
    cluster_dynamic: int = 10
    cluster_radius_range: tuple[float, float] = (1.0, 3.0)
    cluster_min_gap: float = 2.5
    target_in_cluster: float = 0.0
    """Probability that the target is drawn inside one of the patches (else in ``target_region``);
    in the part of the patch that lies in ``target_region``."""
    start_in_cluster: float = 0.0
    """Probability that the start is drawn inside one of the patches (else in ``start_region``); in
    the part of the patch that lies in ``start_region``."""
    cluster_at_wall: float = 0.0
    """Probability that a patch lies flush against a side of the obstacle region (a side drawn
    uniformly, the place along it uniformly), as a dense test world's field meets its walls;
    else it keeps ``min_gap`` from them."""
    start_at_wall: float = 0.0
    """Probability that the start is drawn in a strip along a wall (a wall drawn uniformly), between
    ``wall_band`` m from it, in ``start_region``: a dense test world's start strip, at any scale."""
    wall_band: tuple[float, float] = (2.0, 8.0)
    """The strip of a start at a wall: (nearest, farthest) distance from the wall, m."""
    wall_start_by_patch: float = 0.0
    """Probability that a start at a wall lies beside a dense patch against that wall (where the
    layout has one; its side and extent along the wall), as a dense test world's start strip lies
    along its field. Only a patch flush with a wall of the arena counts (one flush with the side of
    an ``obstacle_region`` inset from the walls does not)."""
    cluster_in_corner: float = 0.0
    """Probability that a patch lies in a corner of the obstacle region, flush with its two sides (a free
    corner drawn uniformly; tried before ``cluster_at_wall``): a field with a wall along one side as
    well as behind it, as a dense test world's field has."""
    target_across_patch: float = 0.0
    """Probability that, when the start lies beside a patch against a wall (``wall_start_by_patch``),
    the target is drawn across that patch: in the strip ``wall_band`` beyond the patch's far side,
    along the same extent, so that the mission crosses the whole field, as a dense test world's
    does (else the target is drawn as without this option)."""
    arrive_across_patch: float = 0.0
    """Probability that a mission across a patch (``target_across_patch``) is flown the other way: the
    start in the strip beyond the patch's far side (not at a wall, so at any initial speed), the target
    in the wall strip beside the patch, so that the mission crosses the field and ends ``wall_band``
    from the wall behind it, as a dense test world's does. 0 draws nothing (the world's draws are
    those without this option)."""
    cluster_motion_in_patch: bool = False
    """Each patch's moving cylinders reflect off their patch's edges, as a dense test world's off its
    obstacle region, so that a field keeps its moving cylinders over an episode (False: every moving
    cylinder roams the whole obstacle region). No draw depends on it."""

    def __post_init__(self) -> None:
        if not self.name:
            raise ValueError("WorldConfig.name must be a non-empty string")
        _check_positive(width=self.width, height=self.height, min_gap=self.min_gap,
                        success_radius=self.success_radius, mission_time=self.mission_time,
                        obstacle_half_height=self.obstacle_half_height)
        _check_nonnegative(target_speed=self.target_speed, start_clearance=self.start_clearance,
                           target_clearance=self.target_clearance,
                           min_start_target_distance=self.min_start_target_distance)
        for name in ("n_static", "n_dynamic"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 0:
                raise ValueError(f"{name} must be an integer >= 0, got {value!r}")
        _check_range("radius_range", self.radius_range)
        _check_range("dynamic_speed_range", self.dynamic_speed_range, strict=False)
        if not 0.0 <= self.target_turn_prob < 1.0:
            raise ValueError(f"target_turn_prob must lie in [0, 1), got {self.target_turn_prob!r}")
        for name in ("obstacle_region", "start_region", "target_region"):
            _check_rect(name, getattr(self, name), self.width, self.height)
        if not isinstance(self.clusters, int) or isinstance(self.clusters, bool) or self.clusters < 0:
            raise ValueError(f"clusters must be an integer >= 0, got {self.clusters!r}")
        if self.clusters:
            _check_positive(cluster_size=self.cluster_size, cluster_min_gap=self.cluster_min_gap)
            _check_range("cluster_radius_range", self.cluster_radius_range)
            for name in ("cluster_static", "cluster_dynamic"):
                value = getattr(self, name)
                if not isinstance(value, int) or isinstance(value, bool) or value < 0:
                    raise ValueError(f"{name} must be an integer >= 0, got {value!r}")
        for name in ("target_in_cluster", "start_in_cluster", "cluster_at_wall", "start_at_wall",
                     "wall_start_by_patch", "target_across_patch", "cluster_in_corner", "arrive_across_patch"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
                raise ValueError(f"{name} must be a probability in [0, 1], got {value!r}")
        _check_range("wall_band", self.wall_band)
        if self.wall_start_by_patch and not (self.start_at_wall and self.clusters and self.cluster_at_wall):
            raise ValueError(f"wall_start_by_patch={self.wall_start_by_patch!r} needs start_at_wall, clusters and "
                             f"cluster_at_wall > 0 (got {self.start_at_wall!r}, {self.clusters!r}, "
                             f"{self.cluster_at_wall!r}): no start at a wall could lie beside a patch against it")
        if self.target_across_patch and not self.wall_start_by_patch:
            raise ValueError(f"target_across_patch={self.target_across_patch!r} needs wall_start_by_patch > 0 "
                             f"(got {self.wall_start_by_patch!r}): no start would lie beside a patch to cross")
        if self.arrive_across_patch and not self.target_across_patch:
            raise ValueError(f"arrive_across_patch={self.arrive_across_patch!r} needs target_across_patch > 0 "
                             f"(got {self.target_across_patch!r}): no mission would cross a patch to reverse")
        if not isinstance(self.cluster_motion_in_patch, bool):
            raise ValueError(f"cluster_motion_in_patch must be True or False, got {self.cluster_motion_in_patch!r}")
        if self.cluster_motion_in_patch and not (self.clusters and self.cluster_dynamic):
            raise ValueError(f"cluster_motion_in_patch=True needs clusters and cluster_dynamic > 0 (got "
                             f"{self.clusters!r}, {self.cluster_dynamic!r}): no patch has a moving cylinder to keep")
        if 2 * self.wall_band[1] >= min(self.width, self.height):
            raise ValueError(f"wall_band={self.wall_band!r} must be narrower than half the arena "
                             f"({self.width} x {self.height} m)")
        x0, y0, x1, y1 = self.obstacle_region
        if 2 * self.radius_range[1] + 2 * self.min_gap > min(x1 - x0, y1 - y0):
            raise ValueError(
                f"obstacle_region={self.obstacle_region!r} is too small for radius up to "
                f"{self.radius_range[1]} m with min_gap={self.min_gap} m"
            )

    @property
    def diagonal(self) -> float:
        return math.hypot(self.width, self.height)

    @property
    def static_count(self) -> int:
        """Static cylinders of every layout, the dense patches' included."""
        return self.n_static + self.clusters * self.cluster_static

    @property
    def dynamic_count(self) -> int:
        """Moving cylinders of every layout, the dense patches' included."""
        return self.n_dynamic + self.clusters * self.cluster_dynamic


@dataclass(frozen=True)
class ControllerGains:
    """Gains and limits of the low-level controller (see ``uavnav_mj.sim.controller``)."""

    k_vel: float = 2.2
    """Horizontal velocity loop gain, 1/s."""
    accel_max: float = 4.5
    """Horizontal acceleration limit, m/s^2 (tilt ~25 deg)."""
    k_z: float = 6.0
    """Altitude position gain, 1/s^2."""
    k_vz: float = 5.0
    """Altitude velocity gain, 1/s."""
    accel_z_max: float = 5.0
    tilt_max: float = 0.5
    """Maximum commanded tilt, rad."""
    omega_att: float = 14.0
    """Roll/pitch attitude loop natural frequency, rad/s."""
    zeta_att: float = 0.8
    omega_yaw: float = 4.0
    """Yaw loop natural frequency, rad/s."""
    zeta_yaw: float = 0.9
    yaw_torque_frac: float = 0.5
    """Fraction of the hover thrust's reaction torque that the yaw loop may use."""

    def __post_init__(self) -> None:
        _check_positive(**{f: getattr(self, f) for f in self.__dataclass_fields__})
        if self.tilt_max >= math.pi / 2:
            raise ValueError(f"tilt_max must be < pi/2 rad, got {self.tilt_max!r}")
        if self.yaw_torque_frac > 1.0:
            raise ValueError(f"yaw_torque_frac must lie in (0, 1], got {self.yaw_torque_frac!r}")


@dataclass(frozen=True)
class PBRSReward:
    """The paper's reward: base terms plus potential-based shaping (SPEC section 2).

    Phi(s) = -k_D d_t - k_theta |alpha| + k_obs sum_i d_i / r_cap, with d_t in m and alpha in rad.
    ``gamma=None`` (the default, env reward ``"pbrs"``) is the paper's form, F = Phi(s') - Phi(s)
    everywhere. With ``gamma`` set (env reward ``"pbrs-exact"``: 0.99, TD3's discount) the shaping
    is exact PBRS, F = gamma Phi(s') - Phi(s) with Phi = 0 at terminal states, which provably leaves
    the optimal policy unchanged -- and by the same token adds no time pressure: under exact PBRS
    the discounted shaping sums to -Phi(s_0) however slowly the target is reached. The paper's form
    does not telescope under discounting and rewards progress made early, which is what makes it
    time-efficient. Measured (TD3 on Train-v0, 300k steps, 100 test episodes): exact PBRS 85 %
    success at 1.64x the straight-line time, the baseline reward 92 % at 1.22x; hence the default.
    """

    k_T: float = 100.0
    k_C: float = 100.0
    k_V: float = 0.05
    v_c: float = 2.5
    """Speed below which r_V is negative, m/s."""
    k_D: float = 0.2
    k_theta: float = 1.0
    k_obs: float = 0.5
    gamma: float | None = None
    k_B: float = 0.0
    """Ours, not the paper's (0 leaves the paper's reward exactly as it is): the weight of a
    stopping-distance penalty, -k_B times how far the nearest fan return lies inside the distance
    the UAV needs to stop short of it, one decision's flight plus braking at a_max
    (``rewards.stopping_overlap``). Reward ``"pbrs-brake"``."""
    brake_walls: bool = False
    """Ours: the stopping-distance penalty counts the arena's four walls as returns too (their
    distances and the velocity toward each, ``rewards.wall_returns``), not only the fan's. Needs
    k_B > 0. Reward ``"pbrs-brake-walls"``. As for a cylinder, r_uav is kept from the wall, so the
    full penalty comes 0.35 m before the UAV's centre leaves the arena (the exit): a margin, kept
    as round 13 trained it."""
    k_I: float = 0.0
    """Ours (0 leaves the paper's reward exactly as it is): the weight of a penalty on the safety
    filter's intervention when a filter flies the policy in training (``velocity_filter``), -k_I
    times the mean over the decision's filter calls of |v* - v_des| / v_max (at most 2 for a filter
    whose answers are no faster than v_max). It makes
    asking for what the filter will not fly cost something, so that the policy learns the filter's
    pace instead of leaning on it. Needs a velocity filter. Reward ``"pbrs-intervention"``."""

    def __post_init__(self) -> None:
        _check_nonnegative(k_T=self.k_T, k_C=self.k_C, k_V=self.k_V, v_c=self.v_c, k_D=self.k_D,
                           k_theta=self.k_theta, k_obs=self.k_obs, k_B=self.k_B, k_I=self.k_I)
        if not isinstance(self.brake_walls, bool):
            raise ValueError(f"brake_walls must be True or False, got {self.brake_walls!r}")
        if self.brake_walls and self.k_B == 0.0:
            raise ValueError(f"brake_walls=True needs k_B > 0 (the penalty it adds the walls to), got k_B={self.k_B!r}")
        if self.gamma is not None and not 0.0 < self.gamma <= 1.0:
            raise ValueError(f"gamma must lie in (0, 1] or be None, got {self.gamma!r}")


@dataclass(frozen=True)
class BaselineReward:
    """Heuristic reward after Xu et al. 2022 (paper Table II), an approximation.

    Their coefficients are not public. Success +k_T, failure -k_C, a low-velocity penalty, and
    dense heuristic terms that are NOT potential differences: -k_dist d_t / diagonal per step,
    -k_align |alpha| / pi per step, and -k_prox (1 - d_min / prox_range)^2 when the nearest forward
    ray is closer than prox_range.
    """

    k_T: float = 100.0
    k_C: float = 100.0
    k_lowv: float = 0.1
    v_c: float = 2.5
    k_dist: float = 0.5
    k_align: float = 0.2
    k_prox: float = 1.0
    prox_range: float = 15.0

    def __post_init__(self) -> None:
        _check_nonnegative(**{f: getattr(self, f) for f in self.__dataclass_fields__})
        _check_positive(prox_range=self.prox_range)


OBSERVATIONS = ("paper", "metric", "metric-motion", "ego")
"""The observation variants (``EnvConfig.observation``; ``uavnav_mj.task.observation``)."""
MOTION_LOOKBACK = 1.0
"""How far back the "metric-motion" observation looks, s."""
ACTIONS = ("paper", "speed", "bearing")
"""The action's meanings (``EnvConfig.action``)."""


@dataclass(frozen=True)
class EnvConfig:
    """Everything an environment is built from. ``world`` picks the arena."""

    world: WorldConfig
    dt: float = 0.01
    decision_hz: float = 1.0
    tick_hz: float = 10.0
    """Rate of the obstacle and target kinematics updates (reflections, target turns), Hz."""
    v_max: float = 5.0
    a_max: float = 2.0
    omega_max: float = math.radians(45.0)
    r_cap: float = 50.0
    altitude: float = 2.0
    crash_altitude_error: float = 1.0
    """The episode ends as a collision ("crash") if |z - altitude| exceeds this, m."""
    r_uav: float = 0.35
    reward: PBRSReward | BaselineReward = field(default_factory=PBRSReward)
    gains: ControllerGains = field(default_factory=ControllerGains)
    observation: str = "paper"
    """The observation variant: ``"paper"`` (the paper's, SPEC section 2) or ``"metric"`` (lengths
    in metres over r_cap, wall distances instead of positions) or ``"metric-motion"`` (the metric
    one, plus the ring scan of 1 s ago in the current fan's directions and the displacement since
    then, so that motion can be seen; 1 s must be a whole number of decision periods) or ``"ego"``
    (the metric one in the body frame: the boundary's distances along the body axes and the
    target's relative bearing as its sine and cosine, so that it reads the same at every heading);
    see ``uavnav_mj.task.observation``."""
    action: str = "paper"
    """The action's meaning: ``"paper"`` (lambda_v accelerates the commanded speed at a_max,
    clipped at 0 and v_max) or ``"speed"`` (lambda_v sets it: (lambda_v + 1) / 2 v_max); the
    heading is rate-limited at omega_max in both. ``"bearing"``: the speed as ``"speed"``, and
    lambda_th sets the heading relative to the target's bearing, theta_A = bearing + lambda_th pi,
    so that the zero action flies straight at the target (no rate limit but the vehicle's own)."""
    start_speed_max: float = 0.0
    """The UAV starts flying along its (random) heading at a speed drawn uniformly in
    [0, start_speed_max] m/s; 0: at rest, as in the paper (and no draw is made)."""
    filter_hz: float | None = None
    """Rate of the velocity filter (``UavNavEnv(velocity_filter=...)``), Hz: ``None`` runs it once a
    decision, on the decision's v_des; a rate that is a whole multiple of decision_hz runs it that
    many times a decision on the same v_des, with a sensing before each call (a policy at 1 Hz
    above a filter at 10 Hz, as deployed). No effect without a filter."""
    range_noise: float = 0.0
    """Sensing fault: the standard deviation of Gaussian noise on every LiDAR return, m (the policy's
    fan and the filter's ring alike; ``uavnav_mj.task.sensing``). 0: exact ranges."""
    range_dropout: float = 0.0
    """Sensing fault: the probability that a return is lost and reads r_cap, per return. 0: none lost."""
    sensing_latency: int = 0
    """Sensing fault: the scan delivered is this many sensing updates old (one a decision, or one
    per filter call with ``filter_hz``). 0: the scan of now."""
    obstacle_speed_max: float | None = None
    """The moving cylinders' top speed, m/s, replacing the world's (``WorldConfig.dynamic_speed_range``'s
    upper end; the lower end is kept, or lowered to it). ``None``: the world's."""

    def __post_init__(self) -> None:
        if not isinstance(self.world, WorldConfig):
            raise ValueError(f"world must be a WorldConfig, got {type(self.world).__name__}")
        if self.observation not in OBSERVATIONS:
            raise ValueError(f"observation={self.observation!r} must be one of {OBSERVATIONS}")
        if self.action not in ACTIONS:
            raise ValueError(f"action={self.action!r} must be one of {ACTIONS}")
        if isinstance(self.range_noise, bool) or not (isinstance(self.range_noise, (int, float))
                                                        and math.isfinite(self.range_noise) and self.range_noise >= 0):
            raise ValueError(f"range_noise={self.range_noise!r} must be a standard deviation >= 0, in m")
        if isinstance(self.range_dropout, bool) or not (isinstance(self.range_dropout, (int, float))
                                                          and 0.0 <= self.range_dropout <= 1.0):
            raise ValueError(f"range_dropout={self.range_dropout!r} must be a probability per return in [0, 1]")
        if isinstance(self.sensing_latency, bool) or not isinstance(self.sensing_latency, int) or not (
                0 <= self.sensing_latency <= 100):
            raise ValueError(f"sensing_latency={self.sensing_latency!r} must be a whole number of sensing updates "
                             "in [0, 100]")
        if self.obstacle_speed_max is not None and (isinstance(self.obstacle_speed_max, bool) or not (
                isinstance(self.obstacle_speed_max, (int, float)) and math.isfinite(self.obstacle_speed_max)
                and self.obstacle_speed_max >= 0)):
            raise ValueError(f"obstacle_speed_max={self.obstacle_speed_max!r} must be a speed >= 0, in m/s, or None")
        if not (math.isfinite(self.start_speed_max) and 0.0 <= self.start_speed_max <= self.v_max):
            raise ValueError(f"start_speed_max={self.start_speed_max!r} must be in [0, v_max={self.v_max}] m/s")
        _check_positive(dt=self.dt, decision_hz=self.decision_hz, tick_hz=self.tick_hz,
                        v_max=self.v_max, a_max=self.a_max, omega_max=self.omega_max,
                        r_cap=self.r_cap, altitude=self.altitude,
                        crash_altitude_error=self.crash_altitude_error, r_uav=self.r_uav)
        for name, period in (("decision period 1/decision_hz", 1.0 / self.decision_hz),
                             ("tick period 1/tick_hz", 1.0 / self.tick_hz)):
            ratio = period / self.dt
            if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
                raise ValueError(
                    f"the {name} = {period!r} s must be an integer multiple of the physics step "
                    f"dt = {self.dt!r} s"
                )
        if self.filter_hz is not None and self.substeps % filter_calls(self.filter_hz, self.decision_hz):
            raise ValueError(f"filter_hz={self.filter_hz!r} must split the decision's {self.substeps} physics steps "
                             "evenly")
        if not isinstance(self.reward, (PBRSReward, BaselineReward)):
            raise ValueError(f"reward must be PBRSReward or BaselineReward, got {self.reward!r}")
        back = MOTION_LOOKBACK * self.decision_hz
        if self.observation == "metric-motion" and (abs(back - round(back)) > 1e-9 * back or round(back) < 1):
            raise ValueError(f"observation='metric-motion' looks back {MOTION_LOOKBACK} s, which must be a whole "
                             f"number of decision periods; decision_hz={self.decision_hz!r} gives {back:g}")
        steps = self.world.mission_time * self.decision_hz
        if abs(steps - round(steps)) > 1e-9 * steps:
            raise ValueError(
                f"mission_time={self.world.mission_time} s must be a whole number of decision "
                f"periods at decision_hz={self.decision_hz}"
            )

    @property
    def substeps(self) -> int:
        """Physics steps per decision."""
        return round(1.0 / (self.decision_hz * self.dt))

    @property
    def filter_calls(self) -> int:
        """Velocity-filter calls per decision (1 unless ``filter_hz`` asks for more)."""
        return 1 if self.filter_hz is None else filter_calls(self.filter_hz, self.decision_hz)

    @property
    def tick_substeps(self) -> int:
        return round(1.0 / (self.tick_hz * self.dt))

    @property
    def max_decisions(self) -> int:
        return round(self.world.mission_time * self.decision_hz)
