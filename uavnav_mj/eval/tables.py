"""The benchmark's tables: one summary row per (world, method) from its episode rows, and the
paper's Tables III and IV beside ours."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from uavnav_mj.core import provenance
from uavnav_mj.core.outcomes import OUTCOMES
from uavnav_mj.core.stats import wilson
from uavnav_mj.policies.methods import OURS_METHODS, method, method_names

OUTCOME_KEYS = OUTCOMES
"""The outcomes counted per table row (``uavnav_mj.core.outcomes.OUTCOMES``)."""

PAPER = {
    "DenseStatic": {
        "rl-1hz": (44, 2, 51, 3, 102.84), "rl-10hz": (73, 4, 22, 1, 74.95), "clf-qp": (75, 24, 1, 0, 52.93),
        "clf-cbf-qp": (99, 1, 0, 0, 59.52), "clf-cbf-qp-novmax": (100, 0, 0, 0, 59.55),
    },
    "DenseDynamic": {
        "rl-1hz": (65, 4, 14, 17, 157.25), "rl-10hz": (79, 3, 10, 8, 118.85), "clf-qp": (59, 38, 3, 0, 45.88),
        "clf-cbf-qp": (98, 2, 0, 0, 55.52), "clf-cbf-qp-novmax": (100, 0, 0, 0, 55.91),
    },
    # Tables I/II: the main (PBRS, random) policy's test success (962 of 1000, so 96.2 per 100) and
    # mean episode steps
    "Train": {"rl-1hz": (96.2, None, None, None, 267.29)},
}


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """One table row from the episode rows of one (world, method)."""
    done = [r for r in rows if r["outcome"] != "error"]
    counts = {k: sum(r["outcome"] == k for r in done) for k in OUTCOME_KEYS}
    succ = [r for r in done if r["outcome"] == "success"]
    ftimes = (np.concatenate([np.asarray(r.get("filter_times_us", []), dtype=float) for r in done])
              if done else [])
    times = np.concatenate([np.asarray(r.get("qp_times_us", []), dtype=float) for r in done]) if done else []
    out: dict[str, Any] = {
        "world": rows[0]["world"], "method": rows[0]["method"], "episodes": len(rows),
        "seeds": sorted(r["seed"] for r in rows), **counts, "errors": len(rows) - len(done),
        "mean_mission_time_s": _mean([r["mission_time"] for r in done]),
        "mean_mission_time_success_s": _mean([r["mission_time"] for r in succ]),
        "min_clearance_m": min((r["min_clearance"] for r in done), default=math.nan),
        "qp_solves": sum(r.get("qp_solves", 0) for r in done),
        "qp_infeasible": sum(r.get("qp_infeasible", 0) for r in done),
        "qp_solve_us_p50": float(np.percentile(times, 50)) if len(times) else None,
        "qp_solve_us_p99": float(np.percentile(times, 99)) if len(times) else None,
        "filter_us_p50": float(np.percentile(ftimes, 50)) if len(ftimes) else None,
        "filter_us_p99": float(np.percentile(ftimes, 99)) if len(ftimes) else None,
        "intervention_mean": _mean([r["intervention_mean"] for r in done if "intervention_mean" in r]),
    }
    hindsight = [r["collision_report"]["hindsight"] for r in done
                 if r["outcome"] == "collision" and (r.get("collision_report") or {}).get("hindsight")]
    if hindsight:
        out["collisions_avoidable"] = sum(h["avoidable"] for h in hindsight)
        out["collisions_unavoidable"] = sum(not h["avoidable"] for h in hindsight)
    n = len(done)
    if n:
        for key in ("success", "collision"):
            lo, hi = wilson(counts[key], n)
            out[f"{key}_rate_ci95"] = [round(lo, 4), round(hi, 4)]
    for key in ("fallback_hover", "fallback_soften", "constraints_formed", "formed_inside", "steps_inside",
                "escapes", "fallback_shield", "shield_overrides", "shield_unsafe"):
        if any(key in r for r in done):
            out[key] = sum(r.get(key, 0) for r in done)
    if "mean_mission_time_s" in out and out["mean_mission_time_s"] is not None:
        out["mean_steps_1hz"] = out["mean_mission_time_s"]  # one 1 Hz step = 1 s of mission time
    return out


def summaries(rows: list[dict[str, Any]], policy: str | None = None,
              versions: dict[str, str] | None = None) -> list[dict[str, Any]]:
    """:func:`summarise` of every (world, method) group of ``rows``, in order of first appearance,
    each with ``versions`` and the policy that drove it added: ``policy``, or the shipped policy a
    registered method is bound to (:attr:`Method.policy`)."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["world"], r["method"]), []).append(r)
    bound = {n: method(n).policy for n in method_names()}
    return [{**summarise(g), "policy": bound.get(g[0]["method"]) or policy, "versions": versions}
            for g in groups.values()]


def _mean(values: list[float]) -> float | None:
    return float(np.mean(values)) if values else None


def _fmt(v, spec: str) -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def paper_figures(world: str, name: str) -> tuple | None:
    """The paper's figures for method ``name`` in ``world`` (``PAPER``), if it reports any: the ensemble's
    rows stand beside those of the paper's method they bind (``ensemble-rl-1hz`` beside ``rl-1hz``)."""
    paper = PAPER.get(world, {})
    return paper.get(name.removeprefix("ensemble-") if name in OURS_METHODS else name)


def format_table(world: str, groups: list[dict[str, Any]]) -> str:
    width = max([19, *(len(g["method"]) + 1 for g in groups)])
    lines = [f"{world}  (ours | paper)",
             f"{'method':<{width}}{'succ':>6}{'coll':>6}{'oob':>5}{'t.o.':>6}{'err':>4}"
             f"{'succ 95% CI':>14}{'coll 95% CI':>14}"
             f"{'time s':>8}{'steps':>8}{'clear m':>8}{'infeas':>7} | {'succ':>5}{'coll':>5}{'oob':>5}{'t.o.':>5}"
             f"{'steps':>8}"]
    for g in groups:
        p = paper_figures(world, g["method"])
        ours = (f"{g['method']:<{width}}{g['success']:>6}{g['collision']:>6}{g['out_of_bounds']:>5}"
                f"{g['timeout']:>6}"
                f"{g['errors']:>4}{_ci(g.get('success_rate_ci95')):>14}{_ci(g.get('collision_rate_ci95')):>14}"
                f"{_fmt(g['mean_mission_time_s'], '.1f'):>8}{_fmt(g.get('mean_steps_1hz'), '.1f'):>8}"
                f"{_fmt(g['min_clearance_m'], '.2f'):>8}{g['qp_infeasible']:>7}")
        theirs = ("" if p is None else "".join(f"{_fmt(v, 'g'):>5}" for v in p[:4]) + f"{_fmt(p[4], '.2f'):>8}")
        lines.append(f"{ours} | {theirs}")
    lines.append(f"({groups[0]['episodes']} episodes each; CI: 95 % Wilson interval of the rate in %, rows whose "
                 "intervals overlap cannot be told apart; time and steps: mean over all episodes; clearance: "
                 "smallest over all episodes, ground truth)")
    return "\n".join(lines)


def _ci(ci) -> str:
    return "-" if not ci else f"{100 * ci[0]:.1f}-{100 * ci[1]:.1f}"


def software_versions() -> dict[str, str]:
    return provenance.software_versions("proxsuite", "daqp")


__all__ = ["OUTCOME_KEYS", "PAPER", "format_table", "paper_figures", "software_versions", "summaries", "summarise"]
