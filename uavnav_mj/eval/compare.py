"""Paired comparison of two methods on the same seeds: ``uavnav-compare A B`` (or
``python -m uavnav_mj.eval.compare``).

A and B are benchmark JSONs (``python -m uavnav_mj.eval --json``), result cards of one protocol
(``--card``; ``--condition`` picks the protocol's condition), or one JSON and two method names
(``--methods A B``). For each world, the episodes that both ran on the same seed are paired:

* success: the difference in success rate, and McNemar's exact test on the discordant pairs (the
  seeds one method succeeded on and the other did not), ``scipy.stats.binomtest``;
* time: the ratio of mean mission times over the seeds both succeeded on, with a paired bootstrap
  95 % interval (``scipy.stats.bootstrap(paired=True)``, seeded);
* a verdict in words: better, worse, or not distinguishable at 95 %.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

LEVEL = 0.95
BOOTSTRAP_RESAMPLES = 9999
BOOTSTRAP_SEED = 0


def mcnemar(a: Sequence[bool], b: Sequence[bool]) -> dict[str, Any]:
    """McNemar's exact test of paired successes ``a[i]``, ``b[i]``: ``{"a_only", "b_only", "p"}``
    (two-sided; p = 1 with no discordant pair)."""
    from scipy.stats import binomtest

    if len(a) != len(b):
        raise ValueError(f"mcnemar needs paired outcomes, got {len(a)} and {len(b)}")
    a_only = int(sum(x and not y for x, y in zip(a, b)))
    b_only = int(sum(y and not x for x, y in zip(a, b)))
    n = a_only + b_only
    p = 1.0 if n == 0 else float(binomtest(a_only, n, 0.5).pvalue)
    return {"a_only": a_only, "b_only": b_only, "p": p}


def time_ratio(a: Sequence[float], b: Sequence[float]) -> dict[str, Any]:
    """mean(a) / mean(b) over paired times, with the paired bootstrap interval (BCa, ``LEVEL``; the
    percentile interval where BCa is undefined)."""
    from scipy.stats import bootstrap

    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape or a.size < 1:
        raise ValueError(f"time_ratio needs paired times, got {a.size} and {b.size}")
    ratio = float(a.mean() / b.mean())
    if a.size < 3 or np.all(a == a[0]) and np.all(b == b[0]):
        return {"ratio": ratio, "ci95": None, "pairs": int(a.size)}
    def statistic(x, y, axis=-1):
        return x.mean(axis=axis) / y.mean(axis=axis)

    for method in ("BCa", "percentile"):  # BCa is undefined where every resample gives one value
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")  # scipy's DegenerateDataWarning: answered by the percentile interval
            res = bootstrap((a, b), statistic, paired=True, vectorized=True, confidence_level=LEVEL,
                            n_resamples=BOOTSTRAP_RESAMPLES, method=method, rng=np.random.default_rng(BOOTSTRAP_SEED))
        lo, hi = res.confidence_interval
        if np.isfinite(lo) and np.isfinite(hi):
            break
    return {"ratio": ratio, "ci95": [float(lo), float(hi)], "pairs": int(a.size)}


def compare_rows(rows_a: Sequence[Mapping[str, Any]], rows_b: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per world, A against B on their common seeds (episode rows with world, seed, outcome, mission_time)."""
    out = []
    worlds = list(dict.fromkeys(r["world"] for r in rows_a))
    for world in worlds:
        a = {r["seed"]: r for r in rows_a if r["world"] == world and r["outcome"] != "error"}
        b = {r["seed"]: r for r in rows_b if r["world"] == world and r["outcome"] != "error"}
        seeds = sorted(set(a) & set(b))
        if not seeds:
            continue
        sa = [a[s]["outcome"] == "success" for s in seeds]
        sb = [b[s]["outcome"] == "success" for s in seeds]
        both = [s for s, x, y in zip(seeds, sa, sb) if x and y]
        entry: dict[str, Any] = {"world": world, "seeds": len(seeds), "success_a": int(sum(sa)),
                                 "success_b": int(sum(sb)), "success_difference": (sum(sa) - sum(sb)) / len(seeds),
                                 "mcnemar": mcnemar(sa, sb)}
        if both:
            entry["time"] = time_ratio([a[s]["mission_time"] for s in both], [b[s]["mission_time"] for s in both])
        entry["verdict"] = verdict(entry)
        out.append(entry)
    return out


