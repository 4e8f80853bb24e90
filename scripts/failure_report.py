"""Why a policy fails in its training world: the failures of the seeded test, and the same seeds
with exploration noise.

    .venv/bin/python scripts/failure_report.py [--policy mptd3-pbrs-random] [--episodes 1000]
        [--noise 0.1] [--noise-seeds 3] [--workers 2] [--json docs/results/failures-POLICY.json]

1. The test of Table I/II (``--episodes`` seeded episodes in ``Train-v0``, seeds 1000..): every
   failure with its outcome; a time-out also with the distance to the target at the end and how
   far the UAV moved over its last 60 decisions: "stalled" when its path there is under 1 m (the
   policy holds the speed command at zero: the action is an acceleration, and a braking command
   at zero speed changes nothing, so a deterministic policy that brakes there never moves again).
2. The same ``--episodes`` seeds flown with Gaussian noise of std ``--noise`` added to the action
   (clipped to [-1, 1]; the training runs explore with 0.1), ``--noise-seeds`` noise draws per seed:
   the success rate of the *stochastic* policy, the one whose success the training log counts.

An exit (out of bounds) is also told by the wall it leaves through, against the wall nearest the
start: the start's own wall, a side wall, or the far wall.

If the deterministic policy's failures are mostly time-outs that noise turns into successes, the
gap between training success (with noise) and test success (without) is a deterministic policy
stuck in loops, not a policy that cannot reach the target.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

from uavnav_mj.core.provenance import write_episode_report
from uavnav_mj.eval import make_env
from uavnav_mj.policies.methods import run_episode
from uavnav_mj.policies.policy import Policy
from uavnav_mj.scaleout.executors import run_pool

_W: dict = {}


def _init(policy_name: str, world: str) -> None:
    _W["policy"] = Policy.load(policy_name)
    # the benchmark's 1 Hz environment, the policy checked against it; no clearance tracking (not reported)
    _W["env"] = make_env(world, "rl-1hz", _W["policy"], track_clearance=False)


WALLS = ("west", "east", "south", "north")


def _nearest_wall(xy: np.ndarray, width: float, height: float) -> int:
    """The index in ``WALLS`` of the arena wall nearest ``xy`` (beyond a wall, that wall)."""
    return int(np.argmin([xy[0], width - xy[0], xy[1], height - xy[1]]))


def exit_side(start: np.ndarray, end: np.ndarray, width: float, height: float) -> str:
    """Which wall an exit at ``end`` leaves through, seen from a start at ``start``: ``start`` (the
    start's nearest wall), ``far`` (the wall opposite it) or ``side``."""
    a, b = _nearest_wall(start, width, height), _nearest_wall(end, width, height)
    return "start" if a == b else "far" if a // 2 == b // 2 else "side"


NEAR_MISS_M = 5.0
"""An exit that came this close to the target first (at a decision) missed the target, rather than the way."""


def _episode(task: tuple[int, float, int]) -> dict:
    """(seed, noise std, noise seed) -> outcome, mission time, end distance, closest approach to the
    target at a decision, last-60 displacement."""
    seed, sigma, noise_seed = task
    env, policy = _W["env"], _W["policy"]
    rng = np.random.default_rng([seed, noise_seed])

    def noisy(obs):
        return np.clip(policy(obs) + rng.normal(0.0, sigma, 2), -1.0, 1.0)

    positions, targets = [], []

    def track(env, info):
        positions.append(info["position"][:2].copy())
        targets.append(np.array(info["target"], dtype=float))

    row = run_episode(env, noisy if sigma > 0 else policy, seed, frame_hook=track)
    pos = np.asarray(positions)
    tail = pos[-61:]
    target = targets[-1]
    world = env.unwrapped.config.world
    exit_wall = exit_side(pos[0], pos[-1], world.width, world.height) if row["outcome"] == "out_of_bounds" else None
    return {k: round(v, 3) if isinstance(v, float) else v for k, v in {
        "seed": seed, "noise": sigma, "noise_seed": noise_seed, "outcome": row["outcome"],
        "decisions": row["decisions"], "start_distance": row["start_distance"],
        "end_distance": float(np.linalg.norm(pos[-1] - target)),
        "closest_target": float(np.min(np.linalg.norm(pos - np.asarray(targets), axis=1))),
        "last60_displacement": float(np.linalg.norm(tail[-1] - tail[0])),
        "last60_path": float(np.sum(np.linalg.norm(np.diff(tail, axis=0), axis=1))),
        "end_x": float(pos[-1][0]), "end_y": float(pos[-1][1]), "exit": exit_wall,
    }.items()}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policy", default="mptd3-pbrs-random")
    p.add_argument("--world", default="Train")
    p.add_argument("--episodes", type=int, default=1000)
    p.add_argument("--seed", type=int, default=1000)
    p.add_argument("--noise", type=float, default=0.1)
    p.add_argument("--noise-seeds", type=int, default=3)
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--json", type=Path, default=None)
    args = p.parse_args()
    if args.episodes < 1 or args.noise < 0 or args.noise_seeds < 1 or args.workers < 1:
        p.error("--episodes, --noise-seeds and --workers must be >= 1 and --noise >= 0")
    seeds = range(args.seed, args.seed + args.episodes)
    tasks = [(s, 0.0, 0) for s in seeds] + [(s, args.noise, k) for s in seeds for k in range(args.noise_seeds)]
    try:
        Policy.load(args.policy)
    except (FileNotFoundError, ValueError, OSError) as exc:
        p.error(f"--policy: {exc}")
    t0 = time.time()
    results, interrupted = run_pool(_episode, tasks, workers=args.workers, initializer=_init,
                                    initargs=(args.policy, args.world), progress=True)
    if interrupted:  # a report of part of the seeds would read as the whole test's
        sys.exit(f"interrupted after {sum(r is not None for r in results)} of {len(tasks)} episodes; nothing written")
    rows = results
    det = [r for r in rows if r["noise"] == 0]
    noisy = [r for r in rows if r["noise"] > 0]
    fails = [r for r in det if r["outcome"] != "success"]
    by_seed: dict[int, list[dict]] = {}
    for r in noisy:
        by_seed.setdefault(r["seed"], []).append(r)
    print(f"{args.policy} in {args.world}, seeds {args.seed}..{args.seed + args.episodes - 1} "
          f"({time.time() - t0:.0f} s, {args.workers} workers)")
    print(f"deterministic: {sum(r['outcome'] == 'success' for r in det)}/{len(det)} success; failures "
          f"{dict(Counter(r['outcome'] for r in fails))}")
    touts = [r for r in fails if r["outcome"] == "timeout"]
    if touts:
        stalled = [r for r in touts if r["last60_path"] < 1.0]
        print(f"  time-outs: {len(stalled)} of {len(touts)} stalled (moved < 1 m over the last 60 decisions; "
              f"{sum(r['end_distance'] > 0.9 * r['start_distance'] for r in stalled)} of them never left the start)")
        print(f"  time-outs: end distance to target median {np.median([r['end_distance'] for r in touts]):.1f} m; "
              f"displacement over the last 60 decisions median "
              f"{np.median([r['last60_displacement'] for r in touts]):.1f} m for a path of "
              f"{np.median([r['last60_path'] for r in touts]):.1f} m")
    exits = Counter(r["exit"] for r in fails if r["outcome"] == "out_of_bounds")
    if exits:
        print(f"  exits: {exits['start']} by the start's wall, {exits['side']} by a side wall, {exits['far']} by the "
              "far wall")
        near = sum(r["closest_target"] <= NEAR_MISS_M for r in fails if r["outcome"] == "out_of_bounds")
        print(f"  exits that had come within {NEAR_MISS_M:g} m of the target (at a decision) first: {near}")
    rescued = Counter()
    for r in fails:
        ok = sum(x["outcome"] == "success" for x in by_seed[r["seed"]])
        rescued[r["outcome"]] += ok / args.noise_seeds
    print("  share of each failed seed's noisy runs that succeed, summed per outcome: "
          + ", ".join(f"{k} {rescued[k]:.1f} of {v}" for k, v in Counter(r["outcome"] for r in fails).items()))
    n_ok = sum(r["outcome"] == "success" for r in noisy)
    print(f"with action noise {args.noise:g} ({args.noise_seeds} draws per seed): {n_ok}/{len(noisy)} = "
          f"{n_ok / len(noisy):.1%} success; outcomes {dict(Counter(r['outcome'] for r in noisy))}")
    if args.json:
        write_episode_report(args.json, " ".join(["scripts/failure_report.py", *sys.argv[1:]]),
                             vars(args) | {"json": str(args.json)}, rows)


if __name__ == "__main__":
    main()
