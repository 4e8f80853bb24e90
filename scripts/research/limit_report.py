"""Each method's time over the limit (``python -m uavnav_mj.studies.limit``), beside its time over the
straight-line bound, on the same tuning seeds.

    .venv/bin/python scripts/research/limit_report.py LIMIT.json EVAL.json [EVAL.json ...] [--out OUT.md]

Per (world, method), over the seeds where the method succeeded and the limit is known: the mean of
mission time / limit and of mission time / straight-line bound, each with a bootstrap 95 % interval
over seeds (``uavnav_mj.core.stats.bootstrap_ci``), and the limit's own time over the bound on those
seeds. Where two evaluation files hold the same episode, the later one wins (a method rerun at a
newer commit). Tuning seeds only: the limit search never runs on benchmark or acceptance seeds.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from uavnav_mj.core import resultfiles
from uavnav_mj.core.stats import bootstrap_ci


def ci(values: list[float]) -> str:
    lo, hi = bootstrap_ci(np.array(values), statistic=np.mean, seed=0)
    return f"{np.mean(values):.2f} ({lo:.2f}-{hi:.2f})"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("limit", type=Path)
    ap.add_argument("evals", type=Path, nargs="+")
    ap.add_argument("--out", type=Path)
    args = ap.parse_args(argv)
    try:
        limit = resultfiles.read_json(args.limit)
        evals = [resultfiles.read_json(p) for p in args.evals]
    except (OSError, ValueError) as exc:
        ap.error(str(exc))
    lim = {(r["world"], r["seed"]): r for r in limit["rows"] if r.get("limit_time")}
    lines = ["| world | method | seeds | time / limit (95 % CI) | time / straight-line bound | limit / bound |",
             "|---|---|---|---|---|---|"]
    # where two files hold the same (world, method, seed), the later one on the command line wins
    rows = list({(r["world"], r["method"], r["seed"]): r for doc in evals for r in doc["episodes"]}.values())
    for world in dict.fromkeys(r["world"] for r in rows):
        for m in dict.fromkeys(r["method"] for r in rows):
            cell = [r for r in rows if r["world"] == world and r["method"] == m and r["outcome"] == "success"
                    and (world, r["seed"]) in lim]
            if len(cell) < 2:
                continue
            over_limit = [r["mission_time"] / lim[(world, r["seed"])]["limit_time"] for r in cell]
            over_bound = [r["mission_time"] / lim[(world, r["seed"])]["straight_line_s"] for r in cell]
            lim_bound = [lim[(world, r["seed"])]["limit_over_bound"] for r in cell]
            lines.append(f"| {world} | `{m}` | {len(cell)} | {ci(over_limit)} | {ci(over_bound)} | {ci(lim_bound)} |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