def verdict(entry: Mapping[str, Any]) -> str:
    """Words for one world's comparison: success first (McNemar at 95 %), then time (the interval of
    the ratio apart from 1)."""
    words = []
    m = entry["mcnemar"]
    if m["p"] < 1 - LEVEL:
        words.append("A succeeds more often than B" if m["a_only"] > m["b_only"] else "A succeeds less often than B")
    else:
        words.append("success not distinguishable at 95 %")
    t = entry.get("time")
    if t and t["ci95"]:
        lo, hi = t["ci95"]
        words.append("A is faster" if hi < 1 else "A is slower" if lo > 1 else "time not distinguishable at 95 %")
    # success first; time over the seeds both reached decides only where success cannot be told apart,
    # and a success won at a time lost (or the reverse) is "mixed"
    success = 1 if "more often" in words[0] else -1 if "less often" in words[0] else 0
    time = 0 if len(words) < 2 else 1 if words[1] == "A is faster" else -1 if words[1] == "A is slower" else 0
    if success and time and success != time:
        head = "mixed"
    elif success or time:
        head = "better" if (success or time) > 0 else "worse"
    else:
        head = "not distinguishable"
    return f"{head}: " + "; ".join(words)


def _rows(path: Path, method: str | None, condition: str = "nominal") -> tuple[list[dict[str, Any]], str]:
    from uavnav_mj.core import resultfiles

    try:
        doc = resultfiles.read_json(path)  # X.json, or its compressed X.json.gz
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: not readable JSON ({type(exc).__name__}: {exc})") from None
    if isinstance(doc, dict) and "card_format" in doc:  # a result card: its per-seed outcomes
        from uavnav_mj.eval.cards import episode_rows, read_card

        card = read_card(path)
        return episode_rows(card, condition), card["submission"]["name"]
    try:
        episodes = doc["episodes"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{path}: not a benchmark JSON with episodes ({type(exc).__name__}: {exc})") from None
    methods = list(dict.fromkeys(r["method"] for r in episodes))
    if method is None:
        if len(methods) != 1:
            raise ValueError(f"{path} holds the methods {methods}; name the one to compare with --methods")
        method = methods[0]
    if method not in methods:  # a name from before 1.0 in an old file, or the other way round
        from uavnav_mj.policies.methods import METHOD_ALIASES

        other = {**METHOD_ALIASES, **{v: k for k, v in METHOD_ALIASES.items()}}.get(method)
        if other in methods:
            return [r for r in episodes if r["method"] == other], method
    if method not in methods:
        raise ValueError(f"{path}: no episodes of method {method!r} (it has {methods})")
    return [r for r in episodes if r["method"] == method], method


def format_report(results: list[dict[str, Any]], name_a: str, name_b: str) -> str:
    lines = [f"A = {name_a}, B = {name_b} (paired on common seeds)"]
    for e in results:
        m, t = e["mcnemar"], e.get("time")
        time_text = "-" if not t else (f"time A/B {t['ratio']:.3f}" + (
            f" ({t['ci95'][0]:.3f}-{t['ci95'][1]:.3f}, paired bootstrap) over {t['pairs']} seeds both reached"
            if t["ci95"] else f" over {t['pairs']} seeds"))
        lines.append(f"{e['world']}: {e['seeds']} seeds; success {e['success_a']} vs {e['success_b']} "
                     f"(difference {100 * e['success_difference']:+.1f} points; McNemar p = {m['p']:.3g}, "
                     f"{m['a_only']} seeds only A, {m['b_only']} only B); {time_text}")
        lines.append(f"  -> {e['verdict']}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="uavnav-compare", description=__doc__.split("\n\n")[0])
    p.add_argument("a", type=Path, help="benchmark JSON or result card of A")
    p.add_argument("b", type=Path, nargs="?", help="benchmark JSON or result card of B (default: A's file, with "
                   "--methods)")
    p.add_argument("--condition", default="nominal", help="for cards: the protocol condition to compare "
                   "(default nominal)")
    p.add_argument("--methods", nargs=2, metavar=("A", "B"), help="the methods to compare, when a file holds several")
    p.add_argument("--json", type=Path, help="also write the comparison here")
    args = p.parse_args(argv)
    if args.b is None and args.methods is None:
        p.error("name B's file, or two methods of A's file with --methods A B")
    name_a, name_b = args.methods or (None, None)
    try:
        rows_a, name_a = _rows(args.a, name_a, args.condition)
        rows_b, name_b = _rows(args.b or args.a, name_b, args.condition)
    except ValueError as exc:
        p.error(str(exc))
    results = compare_rows(rows_a, rows_b)
    if not results:
        p.error(f"{name_a} and {name_b} share no seed in any world")
    print(format_report(results, name_a, name_b))
    if args.json:
        args.json.write_text(json.dumps({"a": name_a, "b": name_b, "worlds": results}, indent=1) + "\n")
    return 0


__all__ = ["compare_rows", "main", "mcnemar", "time_ratio", "verdict"]

if __name__ == "__main__":
    sys.exit(main())
