"""The report of an acceptance round of the tracked filters (``scripts/acceptance_tracked.sh``): one
row per condition, world and method, and the paired comparison of each tracked filter with the
round-2 filter it replaces.

Per row: episodes; collisions with their 95 % Wilson interval, or 3/n where none was seen; success
and time-outs; the mean time over the straight-line bound (start distance / v_max) of the
successes with a bootstrap 95 % interval; the smallest ground-truth clearance; the filter's p99
cost. Then every collision, with what was hit. Then, per condition and world, the tracked filter
against the round-2 one on the same seeds (``uavnav_mj.eval.compare``: McNemar on success, the
paired bootstrap interval of the time ratio, a verdict in words).

    .venv/bin/python scripts/acceptance_tracked_report.py --round 4 [--dir docs/results/acceptance-4]
    .venv/bin/python scripts/acceptance_tracked_report.py --round 5 --dir docs/results/acceptance-5-ext  # an extension
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from uavnav_mj.core import resultfiles
from uavnav_mj.core.config import EnvConfig
from uavnav_mj.core.stats import bootstrap_ci, rate
from uavnav_mj.eval.compare import compare_rows
from uavnav_mj.eval.reports import collision_summary, collision_text

CONDITIONS = ("nominal", "range-noise-0.05", "dropout-0.1", "latency-1", "cylinders-3mps", "all-four")
BLOCKS = {3: 100000, 4: 110000, 5: 120000, 6: 130000, 7: 140000}
"""Each round's acceptance block starts here (10,000 seeds; ``scripts/acceptance_tracked.sh``)."""
PAIRS = (("ensemble-lidar-cbf-tracked", "ensemble-lidar-cbf"), ("goal-cbf-tracked", "goal-cbf"),
         ("intervention-lidar-cbf-tracked", "ensemble-lidar-cbf-tracked"),
         ("intervention-lidar-cbf", "ensemble-lidar-cbf"),
         ("intervention-lidar-cbf-tracked", "intervention-lidar-cbf-tracked-r6"))
"""(A, B) compared on the same seeds where a round ran both: a tracked filter against the round-2 one it replaces,
(round 6) round 21's policy against the shipped ensemble through the same filter, and (round 7) round 8's
tracker against round 6's."""
V_MAX = EnvConfig.v_max


def summarise(rows: list[dict], p99: float | None) -> dict:
    n = len(rows)
    k_coll = sum(r["outcome"] == "collision" for r in rows)
    ok = [r for r in rows if r["outcome"] == "success"]
    ratios = [r["mission_time"] / (r["start_distance"] / V_MAX) for r in ok]
    out = {"episodes": n, "collision": rate(k_coll, n), "success": rate(len(ok), n),
           "timeouts": sum(r["outcome"] == "timeout" for r in rows),
           "out_of_bounds": sum(r["outcome"] == "out_of_bounds" for r in rows),
           "errors": sum(r["outcome"] == "error" for r in rows),
           "min_clearance": round(min((r["min_clearance"] for r in rows), default=float("nan")), 3),
           "filter_us_p99": p99}
    if ratios:
        lo, hi = bootstrap_ci(np.array(ratios), statistic=np.mean, seed=0)
        out["time_over_bound"] = {"mean": round(float(np.mean(ratios)), 3), "ci95": [round(lo, 3), round(hi, 3)]}
    return out


def p99_text(p99: float | None) -> str:
    """A cell's filter p99 in us, or - where the cell joins runs (no one run's p99 is the cell's)."""
    return "-" if p99 is None else f"{p99:.0f}"


def fmt_rate(r: dict) -> str:
    if r["k"] == 0:
        return f"0/{r['n']} (<= {100 * r['upper95']:.1f} %)"
    return f"{r['k']}/{r['n']} ({100 * r['ci95'][0]:.1f}-{100 * r['ci95'][1]:.1f} %)"


def collisions_by_condition(rows: list[dict]) -> dict[tuple[str, str], tuple[int, int]]:
    """(condition, method) -> (collisions, episodes) over both worlds."""
    out: dict[tuple[str, str], tuple[int, int]] = {}
    for r in rows:
        k, n = out.get((r["condition"], r["method"]), (0, 0))
        out[(r["condition"], r["method"])] = (k + r["collision"]["k"], n + r["collision"]["n"])
    return out


