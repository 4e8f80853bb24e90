"""The whole filter's cost per 10 Hz decision (perception, QP, fallback and shield), side by side.

Flies ``--episodes`` seeded episodes of each filtered method in both dense worlds in this one
process (the main policy where the method uses it) and prints p50 / p99 / max of the filter call,
as the benchmark measures it (``SafetyFilter`` times every call), and the QP solve alone. Run it
with nothing else on the machine: p99 is a tail, and a busy core moves it first.

    .venv/bin/python scripts/bench/bench_filter.py [--episodes 20] [--seed 5000]
    PYTHONPATH=scripts/research .venv/bin/python scripts/bench/bench_filter.py --episodes 10 \
        --method lidar-cbf-tracked --filter tracker_variants:round4_lidar_filter   # beside round 4's design
    .venv/bin/python scripts/bench/bench_filter.py --episodes 10 --method goal-cbf-tracked --reference

``--reference`` also times each method with its NumPy reference instead of the compiled kernels
(``SafetyFilter.use_compiled(False)``: the same decisions, bit for bit), in the same run, and prints
the compiled over the reference p50 and p99.

``--stages`` also splits each call into its stages (``FilterStats.perception_times``,
``shield_times``; the rest is the QP, its fallback and the bookkeeping) and prints their means over
all calls and over the slowest 1 % (the calls at or above the p99), where the tail's time goes.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

from uavnav_mj.core import provenance
from uavnav_mj.eval.plugins import filter_method
from uavnav_mj.policies.methods import DEFAULT_METHODS, method, run_episode
from uavnav_mj.policies.policy import DEFAULT_POLICY, Policy
from uavnav_mj.safety.cbf import SafetyFilter
from uavnav_mj.task.env import UavNavEnv


def safety_filter(filt) -> SafetyFilter:
    """The ``SafetyFilter`` inside a method's filter (through its wrappers' ``inner``)."""
    while not isinstance(filt, SafetyFilter):
        if not hasattr(filt, "inner"):
            raise ValueError(f"{filt!r} holds no SafetyFilter: --reference times the package's own filters only")
        filt = filt.inner
    return filt


def time_filter(name: str, world: str, m, filt, policy, seed: int, episodes: int) -> dict:
    """The filter's p50 / p99 / max per call and the QP's, over ``episodes`` seeded episodes of ``world``."""
    env = UavNavEnv(world, decision_hz=m.decision_hz, velocity_filter=filt, track_clearance=True)
    calls, qp, perception, shield = [], [], [], []
    try:
        inner = safety_filter(filt)
    except ValueError:  # a user's filter of its own: no stages to split
        inner = None
    started = time.perf_counter()
    for i in range(episodes):
        row = run_episode(env, policy if m.uses_policy else None, seed + i)
        calls += row["filter_times_us"]
        qp += row["qp_times_us"]
        if inner is not None and len(inner.stats.perception_times) == len(row["filter_times_us"]):
            perception += inner.stats.perception_times
            shield += inner.stats.shield_times
    wall = time.perf_counter() - started
    c, q = np.asarray(calls), np.asarray(qp)
    out = {"method": name, "world": world, "decisions": len(c), "wall_s": round(wall, 1),
           "filter_us_p50": round(float(np.percentile(c, 50)), 1),
           "filter_us_p99": round(float(np.percentile(c, 99)), 1), "filter_us_max": round(float(c.max()), 1),
           "qp_us_p50": round(float(np.percentile(q, 50)), 1), "qp_us_p99": round(float(np.percentile(q, 99)), 1)}
    if len(perception) == len(c):
        out["stages_us"] = stage_means(c, np.asarray(perception) * 1e6, np.asarray(shield) * 1e6)
    return out


def stage_means(call_us: np.ndarray, perception_us: np.ndarray, shield_us: np.ndarray) -> dict:
    """Mean perception, shield and rest (us) over all calls and over those at or above the p99."""
    rest = call_us - perception_us - shield_us
    slow = call_us >= np.percentile(call_us, 99)
    return {part: {stage: round(float(x[sel].mean()), 1) for stage, x in
                   (("perception", perception_us), ("shield", shield_us), ("rest", rest))}
            for part, sel in (("all", np.ones(len(call_us), bool)), ("slowest_1pct", slow))}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--seed", type=int, default=5000, help="first seed (default 5000: tuning seeds)")
    p.add_argument("--method", action="append", default=None)
    p.add_argument("--filter", action="append", default=[], metavar="MODULE:FACTORY",
                   help="repeatable: also time FACTORY() of MODULE, driven by the main policy, as user:MODULE:FACTORY")
    p.add_argument("--reference", action="store_true",
                   help="also time each method with the NumPy reference of the compiled kernels, side by side")
    p.add_argument("--stages", action="store_true",
                   help="also print where the calls' time goes: perception, shield, the rest (all, slowest 1 %%)")
    p.add_argument("--json", type=Path, default=None)
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error(f"--episodes must be >= 1, got {args.episodes}")
    names = args.method or ([] if args.filter else [
        m for m in (*DEFAULT_METHODS, "lidar-cbf-v1") if method(m).decision_hz == 10.0
        and method(m).policy is None and method(m).make_filter() is not None])
    if os.getcwd() not in sys.path:
        sys.path.insert(0, os.getcwd())  # as the benchmark's --filter: a module beside the caller
    try:
        user = [filter_method(spec) for spec in args.filter]
    except ValueError as exc:
        p.error(f"--filter: {exc}")
    policy = Policy.load(DEFAULT_POLICY)
    rows = []
    timed = [method(n) for n in names] + user
    width = max([20] + [len(m.name) + 2 + 11 * args.reference for m in timed])
    print(f"{'method':<{width}}{'world':<14}{'decisions':>10}{'filter p50 us':>15}{'p99 us':>9}{'max us':>9}"
          f"{'QP p50 us':>11}{'QP p99 us':>11}")
    variants = ("compiled", "NumPy") if args.reference else ("",)
    for m in timed:
        for world in ("DenseStatic", "DenseDynamic"):
            pair = {}
            for variant in variants:
                filt = m.make_filter()
                if variant == "NumPy":
                    safety_filter(filt).use_compiled(False)
                name = f"{m.name} ({variant})" if variant else m.name
                r = time_filter(name, world, m, filt, policy, args.seed, args.episodes)
                rows.append(r)
                pair[variant] = r
                print(f"{name:<{width}}{world:<14}{r['decisions']:>10}{r['filter_us_p50']:>15.0f}"
                      f"{r['filter_us_p99']:>9.0f}{r['filter_us_max']:>9.0f}{r['qp_us_p50']:>11.0f}"
                      f"{r['qp_us_p99']:>11.0f}")
                if args.stages and "stages_us" in r:
                    for part, st in r["stages_us"].items():
                        print(f"{'  ' + part.replace('_', ' ').replace('pct', ' %'):<{width}}{'':<14}"
                              + "  ".join(f"{k} {v:.0f} us" for k, v in st.items()))
            if args.reference:
                a, b = pair["compiled"], pair["NumPy"]
                p50, p99 = a["filter_us_p50"] / b["filter_us_p50"], a["filter_us_p99"] / b["filter_us_p99"]
                print(f"{'  compiled / NumPy':<{width}}{world:<14}{'':>10}{p50:>15.2f}{p99:>9.2f}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"rows": rows, "seed": args.seed, "episodes": args.episodes,
                                         "command": "python scripts/bench/bench_filter.py "
                                                    + " ".join(argv or sys.argv[1:]),
                                         "versions": provenance.software_versions("daqp")}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
