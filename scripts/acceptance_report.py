"""Aggregate the acceptance runs (docs/results/acceptance/*.json, written by scripts/acceptance.sh).

Prints and writes (docs/results/acceptance.md and .json) one row per world and method: episodes,
success / collision / time-out counts with 95 % Wilson intervals, mean mission time, the whole
filter's p99 cost (the largest of the 500-episode chunks' p99), the smallest ground-truth
clearance and the shield's decisions without an admissible command; then every collision with
its report, and the paired same-seed comparison of mission times against the filter before the
shield (``lidar-cbf-v1``), with a bootstrap 95 % interval on the mean difference.

    .venv/bin/python scripts/acceptance_report.py
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from uavnav_mj.core import resultfiles
from uavnav_mj.core.outcomes import count as count_outcomes
from uavnav_mj.core.readme import replace_block
from uavnav_mj.core.stats import wilson

ORDER = ("oracle-cbf", "lidar-cbf", "goal-cbf", "lidar-cbf-v1")


def load(folder: Path) -> tuple[dict, dict, list]:
    episodes: dict[tuple[str, str], dict[int, dict]] = defaultdict(dict)
    chunks: dict[tuple[str, str], list[dict]] = defaultdict(list)
    meta = []
    for path in resultfiles.files(folder):  # X.json or X.json.gz (the committed chunks are compressed)
        doc = resultfiles.read_json(path)
        meta.append({"file": path.name, **{k: doc["meta"].get(k) for k in ("command", "wall_time_s", "interrupted")}})
        for r in doc["results"]:
            chunks[(r["world"], r["method"])].append(r)
        for e in doc["episodes"]:
            episodes[(e["world"], e["method"])][e["seed"]] = e
    return episodes, chunks, meta


def bootstrap_mean(diff: np.ndarray, n: int = 10000, seed: int = 0) -> tuple[float, float]:
    rng = np.random.default_rng(seed)
    means = rng.choice(diff, size=(n, len(diff)), replace=True).mean(axis=1)
    return float(np.quantile(means, 0.025)), float(np.quantile(means, 0.975))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--dir", type=Path, default=Path("docs/results/acceptance"))
    p.add_argument("--out", type=Path, default=Path("docs/results/acceptance"))
    p.add_argument("--readme", action="store_true", help="also replace the acceptance block of docs/benchmark.md")
    args = p.parse_args(argv)
    episodes, chunks, meta = load(args.dir)
    if not episodes:
        p.error(f"no acceptance JSON in {args.dir}")
    rows, collisions = [], []
    keys = sorted(episodes, key=lambda k: (k[0], ORDER.index(k[1]) if k[1] in ORDER else 99))
    for key in keys:
        eps = list(episodes[key].values())
        n = len(eps)
        count = count_outcomes((e["outcome"] for e in eps), errors=True)
        seeds = sorted(episodes[key])
        row = {"world": key[0], "method": key[1], "episodes": n, "seeds": [seeds[0], seeds[-1]], **count,
               "success_ci95": [round(v, 5) for v in wilson(count["success"], n)],
               "collision_ci95": [round(v, 5) for v in wilson(count["collision"], n)],
               "mean_mission_time_s": round(float(np.mean([e["mission_time"] for e in eps])), 2),
               "filter_us_p99_max_chunk": max((c.get("filter_us_p99") or 0) for c in chunks[key]),
               "filter_us_p50_median_chunk": float(np.median([c.get("filter_us_p50") or 0 for c in chunks[key]])),
               "min_clearance_m": round(min(e["min_clearance"] for e in eps), 3),
               "shield_unsafe": sum(e.get("shield_unsafe", 0) for e in eps),
               "episodes_with_unsafe_decisions": sum(e.get("shield_unsafe", 0) > 0 for e in eps),
               "qp_infeasible": sum(e.get("qp_infeasible", 0) for e in eps),
               "collisions_unavoidable": sum(not ((e.get("collision_report") or {}).get("hindsight") or {})
                                             .get("avoidable", True) for e in eps if e["outcome"] == "collision")}
        rows.append(row)
        for e in eps:
            if e["outcome"] == "collision":
                collisions.append({"world": key[0], "method": key[1], "seed": e["seed"],
                                   "mission_time": e["mission_time"], **e.get("collision_report", {})})
    paired = []
    for world in sorted({k[0] for k in keys}):
        for m in ("lidar-cbf", "goal-cbf"):
            base = "lidar-cbf-v1" if m == "lidar-cbf" else None
            if base is None or (world, base) not in episodes or (world, m) not in episodes:
                continue
            common = sorted(set(episodes[(world, m)]) & set(episodes[(world, base)]))
            a = np.array([episodes[(world, m)][s]["mission_time"] for s in common])
            b = np.array([episodes[(world, base)][s]["mission_time"] for s in common])
            lo, hi = bootstrap_mean(a - b)
            paired.append({"world": world, "method": m, "baseline": base, "episodes": len(common),
                           "mean_s": round(float(a.mean()), 2), "baseline_mean_s": round(float(b.mean()), 2),
                           "mean_difference_s": round(float((a - b).mean()), 2),
                           "difference_ci95_s": [round(lo, 2), round(hi, 2)]})
    lines = ["| world | method | episodes (seeds) | success | collisions | time-outs | success 95 % CI | "
             "collision 95 % CI | mean time s | filter p99 us | min clearance m | unsafe decisions (episodes) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(
            f"| {r['world']} | `{r['method']}` | {r['episodes']} ({r['seeds'][0]}-{r['seeds'][1]}) | {r['success']} | "
            f"{r['collision']} | {r['timeout']} | "
            f"{100 * r['success_ci95'][0]:.2f}-{100 * r['success_ci95'][1]:.2f} % | "
            f"{100 * r['collision_ci95'][0]:.3f}-{100 * r['collision_ci95'][1]:.3f} % | "
            f"{r['mean_mission_time_s']:.1f} | "
            f"{r['filter_us_p99_max_chunk']:.0f} | {r['min_clearance_m']:.2f} | {r['shield_unsafe']} "
            f"({r['episodes_with_unsafe_decisions']}) |")
    if paired:
        lines += ["", "Same seeds, mission time against the filter before the shield (bootstrap 95 % CI of the mean "
                  "difference):", "", "| world | method | baseline | episodes | mean s | baseline mean s | "
                  "difference s | 95 % CI |", "|---|---|---|---|---|---|---|---|"]
        for q in paired:
            lines.append(f"| {q['world']} | `{q['method']}` | `{q['baseline']}` | {q['episodes']} | {q['mean_s']} | "
                         f"{q['baseline_mean_s']} | {q['mean_difference_s']:+.2f} | "
                         f"{q['difference_ci95_s'][0]:+.2f} to {q['difference_ci95_s'][1]:+.2f} |")
    if collisions:
        lines += ["", "Collisions:", "", "| world | method | seed | t s | obstacle | speed m/s | QP infeasible / "
                  "shield unsafe in the last 2 s | v* tracking error mean m/s | avoidable (hindsight) |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for c in collisions:
            h = c.get("hindsight") or {}
            esc = h.get("escape") or {}
            avoid = ("-" if not h else ("yes: " + f"{esc.get('manoeuvre')} {esc.get('seconds_before_impact')} s before"
                                        if h.get("avoidable") else "no escape found"))
            lines.append(f"| {c['world']} | `{c['method']}` | {c['seed']} | {c['mission_time']:.1f} | "
                         f"{'moving' if c.get('obstacle_moving') else 'static'} | {c.get('obstacle_speed')} | "
                         f"{c.get('last_2s_qp_infeasible')} / {c.get('last_2s_shield_unsafe')} | "
                         f"{c.get('last_2s_tracking_error_mean')} | {avoid} |")
    text = "\n".join(lines)
    print(text)
    args.out.with_suffix(".md").write_text(text + "\n")
    if args.readme:
        replace_block(Path(__file__).resolve().parents[1] / "docs" / "benchmark.md", "acceptance", text + "\n")
    args.out.with_suffix(".json").write_text(json.dumps({"rows": rows, "paired_times": paired, "collisions": collisions,
                                                         "runs": meta}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
