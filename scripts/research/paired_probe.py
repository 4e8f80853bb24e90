"""Two runs of variants of one method on the same seeds, paired world by world: collisions, the
shield's decisions with no admissible command, the change in minimum clearance over the episodes in
which either run had such a decision (mean, bootstrap 95 %), the smallest clearance, the near
misses (episodes whose ground-truth clearance fell below ``NEAR_MISS`` m, collisions included:
they come ten times as often as collisions, so they can show a change that collisions cannot),
with McNemar's exact test on the seeds where only one run had one, and the paired time ratio
(variant over base).

    .venv/bin/python scripts/research/paired_probe.py BASE.json VARIANT.json \
        [--base-method NAME] [--variant-method NAME]

A run of several methods needs the method named (each run's first row's method otherwise).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from uavnav_mj.core import resultfiles
from uavnav_mj.core.stats import bootstrap_ci
from uavnav_mj.eval.compare import mcnemar
from uavnav_mj.eval.reports import paired_ratios, ratio_text

NEAR_MISS = 0.1
"""A near miss: an episode whose least ground-truth clearance fell below this, m."""


def paired(base: list[dict], variant: list[dict], world: str) -> dict:
    """The figures of one world over the seeds both runs have (``ValueError`` if none)."""
    ea = {e["seed"]: e for e in base if e["world"] == world}
    eb = {e["seed"]: e for e in variant if e["world"] == world}
    seeds = sorted(set(ea) & set(eb))
    if not seeds:
        raise ValueError(f"no {world} seed in both runs")
    squeeze = [s for s in seeds if (ea[s].get("shield_unsafe") or 0) or (eb[s].get("shield_unsafe") or 0)]
    diff = np.array([eb[s]["min_clearance"] - ea[s]["min_clearance"] for s in squeeze])
    ci = bootstrap_ci(diff, statistic=np.mean, seed=0) if len(diff) > 1 else (float("nan"), float("nan"))
    near = [[E[s]["outcome"] == "collision" or E[s]["min_clearance"] < NEAR_MISS for s in seeds] for E in (ea, eb)]
    return {"seeds": len(seeds),
            "near_misses": [sum(n) for n in near], "near_miss_mcnemar": mcnemar(*near),
            "collisions": [sum(E[s]["outcome"] == "collision" for s in seeds) for E in (ea, eb)],
            "unsafe": [sum(E[s].get("shield_unsafe") or 0 for s in seeds) for E in (ea, eb)],
            "squeezed": len(squeeze), "clearance_change": float(diff.mean()) if len(diff) else float("nan"),
            "clearance_change_ci95": [float(ci[0]), float(ci[1])],
            "smallest": [min(E[s]["min_clearance"] for s in seeds) for E in (ea, eb)]}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("base", type=Path)
    p.add_argument("variant", type=Path)
    p.add_argument("--base-method", default=None, help="the base run's method (default: its first row's)")
    p.add_argument("--variant-method", default=None, help="the variant run's method (default: its first row's)")
    args = p.parse_args(argv)
    runs = []
    for path in (args.base, args.variant):
        if not resultfiles.exists(path):
            p.error(f"{path}: no such results file")
        runs.append(resultfiles.read_json(path)["episodes"])
    mb = args.base_method or runs[0][0]["method"]
    mv = args.variant_method or runs[1][0]["method"]
    base = [e for e in runs[0] if e["method"] == mb]
    variant = [e for e in runs[1] if e["method"] == mv]
    for path, name, rows in ((args.base, mb, base), (args.variant, mv, variant)):
        if not rows:
            p.error(f"{path}: no episode of the method {name!r}")
    for world in dict.fromkeys(e["world"] for e in base):
        try:
            f = paired(base, variant, world)
        except ValueError as exc:
            p.error(str(exc))
        lo, hi = f["clearance_change_ci95"]
        ratio = paired_ratios(variant + base, mv, mb).get(world)
        print(f"{world}, {f['seeds']} seeds: collisions {f['collisions'][0]} / {f['collisions'][1]}; decisions with no "
              f"admissible command {f['unsafe'][0]} / {f['unsafe'][1]}; min clearance, variant - base, over the "
              f"{f['squeezed']} episodes with one: {f['clearance_change']:+.3f} m ({lo:+.3f} to {hi:+.3f}); smallest "
              f"{f['smallest'][0]:.3f} / {f['smallest'][1]:.3f} m; near misses (< {NEAR_MISS} m) "
              f"{f['near_misses'][0]} / {f['near_misses'][1]} (McNemar p = {f['near_miss_mcnemar']['p']:.2g}); "
              f"time {ratio_text(f'{mv} / {mb}', ratio)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
