"""README tables (paper Tables III-IV layout) from a benchmark JSON written by ``python -m uavnav_mj.eval``.

    .venv/bin/python scripts/bench_tables.py [--json results/benchmark.json] [--no-readme]

Copies the JSON to ``docs/results/benchmark.json``, writes ``docs/results/benchmark.md`` and
replaces the block between ``<!-- benchmark-tables -->`` markers in README.md.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

from uavnav_mj.core.readme import replace_block
from uavnav_mj.eval import paper_figures

ROOT = Path(__file__).resolve().parents[1]

TITLES = {"Train": "Train-v0 (each policy at 1 Hz in the paper's training world; paper: per 100 of its 1000 tests)",
          "DenseStatic": "DenseStatic-v0 (paper Table III, static target)",
          "DenseDynamic": "DenseDynamic-v0 (paper Table IV, moving target)"}


def _f(v, spec=".1f") -> str:
    return "-" if v is None else format(v, spec)


def tables(doc: dict) -> str:
    meta = doc["meta"]
    by_world: dict[str, list[dict]] = {}
    for g in doc["results"]:
        by_world.setdefault(g["world"], []).append(g)
    bound = ", ".join(f"`{n}`" for n in meta.get("plan", {}).get("bound_policies", {}))
    out = [f"Policy `{meta['policy']}`" + (f" (the `ours-*` rows: {bound})" if bound else "")
           + f", {meta['episodes']} episodes per row, seeds {meta['seed']}.., "
           f"{meta['workers']} workers, {meta['wall_time_s']} s wall (`{meta['command']}`)"
           + (" **(interrupted: partial)**" if meta.get("interrupted") else ""), "",
           "CI: 95 % Wilson interval of the rate, in %. With 100 episodes a row, 100/100 (96.3-100) and 98/100 "
           "(93.0-99.4) overlap: such rows cannot be told apart; the acceptance runs below have 2,500-5,000 "
           "episodes a row for that reason.", ""]
    for world, groups in by_world.items():
        out += [f"**{TITLES.get(world, world)}**", "",
                "| method | succ. | coll. | o.o.b. | t.o. | succ. 95 % CI | coll. 95 % CI "
                "| mission time s (= 1 Hz steps) "
                "| time, successes s | min clearance m | QP infeasible | QP p50 / p99 us | filter p50 / p99 us "
                "| mean intervention m/s | paper succ./coll./o.o.b./t.o. | paper steps |",
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for g in groups:
            p = paper_figures(world, g["method"])
            ps = "-" if p is None else "/".join("-" if v is None else str(v) for v in p[:4])
            qp = "-" if g["qp_solve_us_p50"] is None else f"{g['qp_solve_us_p50']:.0f} / {g['qp_solve_us_p99']:.0f}"
            err = f" (+{g['errors']} errors)" if g["errors"] else ""
            filt = ("-" if g.get("filter_us_p50") is None else
                    f"{g['filter_us_p50']:.0f} / {g['filter_us_p99']:.0f}")
            ci = [("-" if g.get(k) is None else f"{100 * g[k][0]:.1f}-{100 * g[k][1]:.1f}")
                  for k in ("success_rate_ci95", "collision_rate_ci95")]
            out.append(
                f"| `{g['method']}` | {g['success']}{err} | {g['collision']} | {g['out_of_bounds']} | {g['timeout']} | "
                f"{ci[0]} | {ci[1]} | {_f(g['mean_mission_time_s'])} | {_f(g['mean_mission_time_success_s'])} | "
                f"{_f(g['min_clearance_m'], '.2f')} | {g['qp_infeasible']} | {qp} | {filt} | "
                f"{_f(g['intervention_mean'], '.2f')} | "
                f"{ps} | {_f(None if p is None else p[4], '.2f')} |")
        out.append("")
    return "\n".join(out)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", type=Path, default=ROOT / "results" / "benchmark.json")
    p.add_argument("--no-readme", action="store_true")
    args = p.parse_args()
    doc = json.loads(args.json.read_text())
    dest = ROOT / "docs" / "results"
    dest.mkdir(parents=True, exist_ok=True)
    if args.json.resolve() != (dest / "benchmark.json").resolve():
        shutil.copy(args.json, dest / "benchmark.json")
    md = tables(doc)
    (dest / "benchmark.md").write_text(md)
    if not args.no_readme:
        replace_block(ROOT / "README.md", "benchmark-tables", md)
    print(md)


if __name__ == "__main__":
    main()
