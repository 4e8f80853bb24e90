"""The paper's Tables I and II over several training seeds, from a training sweep (issue 14).

    python -m uavnav_mj.studies.sweep --grid world=Train,TrainFixed --grid reward=pbrs,baseline --seeds 0,1,2 \\
        --steps 1000000 --eval-episodes 500 --num-cpus 2 --out runs/tables
    .venv/bin/python scripts/sweep_tables.py [--sweep runs/tables] [--episodes 1000] [--workers 2]

For every finished trial of the sweep: its policy's test, the paper's (``--episodes`` seeded
episodes of ``Train-v0`` at 1 Hz from seed 1000, the same for every trial, exactly as
``scripts/train_report.py`` tests the shipped policies; kept in ``docs/results/tables/<trial>.json``,
so a rerun tests only the trials that finished since), and its training statistics over the whole
run from its ``episodes.csv``. Per configuration over its seeds: the mean with a percentile
bootstrap 95 % interval and the interquartile mean (``uavnav_mj.core.stats``, as the sweep's own table).
A difference between two rows is called one only where their intervals do not overlap. Writes
``docs/results/tables/tables.json`` and ``tables.md`` and replaces the block between
``<!-- sweep-tables -->`` markers in ``docs/paper.md`` (``--no-readme``: not that).

The sweep's own table (``runs/tables/sweep.md``) tests on tuning seeds (5000-5499); this one on the
benchmark's test seeds, which no training choice was made on.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from uavnav_mj.core.provenance import git_commit, software_versions
from uavnav_mj.core.readme import replace_block
from uavnav_mj.eval.reports import PAPER_TABLE_I as PAPER_T1
from uavnav_mj.eval.reports import PAPER_TABLE_II as PAPER_T2
from uavnav_mj.eval.reports import paper_test, training_stats
from uavnav_mj.studies.sweep import interval

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "results" / "tables"
CONFIGS = {  # (world, reward) -> the policy name of the paper's tables (the last is not in the paper)
    ("TrainFixed", "pbrs"): "mptd3-pbrs-fixed",
    ("Train", "pbrs"): "mptd3-pbrs-random",
    ("Train", "baseline"): "mptd3-baseline-random",
    ("TrainFixed", "baseline"): "mptd3-baseline-fixed",
}


def finished_trials(sweep: Path) -> list[dict]:
    """The sweep's finished trials (the sweep writes a trial's ``result.json`` when it has trained
    and tested), each with its world, reward and seed."""
    out = []
    for result in sorted((sweep / "trials").glob("*/result.json")):
        folder = result.parent
        done = json.loads(result.read_text())
        cfg = done["config"]
        out.append({"name": folder.name, "folder": folder, "world": cfg["world"], "reward": cfg["reward"],
                    "seed": int(cfg["seed"]), "steps": int(cfg["steps"]),
                    "trained_at": done.get("git_commit")})  # the code that trained it
    return out


def trial_figures(trial: dict, episodes: int, workers: int, out: Path) -> dict:
    """The trial's test (computed once, then read from ``out``) and training figures."""
    path = out / f"{trial['name']}.json"
    if path.is_file():
        test = json.loads(path.read_text())
    else:
        test = paper_test(str(trial["folder"] / "policy"), episodes, workers)
        test["versions"], test["git_commit"] = software_versions(), git_commit()  # the code that tested it
        out.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(test, indent=1) + "\n")
    train = {k: v for k, v in training_stats(trial["folder"] / "episodes.csv").items() if not k.startswith("_")}
    return {**{k: trial[k] for k in ("name", "world", "reward", "seed", "steps", "trained_at")}, "test": test,
            "train": train}


def summary(values: list[float | None]) -> dict:
    """The sweep's :func:`~uavnav_mj.studies.sweep.interval` over the seeds that have the figure (a policy
    with no success has no time / lower bound)."""
    return interval([float(v) for v in values if v is not None])


def aggregate(rows: list[dict]) -> dict[str, dict]:
    """Per configuration (the paper's policy name): the seeds and the summaries of each figure."""
    out = {}
    for (world, reward), name in CONFIGS.items():
        mine = sorted((r for r in rows if (r["world"], r["reward"]) == (world, reward)), key=lambda r: r["seed"])
        if not mine:
            continue
        test, train = [r["test"] for r in mine], [r["train"] for r in mine]
        out[name] = {
            "world": world, "reward": reward, "seeds": [r["seed"] for r in mine],
            "test_success_pct": summary([100.0 * t["success"] / t["episodes"] for t in test]),
            "test_mean_steps": summary([t["mean_steps"] for t in test]),
            "time_over_lower_bound": summary([t["time_over_lower_bound"] for t in test]),
            "train_success_pct": summary([100.0 * t["success_rate"] for t in train]),
            "train_mean_steps": summary([t["mean_steps"] for t in train]),
        }
    return out


def _cell(s: dict, fmt: str = "{:.1f}") -> str:
    if s["mean"] is None:
        return "-"
    lo, hi = s["mean_ci95"]
    return f"{fmt.format(s['mean'])} [{fmt.format(lo)}, {fmt.format(hi)}]"


COMPARISONS = (  # (table, row a, row b, figure, what)
    ("Table I", "mptd3-pbrs-random", "mptd3-pbrs-fixed", "test_success_pct",
     "random against fixed layouts, test success"),
    ("Table II", "mptd3-pbrs-random", "mptd3-baseline-random", "test_success_pct",
     "PBRS against the baseline reward, test success"),
    ("Table II", "mptd3-pbrs-random", "mptd3-baseline-random", "test_mean_steps",
     "PBRS against the baseline reward, test mean steps"),
    ("Table II", "mptd3-pbrs-random", "mptd3-baseline-random", "time_over_lower_bound",
     "PBRS against the baseline reward, test time / lower bound (lower: closer to the straight line)"),
)


