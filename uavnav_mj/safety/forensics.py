"""Every collision explained: what was hit, what the filter did before, and whether it was avoidable.

The cylinders' motion and the target's do not depend on the UAV and replay exactly from the
seed, and the UAV's flight depends only on the setpoints it was given: the velocity v* and the
heading theta_A (the yaw the attitude loop tracks, which the env re-synchronises to v* except when
|v*| < 1e-3 m/s, where the action's own heading stays). So a collision can be replayed bit for bit
from its seed and its v* and heading logs (``replay``), and changed at any decision: the
hindsight search (``hindsight``) starts from the state at decisions in the last 2 s before impact
and holds evasive commands on the real physics (full braking, full speed to either side of the
flown velocity, reversal, and eight headings at full speed). A collision is *unavoidable* only if
none of them survives until 2 s after the original impact.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np


class ReplayFilter:
    """A velocity filter that replays ``log`` (n, 2) of v* and, from decision ``switch`` on, holds ``command``."""

    def __init__(self, log: np.ndarray, switch: int, command: np.ndarray) -> None:
        self.log, self.switch, self.command = np.asarray(log, float), int(switch), np.asarray(command, float)
        self.reset()

    def reset(self) -> None:
        self.k = 0

    def __call__(self, inp) -> np.ndarray:
        k = self.k
        self.k += 1
        return self.log[k].copy() if k < self.switch else self.command.copy()


def collision_record(env, events: list[tuple]) -> dict[str, Any]:
    """What was hit (ground truth at the end of the episode) and the filter's last 2 s."""
    xy, radii, vel = env.obstacles()
    p = env.position[:2]
    gap = np.hypot(*(xy - p).T) - radii - env.config.r_uav
    j = int(np.argmin(gap))
    speed = float(np.hypot(*vel[j]))
    last = [e for e in events if e[0] >= events[-1][0] - 2.0 + 1e-9] if events else []
    if not last:
        return {"obstacle": int(j), "obstacle_moving": speed > 0.0, "obstacle_speed": round(speed, 3),
                "obstacle_radius": round(float(radii[j]), 3), "gap_at_end_m": round(float(gap[j]), 3)}
    err = [math.hypot(a[6] - b[8], a[7] - b[9]) for a, b in zip(last[:-1], last[1:])]
    return {
        "obstacle": int(j), "obstacle_moving": speed > 0.0, "obstacle_speed": round(speed, 3),
        "obstacle_radius": round(float(radii[j]), 3), "gap_at_end_m": round(float(gap[j]), 3),
        "last_2s_qp_infeasible": int(sum(bool(e[1]) for e in last)),
        "last_2s_fallbacks": sorted({e[2] for e in last if e[2]}),
        "last_2s_shield_overrides": int(sum(bool(e[3]) for e in last)),
        "last_2s_shield_unsafe": int(sum(not e[4] for e in last)),
        "last_2s_tracking_error_mean": round(float(np.mean(err)), 3) if err else None,
        "last_2s_tracking_error_max": round(float(np.max(err)), 3) if err else None,
    }


def evasive_commands(velocity: np.ndarray, v_max: float) -> list[tuple[str, np.ndarray]]:
    """Full braking, full speed to either side of ``velocity``, reversal, and 8 headings at v_max."""
    speed = float(np.hypot(*velocity))
    d = velocity / speed if speed > 1e-6 else np.array([1.0, 0.0])
    out = [("brake", np.zeros(2)), ("left", v_max * np.array([-d[1], d[0]])),
           ("right", v_max * np.array([d[1], -d[0]])), ("reverse", -v_max * d)]
    for k in range(8):
        a = k * math.pi / 4
        out.append((f"heading {45 * k}", v_max * np.array([math.cos(a), math.sin(a)])))
    return out


def replay(world, seed: int, v_star_log: np.ndarray, decisions: int, decision_hz: float = 10.0,
           heading_log: np.ndarray | None = None, command: np.ndarray | None = None):
    """A ``UavNavEnv`` of ``world`` reset at ``seed`` and flown ``decisions`` decisions on the logged
    v* (and, given ``heading_log``, the logged heading commands theta_A: ``env.heading_command``
    after each original step); then its filter holds ``command`` (default zero) for every later
    step. The original episode is reproduced bit for bit when both logs are given; without
    ``heading_log`` only where the heading follows v* (a filter's policy-free command, as
    ``goal-cbf``'s). Raises ``RuntimeError`` if the replay ends before ``decisions`` (the logs do not
    reproduce a flight that went on that long). The caller closes the env."""
    from uavnav_mj.task.env import UavNavEnv

    log = np.asarray(v_star_log, float)
    if not 0 <= decisions <= len(log):
        raise ValueError(f"decisions={decisions} must be in [0, {len(log)}], the v* log's length")
    if heading_log is not None and len(heading_log) < decisions:
        raise ValueError(f"heading_log has {len(heading_log)} entries, expected at least decisions={decisions}")
    env = UavNavEnv(world, decision_hz=decision_hz,
                    velocity_filter=ReplayFilter(log, decisions, np.zeros(2) if command is None else command))
    env.reset(seed=seed)
    for k in range(decisions):
        if heading_log is not None:
            env.heading_command = float(heading_log[k])
        _, _, terminated, truncated, info = env.step(np.zeros(2))
        if (terminated or truncated) and k < decisions - 1:
            env.close()
            raise RuntimeError(f"the replay of seed {seed} ended at decision {k + 1} ({info['outcome']}), before "
                               f"decision {decisions}: the logs do not reproduce the episode")
    return env


def hindsight(world, seed: int, v_star_log: np.ndarray, impact_decision: int, decision_hz: float = 10.0,
              window_s: float = 2.0, after_s: float = 2.0, every: int = 2,
              heading_log: np.ndarray | None = None) -> dict[str, Any]:
    """Search for an escape from the state at every ``every``-th decision of the last ``window_s``
    before impact: replay the logged v* (and headings, ``replay``), then hold each evasive command
    until ``after_s`` after the original impact. Returns ``{"avoidable": bool, "escape": {...} or
    None, "tried": n}``."""
    log = np.asarray(v_star_log, float)
    n_window = round(window_s * decision_hz)
    end = impact_decision + round(after_s * decision_hz)
    tried = 0
    for switch in range(impact_decision - 1, max(-1, impact_decision - 1 - n_window), -every):
        probe = replay(world, seed, log, switch, decision_hz, heading_log)
        vel = probe.velocity
        probe.close()
        for name, cmd in evasive_commands(vel, probe.config.v_max):
            tried += 1
            env = replay(world, seed, log, switch, decision_hz, heading_log, cmd)
            outcome = "running"
            for _ in range(end - switch):
                _, _, terminated, truncated, info = env.step(np.zeros(2))
                outcome = info["outcome"]
                if terminated or truncated:
                    break
            env.close()
            if outcome not in ("collision", "out_of_bounds"):
                return {"avoidable": True, "tried": tried,
                        "escape": {"decision": switch, "seconds_before_impact": round((impact_decision - switch)
                                                                                      / decision_hz, 2),
                                   "manoeuvre": name, "command": [round(float(c), 3) for c in cmd],
                                   "outcome": outcome}}
    return {"avoidable": False, "tried": tried, "escape": None}
