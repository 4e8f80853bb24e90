"""The benchmark: ``python -m uavnav_mj.eval``.

With no arguments: the main shipped policy's test in ``Train-v0`` and every method of
:mod:`uavnav_mj.methods` in ``DenseStatic-v0`` and ``DenseDynamic-v0``, 100 seeded episodes each,
printed in the layout of the paper's tables with the paper's numbers beside ours, and written as
JSON (``results/benchmark.json`` unless ``--json`` says otherwise).

Episode ``i`` of every (world, method) uses seed ``--seed + i``: all methods meet the same worlds,
starts and targets. Episodes run in ``--workers`` processes and are collected by index, so the
results do not depend on the number of workers. An exception inside an episode becomes an error
row; Ctrl-C (or any crash of the run) still writes every finished episode, marked ``interrupted``.
Collisions and clearance are ground truth from the physics (``UavNavEnv(track_clearance=True)``),
never what a filter believes.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
import traceback
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

from uavnav_mj import provenance
from uavnav_mj.config import WORLDS, world_name
from uavnav_mj.methods import DEFAULT_METHODS, METHODS, SAFETY_METHODS, method, run_episode
from uavnav_mj.policy import DEFAULT_POLICY, Policy
from uavnav_mj.stats import wilson

OUTCOME_KEYS = ("success", "collision", "out_of_bounds", "timeout")
DENSE_WORLDS = ("DenseStatic", "DenseDynamic")
DEFAULT_SEED = 1000

# The paper's Tables III (static target) and IV (dynamic target): success, collision, out of
# bounds, time-out (of 100) and mean steps.
PAPER = {
    "DenseStatic": {
        "rl-1hz": (44, 2, 51, 3, 102.84), "rl-10hz": (73, 4, 22, 1, 74.95), "clf-qp": (75, 24, 1, 0, 52.93),
        "clf-cbf-qp": (99, 1, 0, 0, 59.52), "clf-cbf-qp-novmax": (100, 0, 0, 0, 59.55),
    },
    "DenseDynamic": {
        "rl-1hz": (65, 4, 14, 17, 157.25), "rl-10hz": (79, 3, 10, 8, 118.85), "clf-qp": (59, 38, 3, 0, 45.88),
        "clf-cbf-qp": (98, 2, 0, 0, 55.52), "clf-cbf-qp-novmax": (100, 0, 0, 0, 55.91),
    },
    # Tables I/II: the main (PBRS, random) policy's test success (962 of 1000, so 96.2 per 100) and
    # mean episode steps
    "Train": {"rl-1hz": (96.2, None, None, None, 267.29)},
}

# ---------------------------------------------------------------------------------- workers
_WORKER: dict[str, Any] = {}


def _init_worker(policy_path: str | None, video_dir: str | None, video_options: dict[str, Any] | None = None) -> None:
    os.environ.setdefault("MUJOCO_GL", "egl")
    _WORKER.clear()
    _WORKER["policy"] = Policy.load(policy_path) if policy_path else None
    _WORKER["envs"] = {}
    _WORKER["video_dir"] = video_dir
    _WORKER["video_options"] = dict(video_options or {})


def _env_for(world: str, name: str):
    from uavnav_mj.env import UavNavEnv

    key = (world, name)
    envs = _WORKER["envs"]
    if key not in envs:
        m = method(name)
        env = UavNavEnv(world, decision_hz=m.decision_hz, velocity_filter=m.make_filter(), track_clearance=True)
        if _WORKER["policy"] is not None and m.uses_policy:
            _WORKER["policy"].check_env(env.config)
        envs[key] = env
    return envs[key]


def _run_task(task: tuple[int, str, str, int, bool]) -> tuple[int, dict[str, Any]]:
    index, world, name, seed, record = task
    row: dict[str, Any] = {"world": world, "method": name, "seed": seed}
    try:
        env = _env_for(world, name)
        policy = _WORKER["policy"] if method(name).uses_policy else None
        if policy is None and method(name).uses_policy:
            raise ValueError(f"method {name!r} needs a policy")
        if record:
            from uavnav_mj.video import EpisodeRecorder

            rec = EpisodeRecorder(Path(_WORKER["video_dir"]) / f"{world}-{name}-seed{seed}.mp4",
                                  **_WORKER["video_options"])
            try:
                row.update(run_episode(env, policy, seed, frame_hook=rec, explain=name in SAFETY_METHODS))
            finally:
                row["video"] = str(rec.finish())
        else:
            row.update(run_episode(env, policy, seed, explain=name in SAFETY_METHODS))
    except Exception as exc:  # one episode's failure is a row, not the end of the run
        row.update({"outcome": "error", "error": f"{type(exc).__name__}: {exc}",
                    "traceback": traceback.format_exc(limit=5)})
    return index, row


# ---------------------------------------------------------------------------------- summary
def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """One table row from the episode rows of one (world, method)."""
    done = [r for r in rows if r["outcome"] != "error"]
    counts = {k: sum(r["outcome"] == k for r in done) for k in OUTCOME_KEYS}
    succ = [r for r in done if r["outcome"] == "success"]
    ftimes = (np.concatenate([np.asarray(r.get("filter_times_us", []), dtype=float) for r in done])
              if done else [])
    times = np.concatenate([np.asarray(r.get("qp_times_us", []), dtype=float) for r in done]) if done else []
    out: dict[str, Any] = {
        "world": rows[0]["world"], "method": rows[0]["method"], "episodes": len(rows),
        "seeds": sorted(r["seed"] for r in rows), **counts, "errors": len(rows) - len(done),
        "mean_mission_time_s": _mean([r["mission_time"] for r in done]),
        "mean_mission_time_success_s": _mean([r["mission_time"] for r in succ]),
        "min_clearance_m": min((r["min_clearance"] for r in done), default=math.nan),
        "qp_solves": sum(r.get("qp_solves", 0) for r in done),
        "qp_infeasible": sum(r.get("qp_infeasible", 0) for r in done),
        "qp_solve_us_p50": float(np.percentile(times, 50)) if len(times) else None,
        "qp_solve_us_p99": float(np.percentile(times, 99)) if len(times) else None,
        "filter_us_p50": float(np.percentile(ftimes, 50)) if len(ftimes) else None,
        "filter_us_p99": float(np.percentile(ftimes, 99)) if len(ftimes) else None,
        "intervention_mean": _mean([r["intervention_mean"] for r in done if "intervention_mean" in r]),
    }
    hindsight = [r["collision_report"]["hindsight"] for r in done
                 if r["outcome"] == "collision" and (r.get("collision_report") or {}).get("hindsight")]
    if hindsight:
        out["collisions_avoidable"] = sum(h["avoidable"] for h in hindsight)
        out["collisions_unavoidable"] = sum(not h["avoidable"] for h in hindsight)
    n = len(done)
    if n:
        for key in ("success", "collision"):
            lo, hi = wilson(counts[key], n)
            out[f"{key}_rate_ci95"] = [round(lo, 4), round(hi, 4)]
    for key in ("fallback_hover", "fallback_soften", "constraints_formed", "formed_inside", "steps_inside",
                "escapes", "fallback_shield", "shield_overrides", "shield_unsafe"):
        if any(key in r for r in done):
            out[key] = sum(r.get(key, 0) for r in done)
    if "mean_mission_time_s" in out and out["mean_mission_time_s"] is not None:
        out["mean_steps_1hz"] = out["mean_mission_time_s"]  # one 1 Hz step = 1 s of mission time
    return out


def _mean(values: list[float]) -> float | None:
    return float(np.mean(values)) if values else None


def _fmt(v, spec: str) -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def format_table(world: str, groups: list[dict[str, Any]]) -> str:
    paper = PAPER.get(world, {})
    lines = [f"{world}  (ours | paper)",
             f"{'method':<19}{'succ':>6}{'coll':>6}{'oob':>5}{'t.o.':>6}{'err':>4}"
             f"{'succ 95% CI':>14}{'coll 95% CI':>14}"
             f"{'time s':>8}{'steps':>8}{'clear m':>8}{'infeas':>7} | {'succ':>5}{'coll':>5}{'oob':>5}{'t.o.':>5}"
             f"{'steps':>8}"]
    for g in groups:
        p = paper.get(g["method"])
        ours = (f"{g['method']:<19}{g['success']:>6}{g['collision']:>6}{g['out_of_bounds']:>5}{g['timeout']:>6}"
                f"{g['errors']:>4}{_ci(g.get('success_rate_ci95')):>14}{_ci(g.get('collision_rate_ci95')):>14}"
                f"{_fmt(g['mean_mission_time_s'], '.1f'):>8}{_fmt(g.get('mean_steps_1hz'), '.1f'):>8}"
                f"{_fmt(g['min_clearance_m'], '.2f'):>8}{g['qp_infeasible']:>7}")
        theirs = ("" if p is None else "".join(f"{_fmt(v, 'g'):>5}" for v in p[:4]) + f"{_fmt(p[4], '.2f'):>8}")
        lines.append(f"{ours} | {theirs}")
    lines.append(f"({groups[0]['episodes']} episodes each; CI: 95 % Wilson interval of the rate in %, rows whose "
                 "intervals overlap cannot be told apart; time and steps: mean over all episodes; clearance: "
                 "smallest over all episodes, ground truth)")
    return "\n".join(lines)


def _ci(ci) -> str:
    return "-" if not ci else f"{100 * ci[0]:.1f}-{100 * ci[1]:.1f}"


def software_versions() -> dict[str, str]:
    return provenance.software_versions("proxsuite", "daqp")


# ---------------------------------------------------------------------------------- run
def plan(worlds: list[str], methods: list[str] | None, episodes: int, train_episodes: int,
         seed: int) -> list[tuple[str, str, int]]:
    tasks = []
    for world in worlds:
        names = methods or (["rl-1hz"] if world in ("Train", "TrainFixed") else list(DEFAULT_METHODS))
        n = train_episodes if world in ("Train", "TrainFixed") and methods is None else episodes
        tasks += [(world, name, seed + i) for name in names for i in range(n)]
    return tasks


def evaluate(tasks: list[tuple[str, str, int]], policy: str | None, workers: int = 1,
             video_dir: str | None = None, video_episodes: int = 1, video_options: dict[str, Any] | None = None,
             progress: bool = False) -> tuple[list[dict[str, Any]], bool]:
    """Run the tasks; returns (rows in task order, interrupted).

    With ``video_dir``, the first ``video_episodes`` episodes of each (world, method) are filmed
    into ``video_dir`` as ``{world}-{method}-seed{seed}.mp4`` (their rows gain ``"video"``);
    ``video_options`` are keyword arguments of :class:`uavnav_mj.video.EpisodeRecorder` (camera,
    size, fps, ...). Filming only reads the simulation: every row is what it would be without it."""
    if video_episodes < 0:
        raise ValueError(f"video_episodes={video_episodes!r} must be >= 0")
    filmed: dict[tuple[str, str], int] = {}
    jobs = []
    for i, (world, name, seed) in enumerate(tasks):
        film = video_dir is not None and filmed.get((world, name), 0) < video_episodes
        if film:
            filmed[(world, name)] = filmed.get((world, name), 0) + 1
        jobs.append((i, world, name, seed, film))
    rows: list[dict[str, Any] | None] = [None] * len(jobs)
    interrupted = False
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs), unit="ep", mininterval=1.0, file=sys.stderr)
    try:
        # Recording runs in worker processes even with one worker: they import MuJoCo with the GL
        # backend chosen for them, whatever this process imported.
        if workers <= 1 and video_dir is None:
            _init_worker(policy, video_dir)
            for job in jobs:
                i, row = _run_task(job)
                rows[i] = row
                if bar:
                    bar.update()
        else:
            ctx = get_context("spawn")
            with ProcessPoolExecutor(max(1, workers), mp_context=ctx, initializer=_init_worker,
                                     initargs=(policy, video_dir, video_options)) as pool:
                pending = {pool.submit(_run_task, job) for job in jobs}
                try:
                    while pending:
                        finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                        for fut in finished:
                            i, row = fut.result()
                            rows[i] = row
                            if bar:
                                bar.update()
                except BaseException:
                    for fut in pending:
                        fut.cancel()
                    raise
    except KeyboardInterrupt:
        interrupted = True
    except Exception as exc:  # e.g. a worker process killed: keep what finished
        interrupted = True
        print(f"evaluation stopped by {type(exc).__name__}: {exc}", file=sys.stderr)
    finally:
        if bar:
            bar.close()
    return [r for r in rows if r is not None], interrupted


def write_json(path: Path, rows: list[dict[str, Any]], meta: dict[str, Any]) -> dict[str, Any]:
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["world"], r["method"]), []).append(r)
    versions = meta["versions"]
    results = [{**summarise(g), "policy": meta["policy"], "versions": versions} for g in groups.values()]
    episodes = [{k: v for k, v in r.items() if k not in ("qp_times_us", "filter_times_us")} for r in rows]
    doc = {"meta": meta, "results": results, "episodes": episodes}
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(doc, indent=1, default=_json_default) + "\n")
    tmp.replace(path)
    return doc


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def _world_arg(text: str) -> str:
    try:
        return world_name(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _parse_size(p: argparse.ArgumentParser, text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        p.error(f"--video-size {text!r}: expected WIDTHxHEIGHT, e.g. 640x480")
    if w <= 0 or h <= 0 or w % 16 or h % 16:
        p.error(f"--video-size {text!r}: width and height must be positive multiples of 16 (H.264 macroblocks)")
    return w, h


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m uavnav_mj.eval", description=__doc__.split("\n\n")[0])
    p.add_argument("--world", action="append", type=_world_arg, metavar="WORLD",
                   help=f"repeatable; a name ({', '.join(WORLDS)}) or its Gymnasium id, e.g. "
                   "uavnav_mj/DenseStatic-v0 (default: Train and both dense worlds)")
    p.add_argument("--method", action="append", choices=METHODS, help="repeatable (default: all; rl-1hz in Train)")
    p.add_argument("--episodes", type=int, default=100, help="episodes per world and method (default 100)")
    p.add_argument("--train-episodes", type=int, default=None, help="episodes of the default Train test "
                   "(default: --episodes)")
    p.add_argument("--seed", type=int, default=DEFAULT_SEED, help=f"seed of episode 0 (default {DEFAULT_SEED})")
    p.add_argument("--policy", default=DEFAULT_POLICY, help="shipped policy name or a policy directory")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--json", type=Path, default=Path("results/benchmark.json"))
    p.add_argument("--video", type=Path, default=None, metavar="DIR",
                   help="record the first episode(s) of each world and method as mp4 into DIR")
    p.add_argument("--video-episodes", type=int, default=1, metavar="N",
                   help="with --video: how many episodes of each world and method to record (default 1)")
    p.add_argument("--video-camera", choices=("top", "chase"), default="top", help="with --video (default top)")
    p.add_argument("--video-size", default="640x480", metavar="WxH",
                   help="with --video: frame size, multiples of 16 (default 640x480)")
    p.add_argument("--video-fps", type=float, default=10.0,
                   help="with --video: frames per simulated second, played in real time (default 10)")
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error(f"--episodes must be >= 1, got {args.episodes}")
    if args.workers < 1:
        p.error(f"--workers must be >= 1, got {args.workers}")
    video_options = None
    if args.video is not None:
        video_options = {"camera": args.video_camera, "size": _parse_size(p, args.video_size), "fps": args.video_fps}
        if args.video_episodes < 1:
            p.error(f"--video-episodes must be >= 1, got {args.video_episodes}")
        if args.video_fps <= 0:
            p.error(f"--video-fps must be > 0, got {args.video_fps}")
    os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        policy = Policy.load(args.policy)  # fail early on a bad policy, in one line
    except (FileNotFoundError, ValueError) as exc:
        p.error(f"--policy: {exc}")
    worlds = args.world or ["Train", *DENSE_WORLDS]
    tasks = plan(worlds, args.method, args.episodes, args.train_episodes or args.episodes, args.seed)
    if args.video is not None:
        from uavnav_mj.video import choose_backend

        os.environ["MUJOCO_GL"] = choose_backend()  # the workers import MuJoCo with it
    started = time.time()
    rows, interrupted = evaluate(tasks, args.policy, args.workers, str(args.video) if args.video else None,
                                 video_episodes=args.video_episodes, video_options=video_options,
                                 progress=not args.no_progress)
    meta = {
        "command": " ".join(["python -m uavnav_mj.eval", *(argv if argv is not None else sys.argv[1:])]),
        "policy": policy.name, "policy_trained": {k: policy.metadata.get(k) for k in ("num_timesteps", "git_commit")},
        "seed": args.seed, "episodes": args.episodes, "workers": args.workers,
        "wall_time_s": round(time.time() - started, 1),
        "interrupted": interrupted, "tasks_planned": len(tasks), "tasks_done": len(rows),
        "video": None if args.video is None else {"dir": str(args.video), "episodes": args.video_episodes,
                                                  **video_options, "backend": os.environ["MUJOCO_GL"]},
        "versions": software_versions(), "host": platform.node(), "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    doc = write_json(args.json, rows, meta)
    by_world: dict[str, list[dict[str, Any]]] = {}
    for g in doc["results"]:
        by_world.setdefault(g["world"], []).append(g)
    for world, groups in by_world.items():
        print(format_table(world, groups))
        print()
    print(f"{len(rows)}/{len(tasks)} episodes in {meta['wall_time_s']} s with {args.workers} workers -> {args.json}"
          + ("  (INTERRUPTED: partial results)" if interrupted else ""))
    return 130 if interrupted else 0


if __name__ == "__main__":
    sys.exit(main())
