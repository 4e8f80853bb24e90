"""Paired mission-time ratios between methods of one benchmark JSON, with a bootstrap over seeds.

    .venv/bin/python scripts/time_ratio.py [--json docs/results/benchmark.json] [--pair A:B ...]

For each world and each pair ``A:B`` (default: ``ours-lidar-cbf`` against ``goal-cbf`` and against
``lidar-cbf``) it takes the seeds that both methods ran in that world and both reached the target,
and prints the ratio of their summed mission times (A's over B's), with a percentile-bootstrap
95 % interval over those seeds (``uavnav_mj.stats.bootstrap_ci``, resampling seeds with their pair).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from uavnav_mj.stats import bootstrap_ci

ROOT = Path(__file__).resolve().parents[1]
PAIRS = ("ours-lidar-cbf:goal-cbf", "ours-lidar-cbf:lidar-cbf")


def ratios(episodes: list[dict], a: str, b: str) -> dict[str, dict]:
    """``{world: {"ratio", "ci95", "seeds", "mean_a", "mean_b"}}`` for the worlds where both ran."""
    times: dict[tuple[str, str], dict[int, float]] = {}
    for e in episodes:
        if e["outcome"] == "success":
            times.setdefault((e["world"], e["method"]), {})[e["seed"]] = e["mission_time"]
    out = {}
    for world in sorted({w for w, _ in times}):
        ta, tb = times.get((world, a), {}), times.get((world, b), {})
        seeds = sorted(set(ta) & set(tb))
        if not seeds:
            continue
        x, y = np.array([ta[s] for s in seeds]), np.array([tb[s] for s in seeds])

        def ratio(idx, axis=-1, x=x, y=y):
            idx = idx.astype(int)
            return x[idx].sum(axis=axis) / y[idx].sum(axis=axis)

        out[world] = {"ratio": float(x.sum() / y.sum()), "ci95": bootstrap_ci(np.arange(len(seeds)), ratio),
                      "seeds": len(seeds), "mean_a": float(x.mean()), "mean_b": float(y.mean())}
    return out


def _pair(text: str) -> tuple[str, str]:
    a, sep, b = text.partition(":")
    if not (sep and a and b):
        raise argparse.ArgumentTypeError(f"--pair {text!r}: expected METHOD_A:METHOD_B")
    return a, b


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", type=Path, default=ROOT / "docs" / "results" / "benchmark.json")
    p.add_argument("--pair", type=_pair, action="append", help="METHOD_A:METHOD_B (repeatable)")
    args = p.parse_args()
    if not args.json.is_file():
        p.error(f"--json {args.json}: no such file")
    episodes = json.loads(args.json.read_text())["episodes"]
    methods = {e["method"] for e in episodes}
    for a, b in args.pair or [_pair(x) for x in PAIRS]:
        missing = [m for m in (a, b) if m not in methods]
        if missing:
            p.error(f"{args.json} has no episodes of {', '.join(missing)} (it has: {', '.join(sorted(methods))})")
        for world, r in ratios(episodes, a, b).items():
            lo, hi = r["ci95"]
            print(f"{world:14s} {a} / {b}: {r['mean_a']:.1f} / {r['mean_b']:.1f} s = {r['ratio']:.3f} "
                  f"({lo:.3f}-{hi:.3f}) over {r['seeds']} seeds both reached")


if __name__ == "__main__":
    main()
