"""Simulation speed: decisions per second per world at 1 Hz and 10 Hz, and the overhead of
``env.step`` over the bare ``mj_step`` cost of the same physics steps, measured side by side.

    python scripts/bench/bench_sim.py [--decisions 3000] [--seed 0] [--reference] [--observation V] [--worlds W ...]
                                [--filter METHOD]

For each world and rate: a fixed seeded policy (full speed, gentle turns) is stepped, after a
few untimed decisions that load the compiled loop; episode resets are excluded from the step
timing (they are reported separately: a new layout is written into the model). ``--reference``
times the pure-Python substep loop instead of the compiled one. The bare cost is measured in
the same loop: before every decision the state is copied (untimed) and the same number of
``mj_step`` calls are timed on the copy (same model, sensors off as in the substeps, the rotor
commands held), so both see the same scenes. ``--filter METHOD`` adds a row per world: 1 Hz
decisions with that method's filter in the loop at 10 Hz, as ``train --filter METHOD --filter-hz
10`` flies them.
"""

from __future__ import annotations

import argparse
import platform
import time

import mujoco
import numpy as np

from uavnav_mj.core.config import OBSERVATIONS
from uavnav_mj.policies.methods import method
from uavnav_mj.sim import fastloop
from uavnav_mj.task.env import UavNavEnv
from uavnav_mj.worlds.catalog import WORLDS

WARMUP = 3


def bench(world: str, hz: float, decisions: int, seed: int, compiled: bool = True,
          observation: str = "paper", filter_method: str | None = None) -> dict[str, float]:
    """One world at one decision rate; ``filter_method``: that method's filter in the loop at 10 Hz."""
    options = {} if filter_method is None else {"velocity_filter": method(filter_method).make_filter(),
                                                 "filter_hz": 10.0}
    env = UavNavEnv(world, decision_hz=hz, observation=observation, **options)
    env.sim.compiled = compiled
    rng = np.random.default_rng(seed)
    for k in range(WARMUP):  # untimed: the first call of the compiled loop loads it (~1 s, once a process)
        env.reset(seed=seed + k)
        env.step(np.array([1.0, 0.0], dtype=np.float32))
    env.reset(seed=seed)
    step_time = reset_time = bare_time = 0.0
    steps = physics = resets = 0
    shadow = mujoco.MjData(env.model)
    while steps < decisions:
        a = np.array([1.0, rng.uniform(-0.3, 0.3)], dtype=np.float32)
        m, d = env.model, env.data
        mujoco.mj_copyData(shadow, m, d)
        n0 = env.sim.step_count
        t0 = time.perf_counter()
        _, _, term, trunc, _ = env.step(a)
        step_time += time.perf_counter() - t0
        n = env.sim.step_count - n0
        t0 = time.perf_counter()
        for _ in range(n):
            mujoco.mj_step(m, shadow)
        bare_time += time.perf_counter() - t0
        physics += n
        steps += 1
        if term or trunc:
            t0 = time.perf_counter()
            env.reset(seed=seed + 1 + resets)
            reset_time += time.perf_counter() - t0
            resets += 1
            shadow = mujoco.MjData(env.model)
    bare = bare_time / max(physics, 1)
    per_decision = step_time / steps
    per_physics = step_time / max(physics, 1)
    return {
        "decisions_per_s": 1.0 / per_decision,
        "ms_per_decision": per_decision * 1e3,
        "us_per_physics_step": per_physics * 1e6,
        "bare_us_per_mj_step": bare * 1e6,
        "overhead_ratio": per_physics / bare,
        "realtime_factor": (physics * env.config.dt) / step_time,
        "ms_per_reset": reset_time / max(resets, 1) * 1e3,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--decisions", type=int, default=3000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--reference", action="store_true", help="the pure-Python substep loop (compiled off)")
    ap.add_argument("--observation", default="paper", choices=OBSERVATIONS, help="the observation variant")
    ap.add_argument("--filter", default=None, metavar="METHOD",
                    help="also time 1 Hz decisions with METHOD's filter in the loop at 10 Hz (train --filter METHOD "
                    "--filter-hz 10), e.g. lidar-cbf")
    ap.add_argument("--worlds", nargs="+", default=list(WORLDS), choices=list(WORLDS), metavar="WORLD",
                    help="worlds to time (default: all)")
    args = ap.parse_args()
    if args.filter is not None:
        try:
            if method(args.filter).make_filter() is None:
                ap.error(f"--filter {args.filter!r}: that method has no velocity filter")
        except ValueError as exc:
            ap.error(str(exc))
    compiled = fastloop.AVAILABLE and not args.reference
    print(f"# {platform.processor() or platform.machine()}, mujoco {mujoco.__version__}, substep loop "
          f"{'compiled (numba)' if compiled else 'reference (Python)'}, observation {args.observation!r}")
    print(f"{'world':<24}{'Hz':>4}{'decisions/s':>13}{'ms/decision':>13}{'us/step':>9}"
          f"{'bare us':>9}{'ratio':>7}{'x realtime':>12}{'ms/reset':>10}")
    runs = [(1.0, None), (10.0, None)] + ([(1.0, args.filter)] if args.filter else [])
    for world in args.worlds:
        for hz, filt in runs:
            decisions = args.decisions if hz == 1.0 else args.decisions * 3
            r = bench(world, hz, decisions, args.seed, compiled, args.observation, filt)
            label = f"{world}{'' if filt is None else ' +' + filt}"
            print(f"{label:<24}{hz:>4.0f}{r['decisions_per_s']:>13.0f}{r['ms_per_decision']:>13.3f}"
                  f"{r['us_per_physics_step']:>9.2f}{r['bare_us_per_mj_step']:>9.2f}{r['overhead_ratio']:>7.2f}"
                  f"{r['realtime_factor']:>12.0f}{r['ms_per_reset']:>10.1f}")


if __name__ == "__main__":
    main()