def against(table: list[dict], this: int, other: int, path: Path) -> list[str]:
    """This round's collisions per condition and method beside ``other``'s (its report JSON), each
    with its Wilson interval or 3/n: different seeds, so the comparison is of rates, unpaired."""
    before = collisions_by_condition(json.loads(path.read_text())["rows"])
    now = collisions_by_condition(table)
    lines = [f"Collisions over both worlds, round {this} beside round {other} (other seeds: rates, unpaired):", "",
             f"| condition | method | round {this} | round {other} |", "|---|---|---|---|"]
    totals: dict[str, list[int]] = {}
    for (cond, m), (k, n) in now.items():
        old = before.get((cond, m))
        lines.append(f"| {cond} | `{m}` | {fmt_rate(rate(k, n))} | {fmt_rate(rate(*old)) if old else '-'} |")
        if old:
            t = totals.setdefault(m, [0, 0, 0, 0])
            t[0], t[1], t[2], t[3] = t[0] + k, t[1] + n, t[2] + old[0], t[3] + old[1]
    for m, (k, n, k_old, n_old) in totals.items():
        lines.append(f"| the conditions both ran | `{m}` | {fmt_rate(rate(k, n))} | {fmt_rate(rate(k_old, n_old))} |")
    return lines


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--round", type=int, required=True, choices=sorted(BLOCKS))
    ap.add_argument("--dir", type=Path, default=None, help="default docs/results/acceptance-ROUND")
    ap.add_argument("--against", type=int, default=None, choices=sorted(BLOCKS), metavar="ROUND",
                    help="also set this round's collisions (both worlds) beside an earlier round's report "
                         "(docs/results/acceptance-ROUND.json: other seeds, so unpaired)")
    ap.add_argument("--also", type=Path, action="append", default=[], metavar="DIR",
                    help="repeatable: an extension of the round on other seeds of its block (its own commit.txt), "
                         "whose rows join --dir's cell by cell; the report is then named DIR+... (--name)")
    ap.add_argument("--name", default=None, help="the report's name beside the folders (default: --dir's name)")
    args = ap.parse_args()
    args.dir = args.dir or Path(f"docs/results/acceptance-{args.round}")
    commits = []
    for d in (args.dir, *args.also):
        if not (d / "commit.txt").is_file():
            ap.error(f"{d} holds no round (no commit.txt): run ROUND={args.round} bash scripts/acceptance_tracked.sh")
        commits.append((d / "commit.txt").read_text().strip())
    commit = commits[0]
    table, collisions, pairs, lines, seeds = [], [], [], [], set()
    for cond in CONDITIONS:
        paths = [resultfiles.stored(d / f"{cond}.json") for d in (args.dir, *args.also)]  # X.json or X.json.gz
        if paths[0] is None:
            continue
        docs = [resultfiles.read_json(path) for path in paths if path is not None]
        doc = {"episodes": [r for d in docs for r in d["episodes"]],
               "results": docs[0]["results"] if len(docs) == 1 else []}  # the p99 of one run only
        rows = doc["episodes"]
        keys = [(r["world"], r["method"], r["seed"]) for r in rows]
        if len(set(keys)) != len(keys):
            ap.error(f"{cond}: an episode appears twice across {', '.join(map(str, (args.dir, *args.also)))}")
        seeds.update(r["seed"] for r in rows)
        for world in dict.fromkeys(r["world"] for r in rows):
            for m in dict.fromkeys(r["method"] for r in rows):
                cell = [r for r in rows if r["world"] == world and r["method"] == m]
                p99 = next((x.get("filter_us_p99") for x in doc["results"] if x["world"] == world
                            and x["method"] == m), None)
                s = summarise(cell, p99)
                table.append({"condition": cond, "world": world, "method": m, **s})
                collisions += [{"condition": cond, "method": m, **collision_summary(r)}
                               for r in cell if r["outcome"] == "collision"]
        for new, old in PAIRS:
            a = [r for r in rows if r["method"] == new]
            b = [r for r in rows if r["method"] == old]
            if a and b:
                for entry in compare_rows(a, b):
                    pairs.append({"condition": cond, "a": new, "b": old, **entry})
    block = BLOCKS[args.round]
    first, last = (min(seeds), max(seeds)) if seeds else (block, block - 1)  # an extension starts inside the block
    if seeds and not block <= first <= last < block + 10000:
        ap.error(f"{args.dir} holds seeds {first}-{last}, outside round {args.round}'s block {block}-{block + 9999}")
    lines.append(f"Acceptance round {args.round}: seeds {first}-{last} of each dense world, commit "
                 + " and ".join(c[:7] for c in dict.fromkeys(commits)) + ".\n")
    lines.append("| condition | world | method | collisions | success | time-outs | time / bound (95 % CI) "
                 "| min clearance m | filter p99 us |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for t in table:
        tob = t.get("time_over_bound")
        tob_s = "-" if not tob else f"{tob['mean']:.2f} ({tob['ci95'][0]:.2f}-{tob['ci95'][1]:.2f})"
        lines.append(f"| {t['condition']} | {t['world']} | `{t['method']}` | {fmt_rate(t['collision'])} | "
                     f"{t['success']['k']}/{t['success']['n']} | {t['timeouts']} | {tob_s} | "
                     f"{t['min_clearance']:.2f} | {p99_text(t['filter_us_p99'])} |")
    lines.append("")
    lines.append("| condition | world | A / B on the same seeds | success | time ratio (95 % CI) | verdict |")
    lines.append("|---|---|---|---|---|---|")
    for p in pairs:
        tr = p.get("time")
        tr_s = "-" if not tr else (f"{tr['ratio']:.3f}" + ("" if tr["ci95"] is None else
                                                           f" ({tr['ci95'][0]:.3f}-{tr['ci95'][1]:.3f})"))
        lines.append(f"| {p['condition']} | {p['world']} | `{p['a']}` / `{p['b']}` | {p['success_a']} / "
                     f"{p['success_b']} of {p['seeds']} | {tr_s} | {p['verdict']} |")
    if args.against is not None:
        lines += [""] + against(table, args.round, args.against, args.dir.parent / f"acceptance-{args.against}.json")
    lines.append("")
    lines.append(f"Collisions: {len(collisions)}.")
    for c in collisions:
        lines.append(f"* {c['condition']}, {c['world']}, `{c['method']}`, seed {c['seed']}, "
                     f"t = {c['mission_time']:.1f} s: {collision_text(c)}")
    text = "\n".join(lines) + "\n"
    print(text)
    name = args.name or args.dir.name
    (args.dir.parent / f"{name}.md").write_text(text)
    (args.dir.parent / f"{name}.json").write_text(json.dumps(
        {"commit": commit, **({"commits": commits} if args.also else {}), "seeds": [first, last],
         "block": [block, block + 9999], "rows": table, "pairs": pairs, "collisions": collisions}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
