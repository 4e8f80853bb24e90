"""Report helpers shared by the report scripts (``scripts/time_ratio.py``, ``train_report.py``,
``sweep_tables.py``) and the design record's probes (``scripts/research/``): what they compute from
the episode rows of result files and from training logs.

An episode row is a dict as ``python -m uavnav_mj.eval`` writes it under ``"episodes"``: at least
``world``, ``method``, ``seed``, ``outcome`` and ``mission_time`` (``start_distance`` for the
straight-line ratio). Result files may be stored compressed (:mod:`uavnav_mj.core.resultfiles`).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from uavnav_mj.core import resultfiles
from uavnav_mj.core.config import EnvConfig
from uavnav_mj.core.outcomes import count as count_outcomes
from uavnav_mj.core.stats import sum_ratio
from uavnav_mj.eval import DEFAULT_SEED, evaluate
from uavnav_mj.policies.policy import Policy

PAPER_TABLE_I = {"mptd3-pbrs-fixed": (774, 396.53), "mptd3-pbrs-random": (962, 267.29)}
"""The paper's Table I, per policy: (test successes of 1000, test mean steps)."""
PAPER_TABLE_II = {"mptd3-baseline-random": (91.07, 95.6, 336.78, 328.89),
                  "mptd3-pbrs-random": (91.58, 96.2, 270.3, 267.29)}
"""The paper's Table II, per policy: (train success %, test success %, train mean steps, test mean steps)."""


def read_episodes(path: str | Path) -> list[dict]:
    """The episode rows of a result JSON, or of every result JSON in a folder together (an acceptance
    run's chunks), plain or compressed; ``FileNotFoundError`` if there is none."""
    path = Path(path)
    found = resultfiles.files(path) if path.is_dir() else [path] if resultfiles.exists(path) else []
    if not found:
        raise FileNotFoundError(f"{path}: no such file, nor a folder of result JSONs")
    return [e for f in found for e in resultfiles.read_json(f)["episodes"]]


def successes(episodes: list[dict], method: str, world: str) -> tuple[int, int]:
    """(successes, episodes) of ``method`` in ``world``."""
    mine = [e for e in episodes if e["method"] == method and e["world"] == world]
    return sum(e["outcome"] == "success" for e in mine), len(mine)


def success_times(episodes: list[dict], method: str) -> dict[str, dict[int, float]]:
    """``{world: {seed: mission_time}}`` of the method's successful episodes."""
    times: dict[str, dict[int, float]] = {}
    for e in episodes:
        if e["method"] == method and e["outcome"] == "success":
            times.setdefault(e["world"], {})[e["seed"]] = e["mission_time"]
    return times


def paired_ratios(episodes: list[dict], a: str, b: str, episodes_b: list[dict] | None = None) -> dict[str, dict]:
    """Paired mission-time ratios of method ``a`` over method ``b``, per world where both ran:
    ``{world: {"ratio", "ci95", "seeds", "mean_a", "mean_b", "a_faster", "median_episode_ratio"}}``
    over the seeds both reached the target on (the ratio of summed times, with the bootstrap of
    :func:`~uavnav_mj.core.stats.sum_ratio` over those seeds). B's episodes come from ``episodes_b``
    when given (two policies flown by the same method), else from ``episodes``."""
    times_a = success_times(episodes, a)
    times_b = success_times(episodes if episodes_b is None else episodes_b, b)
    out = {}
    for world in sorted(set(times_a) & set(times_b)):
        ta, tb = times_a[world], times_b[world]
        seeds = sorted(set(ta) & set(tb))
        if not seeds:
            continue
        x, y = np.array([ta[s] for s in seeds]), np.array([tb[s] for s in seeds])
        out[world] = {**sum_ratio(x, y), "mean_a": float(x.mean()), "mean_b": float(y.mean()),
                      "a_faster": float(np.mean(x < y)), "median_episode_ratio": float(np.median(x / y))}
    return out


def over_straight_line(episodes: list[dict], method: str, v_max: float = EnvConfig.v_max) -> dict[str, dict]:
    """``{world: {"ratio", "ci95", "seeds"}}``: the method's summed mission times over its summed straight-line
    times (start distance / ``v_max``), over its successful episodes in each world."""
    out = {}
    for world in sorted({e["world"] for e in episodes if e["method"] == method}):
        succ = [e for e in episodes if e["world"] == world and e["method"] == method and e["outcome"] == "success"]
        if not succ:
            continue
        out[world] = sum_ratio(np.array([e["mission_time"] for e in succ]),
                               np.array([e["start_distance"] / v_max for e in succ]))
    return out


