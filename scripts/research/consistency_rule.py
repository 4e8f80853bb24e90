"""Round 8 of the tracker: its speed bound widened where its own innovations say the model does not
hold (``TrackerParams.consistency``), judged by acceptance round 7 (issue 34).

    .venv/bin/python scripts/research/consistency_rule.py [--dir docs/results/acceptance-7]

Written before any of round 7's episodes ran (``docs/results/tracker-round8/probe.md`` has the
tuning that led to it). Acceptance round 7 takes the block 140000-149999: its first ``N``
seeds of each dense world under each of the six conditions, from one clean checkout of the frozen
design, run once:

    ROUND=7 N=400 METHODS="intervention-lidar-cbf-tracked intervention-lidar-cbf-tracked-r6 \\
      ensemble-lidar-cbf-tracked" bash scripts/acceptance_tracked.sh

``intervention-lidar-cbf-tracked`` flies the round-8 tracker (consistency 0.3);
``intervention-lidar-cbf-tracked-r6`` is the same policy and filter with round 6's tracker
(consistency 0), on the same seeds. The round-8 tracker **stays** iff

* (a) over the six conditions and both worlds, its collisions are not more than round 6's;
* (b) nominal sensing, in each dense world, the paired mission-time ratio (round 8 over round 6) has
  its bootstrap 95 % interval's upper end at most 1.05.

Otherwise the tracked methods go back to round 6's tracker. It is **shown safer** only if, besides,
McNemar's exact test on the episodes where one of the two collided gives p < 0.05 (reported either
way). ``ensemble-lidar-cbf-tracked`` (round 8's tracker, the shipped ensemble) is reported, not
judged. Whatever the verdict, every collision is explained and no design is tuned on them.

``--extension DIR`` (added after the round's result, which showed the ensemble's 9 collisions with
no comparison): the shipped ensemble with round 6's tracker on the same seeds
(``ROUND=7 N=400 METHODS="ensemble-lidar-cbf-tracked-r6" OUT=docs/results/acceptance-7-ext bash
scripts/acceptance_tracked.sh``, from a clean checkout of 7584c05), reported the same way, not judged.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from uavnav_mj.core import resultfiles
from uavnav_mj.eval.compare import mcnemar
from uavnav_mj.eval.reports import paired_ratios, ratio_text

ROOT = Path(__file__).resolve().parents[2]
ACCEPTANCE = ROOT / "docs" / "results" / "acceptance-7"
NEW, OLD = "intervention-lidar-cbf-tracked", "intervention-lidar-cbf-tracked-r6"
ENSEMBLE = "ensemble-lidar-cbf-tracked"
DENSE = ("DenseStatic", "DenseDynamic")
CONDITIONS = ("nominal", "range-noise-0.05", "dropout-0.1", "latency-1", "cylinders-3mps", "all-four")
TIME_LIMIT = 1.05
"""(b): the nominal time ratio's upper 95 % bound, per world, at most this."""


