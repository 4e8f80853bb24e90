"""The benchmark's tables (paper Tables III-IV layout) from a JSON written by ``python -m uavnav_mj.eval``.

    .venv/bin/python scripts/bench_tables.py [--json results/benchmark.json] [--no-readme]
    .venv/bin/python scripts/bench_tables.py --json docs/results/benchmark.json   # from the committed run

Copies the JSON to ``docs/results/benchmark.json``, writes ``docs/results/benchmark.md``, replaces
the block between ``<!-- benchmark-tables -->`` markers in ``docs/benchmark.md`` (every row) and the
block between ``<!-- benchmark-headline -->`` markers in README.md (the headline rows, with their
95 % intervals); ``--no-readme``: neither block. Methods are named as today's registry names them
(``uavnav_mj.policies.methods.METHOD_ALIASES``: a run written before 1.0 has ``ours-*`` rows).
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

from uavnav_mj.core.readme import replace_block
from uavnav_mj.eval import paper_figures
from uavnav_mj.policies.methods import METHOD_ALIASES
from uavnav_mj.policies.policy import POLICY_ALIASES

ROOT = Path(__file__).resolve().parents[1]

TITLES = {"Train": "Train-v0 (each policy at 1 Hz in the paper's training world; paper: per 100 of its 1000 tests)",
          "DenseStatic": "DenseStatic-v0 (paper Table III, static target)",
          "DenseDynamic": "DenseDynamic-v0 (paper Table IV, moving target)"}


HEADLINE = ("rl-1hz", "clf-cbf-qp", "lidar-cbf", "goal-cbf", "ensemble-rl-1hz", "ensemble-lidar-cbf")
"""The headline's methods, in this order: the paper's policy alone and through the paper's filter,
ours (``lidar-cbf``), no learning through ours (``goal-cbf``), our policy alone and through ours."""
WORLD_IDS = {"Train": "Train-v0", "DenseStatic": "DenseStatic-v0", "DenseDynamic": "DenseDynamic-v0"}


def _name(method: str) -> str:
    return METHOD_ALIASES.get(method, method)


def _f(v, spec=".1f") -> str:
    return "-" if v is None else format(v, spec)


def tables(doc: dict) -> str:
    meta = doc["meta"]
    by_world: dict[str, list[dict]] = {}
    for g in doc["results"]:
        by_world.setdefault(g["world"], []).append(g)
    plan = meta.get("plan", {})
    bound = ", ".join(f"`{POLICY_ALIASES.get(n, n)}`" for n in (plan.get("bound_policies", {}) if isinstance(plan, dict)
                                                                   else {}))
    out = [f"Policy `{meta['policy']}`" + (f" (the `ensemble-*` rows: {bound})" if bound else "")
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
            p = paper_figures(world, _name(g["method"]))
            ps = "-" if p is None else "/".join("-" if v is None else str(v) for v in p[:4])
            qp = "-" if g["qp_solve_us_p50"] is None else f"{g['qp_solve_us_p50']:.0f} / {g['qp_solve_us_p99']:.0f}"
            err = f" (+{g['errors']} errors)" if g["errors"] else ""
            filt = ("-" if g.get("filter_us_p50") is None else
                    f"{g['filter_us_p50']:.0f} / {g['filter_us_p99']:.0f}")
            ci = [("-" if g.get(k) is None else f"{100 * g[k][0]:.1f}-{100 * g[k][1]:.1f}")
                  for k in ("success_rate_ci95", "collision_rate_ci95")]
            out.append(
                f"| `{_name(g['method'])}` | {g['success']}{err} | {g['collision']} | {g['out_of_bounds']} | "
                f"{g['timeout']} | "
                f"{ci[0]} | {ci[1]} | {_f(g['mean_mission_time_s'])} | {_f(g['mean_mission_time_success_s'])} | "
                f"{_f(g['min_clearance_m'], '.2f')} | {g['qp_infeasible']} | {qp} | {filt} | "
                f"{_f(g['intervention_mean'], '.2f')} | "
                f"{ps} | {_f(None if p is None else p[4], '.2f')} |")
        out.append("")
    return "\n".join(out)


def headline(doc: dict) -> str:
    """The README's table: per world, the :data:`HEADLINE` methods' success and collisions with their
    95 % Wilson intervals, mission time, and the paper's success where it has the row."""
    meta = doc["meta"]
    out = ["| world | method | success | 95 % CI | collisions | 95 % CI | mission time s | paper's success |",
           "|---|---|---|---|---|---|---|---|"]
    for g in sorted((g for g in doc["results"] if _name(g["method"]) in HEADLINE),
                    key=lambda g: (list(WORLD_IDS).index(g["world"]) if g["world"] in WORLD_IDS else 99,
                                   HEADLINE.index(_name(g["method"])))):
        p = paper_figures(g["world"], _name(g["method"]))
        ci = [("-" if g.get(k) is None else f"{100 * g[k][0]:.1f}-{100 * g[k][1]:.1f} %")
              for k in ("success_rate_ci95", "collision_rate_ci95")]
        out.append(f"| {WORLD_IDS.get(g['world'], g['world'])} | `{_name(g['method'])}` | "
                   f"{g['success']} / {g['episodes']} | {ci[0]} | {g['collision']} | {ci[1]} | "
                   f"{_f(g['mean_mission_time_s'])} | {'-' if p is None or p[0] is None else p[0]} |")
    out += ["", f"{meta['episodes']} episodes a row (seeds {meta['seed']}..), the paper's policy `{meta['policy']}`, "
            "the `ensemble-*` rows our policy; intervals 95 % Wilson; the paper's success is its figure for the "
            f"row's method (for an `ensemble-*` row, the method it stands beside). `{meta['command']}`, "
            f"{meta['wall_time_s']} s" + (" **(interrupted: partial)**" if meta.get("interrupted") else "") + "."]
    return "\n".join(out) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", type=Path, default=ROOT / "results" / "benchmark.json")
    p.add_argument("--no-readme", action="store_true",
                   help="write docs/results/benchmark.md only, not the blocks of docs/benchmark.md and README.md")
    args = p.parse_args()
    doc = json.loads(args.json.read_text())
    dest = ROOT / "docs" / "results"
    dest.mkdir(parents=True, exist_ok=True)
    if args.json.resolve() != (dest / "benchmark.json").resolve():
        shutil.copy(args.json, dest / "benchmark.json")
    md = tables(doc)
    (dest / "benchmark.md").write_text(md)
    if not args.no_readme:
        replace_block(ROOT / "docs" / "benchmark.md", "benchmark-tables", md)
        replace_block(ROOT / "README.md", "benchmark-headline", headline(doc))
    print(md)


if __name__ == "__main__":
    main()
