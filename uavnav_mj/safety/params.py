"""The safety filters' parameters (:class:`CBFParams`, :class:`ShieldParams`) and the presets of the
benchmark's methods (``PAPER_PARAMS``, ``LIDAR_PARAMS``, ``SHIELD_PARAMS``, ...), each with how it
was chosen. ``uavnav_mj.safety.cbf``, ``uavnav_mj.safety.shield`` and ``uavnav_mj.policies.methods``
import them."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass


@dataclass(frozen=True)
class CBFParams:
    """Filter gains and limits. Defaults are the paper variants' (the paper gives no values)."""

    k_clf: float = 1.0
    """CLF rate, 0 < k_clf <= sqrt(2) (v_max - v_T,max)."""
    lambda_slack: float = 1e3
    """Penalty on the CLF and boundary slacks (paper: 'heavy')."""
    lambda_boundary: float | None = None
    """Penalty on the boundary slack alone (None: ``lambda_slack``, the paper's single lambda)."""
    k_cbf: float = 1.0
    """Obstacle CBF gain, 1/s."""
    a_b: float = 1.0
    """Boundary CBF gain, 1/s."""
    margin: float = 1.0
    """Boundary margin m, m."""
    d_act: float = 6.0
    """Activation distance: ring returns (or oracle surfaces) closer than this form constraints, m."""
    d_safe: float = 0.5
    """Added to each obstacle radius, m (>= r_uav)."""
    c_dot_max: float = 2.0
    """Bound on an estimated obstacle-centre speed, m/s (the worlds' fastest cylinder moves at 2)."""
    r_dot_max: float = 2.0
    """Bound on an estimated radius rate, m/s."""
    n_polygon: int = 16
    speed_polygon: bool = True
    soften_penalty: float = 1e6
    # clusters source only
    cluster_gap: float = 1.2
    """Adjacent returns farther apart than this (plus 30 % of the range) start a new cluster, m."""
    fit_tolerance: float = 0.05
    """RMS residual below which a circle fit is accepted, m."""
    max_fit_radius: float = 20.0
    moving_margin: float = 0.0
    """Extra radius per m/s of a circle's estimated speed, s: a moving cylinder can reverse at once
    (an elastic reflection), and the UAV needs about this long to reverse too (0: the paper's)."""
    d_perceive: float | None = None
    """clusters source: returns closer than this are clustered and tracked (None: ``d_act``); only
    circles whose surface is closer than ``d_act`` form QP constraints, the shield sees them all, m"""
    lag_lookahead: float = 0.0
    """Obstacle and boundary barriers are evaluated at p + lag_lookahead * v_measured, where the
    UAV will be if its velocity lags the command by that long, s (0: at p, the paper's)."""
    # deadlock escape (``SafetyFilter(escape=True)``)
    escape_speed: float = 0.3
    """The UAV counts as stuck while its measured speed is below this, m/s ..."""
    escape_min_distance: float = 3.0
    """... it is farther than this from the target, m, and some obstacle circle is in the QP."""
    escape_after: float = 2.0
    """Stuck this long starts an escape, s."""
    escape_speed_fraction: float = 0.5
    """An escape adds a tangential velocity of this fraction of v_max around the nearest circle,
    toward the target's side."""
    escape_duration: float = 2.0
    """How long an escape's tangential velocity is added, s."""

    def __post_init__(self) -> None:
        for name in ("k_clf", "lambda_slack", "k_cbf", "a_b", "d_act", "soften_penalty", "cluster_gap",
                     "fit_tolerance", "max_fit_radius", "escape_speed_fraction", "escape_duration"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        for name in ("margin", "d_safe", "c_dot_max", "r_dot_max", "lag_lookahead", "moving_margin", "escape_speed",
                     "escape_min_distance", "escape_after"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        if self.lambda_boundary is not None and not (math.isfinite(self.lambda_boundary) and self.lambda_boundary > 0):
            raise ValueError(f"lambda_boundary must be None or a finite number > 0, got {self.lambda_boundary!r}")
        if not isinstance(self.n_polygon, int) or self.n_polygon < 3:
            raise ValueError(f"n_polygon must be an integer >= 3, got {self.n_polygon!r}")

    def check(self, v_max: float, target_speed_max: float) -> None:
        """The paper's feasibility conditions, with both sides in the message."""
        if self.speed_polygon and v_max < self.c_dot_max + self.r_dot_max:
            raise ValueError(
                f"v_max = {v_max} m/s must be >= c_dot_max + R_dot_max = {self.c_dot_max} + {self.r_dot_max} "
                f"= {self.c_dot_max + self.r_dot_max} m/s for the obstacle CBF to stay feasible"
            )
        bound = math.sqrt(2.0) * (v_max - target_speed_max)
        if self.k_clf > bound:
            raise ValueError(
                f"k_clf = {self.k_clf} must be <= sqrt(2) (v_max - v_T,max) = sqrt(2) ({v_max} - "
                f"{target_speed_max}) = {bound:.4f} for the CLF to stay feasible"
            )


@dataclass(frozen=True)
class ShieldParams:
    """Horizon, margins and candidate set of :class:`Shield`."""

    horizon: float = 2.0
    """prediction horizon, s (covers braking from v_max plus the delay)"""
    step: float = 0.1
    """time grid of the check, s (at 7 m/s of closing speed the chord between two samples sags
    0.7^2 / (8 * 1.6) = 0.04 m into the smallest disc, r = 1 + 0.35 + 0.25 m; part of ``clearance``)"""
    clearance: float = 0.25
    """kept beyond r_uav + R at every instant, m"""
    wall_clearance: float = 0.5
    """kept between the UAV's centre and the arena's walls, m (the episode ends when it leaves)"""
    speeds: tuple[float, ...] = (0.25, 0.5, 0.75, 1.0)
    """candidate speeds as fractions of v_max"""
    n_headings: int = 24
    reversal_speed: float = 0.3
    """a nominal that reverses the command being flown (both at least this fast, m/s, and more
    than 90 degrees apart) is flown as braking first: a yaw setpoint flipped back and forth every
    decision makes the attitude loop drift off both commands (measured), which no vehicle model
    of this kind predicts; 0 disables"""
    reversal_of_velocity: bool = False
    """judge a nominal's reversal against the velocity flown when the command being flown is slower
    than ``reversal_speed`` (after a brake). Off in the shipped design (acceptance round 2); its
    three LiDAR-side collisions came through that gap: a reversal braked to zero, then the next
    turned command flown (README, acceptance round 2)"""
    urgency: float = 1.0
    """when no command is admissible, violations at time t weigh exp(-t / urgency) (s)"""
    reach_margin: float = 1.0
    """obstacles farther than the UAV can get in the horizon (plus this) are not checked, m"""
    evasive_backups: bool = True
    """when no candidate is admissible held on or braked from, try each with the evasive backups
    (eight headings at full speed) before giving up"""
    unsafe_no_reversal: bool = True
    """when no command is admissible, candidates that reverse the command being flown (as in
    ``reversal_speed``) do not compete, unless all do"""
    commit: float = 0.25
    """after a decision with no admissible command, the next keeps the command being flown while
    its score is at most this fraction worse than the best (0: re-choose freely)"""
    turns: tuple[float, ...] = ()
    """extra candidates: the nominal turned by each of these angles, either way, at its own speed
    (degrees; empty: none, round 4's design). The grid's nearest admissible command to a 5 m/s
    nominal is often the nominal scaled to 3/4 (1.25 m/s away) rather than a 15 degree turn at full
    speed (1.3 m/s away), so a blocked flight slows down where it could turn. A probe, off: turns of
    5, 10, 15, 20, 30 and 45 degrees gave the goal seeker 0.99 (0.97-1.02) / 0.98 (0.94-1.02) of its
    time without them (DenseStatic / DenseDynamic, tuning seeds 5000-5099, paired, round 4's 2 s
    horizon): no difference shown"""
    likely_weight: float = 1.0
    """when no command is admissible against the bounded-speed sets: 0, the sets alone decide;
    otherwise the pairs that miss the obstacles' likely motion (each moving on at its present
    velocity; bare distance) compete alone, and if none does, its violation, times this weight,
    is added to the score (``Shield.least_unsafe``)"""
    likely_buffer: float = 0.0
    """by how much a pair must miss the obstacles' likely motion to count as missing it, m (0: bare
    distance, the shipped design). A probe after acceptance round 6, not adopted: one of its
    collisions (130190) followed 2.8 s in which the fallback flew pairs that missed the likely
    motion by 5-90 mm while hundreds of others missed it too (``docs/benchmark.md``, round 6). At
    0.25 m, round 21's policy through the tracked filter under all four faults (tuning seeds
    5200-5599, 800 episodes, paired) had the same 2 collisions in the same episodes, a minimum
    clearance +0.003 m (-0.001 to +0.008) higher where it had a decision with no admissible command,
    and 0.998-1.000 of the time: no difference shown (``docs/results/tracker-round7/probe.md``)"""
    likely_keep: float = 0.0
    """when no command is admissible and > 0: keep away from the obstacles' likely motion first, m.
    Each pair's least bare margin to the likely motion over the horizon, capped at this, is the
    first key of the fallback's choice: only the pairs within ``LIKELY_KEEP_TIE`` of the largest
    capped margin compete, on the sets' score (the discounted violation). 0: off, the shipped
    design (``likely_buffer``'s test, whose decisions it leaves to the bit). ``likely_buffer`` asks
    a pair to miss the likely motion by a fixed margin and otherwise falls back to the violation,
    which is zero for every pair that misses it at all, so a margin shrinking from 0.9 m to 5 mm
    costs nothing there (acceptance round 6's 130190); this key prefers the pair that keeps the
    most, up to the cap. Evaluated in NumPy (the compiled pass does not know it). A probe, off: at
    0.5 m, round 21's policy under all four faults (tuning seeds 5600-6099 of both dense worlds,
    1,000 episodes, paired) had 3 collisions against 3, at 0.997 / 1.007 of the time: no difference
    shown (``docs/results/tracker-round8/probe.md``)"""

    def __post_init__(self) -> None:
        for name in ("horizon", "step"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        if self.step > self.horizon:
            raise ValueError(f"step={self.step} must be <= horizon={self.horizon}")
        for name in ("clearance", "wall_clearance", "reach_margin", "likely_buffer", "likely_keep"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        if not self.speeds or not all(0 < s <= 1 for s in self.speeds):
            raise ValueError(f"speeds={self.speeds!r} must be fractions of v_max in (0, 1]")
        if not all(math.isfinite(a) and 0.0 < a < 180.0 for a in self.turns):
            raise ValueError(f"turns={self.turns!r} must be angles in (0, 180) degrees")
        if not isinstance(self.n_headings, int) or self.n_headings < 4:
            raise ValueError(f"n_headings must be an integer >= 4, got {self.n_headings!r}")


LIKELY_KEEP_TIE = 0.05
"""With ``ShieldParams.likely_keep``: the pairs whose capped margin to the likely motion is within
this of the largest compete on the sets' score, m."""

CHI2_2DOF_999 = 13.8155
"""The 99.9 % point of the chi-square distribution with 2 degrees of freedom (the tracker's association gate)."""


@dataclass(frozen=True)
class TrackerParams:
    """The tracker's noise model and bounds."""

    range_sigma: float = 0.05
    """The range noise (one standard deviation) the filter is designed for, m. Fits are accepted
    within ``fit_sigmas`` of it, and every circle is inflated by ``confidence`` of it."""
    fit_sigmas: float = 2.5
    """A circle fit is accepted while its RMS residual is at most ``max(fit_tolerance, fit_sigmas * range_sigma)``."""
    accel_sigma: float = 0.2
    """White-acceleration process noise, m/s^2 (the cylinders move at a constant velocity between
    reflections; a reflection is a manoeuvre, ``manoeuvre_gate``)."""
    speed_prior: float = 3.0
    """The speed bound of a track whose velocity is unknown (a new track's velocity covariance is
    (speed_prior / confidence)^2), m/s."""
    speed_cap: float | None = 3.0
    """The largest speed bound of any track, m/s: a design bound (1.5 x the worlds' fastest
    cylinder), which trims the bound of a young track whose first estimates overshoot. None: no
    cap, a track seen at 4 m/s is bounded at 4 m/s plus its sigmas. Measured, goal-cbf-tracked,
    seeds 5000-5019 of both dense worlds, time over the straight-line bound (static / dynamic) and
    collisions: cap 3: nominal 1.48 / 1.65, 4 m/s cylinders 1.83 / 1.67, 1 of 40; no cap: 1.58 /
    1.76 and 1.80 / 2.02, 0 of 40 (one collision is inside either's interval)."""
    confidence: float = 2.0
    """Standard deviations in every bound (speed, radius)."""
    fit_radius_sigma: float = 0.5
    """A fit whose radius has a larger standard deviation than this is taken as a partial view, m."""
    radius_prior: float = 2.0
    """The radius a partial view's cylinder is assumed to have until a fit of its track measures it,
    m (the dense worlds' cylinders have 1-3 m) ..."""
    radius_prior_sigma: float = 0.6
    """... give or take this (one standard deviation; a uniform 1-3 m has 0.58), m."""
    across_sigma: float = 0.5
    """A single return's centre measurement: standard deviation across the ray (where on the
    surface the ray hit is unknown), m."""
    coast: float = 0.5
    """An unseen track is kept this long, s (at least a decision period: 0 ends every track at the
    next decision, and every obstacle is then new, at ``speed_prior``, all the time)."""
    gate: float = CHI2_2DOF_999
    """Mahalanobis gate of an association (squared)."""
    overlap: float = 0.5
    """A circle the gate leaves over that overlaps a track's by this much is another view of that
    track's obstacle, not a new one, m (cylinders do not overlap one another)."""
    manoeuvre_gate: float | None = CHI2_2DOF_999
    """Two fits in a row whose squared Mahalanobis distance from the track's prediction exceeds this
    are a manoeuvre (a reflection). At the default, equal to ``gate``, these are fits that the gate
    left over and the overlap rule gave to the track. Before the second's update the track forgets
    its velocity: its velocity covariance becomes a new track's (``speed_prior``) and the
    innovation joins its position covariance. The centre then lands near the measurement, and the
    velocity is re-learnt from the next fits (the estimate itself is kept until they come).
    Points and chords never declare one: their placement error is not Gaussian, and on static
    cylinders they did so 107 times in 10 episodes. Nor does one stray fit: any update within it,
    or any partial view, ends the run. None: never.
    Without it a constant-velocity track with ``accel_sigma`` = 0.2 m/s^2 took 1.5-2 s to turn
    after a reflection, its centre up to 2 m behind and its speed bound down to 0.35-0.8 m/s while
    the cylinder flew 2-3 m/s (tuning seeds 5212, 5225, 5226 of DenseStatic, all four faults)."""
    manoeuvre_across_views: bool = False
    """A probe: points and chords leave the manoeuvre rule's run of fits as it is (they neither
    declare a manoeuvre nor end a run); only a fit within ``manoeuvre_gate`` ends it. False: any
    partial view ends the run, the shipped design. A cylinder that reflects every 0.5 s in a
    tight region, seen mostly as chords, had its reflections missed for 2.5 s: its fits beyond the
    gate came between chords (tuning seed 5998 of DenseDynamic, all four faults; its track's speed
    bound was 1.2-1.5 m/s against the cylinder's 2.26). Off: on seeds 5600-6599 of both dense worlds
    (2,000 episodes, paired) 5 collisions against 7, at 0.99-1.01 of the time; no difference shown
    (``docs/results/tracker-round8/probe.md``)."""
    floor_sigmas: float | None = None
    """A probe: the speed memory keeps |v| - this many sigma of the velocity (None: ``confidence``,
    the shipped design; 0: the speed estimate itself). A track seen only as points and chords
    cannot declare a manoeuvre; after a reflection its speed bound sank to the lower confidence
    bound it had held, 1.86 m/s, while the cylinder flew 2.96 m/s (tuning seed 5915 of
    DenseDynamic, all four faults). Off: at 0, with ``manoeuvre_across_views``, 1.14 / 1.15 of the
    time on seeds 5600-6099 (``docs/results/tracker-round8/probe.md``)."""
    consistency: float = 0.0
    """> 0: each track keeps a running mean of its updates' squared Mahalanobis innovations
    (the NIS, 2 degrees of freedom, so 2 where the constant-velocity model holds), each update
    weighing this much, and its speed bound's sigma is multiplied by sqrt(max(1, mean / 2)). 0:
    off, the shipped design. A Kalman track's velocity sigma shrinks with its updates whether the
    model holds or not: a cylinder reflecting every 0.5 s gave innovations of 50-270 for 2.5 s
    while its bound sank to 1.2 m/s against 2.26 (tuning seed 5998 of DenseDynamic), and a
    partial-view track read a wrong velocity at 0.9-1.2 m/s against 1.70 (6493 of DenseStatic;
    both under all four faults). At 0.3: ``TRACKER_PARAMS``, round 8's design."""
    speed_memory: float = 3.0
    """A track's speed bound is never below the lower confidence bound of its speed (|v| -
    ``confidence`` sigma) at any update of the last ``speed_memory`` seconds, s: a reflection turns
    a cylinder's velocity, not its speed, and the shield's sets grow in every direction anyway. 0:
    the bound of the present estimate alone."""

    extents: bool = True
    """A point or a chord whose track a fit has measured is flown around as the cylinder the track
    knows (``Circle.extent``). False: as the view's own circle only (round 3)."""
    stamped_scans: bool = True
    """A late scan is placed where and when it was measured (``FilterInput.scan_time``,
    ``scan_origin``) and its sets grown over its age. False: read at the position now (round 3)."""

    manoeuvre_resets_velocity: bool = False
    """A probe for the next round, off in round 4's design: a confirmed manoeuvre also sets the
    velocity estimate to the prior's mean (0), not only its covariance, so a coasting track does not
    drift along the velocity it had before the reflection. Measured (goal-cbf-tracked, tuning): all
    four faults, seeds 5300-5399, 2 collisions in 200 either way, time over the bound 1.68 / 1.86
    against 1.68 / 1.88; nominal, 5000-5099, 1 in 200 (round 4's design: 0), 1.58 / 1.63. No
    difference shown."""
    prior_until_fit: bool = False
    """A probe for the next round, off in round 4's design: a track seen only as points and chords
    (no fit has measured its radius) keeps ``speed_prior`` as its speed bound. Round 4's two
    collisions of this kind had young partial-view tracks whose bound sank below the cylinder's
    speed (acceptance seeds 110163 and 110002). Measured with the reset above (goal-cbf-tracked,
    all four faults, tuning seeds 5300-5399 of DenseStatic): 0 collisions, but 53 successes in 100
    and 9.0 x the straight-line bound: far cylinders are seen only as points, and every one at
    3 m/s leaves no admissible command. Not a design."""

    def __post_init__(self) -> None:
        if self.manoeuvre_gate is not None and not (math.isfinite(self.manoeuvre_gate) and self.manoeuvre_gate > 0):
            raise ValueError(f"TrackerParams.manoeuvre_gate must be None or a finite number > 0, got "
                             f"{self.manoeuvre_gate!r}")
        if self.floor_sigmas is not None and not (math.isfinite(self.floor_sigmas) and self.floor_sigmas >= 0):
            raise ValueError(f"TrackerParams.floor_sigmas must be None or a finite number >= 0, got "
                             f"{self.floor_sigmas!r}")
        if not (math.isfinite(self.consistency) and 0.0 <= self.consistency <= 1.0):
            raise ValueError(f"TrackerParams.consistency must be a weight in [0, 1], got {self.consistency!r}")
        for name in ("range_sigma", "accel_sigma", "coast", "overlap", "speed_memory"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"TrackerParams.{name} must be a finite number >= 0, got {value!r}")
        if self.speed_cap is not None and not (math.isfinite(self.speed_cap) and self.speed_cap >= self.speed_prior):
            raise ValueError(f"TrackerParams.speed_cap must be None or a finite number >= speed_prior = "
                             f"{self.speed_prior}, got {self.speed_cap!r}")
        for name in ("fit_sigmas", "fit_radius_sigma", "speed_prior", "confidence", "radius_prior",
                     "radius_prior_sigma", "across_sigma", "gate"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"TrackerParams.{name} must be a finite number > 0, got {value!r}")


# ---------------------------------------------------------------------------------- filter presets
PAPER_PARAMS = CBFParams()
"""The paper's variants. The paper gives no gains; these are ours, fixed before any comparison."""

LIDAR_PARAMS = CBFParams(
    k_clf=2.5,  # the CLF asks for >= k_clf / sqrt(2) = 1.8 m/s toward the target: the policy, trained in
    #             1 km worlds, crawls among dense cylinders, and this pulls it through
    lambda_slack=10.0,  # the CLF stays soft against the policy's wishes near the target ...
    lambda_boundary=1e7,  # ... the walls are as hard as the obstacles: squeezed between a cylinder and a
    #                       wall, the softened fallback eats into the cylinder's margin, not the arena
    a_b=0.4,  # the same k tau < 1/4 argument as k_cbf
    margin=1.5,
    k_cbf=0.4,  # k * tau < 1/4 for the quadrotor's velocity lag tau ~ 0.55 s (no overshoot of h = 0)
    d_act=8.0,
    d_perceive=12.0,  # the shield looks farther than the QP: braking from 5 m/s takes 3.7 m, and a
    #                   2 m/s cylinder closes 4 m in 2 s
    d_safe=0.35 + 0.2 + 0.25,  # r_uav + one 0.1 s period at 2 m/s + tracking margin
    moving_margin=0.6,  # +0.6 m per m/s of a cluster's speed: a cylinder can reverse at once (reflection)
    lag_lookahead=0.5,  # barriers at p + 0.5 s * v: where the lagging quadrotor will be
    r_dot_max=0.0,  # fitted radii do not grow; only chord circles change, and they are re-fitted
)
"""Ours. Tuned on seeds 5000-5059 of the dense worlds (the benchmark uses 1000-1099) with the main
policy at 150k training steps, then fixed. The deadlock escape keeps ``CBFParams``' defaults
(``escape_*``: stuck below 0.3 m/s for 2 s more than 3 m from the target -> 2 s at 0.5 v_max)."""

SHIELD_PARAMS = ShieldParams()
"""The model-predictive shield of our filters (``uavnav_mj.safety.shield``); fixed before tuning."""

LIDAR_SPEED_MARGIN = 0.3
"""Added to the estimated speed of a LiDAR circle seen moving (>= 0.25 m/s) in the shield's
obstacle sets, m/s. Tuned on seeds 5100-5159 of both dense worlds: 0.5 left 15 and 2 of 60
deadlock time-outs, 0.3 none."""

TRACKED_PARAMS = dataclasses.replace(LIDAR_PARAMS, k_cbf=2.0)
"""``LIDAR_PARAMS`` for the tracked filter: the shield certifies every command, so the QP's obstacle
gain only shapes the nominal, and at 0.4 it stretched the flights. ``goal-cbf-tracked`` on seeds
5000-5019 of both dense worlds, time over the straight-line bound (static / dynamic): k_cbf 0.4:
1.91 / 2.06; 1.0: 1.56 / 1.70; 2.0: 1.48 / 1.65; 4.0: 1.51 / 1.64; no obstacle rows at all: 1.46 /
1.71, with more decisions where the shield had no admissible command (14 / 8 an episode against
10 / 8). No collision in any of these 240 episodes, nor in 320 more under 5 cm of range noise, 3 m/s
cylinders, 10 % dropout and one update of latency at k_cbf 1 and 2."""

TRACKED_SHIELD_PARAMS = dataclasses.replace(SHIELD_PARAMS, horizon=1.5)
"""The shield of the tracked filters (round 5): a 1.5 s horizon, not 2 s. A full brake from v_max
= 5 m/s commanded at the next decision leaves 0.09 m to fly after 1.5 s on the identified model
(0.02 m after 2 s; ``tests/test_shield.py``), inside the 0.25 m ``clearance``, so the braking
backup still ends at rest within the horizon. The half second cut is growth that no brake needs:
every set's (speed bound x t) and the model's error bound (0.215 m/s x t). Measured on tuning seeds
(``scripts/research/tracker_variants.py``' factories under ``python -m uavnav_mj.eval``), time over
the straight-line bound (DenseStatic / DenseDynamic), nominal, seeds 5000-5099: the goal seeker
1.58 / 1.66 at 2 s, 1.43 / 1.49 at 1.6 s, 1.37 / 1.43 at 1.5 s, 1.38 / 1.40 at 1.4 s; the ensemble
1.81 / 1.99 at 2 s, 1.70 / 1.82 at 1.5 s. Collisions of the goal seeker in 600 fault episodes
(all four faults on 5200-5399, 3 m/s cylinders on 5400-5499): 3 at each of the four horizons; of the
ensemble in 400 (all four on 5200-5299, 3 m/s on 5400-5499): 1 at 2 s, 1 at 1.5 s. The round-2
filters keep ``SHIELD_PARAMS`` (their rows do not move)."""

TRACKER_PARAMS = TrackerParams(consistency=0.3)
"""The obstacle tracker of the ``*-tracked`` methods (``uavnav_mj.safety.tracking``): designed for 5 cm of
range noise and cylinders up to 3 m/s. Round 8: a track's speed bound widens where its own innovations
say the constant-velocity model does not hold (``consistency`` = 0.3). On tuning seeds 5600-7599 of both
dense worlds under all four faults (4,000 episodes, round 21's policy), 6 collisions against round 6's
15 (McNemar p = 0.06 over four looks, not shown), at 1.00-1.04 of the time; nominal, seeds 5600-5849,
1.001 (0.989-1.014) / 1.026 (0.997-1.058) (``docs/results/tracker-round8/probe.md``). Acceptance round 7
(``scripts/research/consistency_rule.py``, seeds 140000-140399) kept it, not shown safer: 4 collisions
against round 6's 4 in 4,800 episodes, at 0.998 / 1.008 of the nominal time."""

TRACKER_PARAMS_R6 = dataclasses.replace(TRACKER_PARAMS, consistency=0.0)
"""The tracker as acceptance round 6 ran it, for ``intervention-lidar-cbf-tracked-r6`` (the comparison)."""

SNAP_SPEED = 0.3
"""Our filters fly commands slower than this as hover (``SafetyFilter.snap_speed``), m/s."""
