"""The stress suite of the safety filters: attackers, sensor faults, faster cylinders.

Prints one table (collisions with a 95 % Wilson interval, success, time-outs, smallest ground-truth
clearance, shield decisions without an admissible command) and writes docs/results/stress.json
(``--json``) with every episode, each collision's report included. Seeds default to tuning seeds;
an acceptance run passes ``--seed 10000`` or above.

    .venv/bin/python scripts/stress.py                       # everything, 100 seeds a cell
    .venv/bin/python scripts/stress.py --only attack --episodes 300
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from uavnav_mj.core import provenance
from uavnav_mj.core.stats import wilson
from uavnav_mj.eval.stress import ATTACKERS, FAULTS, fast_cylinders_world, stress_episode

WORLDS = ("DenseStatic", "DenseDynamic")
_POLICY = {}


def cells(only: str | None) -> list[dict]:
    out = []
    if only in (None, "attack"):
        out += [{"world": w, "method": m, "attacker": a, "duration": 60.0}
                for w in WORLDS for m in ("lidar-cbf", "oracle-cbf") for a in ATTACKERS]
    if only in (None, "fault"):
        out += [{"world": w, "method": m, "fault": f}
                for w in WORLDS for m in ("lidar-cbf", "goal-cbf") for f in FAULTS]
    if only in (None, "fast"):
        out += [{"world": "fast", "method": m} for m in ("lidar-cbf", "oracle-cbf", "goal-cbf")]
    return out


def _job(args: tuple[dict, int]) -> dict:
    cell, seed = args
    from uavnav_mj.policies.policy import DEFAULT_POLICY, Policy

    if "policy" not in _POLICY:
        _POLICY["policy"] = Policy.load(DEFAULT_POLICY)
    world = fast_cylinders_world() if cell["world"] == "fast" else cell["world"]
    row = stress_episode(world, cell["method"], seed, policy=_POLICY["policy"], attacker=cell.get("attacker"),
                         fault=cell.get("fault"), duration=cell.get("duration"))
    row["cell"] = cell
    return row


def markdown(table: list[dict]) -> str:
    md = ["| world | method | stress | episodes | collisions | collision 95 % CI | success | time-outs | "
          "out of bounds | min clearance m | unsafe decisions |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for e in table:
        lo, hi = e["collision_rate_ci95"]
        md.append(f"| {e['world']} | `{e['method']}` | {e['stress']} | {e['episodes']} | {e['collisions']} | "
                  f"{100 * lo:.1f}-{100 * hi:.1f} % | {e['success']} | {e['timeout']} | {e['out_of_bounds']} | "
                  f"{e['min_clearance_m']:.2f} | {e['shield_unsafe']} |")
    return "\n".join(md) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--episodes", type=int, default=100, help="seeds per cell (default 100)")
    p.add_argument("--seed", type=int, default=6000, help="first seed (default 6000, tuning seeds)")
    p.add_argument("--only", choices=("attack", "fault", "fast"))
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--json", type=Path, default=Path("docs/results/stress.json"))
    p.add_argument("--table-from", type=Path, default=None, metavar="JSON",
                   help="only write the markdown table (next to JSON) of an earlier run's JSON")
    args = p.parse_args(argv)
    if args.table_from is not None:
        text = markdown(json.loads(args.table_from.read_text())["table"])
        args.table_from.with_suffix(".md").write_text(text)
        print(text)
        return 0
    if args.episodes < 1:
        p.error(f"--episodes must be >= 1, got {args.episodes}")
    if 20000 <= args.seed + args.episodes or args.seed < 0:
        p.error(f"--seed {args.seed} with --episodes {args.episodes} reaches the reserved seeds >= 20000")
    started = time.time()
    grid = cells(args.only)
    jobs = [(c, args.seed + i) for c in grid for i in range(args.episodes)]
    rows = []
    with ProcessPoolExecutor(args.workers) as ex:
        for row in ex.map(_job, jobs, chunksize=4):
            rows.append(row)
    table = []
    print(f"{'world':<18}{'method':<12}{'stress':<16}{'n':>5}{'coll':>6}{'coll 95% CI %':>15}{'succ':>6}{'t.o.':>6}"
          f"{'clear m':>9}{'unsafe':>8}")
    for c in grid:
        rs = [r for r in rows if r["cell"] == c]
        n, coll = len(rs), sum(r["outcome"] == "collision" for r in rs)
        lo, hi = wilson(coll, n)
        stress = c.get("attacker") or c.get("fault") or "3 m/s cylinders"
        world = "DenseDynamicFast3" if c["world"] == "fast" else c["world"]
        entry = {"world": world, "method": c["method"], "stress": stress, "episodes": n, "collisions": coll,
                 "collision_rate_ci95": [round(lo, 4), round(hi, 4)],
                 "success": sum(r["outcome"] == "success" for r in rs),
                 "timeout": sum(r["outcome"] == "timeout" for r in rs),
                 "out_of_bounds": sum(r["outcome"] == "out_of_bounds" for r in rs),
                 "min_clearance_m": round(min(r["min_clearance"] for r in rs), 3),
                 "shield_unsafe": sum(r.get("shield_unsafe", 0) for r in rs),
                 "collision_seeds": [r["seed"] for r in rs if r["outcome"] == "collision"]}
        table.append(entry)
        print(f"{world:<18}{c['method']:<12}{stress:<16}{n:>5}{coll:>6}{100 * lo:>7.1f}-{100 * hi:<7.1f}"
              f"{entry['success']:>6}{entry['timeout']:>6}{entry['min_clearance_m']:>9.2f}{entry['shield_unsafe']:>8}")
    args.json.with_suffix(".md").write_text(markdown(table))
    doc = {"meta": {"command": "python scripts/stress.py " + " ".join(argv if argv is not None else sys.argv[1:]),
                    "seed": args.seed, "episodes": args.episodes, "wall_time_s": round(time.time() - started, 1),
                    "versions": provenance.software_versions("daqp")},
           "table": table, "episodes": rows}
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(doc, indent=1, default=lambda o: o.tolist() if isinstance(o, np.ndarray)
                                    else o.item()) + "\n")
    print(f"{len(rows)} episodes in {doc['meta']['wall_time_s']} s -> {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
