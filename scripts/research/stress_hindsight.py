"""Hindsight search (``uavnav_mj.safety.forensics``) for collisions of a stress run: each collision is
flown again from its seed (bit for bit) with the search on. Writes docs/results/stress_hindsight.json.

    .venv/bin/python scripts/research/stress_hindsight.py [--json docs/results/stress.json] [--per-cell 3]
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import defaultdict
from pathlib import Path

from uavnav_mj.eval.stress import fast_cylinders_world, stress_episode
from uavnav_mj.policies.policy import DEFAULT_POLICY, Policy


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", type=Path, default=Path("docs/results/stress.json"))
    p.add_argument("--per-cell", type=int, default=3, help="collisions searched per stress cell (default 3)")
    p.add_argument("--out", type=Path, default=Path("docs/results/stress_hindsight.json"))
    args = p.parse_args(argv)
    doc = json.loads(args.json.read_text())
    policy = Policy.load(DEFAULT_POLICY)
    taken: dict[str, int] = defaultdict(int)
    out = []
    for e in doc["episodes"]:
        if e["outcome"] != "collision":
            continue
        cell = e["cell"]
        key = json.dumps(cell, sort_keys=True)
        if taken[key] >= args.per_cell:
            continue
        taken[key] += 1
        world = fast_cylinders_world() if cell["world"] == "fast" else cell["world"]
        row = stress_episode(world, cell["method"], e["seed"], policy=policy, attacker=cell.get("attacker"),
                             fault=cell.get("fault"), duration=cell.get("duration"), explain=True)
        same = row["outcome"] == e["outcome"] and row["mission_time"] == e["mission_time"]
        h = row["collision_report"]["hindsight"] if row["outcome"] == "collision" else None
        out.append({"cell": cell, "seed": e["seed"], "replayed_identically": same, "hindsight": h,
                    "report": row.get("collision_report")})
        esc = (h or {}).get("escape") or {}
        verdict = "avoidable" if (h or {}).get("avoidable") else "no escape"
        print(cell, e["seed"], "same" if same else "DIFFERENT", verdict, esc.get("manoeuvre"),
              esc.get("seconds_before_impact"))
    args.out.write_text(json.dumps({"source": str(args.json), "collisions": out}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
