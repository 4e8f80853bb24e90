"""Two runs of variants of one method on the same seeds, paired world by world: collisions, the
shield's decisions with no admissible command, the change in minimum clearance over the episodes in
which either run had such a decision (mean, bootstrap 95 %), the smallest clearance, and the paired
time ratio (variant over base).

    .venv/bin/python scripts/research/paired_probe.py BASE.json VARIANT.json
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from uavnav_mj.core import resultfiles
from uavnav_mj.core.stats import bootstrap_ci
from uavnav_mj.eval.reports import paired_ratios, ratio_text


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
    return {"seeds": len(seeds),
            "collisions": [sum(E[s]["outcome"] == "collision" for s in seeds) for E in (ea, eb)],
            "unsafe": [sum(E[s].get("shield_unsafe") or 0 for s in seeds) for E in (ea, eb)],
            "squeezed": len(squeeze), "clearance_change": float(diff.mean()) if len(diff) else float("nan"),
            "clearance_change_ci95": [float(ci[0]), float(ci[1])],
            "smallest": [min(E[s]["min_clearance"] for s in seeds) for E in (ea, eb)]}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("base", type=Path)
    p.add_argument("variant", type=Path)
    args = p.parse_args(argv)
    runs = []
    for path in (args.base, args.variant):
        if not resultfiles.exists(path):
            p.error(f"{path}: no such results file")
        runs.append(resultfiles.read_json(path)["episodes"])
    base, variant = runs
    mb, mv = base[0]["method"], variant[0]["method"]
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
              f"{f['smallest'][0]:.3f} / {f['smallest'][1]:.3f} m; time {ratio_text(f'{mv} / {mb}', ratio)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
