"""Variants of the tracked goal seeker on tuning seeds: ``goal-cbf-tracked`` with some of its
parameters changed, one line a world (collisions, success, time over the straight-line bound, the
shield's overrides and decisions without an admissible command, means over episodes).

    .venv/bin/python scripts/research/tracker_variants.py --set cbf.k_cbf=1.0 --episodes 20
    .venv/bin/python scripts/research/tracker_variants.py --set tracker.speed_cap=none --obstacle-speed-max 4
    .venv/bin/python scripts/research/tracker_variants.py --set shield.reversal_of_velocity=true \\
        --seed 5100 --episodes 100 --sensing-latency 1

``--set GROUP.FIELD=VALUE`` (repeatable) changes a field of ``TRACKED_PARAMS`` (``cbf``),
``TRACKER_PARAMS`` (``tracker``) or ``SHIELD_PARAMS`` (``shield``); ``none``, ``true`` and
``false`` are read as such, anything else as a number. With no ``--set`` it runs the shipped
design. The tuning figures quoted in ``uavnav_mj/safety/params.py`` (k_cbf, speed_cap) and the
``reversal_of_velocity`` probe came from these runs. Tuning seeds only (5000-9999).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

import numpy as np

from uavnav_mj.eval.episodes import make_env
from uavnav_mj.policies.methods import GoalFilter, ours, register_method, run_episode, unregister_method
from uavnav_mj.safety.cbf import SafetyFilter
from uavnav_mj.safety.params import SHIELD_PARAMS, TRACKED_PARAMS, TRACKER_PARAMS
from uavnav_mj.safety.shield import Shield
from uavnav_mj.studies.tune import check_tuning_seeds

GROUPS = {"cbf": TRACKED_PARAMS, "tracker": TRACKER_PARAMS, "shield": SHIELD_PARAMS}


def parse_value(text: str):
    low = text.lower()
    if low in ("none", "true", "false"):
        return {"none": None, "true": True, "false": False}[low]
    return float(text)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--set", action="append", default=[], metavar="GROUP.FIELD=VALUE")
    ap.add_argument("--world", action="append", choices=("DenseStatic", "DenseDynamic"))
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--seed", type=int, default=5000)
    ap.add_argument("--range-noise", type=float, default=0.0)
    ap.add_argument("--range-dropout", type=float, default=0.0)
    ap.add_argument("--sensing-latency", type=int, default=0)
    ap.add_argument("--obstacle-speed-max", type=float, default=None)
    args = ap.parse_args(argv)
    try:
        check_tuning_seeds(args.seed, args.episodes)
    except ValueError as exc:
        ap.error(str(exc))
    changes: dict[str, dict] = {g: {} for g in GROUPS}
    for item in args.set:
        key, sep, value = item.partition("=")
        group, dot, name = key.partition(".")
        if not (sep and dot and group in GROUPS and name in {f.name for f in dataclasses.fields(GROUPS[group])}):
            ap.error(f"--set {item!r}: expected GROUP.FIELD=VALUE with GROUP one of {tuple(GROUPS)} and FIELD one "
                     "of its parameters' fields")
        try:
            changes[group][name] = parse_value(value)
        except ValueError:
            ap.error(f"--set {item!r}: {value!r} is not a number, none, true or false")
    try:
        cbf, tracker, shield = (dataclasses.replace(GROUPS[g], **changes[g]) for g in ("cbf", "tracker", "shield"))
    except (TypeError, ValueError) as exc:
        ap.error(f"--set: {exc}")
    register_method("tracker-variant", lambda solver: GoalFilter(SafetyFilter(
        cbf, **ours(solver, tracker=tracker, shield=Shield(shield)))), "a variant of goal-cbf-tracked",
        uses_policy=False, safety=True, tags=("experimental",))
    conditions = {k: v for k, v in (("range_noise", args.range_noise), ("range_dropout", args.range_dropout),
                                    ("sensing_latency", args.sensing_latency),
                                    ("obstacle_speed_max", args.obstacle_speed_max)) if v}
    try:
        for world in args.world or ["DenseStatic", "DenseDynamic"]:
            env = make_env(world, "tracker-variant", conditions=conditions or None)
            rows = [run_episode(env, None, args.seed + i) for i in range(args.episodes)]
            ok = [r for r in rows if r["outcome"] == "success"]
            v_max = env.config.v_max
            ratio = np.mean([r["mission_time"] / (r["start_distance"] / v_max) for r in ok]) if ok else np.nan
            print(f"{world:<13} {' '.join(args.set) or 'shipped'} {conditions or 'nominal'}: collisions "
                  f"{sum(r['outcome'] == 'collision' for r in rows)}/{len(rows)}, success {len(ok)}, time / bound "
                  f"{ratio:.2f}, overrides {np.mean([r['shield_overrides'] for r in rows]):.0f}, no admissible command "
                  f"{np.mean([r['shield_unsafe'] for r in rows]):.0f} (means an episode)", flush=True)
    finally:
        unregister_method("tracker-variant")  # a variant is this run's, not the registry's
    return 0


if __name__ == "__main__":
    sys.exit(main())
