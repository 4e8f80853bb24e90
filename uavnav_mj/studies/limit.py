"""The limit of a flight through a dense world, measured: the fastest collision-free flight of one
episode that a search knowing the whole future finds (``python -m uavnav_mj.studies.limit``).

The cylinders' motion does not depend on the UAV (it reflects off walls and other cylinders only)
and the moving target's neither, so both replay exactly from the episode's seed. So:

1. **Record the world.** ``oracle-cbf`` flies the episode, and every decision the ground truth it is
   given (obstacle centres and radii, the target) is recorded, up to the end of its flight. Its
   flight, when it succeeds, is the first known answer: the limit is at most its time.
2. **Search on the identified vehicle model** (:data:`uavnav_mj.safety.vehicle.IDENTIFIED`, delay
   included): a beam search over piecewise-constant commands, each held for ``segment`` s, at
   ``headings`` headings and the ``speeds`` fractions of v_max, plus straight at the target. A
   branch survives while, at every ``sample``, the UAV's sphere clears every recorded cylinder (at
   its position then, linearly interpolated between decisions) by ``clearance`` and keeps
   ``wall_clearance`` inside the arena; branches are ranked by elapsed time plus the straight-line
   time left at v_max, and the best of each (position, velocity) cell is kept, ``beam`` of them.
   The first branch to come within the success radius (less ``goal_margin``) ends the search.
3. **Confirm on the physics.** The winner is flown in the MuJoCo simulation, tracking the planned
   path (v* = the planned command + ``track_gain`` x the position error, at most v_max); only a
   flight that reaches the target with no contact counts. The limit of the episode is the faster
   of the confirmed search flight and ``oracle-cbf``'s own (both ground-truth, both physics).

The result is an upper bound on the true limit (a finer search can only be faster) and a lower
bound for any reactive method's time: a method's time over it says how much of its time the
filter loses, where its time over the straight-line bound mixes that with the detours the world
forces. Tuning seeds only (5000-9999): this is a research measurement, never a benchmark row.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from uavnav_mj.safety.vehicle import IDENTIFIED, VehicleModel
from uavnav_mj.task.filters import FilterInput, FilterWrapper

LIMIT_ROW_KEYS = frozenset({"world", "seed", "limit_time"})
"""The keys of every row of a limit run (its stream's rows are read back by them)."""


@dataclass(frozen=True)
class LimitParams:
    segment: float = 0.5
    """a command is held this long, s (a multiple of the 0.1 s decision period)"""
    sample: float = 0.05
    """the clearance check's time step, s"""
    speeds: tuple[float, ...] = (1.0, 0.6, 0.3)
    """candidate speeds, fractions of v_max"""
    headings: int = 16
    beam: int = 48
    clearance: float = 0.4
    """kept beyond r_uav + R at every sample, m (model error over a segment, and the tracking's)"""
    wall_clearance: float = 0.5
    goal_margin: float = 0.3
    """the search's success radius is the world's less this, m"""
    cell: float = 1.0
    """the beam keeps the best branch per cell of this size (and 1 m/s of velocity), m"""
    track_gain: float = 1.5
    """the physics flight's position feedback, 1/s"""

    def __post_init__(self) -> None:
        steps = self.segment / 0.1
        if not (self.segment > 0 and abs(steps - round(steps)) < 1e-9):
            raise ValueError(f"segment={self.segment!r} must be a positive multiple of the 0.1 s decision period")
        if not (0 < self.sample <= self.segment):
            raise ValueError(f"sample={self.sample!r} must be in (0, segment]")
        if not self.speeds or not all(0 < s <= 1 for s in self.speeds):
            raise ValueError(f"speeds={self.speeds!r} must be fractions of v_max in (0, 1]")
        if self.headings < 4 or self.beam < 1:
            raise ValueError(f"headings={self.headings!r} must be >= 4 and beam={self.beam!r} >= 1")


class WorldRecorder(FilterWrapper):
    """Passes the inner filter's answers on and records, every decision, the ground truth it is given."""

    def reset(self) -> None:
        super().reset()
        self.times: list[float] = []
        self.obstacles: list[np.ndarray] = []
        self.targets: list[np.ndarray] = []
        self.first: FilterInput | None = None

    def transform(self, inp: FilterInput) -> FilterInput:
        if self.first is None:
            self.first = inp
        self.times.append(inp.time)
        self.obstacles.append(np.array(inp.oracle_obstacle_xy, dtype=np.float64))
        self.targets.append(np.array(inp.target, dtype=np.float64))
        return inp


@dataclass
class RecordedWorld:
    times: np.ndarray
    """decision times, s (T,)"""
    centres: np.ndarray
    """(T, N, 2), m"""
    radii: np.ndarray
    targets: np.ndarray
    """(T, 2), m"""
    arena: tuple[float, float]
    r_uav: float
    v_max: float
    success_radius: float

    def at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Obstacle centres (S, N, 2) and targets (S, 2) at times ``t`` (S,), linearly interpolated
        (held after the last record)."""
        t = np.clip(np.asarray(t, float), self.times[0], self.times[-1])
        k = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, len(self.times) - 1)
        k1 = np.minimum(k + 1, len(self.times) - 1)
        span = np.where(k1 > k, self.times[k1] - self.times[k], 1.0)
        w = np.where(k1 > k, (t - self.times[k]) / span, 0.0)
        c = self.centres[k] * (1 - w)[:, None, None] + self.centres[k1] * w[:, None, None]
        g = self.targets[k] * (1 - w)[:, None] + self.targets[k1] * w[:, None]
        return c, g


@dataclass
class SearchResult:
    found: bool
    time: float
    """model time of the first branch within the success radius, s (nan if none)"""
    commands: np.ndarray
    """(K, 2): the command of each segment, m/s"""
    positions: np.ndarray
    """(D, 2): the planned position at each decision time 0, 0.1, ..., m"""
    expanded: int


def search(world: RecordedWorld, start: np.ndarray, params: LimitParams | None = None,
           model: VehicleModel = IDENTIFIED, horizon: float | None = None) -> SearchResult:
    """The beam search of the module's docstring, from rest at ``start``, up to ``horizon`` s
    (default: the recorded time)."""
    p = params or LimitParams()
    horizon = float(world.times[-1]) if horizon is None else horizon
    ang = 2 * math.pi * np.arange(p.headings) / p.headings
    dirs = np.column_stack([np.cos(ang), np.sin(ang)])
    fixed = np.concatenate([s * world.v_max * dirs for s in p.speeds] + [np.zeros((1, 2))])
    ts = np.arange(1, int(round(p.segment / p.sample)) + 1) * p.sample  # (S,) within a segment
    dec_per_seg = int(round(p.segment / 0.1))
    dec_t = np.arange(dec_per_seg) * 0.1  # decision times within a segment, from its start
    w_, h_ = world.arena
    reach = world.radii + world.r_uav + p.clearance
    goal_r = world.success_radius - p.goal_margin
    # the beam: positions, velocities, commands in flight (B, 2) and each branch's history
    P = np.asarray(start, float)[None, :].copy()
    V, U = np.zeros((1, 2)), np.zeros((1, 2))
    hist_cmds: list[list[np.ndarray]] = [[]]
    hist_path: list[list[np.ndarray]] = [[np.asarray(start, float)]]
    times = np.concatenate([ts, dec_t[1:], [p.segment]])
    t0, expanded = 0.0, 0
    while len(P) and t0 < horizon - 1e-9:
        t_abs = t0 + ts
        cen, tgt = world.at(t_abs)
        _, dec_tgt = world.at(np.array([t0]))
        to_goal = dec_tgt[0][None, :] - P
        dist = np.maximum(np.hypot(to_goal[:, 0], to_goal[:, 1]), 1e-9)
        straight = to_goal * (world.v_max / dist)[:, None]
        B = len(P)
        cands = np.concatenate([np.broadcast_to(fixed, (B,) + fixed.shape), straight[:, None, :]], axis=1)  # (B, C, 2)
        C = cands.shape[1]
        # one flight of every candidate: the samples, the decisions after the start, the segment's end
        pos, vel = _fly(model, P, V, U, cands, times)
        S, D = len(ts), len(dec_t) - 1
        traj, dec_pos = pos[:, :, :S], pos[:, :, S:S + D]  # (B, C, S, 2), (B, C, D, 2)
        end_p, end_v = pos[:, :, -1], vel[:, :, -1]
        expanded += B * C
        dx = traj[..., None, 0] - cen[None, None, :, :, 0]
        dy = traj[..., None, 1] - cen[None, None, :, :, 1]
        safe = np.all(dx * dx + dy * dy >= (reach * reach)[None, None, None, :], axis=(2, 3))  # (B, C)
        x, y = traj[..., 0], traj[..., 1]
        inside = np.all((x >= p.wall_clearance) & (x <= w_ - p.wall_clearance) & (y >= p.wall_clearance)
                        & (y <= h_ - p.wall_clearance), axis=2)
        ok = safe & inside
        goal_d = np.hypot(x - tgt[None, None, :, 0], y - tgt[None, None, :, 1])  # (B, C, S)
        reached = ok[..., None] & (goal_d <= goal_r)
        if reached.any():
            first_s = np.where(reached.any(axis=2), np.argmax(reached, axis=2), len(ts))
            bi, ci = np.unravel_index(int(np.argmin(first_s)), first_s.shape)
            return SearchResult(True, float(t_abs[first_s[bi, ci]]), np.array(hist_cmds[bi] + [cands[bi, ci]]),
                                np.array(hist_path[bi] + list(dec_pos[bi, ci]) + [end_p[bi, ci]]), expanded)
        bi, ci = np.nonzero(ok)
        if not len(bi):
            break
        score = t0 + p.segment + goal_d[bi, ci, -1] / world.v_max
        order = np.argsort(score, kind="stable")
        keys = np.column_stack([np.round(end_p[bi, ci] / p.cell), np.round(end_v[bi, ci])])[order]
        _, first = np.unique(keys, axis=0, return_index=True)
        pick = order[np.sort(first)][: p.beam]
        pick = pick[np.argsort(score[pick], kind="stable")]
        nb, nc = bi[pick], ci[pick]
        P, V, U = end_p[nb, nc], end_v[nb, nc], cands[nb, nc]
        hist_cmds = [hist_cmds[b] + [cands[b, c]] for b, c in zip(nb, nc)]
        hist_path = [hist_path[b] + list(dec_pos[b, c]) + [end_p[b, c]] for b, c in zip(nb, nc)]
        t0 += p.segment
    return SearchResult(False, math.nan, np.zeros((0, 2)), np.zeros((0, 2)), expanded)


def _fly(model: VehicleModel, P: np.ndarray, V: np.ndarray, U: np.ndarray, cands: np.ndarray,
         t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities (B, C, T, 2) at times ``t`` (T,) > 0 from the start of a segment, for
    the branches' states ``P``, ``V`` and commands in flight ``U`` (B, 2) and each of their
    candidates ``cands`` (B, C, 2): ``U`` acts for the model's delay, then the candidate (what
    :meth:`VehicleModel.rollout` does for one state, here for a whole beam at once)."""
    d, C = model.delay, cands.shape[1]
    pd, vd = model.hold(P, V, U, np.array([d]))
    pd, vd = pd[:, 0], vd[:, 0]
    pos, vel = model.hold(np.repeat(pd[:, None], C, 1), np.repeat(vd[:, None], C, 1), cands, np.maximum(t - d, 0.0))
    early = t <= d
    if early.any():
        pe, ve = model.hold(P, V, U, t[early])  # (B, Te, 2)
        pos[:, :, early] = pe[:, None]
        vel[:, :, early] = ve[:, None]
    return pos, vel


class PlanTracker:
    """A velocity filter that flies a searched plan on the physics: v* = the segment's command +
    ``track_gain`` x (planned position - position), at most v_max; after the plan, straight at the
    target. It ignores v_des, and keeps no ``stats``."""

    def __init__(self, result: SearchResult, params: LimitParams) -> None:
        self.result, self.params = result, params

    def reset(self) -> None:
        pass

    def __call__(self, inp: FilterInput) -> np.ndarray:
        k = int(round(inp.time / 0.1))
        seg = k // int(round(self.params.segment / 0.1))
        if seg >= len(self.result.commands):
            e = inp.target - inp.position
            return e * (inp.v_max / max(float(np.hypot(*e)), 1e-9))
        planned = self.result.positions[min(k, len(self.result.positions) - 1)]
        u = self.result.commands[seg] + self.params.track_gain * (planned - inp.position)
        n = float(np.hypot(*u))
        return u * (inp.v_max / n) if n > inp.v_max else u


def limit_episode(world_name: str, seed: int, params: LimitParams | None = None) -> dict[str, Any]:
    """The limit of one episode (record, search, confirm), as a JSON-able row."""
    from uavnav_mj.policies.methods import method, run_episode
    from uavnav_mj.task.env import UavNavEnv
    from uavnav_mj.worlds.catalog import WORLDS

    p = params or LimitParams()
    rec = WorldRecorder(method("oracle-cbf").make_filter())
    env = UavNavEnv(world_name, decision_hz=10.0, velocity_filter=rec, track_clearance=True)
    oracle = run_episode(env, None, seed)
    first = rec.first
    world = RecordedWorld(np.array(rec.times), np.array(rec.obstacles), np.array(first.oracle_obstacle_r, float),
                          np.array(rec.targets), tuple(first.arena), float(first.r_uav), float(first.v_max),
                          float(WORLDS[world_name].success_radius))
    start = np.array(first.position, float)
    bound = oracle["start_distance"] / world.v_max
    started = time.perf_counter()
    found = search(world, start, p)
    search_s = time.perf_counter() - started
    row: dict[str, Any] = {"world": world_name, "seed": seed, "start_distance": oracle["start_distance"],
                           "straight_line_s": round(bound, 3), "oracle_outcome": oracle["outcome"],
                           "oracle_time": oracle["mission_time"], "search_found": found.found,
                           "search_model_time": None if not found.found else round(found.time, 2),
                           "search_expanded": found.expanded, "search_seconds": round(search_s, 2)}
    if found.found:
        fly = UavNavEnv(world_name, decision_hz=10.0, velocity_filter=PlanTracker(found, p), track_clearance=True)
        flown = run_episode(fly, None, seed)
        row.update({"confirm_outcome": flown["outcome"], "confirm_time": flown["mission_time"],
                    "confirm_min_clearance": flown.get("min_clearance")})
    candidates = [oracle["mission_time"]] if oracle["outcome"] == "success" else []
    if row.get("confirm_outcome") == "success":
        candidates.append(row["confirm_time"])
    row["limit_time"] = min(candidates) if candidates else None
    by_search = row.get("confirm_outcome") == "success" and row["limit_time"] == row["confirm_time"]
    row["limit_source"] = None if not candidates else "search" if by_search else "oracle-cbf"
    row["limit_over_bound"] = None if row["limit_time"] is None else round(row["limit_time"] / bound, 4)
    return row


def main(argv: list[str] | None = None) -> int:
    from uavnav_mj.core import provenance
    from uavnav_mj.eval.results import EpisodeStream, plan_differences, read_stream, stream_path
    from uavnav_mj.studies.tune import check_tuning_seeds

    ap = argparse.ArgumentParser(prog="python -m uavnav_mj.studies.limit", description=__doc__.split("\n\n")[0])
    ap.add_argument("--world", action="append", choices=("DenseStatic", "DenseDynamic"))
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--seed", type=int, default=5000, help="seed of episode 0 (tuning seeds 5000-9999 only)")
    ap.add_argument("--out", type=Path, required=True, help="the JSON (rows stream to OUT.episodes.jsonl)")
    ap.add_argument("--resume", action="store_true",
                    help="keep the rows the stream of an earlier run of the same plan has and run the rest")
    args = ap.parse_args(argv)
    if args.episodes < 1:
        ap.error(f"--episodes {args.episodes}: expected at least 1")
    try:
        check_tuning_seeds(args.seed, args.episodes)
    except ValueError as exc:
        ap.error(str(exc))
    worlds = args.world or ["DenseStatic", "DenseDynamic"]
    params = LimitParams()
    plan = {"worlds": worlds, "seed": args.seed, "episodes": args.episodes, "params": asdict(params),
            "commit": provenance.git_commit()}
    stream = stream_path(args.out)
    done = {}
    if args.resume and stream.is_file():
        before, kept, _ = read_stream(stream, keys=LIMIT_ROW_KEYS)
        diffs = plan_differences(before or {}, plan)
        if diffs:
            ap.error(f"--resume: {stream} is from another run: {'; '.join(diffs)}")
        done = {(r["world"], r["seed"]): r for r in kept}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    rows = []
    out = EpisodeStream(stream, plan, done.values())
    try:
        for w in worlds:
            for seed in range(args.seed, args.seed + args.episodes):
                row = done.get((w, seed))
                if row is None:
                    row = limit_episode(w, seed, params)
                    out.write(row)
                rows.append(row)
    finally:
        out.close()
    summary = {}
    for w in worlds:
        vals = [r["limit_over_bound"] for r in rows if r["world"] == w and r["limit_over_bound"] is not None]
        summary[w] = {"episodes": sum(r["world"] == w for r in rows), "with_limit": len(vals),
                      "limit_over_bound_mean": round(float(np.mean(vals)), 3) if vals else None,
                      "search_confirmed": sum(r["world"] == w and r.get("confirm_outcome") == "success" for r in rows),
                      "search_found": sum(r["world"] == w and r["search_found"] for r in rows)}
        print(f"{w}: limit / straight-line bound {summary[w]['limit_over_bound_mean']} over {len(vals)} episodes "
              f"(search found {summary[w]['search_found']}, confirmed on the physics {summary[w]['search_confirmed']})")
    doc = {"meta": {"command": "python -m uavnav_mj.studies.limit " + " ".join(sys.argv[1:] if argv is None else argv),
                    **plan},
           "summary": summary, "rows": rows}
    args.out.write_text(json.dumps(doc, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
