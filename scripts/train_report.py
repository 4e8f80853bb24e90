"""The paper's Tables I and II from the shipped policies, and the training curves.

    .venv/bin/python scripts/train_report.py [--episodes 1000] [--workers 2] [--runs runs]

* Test: ``--episodes`` seeded episodes (seeds 1000, 1001, ...; the same for every policy) of each
  shipped policy in ``Train-v0`` at 1 Hz, through ``uavnav_mj.eval``'s runner (ground truth outcomes).
  Reported: success count, mean episode steps (1 Hz decisions; all episodes, and successful ones),
  and the mean over successful episodes of mission time / (start distance / v_max).
* Training: from each run's ``episodes.csv`` (``--runs/<name>/``): the fraction of all training
  episodes that succeeded and their mean length in steps, over the whole 1e6 steps as the paper
  reports them, and over the last 100k steps.
* Writes ``docs/results/train_tables.json``, ``docs/results/train_tables.md`` and
  ``docs/training_curves.png``, and replaces the block between ``<!-- train-tables -->`` markers
  in ``docs/paper.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

from uavnav_mj.core.readme import replace_block  # noqa: E402
from uavnav_mj.eval import software_versions  # noqa: E402
from uavnav_mj.eval.reports import PAPER_TABLE_I as PAPER_T1  # noqa: E402
from uavnav_mj.eval.reports import PAPER_TABLE_II as PAPER_T2  # noqa: E402
from uavnav_mj.eval.reports import paper_test, training_stats  # noqa: E402
from uavnav_mj.policies.policy import Policy, shipped_policies  # noqa: E402

POLICIES = ("mptd3-pbrs-random", "mptd3-pbrs-fixed", "mptd3-baseline-random")
SEED_RUNS = ("mptd3-pbrs-random-seed1",)
"""the main configuration again with other seeds: how far seeds alone move the figures"""


def run_info(name: str) -> dict:
    """Training seed, steps and wall time of a shipped policy, from its metadata."""
    meta = Policy.load(name).metadata
    return {"seed": meta["train_config"]["seed"], "num_timesteps": meta["num_timesteps"],
            "wall_time_s": meta.get("wall_time_s"), "resumed": meta.get("resumed")}


def plot_curves(curves: dict[str, tuple], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), dpi=110)
    for name, (step, succ, length) in curves.items():
        k = 100
        if len(step) < k:
            continue
        kern = np.ones(k) / k
        axes[0].plot(step[k - 1:], np.convolve(succ, kern, "valid") * 100, label=name, lw=1.2)
        axes[1].plot(step[k - 1:], np.convolve(length, kern, "valid"), label=name, lw=1.2)
    axes[0].set_ylabel("training success, last 100 episodes (%)")
    axes[1].set_ylabel("episode steps, last 100 episodes")
    for ax in axes:
        ax.set_xlabel("environment steps (1 Hz decisions)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("MPTD3 training on uavnav_mj/Train-v0 and TrainFixed-v0 (MuJoCo physics); seed 0 unless named")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)


def markdown(tests: dict[str, dict], train: dict[str, dict], episodes: int) -> str:
    def f(v, spec=".1f"):
        return "-" if v is None else format(v, spec)

    lines = [f"**Table I: fixed vs random obstacles in training** (test: {episodes} seeded episodes in `Train-v0`)", "",
             "| policy | success (ours) | success (paper) | mean steps (ours) | mean steps (paper) "
             "| steps, successes (ours) | time / lower bound (ours) |",
             "|---|---|---|---|---|---|---|"]
    for name in ("mptd3-pbrs-fixed", "mptd3-pbrs-random"):
        t, p = tests.get(name), PAPER_T1[name]
        if t is None:
            lines.append(f"| `{name}` | (not shipped yet) | {p[0]} | - | {p[1]} | - | - |")
            continue
        lines.append(f"| `{name}` | {t['success']} | {p[0]} | {f(t['mean_steps'])} | {p[1]} | "
                     f"{f(t['mean_steps_success'])} | {f(t['time_over_lower_bound'], '.3f')} |")
    lines += ["", "**Table II: PBRS vs baseline reward** (training: all episodes of the 1e6-step run; "
              f"test: {episodes} seeded episodes)", "",
              "| policy | train success (ours / paper) | test success (ours / paper) | train steps (ours / paper) "
              "| test steps (ours / paper) | time / lower bound (ours) |",
              "|---|---|---|---|---|---|"]
    for name in ("mptd3-baseline-random", "mptd3-pbrs-random"):
        t, p, tr = tests.get(name), PAPER_T2[name], train.get(name)
        if t is None:
            lines.append(f"| `{name}` | (not shipped yet) | - / {p[1]}% | - / {p[2]} | - / {p[3]} | - |")
            continue
        tr_s = f"{tr['success_rate'] * 100:.2f}%" if tr else "-"
        tr_l = f(tr["mean_steps"]) if tr else "-"
        lines.append(f"| `{name}` | {tr_s} / {p[0]}% | {t['success'] / t['episodes'] * 100:.1f}% / {p[1]}% | "
                     f"{tr_l} / {p[2]} | {f(t['mean_steps'])} / {p[3]} | {f(t['time_over_lower_bound'], '.3f')} |")
    seeds = [n for n in ("mptd3-pbrs-random", *SEED_RUNS) if n in tests]
    if len(seeds) > 1:
        lines += ["", "**Seed variation** (the main configuration, `--world Train --reward pbrs`, by training seed; "
                  f"test: the same {episodes} seeded episodes)", "",
                  "| policy | train seed | test success | mean steps | steps, successes | time / lower bound "
                  "| train success | wall time of the run |",
                  "|---|---|---|---|---|---|---|---|"]
        for name in seeds:
            t, tr, meta = tests[name], train.get(name) or {}, tests[name].get("run", {})
            wall = meta.get("wall_time_s")
            lines.append(f"| `{name}` | {meta.get('seed', '-')} | {t['success'] / t['episodes'] * 100:.1f}% | "
                         f"{f(t['mean_steps'])} | {f(t['mean_steps_success'])} | "
                         f"{f(t['time_over_lower_bound'], '.3f')} | "
                         f"{'-' if 'success_rate' not in tr else format(tr['success_rate'] * 100, '.2f') + '%'} | "
                         f"{'-' if wall is None else f'{wall / 60:.0f} min'} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--episodes", type=int, default=1000)
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--runs", type=Path, default=ROOT / "runs")
    p.add_argument("--no-readme", action="store_true")
    p.add_argument("--only", action="append", choices=POLICIES + SEED_RUNS,
                   help="test only these policies now and keep the others' results from the JSON")
    args = p.parse_args()
    out = ROOT / "docs" / "results"
    saved = out / "train_tables.json"
    previous = json.loads(saved.read_text())["test"] if saved.is_file() else {}
    tests = {}
    for name in POLICIES + SEED_RUNS:
        if args.only and name not in args.only:
            if name in previous:
                tests[name] = previous[name]
            continue
        if name in shipped_policies():
            tests[name] = paper_test(name, args.episodes, args.workers)
    for name, t in tests.items():
        t["run"] = run_info(name)
    train, curves = {}, {}
    for name in POLICIES + SEED_RUNS:
        log = args.runs / name / "episodes.csv"
        shipped = ROOT / "docs" / "results" / "training" / f"{name}-episodes.csv"
        src = shipped if shipped.is_file() else log  # a shipped (finished) run first
        if src.is_file():
            stats = training_stats(src)
            curves[name] = stats.pop("_curve")
            train[name] = stats
    doc = {"test": tests, "train": train, "paper": {"table1": PAPER_T1, "table2": PAPER_T2},
           "versions": software_versions(), "command": "python scripts/train_report.py " + " ".join(sys.argv[1:])}
    out.mkdir(parents=True, exist_ok=True)
    (out / "train_tables.json").write_text(json.dumps(doc, indent=1) + "\n")
    md = markdown(tests, train, args.episodes)
    (out / "train_tables.md").write_text(md)
    plot_curves(curves, ROOT / "docs" / "training_curves.png")
    if not args.no_readme:
        replace_block(ROOT / "docs" / "paper.md", "train-tables", md)
    print(md)


if __name__ == "__main__":
    main()
