"""Reward terms as pure functions (SPEC section 2). Every term is returned by name, so the env
can log each one and the reward is exactly their sum."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uavnav_mj.core.config import BaselineReward, PBRSReward

REWARDS = {"pbrs": PBRSReward(), "pbrs-exact": PBRSReward(gamma=0.99), "baseline": BaselineReward(),
           "pbrs-cautious": PBRSReward(k_C=300.0), "pbrs-2hz": PBRSReward(k_V=0.025),
           "pbrs-brake": PBRSReward(k_B=1.0), "pbrs-brake-walls": PBRSReward(k_B=1.0, brake_walls=True),
           "pbrs-intervention": PBRSReward(k_I=0.5)}
"""The reward names the environment (``UavNavEnv(reward=...)``) and ``train --reward`` accept.
``pbrs-cautious`` is ours, not the paper's: its reward with a failure (collision or exit) costing
300 instead of 100, so that a risky shortcut through a dense field stops paying (a diagnostic,
``scripts/research/collision_geometry.py``: the raw policy's fan returned the cylinder it hit at its last
sensing in 9 of 10 collisions, 1.4 m away). Measured and not adopted: trained with it, the
shipped configuration collided more, not less (README, "A failure that costs more").
``pbrs-2hz`` is the paper's reward per second of flight for decisions at 2 Hz: the speed term
k_V (v_cmd - v_c) is paid once a decision, so k_V is halved (0.025); the shaping terms telescope
and the terminal ones are paid once, at any rate. ``pbrs-brake`` is ours too: the paper's reward
plus a stopping-distance penalty of weight k_B = 1 (``stopping_overlap``), paid in every state in
which a fan return lies closer than the UAV needs to stop short of it: the diagnostic's collisions
are flights into cylinders seen a second's flight ahead (README, "A stopping distance in the
reward"). ``pbrs-brake-walls`` counts the arena's walls in that penalty as well (README, "The
walls in the stopping distance"). ``pbrs-intervention`` (ours, issue 34) adds a penalty on the safety
filter's intervention, k_I = 0.5 (``PBRSReward.k_I``): an intervention of v_max / 2 in every call
costs a quarter of what a decision's progress at full speed pays (k_D 5 m = 1.0). For training
with the filter in the loop only."""

FAILURES = ("collision", "out_of_bounds")


@dataclass(frozen=True)
class RewardState:
    """What the rewards read from one observation: distance to target d_t (m), alignment angle
    alpha (rad, in [0, pi]), forward fan ranges normalised by r_cap."""

    d_t: float
    alpha: float
    fan: np.ndarray
    brake: float = 0.0
    """``stopping_overlap`` of this sensing, in [0, 1]; computed only for a reward with k_B > 0."""
    intervention: float = 0.0
    """The mean over the decision's filter calls of |v* - v_des| / v_max (at most 2 where |v*| <= v_max);
    computed only for a reward with k_I > 0."""


def wall_returns(x: float, y: float, vx: float, vy: float, width: float,
                 height: float) -> tuple[np.ndarray, np.ndarray]:
    """The arena's walls as returns for ``stopping_overlap``: the distances to the east, north, west
    and south walls of ``[0, width] x [0, height]`` (m) and the velocity toward each (m/s)."""
    return np.array([width - x, height - y, x, y]), np.array([vx, vy, -vx, -vy])


def stopping_overlap(ranges: np.ndarray, closing: np.ndarray, r_uav: float, a_max: float, tau: float) -> float:
    """How far the nearest return lies inside the UAV's stopping distance, in [0, 1].

    For each ray, with range d (m) and closing speed c = v . u (m/s, the velocity along the ray's
    unit vector u), the UAV needs c tau + c^2 / (2 a_max) to stop short of the return's surface
    point: one decision's flight at c (tau, s: it cannot react sooner) and braking at a_max. The
    overlap of the ray is 1 - max(d - r_uav, 0) / need where that is positive and c > 0, else 0;
    the result is the largest over the rays: 0 with room to stop before every return, 1 at contact
    while closing."""
    d = np.asarray(ranges, dtype=np.float64)
    c = np.asarray(closing, dtype=np.float64)
    if d.shape != c.shape:
        raise ValueError(f"ranges {d.shape} and closing speeds {c.shape} must have one entry a ray")
    if a_max <= 0.0 or tau < 0.0:
        raise ValueError(f"a_max must be > 0 and tau >= 0, got a_max={a_max!r}, tau={tau!r}")
    closing_rays = c > 0.0
    if not np.any(closing_rays):
        return 0.0
    c = c[closing_rays]
    need = c * tau + c * c / (2.0 * a_max)
    gap = np.maximum(d[closing_rays] - r_uav, 0.0)
    return float(np.max(np.maximum(0.0, 1.0 - gap / need)))


def potential(cfg: PBRSReward, s: RewardState) -> float:
    """Phi(s) = Phi_D + Phi_theta + Phi_obs."""
    return sum(potential_terms(cfg, s).values())


def potential_terms(cfg: PBRSReward, s: RewardState) -> dict[str, float]:
    return {
        "D": -cfg.k_D * s.d_t,
        "Theta": -cfg.k_theta * abs(s.alpha),
        "obs": cfg.k_obs * float(np.sum(s.fan)),
    }


def pbrs_terms(cfg: PBRSReward, prev: RewardState, cur: RewardState, outcome: str | None,
               v_cmd: float, potentials: tuple[dict[str, float], dict[str, float]] | None = None) -> dict[str, float]:
    """Terms of the paper's reward for the transition prev -> cur.

    ``outcome`` is None while the episode runs, else "success", "collision", "out_of_bounds" or
    "timeout". Exact PBRS (``cfg.gamma`` set): F = gamma Phi(s') - Phi(s) with Phi(s') = 0 when
    s' is terminal (a time-out is not terminal). Paper form (``gamma=None``): F = Phi(s') - Phi(s).
    ``potentials``: ``(potential_terms(cfg, prev), potential_terms(cfg, cur))`` if already computed.
    """
    terminal = outcome in ("success",) + FAILURES
    p_prev, p_cur = potentials if potentials is not None else (potential_terms(cfg, prev), potential_terms(cfg, cur))
    gamma = 1.0 if cfg.gamma is None else cfg.gamma
    zero_next = terminal and cfg.gamma is not None
    shaping = {k: (0.0 if zero_next else gamma * p_cur[k]) - p_prev[k] for k in p_prev}
    terms = {
        "reward_T": cfg.k_T if outcome == "success" else 0.0,
        "reward_C": -cfg.k_C if outcome in FAILURES else 0.0,
        "reward_V": cfg.k_V * (v_cmd - cfg.v_c),
        "reward_D": shaping["D"],
        "reward_Theta": shaping["Theta"],
        "reward_obs": shaping["obs"],
    }
    if cfg.k_B > 0.0:  # ours; the paper's reward logs its six terms only
        terms["reward_B"] = -cfg.k_B * cur.brake
    if cfg.k_I > 0.0:
        terms["reward_I"] = -cfg.k_I * cur.intervention
    return terms


def baseline_terms(cfg: BaselineReward, cur: RewardState, outcome: str | None, v_cmd: float,
                   diagonal: float, r_cap: float) -> dict[str, float]:
    """Terms of the heuristic baseline reward (an approximation of Xu et al. 2022)."""
    d_min = float(np.min(cur.fan)) * r_cap if len(cur.fan) else math.inf
    prox = max(0.0, 1.0 - d_min / cfg.prox_range)
    return {
        "reward_T": cfg.k_T if outcome == "success" else 0.0,
        "reward_C": -cfg.k_C if outcome in FAILURES else 0.0,
        "reward_lowv": -cfg.k_lowv if v_cmd < cfg.v_c else 0.0,
        "reward_dist": -cfg.k_dist * cur.d_t / diagonal,
        "reward_align": -cfg.k_align * abs(cur.alpha) / math.pi,
        "reward_prox": -cfg.k_prox * prox * prox,
    }
