"""What the policy could see of the cylinder it hit: for every collision of a policy flown raw at
1 Hz in a world, the hit cylinder at each of the last sensings before the contact.

    .venv/bin/python scripts/research/collision_geometry.py --policy ours-zeroshot --world TrainCorners \
        --episodes 500 --seed 5000 [--lookback 3] [--workers 2] [--json F]

The policy's observation holds the forward fan only (9 rays at -60 ... +60 deg, 15 deg apart); the
24-ray ring (every 15 deg around) is sensed at every decision as well (the filters use it). For each
of the last ``--lookback`` sensings this reports, from the ground truth (``Simulator.obstacles``) and
the sensed ranges: the hit cylinder's bearing from the heading, its distance (surface), whether it
lay inside the fan's sector (its outer rays' world azimuths, which tilt moves), whether a fan ray
and whether a ring ray returned it (a ray that read a return, below r_cap, within ``TOL`` of its
analytic distance to that cylinder), and the cylinder's speed towards the UAV. A cylinder no fan
ray returned at the last sensings was invisible to the policy. A crash (altitude lost, which also
ends as a collision) is counted apart: it hit no cylinder.
Use tuning seeds (5000-9999) in training worlds: this is a design diagnostic.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from collections import Counter
from pathlib import Path

import numpy as np

from uavnav_mj.core.geometry import ray_circle, wrap_angle
from uavnav_mj.core.provenance import write_episode_report
from uavnav_mj.eval import make_env
from uavnav_mj.policies.methods import run_episode
from uavnav_mj.policies.policy import Policy
from uavnav_mj.scaleout.executors import run_pool
from uavnav_mj.studies.tune import check_tuning_seeds
from uavnav_mj.worlds.catalog import world_name

TOL = 0.1
"""A ray returned a cylinder when its range is within this of the ray's analytic distance to it, m."""

_W: dict = {}


def init_worker(policy_name: str, world: str) -> None:
    """Load the policy and build the world's environment for :func:`episode` (one per process)."""
    _W["policy"] = Policy.load(policy_name)
    _W["env"] = make_env(world, "rl-1hz", _W["policy"], track_clearance=False)


def sensing(sim) -> dict:
    """The UAV's and the cylinders' state and the ranges of the simulator's latest sensing."""
    xy, radii, vel = sim.obstacles()  # fresh arrays but the layout's radii; the simulator's properties copy
    return {"p": sim.position[:2], "v": sim.velocity, "yaw": float(sim.yaw),
            "fan": sim.fan_ranges, "fan_az": sim.fan_azimuths, "ring": sim.ring_ranges,
            "ring_az": sim.ring_azimuths, "xy": xy, "r": radii.copy(), "vel": vel,
            "r_cap": float(sim.config.r_cap)}


def returned(ranges: np.ndarray, analytic: np.ndarray, r_cap: float) -> bool:
    """Whether any ray read a return (below ``r_cap``) within ``TOL`` of its analytic distance."""
    return bool(np.any((ranges < r_cap) & (np.abs(ranges - analytic) < TOL)))


def in_sector(azimuth: float, fan_az: np.ndarray, angular_radius: float) -> bool:
    """Whether a world azimuth (rad), widened by ``angular_radius``, meets the fan's sector, whose
    edges are its outer rays' world azimuths ``fan_az[0]`` and ``fan_az[-1]`` (ordered, < pi apart)."""
    lo, hi = float(fan_az[0]), float(fan_az[-1])
    centre = lo + wrap_angle(hi - lo) / 2
    half = abs(wrap_angle(hi - lo)) / 2
    return abs(wrap_angle(azimuth - centre)) <= half + angular_radius


def describe(s: dict, k: int) -> dict:
    """Cylinder ``k`` at one sensing ``s`` (a dict of the UAV's and the cylinders' state and the ranges)."""
    c, r, p = s["xy"][k], float(s["r"][k]), s["p"]
    rel = c - p
    dist = float(np.hypot(*rel))
    azimuth = math.atan2(rel[1], rel[0])
    bearing = wrap_angle(azimuth - s["yaw"])
    fan_d = ray_circle(p, s["fan_az"], c, r)
    ring_d = ray_circle(p, s["ring_az"], c, r)
    closing = float(-(s["vel"][k] - s["v"]) @ rel / max(dist, 1e-9))  # > 0: the gap shrinks
    return {"bearing_deg": round(math.degrees(bearing), 1), "surface_m": round(dist - r, 2),
            "in_fan_sector": in_sector(azimuth, s["fan_az"], math.asin(min(1.0, r / max(dist, r)))),
            "fan_returned": returned(s["fan"], fan_d, s["r_cap"]),
            "ring_returned": returned(s["ring"], ring_d, s["r_cap"]),
            "closing_speed": round(closing, 2), "obstacle_speed": round(float(np.hypot(*s["vel"][k])), 2)}


