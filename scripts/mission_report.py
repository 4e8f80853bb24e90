"""Outcomes by kind of mission (``uavnav_mj.worlds.layout.MISSIONS``) in evaluation result files of a training world.

    .venv/bin/python scripts/mission_report.py docs/results/ours-ablation/ego-seed2-arrival.json [more.json ...]

Each episode's mission is read from the environment reset with the episode's world and seed, as the
evaluation reset it (``UavNavEnv.mission``); the counts are each file's episodes, per method. A
diagnosis of where a policy fails, on the episodes a file already holds: it runs no policy.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from pathlib import Path

from uavnav_mj.core import resultfiles
from uavnav_mj.core.outcomes import OUTCOMES
from uavnav_mj.core.stats import wilson
from uavnav_mj.task.env import UavNavEnv
from uavnav_mj.worlds.catalog import WORLDS
from uavnav_mj.worlds.layout import MISSIONS


def _rank(outcome: str) -> int:
    """The order of an outcome in a line: the environment's, then any other (an evaluation ``error``)."""
    return OUTCOMES.index(outcome) if outcome in OUTCOMES else len(OUTCOMES)


def missions(world: str, seeds: list[int]) -> dict[int, str]:
    """The mission of each seed's episode in ``world``."""
    env = UavNavEnv(world)
    out = {}
    for seed in seeds:
        env.reset(seed=seed)
        out[seed] = env.mission
    env.close()
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("files", type=Path, nargs="+", help="evaluation JSON files (python -m uavnav_mj.eval --json)")
    args = p.parse_args()
    for path in args.files:
        if not resultfiles.exists(path):
            p.error(f"{path}: no such file")
        try:
            doc = resultfiles.read_json(path)
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            p.error(f"{path}: not an evaluation result file with episodes ({exc})")
        episodes = doc.get("episodes") if isinstance(doc, dict) else None
        if not isinstance(episodes, list) or not all(isinstance(e, dict) and {"world", "seed", "method", "outcome"}
                                                     <= e.keys() for e in episodes):
            p.error(f"{path}: not an evaluation result file with episodes (expected {{'episodes': [{{'world', "
                    "'seed', 'method', 'outcome', ...}, ...]}})")
        unknown = sorted({e["world"] for e in episodes} - set(WORLDS))
        if unknown:
            p.error(f"{path}: episodes of worlds {unknown}, expected some of {sorted(WORLDS)}")
        by_world: dict[str, list[int]] = {}
        for e in episodes:
            by_world.setdefault(e["world"], []).append(e["seed"])
        kind = {(w, s): m for w, seeds in by_world.items() for s, m in missions(w, sorted(set(seeds))).items()}
        cells: dict[tuple[str, str, str], Counter] = {}
        for e in episodes:
            cells.setdefault((e["world"], e["method"], kind[e["world"], e["seed"]]), Counter())[e["outcome"]] += 1
        print(f"{path}:")
        order = list(MISSIONS)
        for (world, method, mission), c in sorted(cells.items(), key=lambda kv: (kv[0][:2], order.index(kv[0][2]))):
            n, k = sum(c.values()), c["success"]
            lo, hi = wilson(k, n)
            rest = ", ".join(f"{o} {n_o}" for o, n_o in sorted(c.items(), key=lambda kv: _rank(kv[0]))
                             if o != "success")
            tail = f"; {rest}" if rest else ""
            print(f"  {world}-v0 {method} {mission}: {k}/{n} ({100 * lo:.1f}-{100 * hi:.1f} %){tail}")


if __name__ == "__main__":
    main()