def ratio_text(name: str, r: dict | None) -> str:
    """One paired ratio (an entry of :func:`paired_ratios`, or None where nothing paired) in one phrase:
    ``NAME 0.912 (0.880-0.944, 87 ep.)``."""
    return f"{name}: none paired" if r is None else \
        f"{name} {r['ratio']:.3f} ({r['ci95'][0]:.3f}-{r['ci95'][1]:.3f}, {r['seeds']} ep.)"


def collision_summary(row: dict) -> dict:
    """What a collided episode's row says of the collision (its ``collision_report``): what was hit,
    the shield's decisions without an admissible command and the v* tracking error in the last
    2 s, and the hindsight verdict with its escape (``None`` where a field is missing)."""
    rep = row.get("collision_report") or {}
    hind = rep.get("hindsight") or {}
    esc = hind.get("escape") or {}
    return {"world": row.get("world"), "seed": row.get("seed"), "outcome": row.get("outcome"),
            "mission_time": float(row["mission_time"]),
            "obstacle_moving": rep.get("obstacle_moving"), "obstacle_speed": rep.get("obstacle_speed"),
            "obstacle_radius": rep.get("obstacle_radius"), "shield_unsafe": row.get("shield_unsafe"),
            "last_2s_shield_unsafe": rep.get("last_2s_shield_unsafe"),
            "last_2s_tracking_error_mean": rep.get("last_2s_tracking_error_mean"),
            "avoidable": hind.get("avoidable"),
            "escape": {k: esc[k] for k in ("manoeuvre", "seconds_before_impact") if k in esc}}


def collision_text(c: dict) -> str:
    """One line of a :func:`collision_summary`: what was hit, the last 2 s, the hindsight verdict."""
    what = (f"a cylinder moving at {c.get('obstacle_speed') or 0:.2f} m/s" if c.get("obstacle_moving")
            else "a static cylinder")
    esc = c.get("escape") or {}
    verdict = (f"avoidable in hindsight: {esc.get('manoeuvre')} {esc.get('seconds_before_impact')} s before"
               if c.get("avoidable") else "not avoidable in hindsight" if c.get("avoidable") is False
               else "no hindsight")
    return (f"{what}; no admissible command in {c.get('last_2s_shield_unsafe')} decisions of the last 2 s; "
            f"v* tracking error {c.get('last_2s_tracking_error_mean')} m/s; {verdict}")


def paper_test(policy: str, episodes: int, workers: int) -> dict:
    """The test of the paper's Tables I and II for ``policy`` (a shipped name or a policy folder):
    ``episodes`` seeded episodes of ``Train-v0`` raw at 1 Hz from seed 1000 (the same for every
    policy), ground-truth outcomes. Returns the success count, the mean steps (1 Hz decisions; all
    episodes, and successful ones), the mean over successes of mission time / (start distance /
    v_max), the outcome counts and the seeds; ``KeyboardInterrupt`` if the run was interrupted."""
    tasks = [("Train", "rl-1hz", DEFAULT_SEED + i) for i in range(episodes)]
    rows, interrupted = evaluate(tasks, policy, workers)
    if interrupted:
        raise KeyboardInterrupt
    v_max = Policy.load(policy).metadata["env_config"]["v_max"]
    ok = [r for r in rows if r["outcome"] != "error"]
    succ = [r for r in ok if r["outcome"] == "success"]
    return {
        "policy": policy, "episodes": len(rows), "errors": len(rows) - len(ok),
        "outcomes": count_outcomes(r["outcome"] for r in ok),
        "success": len(succ), "mean_steps": float(np.mean([r["decisions"] for r in ok])),
        "mean_steps_success": float(np.mean([r["decisions"] for r in succ])) if succ else None,
        "time_over_lower_bound": float(np.mean([r["mission_time"] / (r["start_distance"] / v_max) for r in succ]))
        if succ else None,
        "seeds": [DEFAULT_SEED, DEFAULT_SEED + episodes - 1],
    }


def training_stats(path: str | Path) -> dict:
    """A training run's figures from its ``episodes.csv``, as the paper's Table II reports them: the
    episodes, the last step, the success rate and mean episode length in steps over the whole run
    and over its last 100k steps; ``"_curve"`` holds the (step, success, length) arrays for plots."""
    with Path(path).open(newline="") as f:
        rows = list(csv.DictReader(f))
    step = np.array([int(r["step"]) for r in rows])
    succ = np.array([int(r["success"]) for r in rows])
    length = np.array([int(r["length"]) for r in rows])
    last = step > step.max() - 100_000
    return {"episodes": len(rows), "steps": int(step.max()), "success_rate": float(succ.mean()),
            "mean_steps": float(length.mean()), "success_rate_last100k": float(succ[last].mean()),
            "mean_steps_last100k": float(length[last].mean()), "_curve": (step, succ, length)}
