"""Two runs of variants of one method on the same seeds, paired world by world: collisions, the
shield's decisions with no admissible command, the change in minimum clearance over the episodes in
which either run had such a decision (mean, bootstrap 95 %), the smallest clearance, the near
misses (episodes whose ground-truth clearance fell below ``NEAR_MISS`` m, collisions included:
on the tuning seeds of round 8, about as often as collisions, so they add little),
with McNemar's exact test on the seeds where only one run had one, and the paired time ratio
(variant over base).

    .venv/bin/python scripts/research/paired_probe.py BASE.json[:METHOD] VARIANT.json[:METHOD] \
        [BASE2.json VARIANT2.json ...]

A run of several methods needs the method named after its path (each run's first row's method
otherwise). With more than one pair of runs (other seeds), each pair is reported and then the
collisions pooled.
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


def pooled(pairs: list[tuple[list[dict], list[dict]]]) -> dict:
    """Collisions over every (base, variant) pair of runs (different seeds each), paired episode by
    episode: the counts and McNemar's exact test (``a_only``: the base's alone)."""
    hits = ([], [])
    for base, variant in pairs:
        ea = {(e["world"], e["seed"]): e for e in base}
        eb = {(e["world"], e["seed"]): e for e in variant}
        for key in sorted(set(ea) & set(eb)):
            hits[0].append(ea[key]["outcome"] == "collision")
            hits[1].append(eb[key]["outcome"] == "collision")
    if not hits[0]:
        raise ValueError("no episode in both runs of any pair")
    return {"episodes": len(hits[0]), "collisions": [sum(h) for h in hits], "mcnemar": mcnemar(*hits)}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("runs", nargs="+", metavar="BASE VARIANT",
                   help="a base run and its variant, each PATH or PATH:METHOD (a run of several methods); more "
                        "pairs (on other seeds) are also pooled")
    args = p.parse_args(argv)
    if len(args.runs) % 2:
        p.error(f"expected pairs of runs (BASE VARIANT ...), got {len(args.runs)} files")
    pairs = []
    for k in range(0, len(args.runs), 2):
        pair = []
        for spec in args.runs[k:k + 2]:
            path, wanted = Path(spec), None
            if not resultfiles.exists(path) and ":" in spec:
                head, _, wanted = spec.rpartition(":")
                path = Path(head)
            if not resultfiles.exists(path):
                p.error(f"{path}: no such results file")
            rows = resultfiles.read_json(path)["episodes"]
            name = wanted or rows[0]["method"]
            rows = [e for e in rows if e["method"] == name]
            if not rows:
                p.error(f"{path}: no episode of the method {name!r}")
            pair.append(rows)
        pairs.append(tuple(pair))
    for base, variant in pairs:
        mb, mv = base[0]["method"], variant[0]["method"]
        if len(pairs) > 1:
            print(f"seeds {min(e['seed'] for e in base)}-{max(e['seed'] for e in base)}:")
        for world in dict.fromkeys(e["world"] for e in base):
            try:
                f = paired(base, variant, world)
            except ValueError as exc:
                p.error(str(exc))
            lo, hi = f["clearance_change_ci95"]
            ratio = paired_ratios(variant + base, mv, mb).get(world)
            print(f"{world}, {f['seeds']} seeds: collisions {f['collisions'][0]} / {f['collisions'][1]}; decisions "
                  f"with no admissible command {f['unsafe'][0]} / {f['unsafe'][1]}; min clearance, variant - base, "
                  f"over the {f['squeezed']} episodes with one: {f['clearance_change']:+.3f} m ({lo:+.3f} to "
                  f"{hi:+.3f}); smallest {f['smallest'][0]:.3f} / {f['smallest'][1]:.3f} m; near misses "
                  f"(< {NEAR_MISS} m) {f['near_misses'][0]} / {f['near_misses'][1]} (McNemar p = "
                  f"{f['near_miss_mcnemar']['p']:.2g}); time {ratio_text(f'{mv} / {mb}', ratio)}")
    if len(pairs) > 1:
        t = pooled(pairs)
        m = t["mcnemar"]
        print(f"pooled, {t['episodes']} episodes: collisions {t['collisions'][0]} / {t['collisions'][1]}; the base's "
              f"alone {m['a_only']}, the variant's alone {m['b_only']}: McNemar p = {m['p']:.2g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
