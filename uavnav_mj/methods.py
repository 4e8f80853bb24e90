"""The benchmark's methods (paper Tables III-IV plus ours) and one seeded episode of any of them.

Every method drives the same environment; the filtered ones query the policy at 10 Hz (physically
the same rates as at 1 Hz, see the env's action semantics) and pass its v_des through a filter:

=====================  ==========  ============================================================
method                 decisions   velocity filter
=====================  ==========  ============================================================
``rl-1hz``             1 Hz        none (the policy alone, as trained)
``rl-10hz``            10 Hz       none
``clf-qp``             10 Hz       CLF + boundary CBFs + speed polygon, no obstacle CBF
``clf-cbf-qp``         10 Hz       the paper's filter as written (one circle; hover fallback)
``clf-cbf-qp-novmax``  10 Hz       the same without the speed polygon
``lidar-cbf``          10 Hz       ours: fitted circle per cluster, velocities, deadlock escape
                                   (``LIDAR_PARAMS``); every command through the model-predictive
                                   shield (``uavnav_mj.shield``), which also answers infeasible QPs
``goal-cbf``           10 Hz       no learning: v_des straight at the target at v_max, through
                                   ``lidar-cbf``
``oracle-cbf``         10 Hz       ``lidar-cbf``'s QP and shield on ground-truth circles and speeds
``lidar-cbf-v1``       10 Hz       ``lidar-cbf`` before the shield: the QP with the softened fallback
=====================  ==========  ============================================================
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from uavnav_mj.cbf import CBFParams, FilterStats, GoalSeeker, SafetyFilter
from uavnav_mj.filters import FilterInput, FilterWrapper
from uavnav_mj.shield import Shield, ShieldParams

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
policy at 150k training steps, then fixed."""

SHIELD_PARAMS = ShieldParams()
"""The model-predictive shield of our filters (``uavnav_mj.shield``); fixed before tuning."""
LIDAR_SPEED_MARGIN = 0.3
"""Added to the estimated speed of a LiDAR circle seen moving (>= 0.25 m/s) in the shield's
obstacle sets, m/s. Tuned on seeds 5100-5159 of both dense worlds: 0.5 left 15 and 2 of 60
deadlock time-outs, 0.3 none."""

SNAP_SPEED = 0.3
"""Our filters fly commands slower than this as hover (``SafetyFilter.snap_speed``), m/s."""

METHODS = ("rl-1hz", "rl-10hz", "clf-qp", "clf-cbf-qp", "clf-cbf-qp-novmax", "lidar-cbf", "goal-cbf", "oracle-cbf",
           "lidar-cbf-v1")
PAPER_METHODS = METHODS[:5]
DEFAULT_METHODS = METHODS[:8]
"""The benchmark's default rows (``lidar-cbf-v1`` is run on request, for comparisons)."""


class GoalFilter(FilterWrapper):
    """Replaces the policy's v_des by :class:`GoalSeeker`'s before the inner filter sees it."""

    def __init__(self, inner: SafetyFilter) -> None:
        super().__init__(inner)
        self.seek = GoalSeeker()

    def transform(self, inp: FilterInput) -> FilterInput:
        return dataclasses.replace(inp, v_des=self.seek(inp.position, inp.target, inp.v_max))


