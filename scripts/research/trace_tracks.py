"""What a tracked filter believed of the cylinder it hit, decision by decision, beside ground truth:
the trace behind every collision explained in round 4 (``docs/results/tracker-round4/tuning.md``,
``docs/benchmark.md``).

    .venv/bin/python scripts/research/trace_tracks.py --world DenseStatic --method goal-cbf-tracked \\
        --seed 5212 --range-noise 0.05 --range-dropout 0.1 --sensing-latency 1 --obstacle-speed-max 3 [--last 35]

It replays the benchmark's episode (``uavnav_mj.eval.make_env``, the same seed and conditions, so the
same episode) and prints, for each of the last ``--last`` decisions:

* ground truth: the gap to the cylinder hit at the end (or the nearest one at the end), the smallest
  gap to any, the UAV's velocity, v*, and that cylinder's velocity;
* the shield: whether it overrode, whether a command was admissible, its margin;
* the tracker: the track nearest the cylinder's true centre, its centre error, radius, velocity,
  speed bound, time since its last measurement and its updates.

A replay explains a finished run; it tunes nothing, so any seed may be traced.
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from uavnav_mj.eval import make_env
from uavnav_mj.policies.methods import method, run_episode
from uavnav_mj.policies.policy import DEFAULT_POLICY, Policy


def trace(world: str, method_name: str, seed: int, conditions: dict) -> tuple[list[dict], dict]:
    """(one record a decision, the episode's row)."""
    m = method(method_name)
    policy = Policy.load(m.policy or DEFAULT_POLICY) if m.uses_policy else None
    env = make_env(world, m, policy, conditions=conditions or None)
    filt = env.velocity_filter
    while getattr(filt, "tracker", None) is None and hasattr(filt, "inner"):
        filt = filt.inner
    if getattr(filt, "tracker", None) is None:
        raise ValueError(f"method {method_name!r} has no tracker (expected a *-tracked method)")
    records = []

    def hook(e, info) -> None:
        xy, r, vel = e.obstacles()
        tp = filt.tracker.params
        records.append({
            "time": e.sim.time, "velocity": e.sim.velocity[:2].copy(),
            "v_star": np.asarray(info.get("v_star", (0, 0))), "xy": xy.copy(),
            "gap": np.hypot(*(xy - e.position[:2]).T) - r - e.config.r_uav, "obstacle_velocity": vel.copy(),
            "event": filt.stats.events[-1] if filt.stats.events else None,
            "tracks": [(t.x.copy(), t.radius, t.speed_bound(tp), e.sim.time - t.seen, t.updates)
                       for t in filt.tracker.tracks]})

    row = run_episode(env, policy, seed, frame_hook=hook)
    return records, row


def line(rec: dict, j: int) -> str:
    c, cv, v, vs = rec["xy"][j], rec["obstacle_velocity"][j], rec["velocity"], rec["v_star"]
    s = (f"t={rec['time']:5.1f} gap={rec['gap'][j]:5.2f} min gap={rec['gap'].min():5.2f} "
         f"v=({v[0]:5.2f},{v[1]:5.2f}) v*=({vs[0]:5.2f},{vs[1]:5.2f}) cylinder v=({cv[0]:5.2f},{cv[1]:5.2f})")
    ev = rec["event"]
    if ev is not None:
        s += f" | shield override={int(ev[3])} admissible={int(ev[4])} margin={ev[5]:5.2f}"
    if rec["tracks"]:
        x, radius, bound, unseen, updates = min(rec["tracks"], key=lambda t: math.hypot(*(t[0][:2] - c)))
        s += (f" | track error={math.hypot(*(x[:2] - c)):4.2f} r={radius:4.2f} v=({x[2]:5.2f},{x[3]:5.2f}) "
              f"bound={bound:4.2f} unseen={unseen:3.1f} updates={updates}")
    return s


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--world", required=True, choices=("DenseStatic", "DenseDynamic"))
    ap.add_argument("--method", default="goal-cbf-tracked")
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--range-noise", type=float, default=0.0)
    ap.add_argument("--range-dropout", type=float, default=0.0)
    ap.add_argument("--sensing-latency", type=int, default=0)
    ap.add_argument("--obstacle-speed-max", type=float, default=None)
    ap.add_argument("--last", type=int, default=35, help="decisions to print, back from the end")
    args = ap.parse_args(argv)
    conditions = {k: v for k, v in (("range_noise", args.range_noise), ("range_dropout", args.range_dropout),
                                    ("sensing_latency", args.sensing_latency),
                                    ("obstacle_speed_max", args.obstacle_speed_max)) if v}
    try:
        records, row = trace(args.world, args.method, args.seed, conditions)
    except ValueError as exc:
        ap.error(str(exc))
    j = int(np.argmin(records[-1]["gap"]))
    print(f"{args.world} {args.method} seed {args.seed} {conditions or 'nominal'}: {row['outcome']} at "
          f"{row['mission_time']:.1f} s; cylinder {j} (the nearest at the end)")
    for rec in records[-args.last:]:
        print(line(rec, j))
    return 0


if __name__ == "__main__":
    sys.exit(main())
