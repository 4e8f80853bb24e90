"""Every tunable value of the benchmark, with its default and the reason for it, in ONE place.

All classes are frozen dataclasses validated in ``__post_init__``; make variants with
``dataclasses.replace``. Units are SI (m, s, rad); the arena is ``[0, width] x [0, height]``.

Choices the paper leaves open, and why:

* physics ``dt = 0.01 s``: the attitude loop (natural frequency 14 rad/s) is well resolved and
  one ``mj_step`` of the scene costs ~10 us, so a 1 s decision is ~100 steps.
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
        x0, y0, x1, y1 = self.obstacle_region
        if 2 * self.radius_range[1] + 2 * self.min_gap > min(x1 - x0, y1 - y0):
            raise ValueError(
                f"obstacle_region={self.obstacle_region!r} is too small for radius up to "
                f"{self.radius_range[1]} m with min_gap={self.min_gap} m"
            )

    @property
    def diagonal(self) -> float:
        return math.hypot(self.width, self.height)


@dataclass(frozen=True)
class ControllerGains:
    """Gains and limits of the low-level controller (see ``uavnav_mj.controller``)."""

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

    def __post_init__(self) -> None:
        _check_nonnegative(k_T=self.k_T, k_C=self.k_C, k_V=self.k_V, v_c=self.v_c, k_D=self.k_D,
                           k_theta=self.k_theta, k_obs=self.k_obs)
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

    def __post_init__(self) -> None:
        if not isinstance(self.world, WorldConfig):
            raise ValueError(f"world must be a WorldConfig, got {type(self.world).__name__}")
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
        if not isinstance(self.reward, (PBRSReward, BaselineReward)):
            raise ValueError(f"reward must be PBRSReward or BaselineReward, got {self.reward!r}")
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
    def tick_substeps(self) -> int:
        return round(1.0 / (self.tick_hz * self.dt))

    @property
    def max_decisions(self) -> int:
        return round(self.world.mission_time * self.decision_hz)


TRAIN = WorldConfig(
    name="Train",
    width=1000.0,
    height=1000.0,
    n_static=20,
    n_dynamic=5,
    radius_range=(15.0, 40.0),
    obstacle_region=(0.0, 0.0, 1000.0, 1000.0),
    start_region=(10.0, 10.0, 990.0, 990.0),
    target_region=(10.0, 10.0, 990.0, 990.0),
    min_gap=10.0,
    start_clearance=10.0,
    min_start_target_distance=50.0,
    success_radius=10.0,
)

TRAIN_FIXED = WorldConfig(**{**TRAIN.__dict__, "name": "TrainFixed", "fixed_layout_seed": 2024})

DENSE_STATIC = WorldConfig(
    name="DenseStatic",
    width=100.0,
    height=100.0,
    n_static=40,
    n_dynamic=10,
    radius_range=(1.0, 3.0),
    obstacle_region=(0.0, 15.0, 100.0, 85.0),
    start_region=(10.0, 3.0, 90.0, 8.0),
    target_region=(10.0, 92.0, 90.0, 97.0),
    min_gap=2.5,
    success_radius=2.0,
    mission_time=300.0,
)

DENSE_DYNAMIC = WorldConfig(
    name="DenseDynamic",
    width=100.0,
    height=100.0,
    n_static=40,
    n_dynamic=10,
    radius_range=(1.0, 3.0),
    obstacle_region=(10.0, 10.0, 90.0, 90.0),
    start_region=(10.0, 2.0, 90.0, 6.0),
    target_region=(10.0, 10.0, 90.0, 90.0),
    min_gap=2.5,
    target_speed=1.0,
    success_radius=2.0,
    mission_time=300.0,
)

WORLDS: dict[str, WorldConfig] = {w.name: w for w in (TRAIN, TRAIN_FIXED, DENSE_STATIC, DENSE_DYNAMIC)}


def world_name(text: str) -> str:
    """The world a name or a Gymnasium id means: ``DenseStatic``, ``DenseStatic-v0`` and
    ``uavnav_mj/DenseStatic-v0`` are one world. Raises ``ValueError`` naming the accepted ones."""
    name = str(text).removeprefix("uavnav_mj/").removesuffix("-v0")
    if name not in WORLDS:
        accepted = ", ".join(f"{w} (or uavnav_mj/{w}-v0)" for w in WORLDS)
        raise ValueError(f"world {text!r} is not one of: {accepted}")
    return name
