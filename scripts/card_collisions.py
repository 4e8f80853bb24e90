"""Explain every collision of a result card: replay each collided episode from its seed, under its
condition, and print what it hit, the filter's last 2 s and the hindsight verdict.

    .venv/bin/python scripts/card_collisions.py docs/results/cards/v1-quick-goal-cbf-tracked.json [--json OUT]

A card keeps only each episode's outcome (``outcomes``, one letter a seed); the collision report
and the hindsight search of ``uavnav_mj.safety.forensics`` come from replaying the episode, which
is seeded, so it is the same episode. Registered methods only (a card of a user's policy or filter
names a submission this script cannot rebuild).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from uavnav_mj.eval import cards
from uavnav_mj.eval.episodes import make_env, policy_for
from uavnav_mj.eval.protocol import protocol
from uavnav_mj.eval.reports import collision_summary, collision_text
from uavnav_mj.policies.methods import method, run_episode


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("card", type=Path)
    ap.add_argument("--json", type=Path, help="also write the reports to this file")
    args = ap.parse_args(argv)
    try:
        card = cards.read_card(args.card)
        proto = protocol(card["protocol"])
    except (ValueError, OSError) as exc:
        ap.error(str(exc))
    sub = card["submission"]
    if sub.get("kind") != "method":
        ap.error(f"{args.card}: field submission/kind: {sub.get('kind')!r}; only a registered method's card "
                 "replays here")
    name = sub.get("method") or sub["name"]
    m = method(name)
    policy = policy_for(m, None)
    first = card["seeds"][0]
    out = []
    for cell in card["results"]:
        codes = cell.get("outcomes")
        if not codes or "C" not in codes:
            continue
        conditions = dict(proto.conditions[cell["condition"]])
        for i, code in enumerate(codes):
            if code != "C":
                continue
            seed = first + i
            env = make_env(cell["world"], m, policy, conditions=conditions or None)
            row = run_episode(env, policy, seed, explain=True)
            entry = {**collision_summary(row), "world": cell["world"], "seed": seed, "condition": cell["condition"]}
            out.append(entry)
            print(f"{cell['world']} {cell['condition']} seed {seed}: {row['outcome']} at "
                  f"{entry['mission_time']:.2f} s; {collision_text(entry)}", flush=True)
    print(f"{len(out)} collisions of {name} replayed from {args.card}")
    if args.json:
        args.json.write_text(json.dumps({"card": str(args.card), "method": name, "collisions": out}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