@dataclass(frozen=True)
class Method:
    name: str
    decision_hz: float
    uses_policy: bool

    def make_filter(self, backend: str = "daqp"):
        n = self.name
        if n in ("rl-1hz", "rl-10hz"):
            return None
        if n == "clf-qp":
            return SafetyFilter(PAPER_PARAMS, source="none", fallback="hover", backend=backend)
        if n == "clf-cbf-qp":
            return SafetyFilter(PAPER_PARAMS, source="paper", fallback="hover", backend=backend)
        if n == "clf-cbf-qp-novmax":
            return SafetyFilter(dataclasses.replace(PAPER_PARAMS, speed_polygon=False), source="paper",
                                fallback="hover", backend=backend)
        ours = {"source": "clusters", "fallback": "shield", "escape": True, "backend": backend,
                "shield": Shield(SHIELD_PARAMS), "lidar_speed_margin": LIDAR_SPEED_MARGIN,
                "snap_speed": SNAP_SPEED}
        if n == "lidar-cbf":
            return SafetyFilter(LIDAR_PARAMS, **ours)
        if n == "goal-cbf":
            return GoalFilter(SafetyFilter(LIDAR_PARAMS, **ours))
        if n == "oracle-cbf":
            return SafetyFilter(LIDAR_PARAMS, **{**ours, "source": "oracle"})
        if n == "lidar-cbf-v1":  # the design before the shield, for the comparison of mission times
            return SafetyFilter(LIDAR_PARAMS, source="clusters", fallback="soften", escape=True, backend=backend)
        raise AssertionError(n)


def method(name: str) -> Method:
    if name not in METHODS:
        raise ValueError(f"method={name!r} is not one of {METHODS}")
    return Method(name, 1.0 if name == "rl-1hz" else 10.0, name != "goal-cbf")


SAFETY_METHODS = ("lidar-cbf", "goal-cbf", "oracle-cbf")
"""The methods that claim safety: each of their collisions gets a hindsight search (``uavnav_mj.forensics``)."""


def run_episode(env, policy, seed: int, frame_hook=None, explain: bool = False) -> dict[str, Any]:
    """One seeded episode of ``env`` (a ``UavNavEnv`` built for a method) driven by ``policy``
    (``None``: zero actions, for methods whose filter ignores v_des). ``frame_hook(env, info)``
    is called after reset and after every decision (video). A collision row gets a
    ``collision_report`` (what was hit, the filter's last 2 s) and, with ``explain``, the hindsight
    search for an escape on the real physics. Returns the result row."""
    obs, info = env.reset(seed=seed)
    start_distance = float(np.linalg.norm(info["position"][:2] - info["target"]))
    if frame_hook is not None:
        frame_hook(env, info)
    done = False
    zero = np.zeros(2)
    v_stars = []
    while not done:
        action = policy(obs) if policy is not None else zero
        obs, _, terminated, truncated, info = env.step(action)
        v_stars.append(info["v_star"])
        done = terminated or truncated
        if frame_hook is not None:
            frame_hook(env, info)
    row: dict[str, Any] = {
        "seed": seed, "outcome": info["outcome"], "crash": bool(info["crash"]),
        "mission_time": float(info["mission_time"]), "decisions": int(info["decisions"]),
        "start_distance": start_distance,
        "min_clearance": float(info.get("min_clearance", math.nan)),
    }
    filt = env.velocity_filter
    st = getattr(filt, "stats", None)  # any VelocityFilter may run; ours keep FilterStats
    if info["outcome"] == "collision":
        from uavnav_mj import forensics

        events = getattr(st, "events", [])
        report = forensics.collision_record(env, events)
        report["hindsight"] = (forensics.hindsight(env.config.world, seed, np.array(v_stars), len(v_stars),
                                                   env.config.decision_hz) if explain else None)
        row["collision_report"] = report
    if isinstance(st, FilterStats):
        times = np.asarray(st.solve_times)
        row.update({
            "qp_solves": st.solves, "qp_infeasible": st.infeasible, "fallback_hover": st.fallback_hover,
            "fallback_soften": st.fallback_soften, "fallback_shield": st.fallback_shield,
            "constraints_formed": st.constraints_formed,
            "formed_inside": st.formed_inside, "steps_inside": st.steps_inside, "escapes": st.escapes,
            "shield_overrides": st.shield_overrides, "shield_unsafe": st.shield_unsafe,
            "intervention_mean": float(np.mean(st.interventions)) if st.interventions else 0.0,
            "qp_times_us": (times * 1e6).round(2).tolist(),
            "filter_times_us": (np.asarray(st.call_times) * 1e6).round(1).tolist(),
        })
    return row