def _compare(agg: dict[str, dict], name_a: str, name_b: str, figure: str, what: str) -> str:
    a, b = (agg.get(n, {}).get(figure, {"values": []}) for n in (name_a, name_b))
    if len(a["values"]) < 2 or len(b["values"]) < 2:
        return f"{what}: not enough seeds in both rows to compare."
    (alo, ahi), (blo, bhi) = a["mean_ci95"], b["mean_ci95"]
    if ahi < blo or bhi < alo:
        hi, lo = (name_a, name_b) if a["mean"] > b["mean"] else (name_b, name_a)
        return f"{what}: `{hi}` above `{lo}`, the intervals do not overlap."
    return f"{what}: the intervals overlap, so the seeds cannot tell the two rows apart."


def markdown(agg: dict[str, dict], rows: list[dict], meta: dict) -> str:
    n = meta["episodes"]
    planned = "" if meta["planned"] is None else f" of {meta['planned']}"
    seeds = max(len(a["seeds"]) for a in agg.values())
    short = [f"`{name}`" + ("" if name in PAPER_T1 or name in PAPER_T2 else " (not in the paper)")
             for name in CONFIGS.values() if len(agg.get(name, {}).get("seeds", ())) < seeds]
    partial = f": partial, not yet trained to {seeds} seeds: {', '.join(short)}" if short else ""
    out = [f"**Tables I and II over training seeds** ({meta['trials']}{planned} sweep trials finished{partial}"
           f"; each trial {meta['steps']:,} MPTD3 steps, `python -m uavnav_mj.studies.sweep`; "
           f"test: {n} seeded episodes of "
           f"`Train-v0` per trial, seeds 1000-{1000 + n - 1}; mean over seeds with a percentile bootstrap 95 % "
           "interval, which with 3 seeds spans their range; `.venv/bin/python scripts/sweep_tables.py`)", "",
           "| configuration | training seeds | test success % | IQM | paper | test mean steps | paper "
           "| time / lower bound | train success % | paper | train mean steps | paper |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, a in agg.items():
        t1, t2 = PAPER_T1.get(name), PAPER_T2.get(name)
        paper_test = f"{t1[0] / 10:.1f}" if t1 else (f"{t2[1]:.1f}" if t2 else "-")
        paper_steps = f"{t1[1]:.1f}" if t1 else (f"{t2[3]:.1f}" if t2 else "-")
        cells = [f"`{name}`", ", ".join(map(str, a["seeds"])), _cell(a["test_success_pct"]),
                 "-" if a["test_success_pct"]["iqm"] is None else f"{a['test_success_pct']['iqm']:.1f}",
                 paper_test, _cell(a["test_mean_steps"]), paper_steps,
                 _cell(a["time_over_lower_bound"], "{:.3f}"), _cell(a["train_success_pct"]),
                 f"{t2[0]:.1f}" if t2 else "-", _cell(a["train_mean_steps"]), f"{t2[2]:.1f}" if t2 else "-"]
        out.append("| " + " | ".join(cells) + " |")
    out += ["", *(f"* {table}, {_compare(agg, *rest)}" for table, *rest in COMPARISONS),
            "", "Per trial (test success of " + str(n) + ", mean steps; training success):", ""]
    for r in sorted(rows, key=lambda r: (r["world"], r["reward"], r["seed"])):
        t = r["test"]
        out.append(f"* `{r['name']}`: {t['success']} / {t['episodes']}, {t['mean_steps']:.1f} steps; "
                   f"training {100 * r['train']['success_rate']:.1f} %")
    return "\n".join(out) + "\n"


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sweep", type=Path, default=ROOT / "runs" / "tables", help="the sweep's --out folder")
    p.add_argument("--episodes", type=int, default=1000, help="test episodes per trial (the paper's 1000)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", type=Path, default=OUT, help="where the tests and tables go (default docs/results/tables)")
    p.add_argument("--no-readme", action="store_true", help="write --out only")
    args = p.parse_args()
    if args.episodes < 1 or args.workers < 1:
        p.error(f"--episodes and --workers must be >= 1, got {args.episodes} and {args.workers}")
    trials = finished_trials(args.sweep)
    if not trials:
        p.error(f"no finished trial in {args.sweep}/trials: run the sweep first (see this script's docstring)")
    plan = args.sweep / "sweep.json"  # written by the sweep when it ends or is stopped
    planned = json.loads(plan.read_text())["meta"]["trials_planned"] if plan.is_file() else None
    rows = [trial_figures(t, args.episodes, args.workers, args.out) for t in trials]
    agg = aggregate(rows)
    meta = {"sweep": str(args.sweep), "trials": len(rows), "planned": planned, "episodes": args.episodes,
            "steps": max(r["steps"] for r in rows), "versions": software_versions(),
            "command": "scripts/sweep_tables.py " + " ".join(sys.argv[1:])}
    md = markdown(agg, rows, meta)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "tables.json").write_text(json.dumps({"meta": meta, "configurations": agg, "trials": rows},
                                                     indent=1) + "\n")
    (args.out / "tables.md").write_text(md)
    if not args.no_readme:
        replace_block(ROOT / "docs" / "paper.md", "sweep-tables", md)
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
