"""Variants of the tracked goal seeker on tuning seeds: ``goal-cbf-tracked`` with some of its
parameters changed, one line a world (collisions, success, time over the straight-line bound, the
shield's overrides and decisions without an admissible command, means over episodes).

    .venv/bin/python scripts/research/tracker_variants.py --set cbf.k_cbf=1.0 --episodes 20
    .venv/bin/python scripts/research/tracker_variants.py --set tracker.speed_cap=none --obstacle-speed-max 4
    .venv/bin/python scripts/research/tracker_variants.py --set shield.reversal_of_velocity=true \\
        --seed 5100 --episodes 100 --sensing-latency 1

``--set GROUP.FIELD=VALUE`` (repeatable) changes a field of ``TRACKED_PARAMS`` (``cbf``),
``TRACKER_PARAMS`` (``tracker``) or ``TRACKED_SHIELD_PARAMS`` (``shield``); ``none``, ``true`` and
``false`` are read as such, anything else as a number. With no ``--set`` it runs the shipped
design. The tuning figures quoted in ``uavnav_mj/safety/params.py`` (k_cbf, speed_cap) and the
``reversal_of_velocity`` probe came from these runs. Tuning seeds only (5000-9999).

The same variants run in parallel under the benchmark, as filter factories (the changes in
``$UAVNAV_VARIANT``, separated by ``;``), with JSON for ``uavnav_mj.eval.compare``; the round-5
horizon and the ``turns`` and full-pace probes came from these::

    UAVNAV_VARIANT="shield.horizon=1.5" PYTHONPATH=scripts/research .venv/bin/python -m uavnav_mj.eval \
        --world DenseStatic --world DenseDynamic --filter tracker_variants:goal_filter --filter-name goal-h15 \
        --episodes 100 --seed 5000 --workers 2 --json results/goal-h15.json

``goal_filter`` is ``goal-cbf-tracked``'s, ``lidar_filter`` ``lidar-cbf-tracked``'s (``--policy
mptd3-corners-ensemble`` for the ensemble's), ``full_pace_filter`` the latter with the policy's
heading flown at v_max, ``path_filter`` ``path-cbf``'s ground-truth route through it. A filter given
with ``--filter`` sees the policy's environment (its observation and action variants), so its
episodes are not ``goal-cbf-tracked``'s: compare a variant with the factory run with no change.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys

import numpy as np

from uavnav_mj.eval.episodes import make_env
from uavnav_mj.policies.methods import GoalFilter, PathFilter, ours, register_method, run_episode, unregister_method
from uavnav_mj.safety.cbf import SafetyFilter
from uavnav_mj.safety.params import SHIELD_PARAMS, TRACKED_PARAMS, TRACKED_SHIELD_PARAMS, TRACKER_PARAMS
from uavnav_mj.safety.shield import Shield
from uavnav_mj.studies.tune import check_tuning_seeds
from uavnav_mj.task.filters import FilterInput, FilterWrapper

GROUPS = {"cbf": TRACKED_PARAMS, "tracker": TRACKER_PARAMS, "shield": TRACKED_SHIELD_PARAMS}


def parse_value(text: str):
    low = text.lower()
    if low in ("none", "true", "false"):
        return {"none": None, "true": True, "false": False}[low]
    if "," in text:  # a tuple, e.g. shield.turns=10,20,45
        return tuple(float(v) for v in text.split(",") if v.strip())
    return float(text)


def variant_params(items: list[str]) -> tuple:
    """(cbf, tracker, shield) parameters with ``GROUP.FIELD=VALUE`` items applied; ValueError names a bad one."""
    changes: dict[str, dict] = {g: {} for g in GROUPS}
    for item in items:
        key, sep, value = item.partition("=")
        group, dot, name = key.partition(".")
        if not (sep and dot and group in GROUPS and name in {f.name for f in dataclasses.fields(GROUPS[group])}):
            raise ValueError(f"--set {item!r}: expected GROUP.FIELD=VALUE with GROUP one of {tuple(GROUPS)} and "
                             "FIELD one of its parameters' fields")
        try:
            changes[group][name] = parse_value(value)
        except ValueError:
            raise ValueError(f"--set {item!r}: {value!r} is not a number, a list of numbers, none, true or "
                             "false") from None
    try:
        return tuple(dataclasses.replace(GROUPS[g], **changes[g]) for g in ("cbf", "tracker", "shield"))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"--set: {exc}") from None


def _from_environment() -> tuple:
    return variant_params([s.strip() for s in os.environ.get("UAVNAV_VARIANT", "").split(";") if s.strip()])


def _tracked(cbf, tracker, shield, solver: str = "daqp") -> SafetyFilter:
    """``lidar-cbf-tracked``'s filter with these ``CBFParams``, ``TrackerParams`` and ``ShieldParams``."""
    return SafetyFilter(cbf, **ours(solver, tracker=tracker, shield=Shield(shield)))


def lidar_filter() -> SafetyFilter:
    """``lidar-cbf-tracked`` with the ``GROUP.FIELD=VALUE`` changes of ``$UAVNAV_VARIANT`` (separated by
    ``;``), for ``python -m uavnav_mj.eval --filter tracker_variants:lidar_filter`` (with
    ``PYTHONPATH=scripts/research``): the same episodes in parallel, JSON for ``uavnav_mj.eval.compare``."""
    return _tracked(*_from_environment())


class FullPace(FilterWrapper):
    """The policy's heading at v_max: its v_des scaled to full speed wherever it asks for more than
    ``hover`` m/s (the filter then chooses how fast it is safe to fly)."""

    def __init__(self, inner, hover: float = 0.5) -> None:
        super().__init__(inner)
        self.hover = hover

    def transform(self, inp: FilterInput) -> FilterInput:
        v = np.asarray(inp.v_des, float)
        speed = float(np.hypot(*v))
        if speed <= self.hover:
            return inp
        return dataclasses.replace(inp, v_des=v * (inp.v_max / speed))


def round4_lidar_filter() -> SafetyFilter:
    """``lidar-cbf-tracked`` as frozen for round 4: the round-2 shield's 2 s horizon
    (``SHIELD_PARAMS``), for measurements side by side with the design now (``bench_filter.py --filter``)."""
    return _tracked(TRACKED_PARAMS, TRACKER_PARAMS, SHIELD_PARAMS)


def round4_goal_filter() -> GoalFilter:
    """``goal-cbf-tracked`` as frozen for round 4 (see :func:`round4_lidar_filter`)."""
    return GoalFilter(round4_lidar_filter())


def full_pace_filter() -> FullPace:
    """:func:`lidar_filter` under :class:`FullPace`."""
    return FullPace(lidar_filter())


def path_filter() -> PathFilter:
    """``path-cbf``'s ground-truth shortest path as the nominal, through :func:`lidar_filter` (a
    reference: how fast the tracked filter lets a good route fly)."""
    return PathFilter(lidar_filter())


def goal_filter() -> GoalFilter:
    """``goal-cbf-tracked`` with the changes of ``$UAVNAV_VARIANT`` (see :func:`lidar_filter`)."""
    return GoalFilter(lidar_filter())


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
    try:
        cbf, tracker, shield = variant_params(args.set)
    except ValueError as exc:
        ap.error(str(exc))
    register_method("tracker-variant", lambda solver: GoalFilter(_tracked(cbf, tracker, shield, solver)),
                    "a variant of goal-cbf-tracked", uses_policy=False, safety=True, tags=("experimental",))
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
