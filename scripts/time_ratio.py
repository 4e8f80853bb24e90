"""Paired mission-time ratios between methods of benchmark JSONs, with a bootstrap over seeds.

    .venv/bin/python scripts/time_ratio.py [--json docs/results/benchmark.json] [--pair A:B ...]

For each world and each pair ``A:B`` (default: ``ours-lidar-cbf`` against ``goal-cbf`` and against
``lidar-cbf``) it takes the seeds that both methods ran in that world and both reached the target,
and prints the ratio of their summed mission times (A's over B's), with a percentile-bootstrap
95 % interval over those seeds (``uavnav_mj.core.stats.sum_ratio``, resampling seeds with their pair),
then the share of those seeds where A was faster and the median of the per-seed ratios.
A side written ``METHOD@PATH`` takes that method's episodes from another JSON (two policies flown
by the same method on the same seeds: ``--pair rl-1hz-lidar-cbf:lidar-cbf@control.json``). A path
that is a folder stands for all its ``*.json`` (or ``*.json.gz``) together (an acceptance run's chunks: ``--json
docs/results/acceptance-ours --pair ours-lidar-cbf:goal-cbf@docs/results/acceptance-2``).

``--straight-line METHOD`` (repeatable) prints instead how far each method's flights are from the
straight line: over its successful episodes, the sum of mission times over the sum of start
distance / v_max (``EnvConfig.v_max``, 5 m/s), with the same bootstrap. Where the target is static
that is a lower bound's multiple (1 is unreachable: the start is at rest and the goal radius is
ignored); where it moves, the straight line to where it started is only a reference.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from uavnav_mj.eval.reports import over_straight_line, paired_ratios, read_episodes

ROOT = Path(__file__).resolve().parents[1]
PAIRS = ("ours-lidar-cbf:goal-cbf", "ours-lidar-cbf:lidar-cbf")


def parse_side(text: str) -> tuple[str, Path | None]:
    method, sep, path = text.partition("@")
    if not method or (sep and not path):
        raise argparse.ArgumentTypeError(f"{text!r}: expected METHOD or METHOD@PATH")
    return method, Path(path) if sep else None


def parse_pair(text: str) -> tuple[tuple[str, Path | None], tuple[str, Path | None]]:
    a, sep, b = text.partition(":")
    if not (sep and a and b):
        raise argparse.ArgumentTypeError(f"--pair {text!r}: expected METHOD_A:METHOD_B")
    return parse_side(a), parse_side(b)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--json", type=Path, default=ROOT / "docs" / "results" / "benchmark.json",
                   help="a benchmark JSON, or a folder of them read together")
    p.add_argument("--pair", type=parse_pair, action="append",
                   help="METHOD_A:METHOD_B, either side as METHOD@PATH for another JSON (repeatable)")
    p.add_argument("--straight-line", metavar="METHOD", action="append",
                   help="print the method's mission time over the straight line's instead (repeatable)")
    args = p.parse_args()
    if args.straight_line and args.pair:
        p.error("--straight-line and --pair are two reports: give one of them")
    loaded: dict[Path, list[dict]] = {}

    def episodes(path: Path | None) -> list[dict]:
        path = args.json if path is None else path
        if path not in loaded:
            try:
                loaded[path] = read_episodes(path)
            except FileNotFoundError as exc:
                p.error(str(exc))
        return loaded[path]

    def require(method: str, path: Path | None) -> None:
        methods = {e["method"] for e in episodes(path)}
        if method not in methods:
            p.error(f"{path or args.json} has no episodes of {method} (it has: {', '.join(sorted(methods))})")

    for method in args.straight_line or []:
        require(method, None)
        for world, r in over_straight_line(episodes(None), method).items():
            lo, hi = r["ci95"]
            print(f"{world:14s} {method} / straight line at v_max: {r['ratio']:.3f} ({lo:.3f}-{hi:.3f}) over "
                  f"{r['seeds']} successes")
    if args.straight_line:
        return
    for (a, path_a), (b, path_b) in args.pair or [parse_pair(x) for x in PAIRS]:
        for m, path in ((a, path_a), (b, path_b)):
            require(m, path)
        name_a, name_b = (m if path is None else f"{m}@{path.name}" for m, path in ((a, path_a), (b, path_b)))
        paired = paired_ratios(episodes(path_a), a, b, episodes(path_b))
        if not paired:
            p.error(f"{name_a} ({path_a or args.json}) and {name_b} ({path_b or args.json}) reached the target "
                    "in no common world and seed: nothing to pair")
        for world, r in paired.items():
            lo, hi = r["ci95"]
            print(f"{world:14s} {name_a} / {name_b}: {r['mean_a']:.1f} / {r['mean_b']:.1f} s = {r['ratio']:.3f} "
                  f"({lo:.3f}-{hi:.3f}) over {r['seeds']} seeds both reached; {name_a} faster in "
                  f"{100 * r['a_faster']:.1f} % of them, median episode ratio {r['median_episode_ratio']:.3f}")


if __name__ == "__main__":
    main()