def verdict(by_condition: dict[str, list[dict]], new: str = NEW, old: str = OLD) -> dict:
    """The rule's verdict from round 7's episode rows by condition (each holds ``new`` and ``old`` on
    the same seeds of both dense worlds)."""
    missing = [c for c in CONDITIONS if c not in by_condition]
    if missing:
        raise ValueError(f"round 7 has no rows for {', '.join(missing)}")
    paired = {m: {} for m in (new, old)}
    for cond in CONDITIONS:
        for e in by_condition[cond]:
            if e["method"] in paired and e["world"] in DENSE:
                paired[e["method"]][(cond, e["world"], e["seed"])] = e
    for m, rows in paired.items():
        if not rows:
            raise ValueError(f"round 7 has no rows of {m}")
    keys = sorted(set(paired[new]) & set(paired[old]))
    if len(keys) != len(paired[new]) or len(keys) != len(paired[old]):
        raise ValueError(f"{new} and {old} must run the same episodes ({len(paired[new])} and {len(paired[old])}, "
                         f"{len(keys)} in both)")
    hit = {m: [paired[m][k]["outcome"] == "collision" for k in keys] for m in (new, old)}
    nominal = paired_ratios(by_condition["nominal"], new, old)
    collisions = {m: sum(hit[m]) for m in (new, old)}
    unsafe = {m: [sum(paired[m][k].get("shield_unsafe") or 0 for k in keys),
                  sum(paired[m][k].get("decisions") or 0 for k in keys)] for m in (new, old)}
    cells = {}
    for cond in CONDITIONS:
        for world in DENSE:
            ks = [i for i, k in enumerate(keys) if k[0] == cond and k[1] == world]
            cells[(cond, world)] = {m: sum(hit[m][i] for i in ks) for m in (new, old)} | {"episodes": len(ks)}
    a = collisions[new] <= collisions[old]
    b = all(nominal.get(w) is not None and nominal[w]["ci95"][1] <= TIME_LIMIT for w in DENSE)
    test = mcnemar(hit[old], hit[new])  # a_only: the episodes only round 6's tracker collided in
    return {"episodes": len(keys), "collisions": collisions, "unsafe": unsafe, "cells": cells, "nominal": nominal,
            "mcnemar": test, "a": a, "b": b, "stays": a and b, "shown_safer": a and b and test["p"] < 0.05}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--dir", type=Path, default=ACCEPTANCE)
    p.add_argument("--extension", type=Path, default=None, metavar="DIR",
                   help="also report the shipped ensemble against its run with round 6's tracker in DIR")
    args = p.parse_args(argv)
    by_condition = {}
    for cond in CONDITIONS:
        path = args.dir / f"{cond}.json"
        if resultfiles.exists(path):
            by_condition[cond] = resultfiles.read_json(path)["episodes"]
    try:
        v = verdict(by_condition)
    except ValueError as exc:
        p.error(f"{args.dir}: {exc} (run: ROUND=7 ... bash scripts/acceptance_tracked.sh, as the docstring says)")
    if args.extension is not None:
        merged = {}
        for cond in CONDITIONS:
            path = args.extension / f"{cond}.json"
            if resultfiles.exists(path) and cond in by_condition:
                merged[cond] = by_condition[cond] + resultfiles.read_json(path)["episodes"]
        try:
            ens = verdict(merged, ENSEMBLE, ENSEMBLE + "-r6")
        except ValueError as exc:
            p.error(f"{args.extension}: {exc}")
    print(f"nominal, {NEW} over {OLD}: " + ", ".join(ratio_text(w, v["nominal"].get(w)) for w in DENSE))
    for (cond, world), c in v["cells"].items():
        print(f"  {cond:17s} {world:13s} collisions {c[NEW]} / {c[OLD]} of {c['episodes']}")
    m = v["mcnemar"]
    print(f"over the six conditions ({v['episodes']} episodes each): collisions {v['collisions'][NEW]} (round 8's "
          f"tracker) / {v['collisions'][OLD]} (round 6's); only round 6's collided in {m['a_only']}, only round 8's "
          f"in {m['b_only']}: McNemar p = {m['p']:.3g}")
    print("reported, decisions with no admissible command: " + "; ".join(
        f"{m} {k} of {n} ({100 * k / max(n, 1):.2f} %)" for m, (k, n) in v["unsafe"].items()))
    print(f"(a) {v['a']}, (b) {v['b']}")
    print("verdict: " + ("round 8's tracker stays" + (", shown safer" if v["shown_safer"] else ", not shown safer")
                         if v["stays"] else "the tracked methods go back to round 6's tracker"))
    if args.extension is not None:
        m = ens["mcnemar"]
        print(f"reported, not judged: {ENSEMBLE} with round 8's / round 6's tracker, over the six conditions "
              f"({ens['episodes']} episodes each): collisions {ens['collisions'][ENSEMBLE]} / "
              f"{ens['collisions'][ENSEMBLE + '-r6']}; only round 6's collided in {m['a_only']}, only round 8's in "
              f"{m['b_only']}: McNemar p = {m['p']:.3g}; nominal time "
              + ", ".join(ratio_text(w, ens["nominal"].get(w)) for w in DENSE))
        for (cond, world), c in ens["cells"].items():
            if c[ENSEMBLE] or c[ENSEMBLE + "-r6"]:
                print(f"  {cond:17s} {world:13s} collisions {c[ENSEMBLE]} / {c[ENSEMBLE + '-r6']} of {c['episodes']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