def episode(task: tuple[int, int]) -> dict:
    """One seeded episode (``task`` = (seed, lookback)) in :func:`init_worker`'s environment; a
    collision with a cylinder gets ``before``: the cylinder at each of the last ``lookback``
    sensings the policy acted on, newest first."""
    seed, lookback = task
    env, policy = _W["env"], _W["policy"]
    trail: list[dict] = []

    def track(env, info):
        trail.append(sensing(env.sim))
        del trail[:-(lookback + 1)]

    row = run_episode(env, policy, seed, frame_hook=track)
    out = {"seed": seed, "outcome": row["outcome"], "decisions": row["decisions"], "crash": row["crash"]}
    if row["outcome"] == "collision" and not row["crash"]:
        k = int(row["collision_report"]["obstacle"])
        # the sensing after the contact (the last frame) is not one the policy acted on
        out["obstacle"], out["moving"] = k, bool(row["collision_report"]["obstacle_moving"])
        out["before"] = [describe(s, k) for s in trail[:-1][::-1]]  # newest first
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policy", default="ours-zeroshot")
    p.add_argument("--world", default="TrainCorners")
    p.add_argument("--episodes", type=int, default=500)
    p.add_argument("--seed", type=int, default=5000)
    p.add_argument("--lookback", type=int, default=3)
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--json", type=Path, default=None)
    args = p.parse_args()
    for option in ("episodes", "lookback", "workers"):
        if getattr(args, option) < 1:
            p.error(f"--{option}: expected >= 1, got {getattr(args, option)}")
    try:
        world_name(args.world)
    except ValueError as exc:
        p.error(f"--world: {exc}")
    try:  # a design diagnostic: tuning seeds only
        seeds = check_tuning_seeds(args.seed, args.episodes, "--seed/--episodes")
    except ValueError as exc:
        p.error(str(exc))
    try:
        Policy.load(args.policy)
    except (FileNotFoundError, ValueError, OSError) as exc:
        p.error(f"--policy: {exc}")
    tasks = [(s, args.lookback) for s in seeds]
    rows, interrupted = run_pool(episode, tasks, workers=args.workers, initializer=init_worker,
                                 initargs=(args.policy, args.world), progress=True)
    rows = [r for r in rows if r is not None]
    if interrupted:  # a report of part of the seeds would read as the whole run's
        sys.exit(f"interrupted after {len(rows)} of {len(tasks)} episodes; nothing written")
    hits = [r for r in rows if "before" in r]
    print(f"{args.policy} raw at 1 Hz in {args.world}, {len(rows)} episodes from seed {args.seed}: "
          f"{len(hits)} collisions with a cylinder ({sum(r['moving'] for r in hits)} moving), "
          f"{sum(r['crash'] for r in rows)} crashes")
    for j in range(args.lookback):
        seen = [r["before"][j] for r in hits if len(r["before"]) > j]
        if not seen:
            break
        print(f"  {j + 1} sensing(s) before contact ({len(seen)}): in the fan's sector "
              f"{sum(d['in_fan_sector'] for d in seen)}, returned by a fan ray {sum(d['fan_returned'] for d in seen)}, "
              f"by a ring ray {sum(d['ring_returned'] for d in seen)}; surface median "
              f"{np.median([d['surface_m'] for d in seen]):.1f} m, closing speed median "
              f"{np.median([d['closing_speed'] for d in seen]):.1f} m/s")
    never = [r for r in hits if not any(d["fan_returned"] for d in r["before"])]
    print(f"  never returned by a fan ray over the last {args.lookback} sensings: {len(never)} "
          f"({sum(r['moving'] for r in never)} moving); bearings at the last sensing: "
          f"{Counter(int(abs(r['before'][0]['bearing_deg']) // 30 * 30) for r in never if r['before'])}")
    if args.json:
        write_episode_report(args.json, " ".join(["scripts/research/collision_geometry.py", *sys.argv[1:]]),
                             vars(args) | {"json": str(args.json)}, rows)


if __name__ == "__main__":
    main()
