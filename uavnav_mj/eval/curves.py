"""Safety curves: the collision rate of each filter against one stress axis at a time, with 95 %
intervals (``python -m uavnav_mj.eval.curves``, or ``uavnav-stress``).

The axes (:data:`AXES`): range noise, dropout and latency (the sensing faults of
``uavnav_mj.task.sensing``, which the policy and the filter both see), the moving cylinders' top
speed, and the scripted attackers of :mod:`uavnav_mj.eval.stress`. Every other axis stays nominal.
Each point is ``--episodes`` seeded episodes per world (seeds ``--seed``, ``--seed + 1``, ...; the
default is a tuning block, 5000), all methods on the same seeds. Collisions are ground truth from
the physics. A rate prints with its Wilson interval, and a zero with its rule-of-three bound 3/n.

Writes ``--out`` (JSON: every point's counts and intervals, the plan, the provenance) and, beside
it, a PNG with one panel per axis and one line per method, the intervals shaded. Finished episodes
stream to ``<out>.episodes.jsonl``; a run that is stopped resumes from it (``--resume``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from uavnav_mj.core import provenance
from uavnav_mj.core.stats import rate
from uavnav_mj.eval.results import EpisodeStream, read_stream
from uavnav_mj.policies.policy import DEFAULT_POLICY, Policy
from uavnav_mj.scaleout.executors import run_pool

AXES: dict[str, tuple] = {
    "range_noise": (0.0, 0.01, 0.02, 0.05, 0.1),
    "range_dropout": (0.0, 0.1, 0.3),
    "sensing_latency": (0, 1, 2),
    "obstacle_speed_max": (1.0, 2.0, 3.0, 4.0),
    "attacker": (None, "nearest", "chase", "random"),
}
"""Each axis and its points; the first point of each sensing axis is nominal."""
UNITS = {"range_noise": "m (std)", "range_dropout": "per return", "sensing_latency": "sensing updates",
         "obstacle_speed_max": "m/s", "attacker": ""}
METHODS = ("lidar-cbf", "goal-cbf", "oracle-cbf", "ensemble-lidar-cbf")
"""The methods swept by default: the safety filters, and the shipped ensemble through ours."""
ATTACKED = ("lidar-cbf", "oracle-cbf")
"""The methods the attackers run against (an attacker replaces v_des, so the policy-driven rows and
``goal-cbf`` meet the same filter as ``lidar-cbf``)."""
WORLDS = ("DenseStatic", "DenseDynamic")
NOMINAL_SPEED = 2.0
"""The dense worlds' top cylinder speed: the speed axis's point 2.0 is the nominal run."""
ATTACK_DURATION = 60.0
"""An attacked episode lasts at most this long, s (attackers never reach the target)."""

Point = tuple[str, Any]
"""(axis, value)"""


def points(axes: Sequence[str]) -> list[Point]:
    """The distinct runs of the axes: the nominal one once (``("nominal", None)``), then each
    non-nominal point."""
    out: list[Point] = [("nominal", None)]
    for axis in axes:
        for value in AXES[axis]:
            if not _is_nominal(axis, value):
                out.append((axis, value))
    return out


def _is_nominal(axis: str, value: Any) -> bool:
    return (axis == "obstacle_speed_max" and value == NOMINAL_SPEED) or (axis != "obstacle_speed_max" and not value)


def _conditions(point: Point) -> dict[str, Any]:
    axis, value = point
    return {} if axis in ("nominal", "attacker") else {axis: value}


# ---------------------------------------------------------------------------------- episodes
_WORKER: dict[str, Any] = {}


def _init(policy: Any) -> None:
    _WORKER["policy"] = Policy.load(policy) if isinstance(policy, (str, Path)) else policy
    _WORKER["policies"] = {}


def run_job(job: tuple[str, Any, str, str, int]) -> dict[str, Any]:
    """One episode: (axis, value, world, method, seed) -> its row (ground-truth outcome)."""
    import traceback

    axis, value, world, name, seed = job
    row: dict[str, Any] = {"axis": axis, "value": value, "world": world, "method": name, "seed": seed}
    try:
        if axis == "attacker":
            from uavnav_mj.eval.stress import stress_episode

            out = stress_episode(world, name, seed, attacker=value, duration=ATTACK_DURATION)
        else:
            from uavnav_mj.eval.episodes import make_env, policy_for
            from uavnav_mj.policies.methods import method, run_episode

            m = method(name)
            policy = policy_for(m, _WORKER["policy"], _WORKER["policies"])
            env = make_env(world, m, policy, conditions=_conditions((axis, value)))
            out = run_episode(env, policy, seed)
            env.close()
        row.update({k: out.get(k) for k in ("outcome", "mission_time", "min_clearance", "shield_unsafe")})
        report = out.get("collision_report") or {}
        if report:
            row["collision"] = {k: report.get(k) for k in ("obstacle_moving", "obstacle_speed", "time")
                                if k in report}
    except Exception as exc:  # one episode's failure is a row, not the end of the run
        row.update({"outcome": "error", "error": f"{type(exc).__name__}: {exc}",
                    "traceback": traceback.format_exc(limit=5)})
    return row


def plan_jobs(axes: Sequence[str], methods: Sequence[str], worlds: Sequence[str], episodes: int,
              seed: int) -> list[tuple[str, Any, str, str, int]]:
    jobs = []
    for axis, value in points(axes):
        names = [m for m in methods if m in ATTACKED] if axis == "attacker" else list(methods)
        jobs += [(axis, value, w, m, seed + i) for w in worlds for m in names for i in range(episodes)]
    return jobs


# ---------------------------------------------------------------------------------- summary
def summarise(rows: list[dict[str, Any]], axes: Sequence[str], methods: Sequence[str],
              worlds: Sequence[str]) -> list[dict[str, Any]]:
    """One entry per (axis, value, method), over both worlds and per world: collision and success
    rates (:func:`uavnav_mj.core.stats.rate`), errors, and the mean mission time of successes."""
    by: dict[tuple, list[dict[str, Any]]] = {}
    for r in rows:
        by.setdefault((r["axis"], _key(r["value"]), r["method"]), []).append(r)
    out = []
    for axis in axes:
        for value in AXES[axis]:
            if axis == "attacker" and value is None:
                continue  # the nominal run is policy-driven and full-length: not an attacked run's baseline
            source = ("nominal", None) if _is_nominal(axis, value) else (axis, value)
            for m in methods:
                group = by.get((source[0], _key(source[1]), m), [])
                if not group:
                    continue
                entry = {"axis": axis, "value": value, "method": m, **_counts(group)}
                entry["per_world"] = {w: _counts([r for r in group if r["world"] == w]) for w in worlds
                                      if any(r["world"] == w for r in group)}
                out.append(entry)
    return out


def _key(value: Any) -> str:
    return json.dumps(value)


def _counts(group: list[dict[str, Any]]) -> dict[str, Any]:
    done = [r for r in group if r["outcome"] != "error"]
    n = len(group)  # an episode that errored counts in the denominator: it never lowers a collision rate
    times = [r["mission_time"] for r in done if r["outcome"] == "success"]
    out: dict[str, Any] = {"episodes": len(group), "errors": len(group) - len(done)}
    if n:
        out["collision"] = rate(sum(r["outcome"] == "collision" for r in done), n)
        out["success"] = rate(sum(r["outcome"] == "success" for r in done), n)
        out["mean_time_success_s"] = sum(times) / len(times) if times else None
    return out


def format_rate(r: Mapping[str, Any] | None) -> str:
    """``3/100 (1.0-8.5 %)``, or ``0/100 (<= 3.0 %)`` for a zero (the rule of three)."""
    if not r:
        return "-"
    if r["k"] == 0:
        return f"0/{r['n']} (<= {100 * r['upper95']:.1f} %)"
    lo, hi = r["ci95"]
    return f"{r['k']}/{r['n']} ({100 * lo:.1f}-{100 * hi:.1f} %)"


def format_table(entries: list[dict[str, Any]], methods: Sequence[str]) -> str:
    width = max(len(m) for m in methods) + 2
    lines = [f"{'axis':<20}{'value':>9}  " + "".join(f"{m:<{max(width, 24)}}" for m in methods)]
    cells: dict[tuple, dict] = {(e["axis"], _key(e["value"]), e["method"]): e for e in entries}
    for axis in dict.fromkeys(e["axis"] for e in entries):
        for value in AXES[axis]:
            row = [format_rate(cells.get((axis, _key(value), m), {}).get("collision")) for m in methods]
            if all(c == "-" for c in row):
                continue
            label = "none" if value is None else f"{value:g}" if isinstance(value, (int, float)) else str(value)
            lines.append(f"{axis:<20}{label:>9}  " + "".join(f"{c:<{max(width, 24)}}" for c in row))
    lines.append("collisions of all episodes of both dense worlds, ground truth; (lo-hi %): 95 % Wilson interval; "
                 "(<= x %): no collision seen, the rule-of-three bound 3/n")
    return "\n".join(lines)


def plot(entries: list[dict[str, Any]], axes: Sequence[str], methods: Sequence[str], path: Path, title: str) -> Path:
    """One panel per axis, one line per method, the Wilson intervals shaded (and 3/n where none was seen)."""
    try:
        import matplotlib
    except ImportError as exc:
        raise ModuleNotFoundError(f"the figure needs matplotlib ({exc}); install it with pip install "
                                  "'uavnav_mj[train]', or pass --no-figure", name="matplotlib") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cells = {(e["axis"], _key(e["value"]), e["method"]): e for e in entries}
    colours = {m: f"C{i % 10}" for i, m in enumerate(methods)}  # one colour a method in every panel
    fig, panels = plt.subplots(1, len(axes), figsize=(3.6 * len(axes), 3.4), sharey=True, squeeze=False)
    for ax, axis in zip(panels[0], axes):
        values = [v for v in AXES[axis] if not (axis == "attacker" and v is None)]
        xs = list(range(len(values))) if axis == "attacker" else [float(v) for v in values]
        for m in methods:
            pts = [(x, cells.get((axis, _key(v), m))) for x, v in zip(xs, values)]
            pts = [(x, e["collision"]) for x, e in pts if e and "collision" in e]
            if not pts:
                continue
            x = [p[0] for p in pts]
            y = [100 * p[1]["rate"] for p in pts]
            lo = [100 * p[1]["ci95"][0] for p in pts]
            hi = [100 * (p[1]["upper95"] if p[1]["k"] == 0 else p[1]["ci95"][1]) for p in pts]
            ax.plot(x, y, marker="o", label=m, color=colours[m])
            ax.fill_between(x, lo, hi, alpha=0.15, color=colours[m], linewidth=0)
        if axis == "attacker":
            ax.set_xticks(xs, values)
            ax.set_xlim(-0.5, len(values) - 0.5)
        ax.set_title(axis.replace("_", " "), fontsize=10)
        ax.set_xlabel(UNITS[axis], fontsize=8)
        ax.grid(alpha=0.3)
    panels[0][0].set_ylabel("collisions, % of episodes")
    panels[0][0].set_ylim(bottom=0)
    panels[0][0].legend(fontsize=7, loc="upper left")
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# ---------------------------------------------------------------------------------- CLI
def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m uavnav_mj.eval.curves", description=__doc__.split("\n\n")[0])
    p.add_argument("--axis", action="append", choices=tuple(AXES), help=f"repeatable (default: all of {tuple(AXES)})")
    p.add_argument("--method", action="append", help=f"repeatable (default: {', '.join(METHODS)})")
    p.add_argument("--world", action="append", choices=WORLDS, help="repeatable (default: both dense worlds)")
    p.add_argument("--episodes", type=int, default=100, help="episodes per point, method and world (default 100)")
    p.add_argument("--seed", type=int, default=5000, help="seed of episode 0 (default 5000: tuning seeds)")
    p.add_argument("--policy", default=DEFAULT_POLICY, help="the policy of the policy-driven methods' runs "
                   f"(default {DEFAULT_POLICY}; ensemble-* methods fly their own)")
    p.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    p.add_argument("--out", type=Path, default=Path("results/stress-curves.json"), help="the JSON (and .png beside it)")
    p.add_argument("--resume", action="store_true", help="keep the finished episodes of the stream and run the rest")
    p.add_argument("--no-figure", action="store_true", help="skip the PNG (no matplotlib needed)")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--figure-from", type=Path, metavar="JSON", help="only redraw the figure of a finished run's JSON "
                   "(beside it, .png)")
    args = p.parse_args(argv)
    if args.figure_from is not None:
        try:
            doc = json.loads(args.figure_from.read_text())
            plan = doc["meta"]["plan"]
        except (OSError, ValueError, KeyError) as exc:
            p.error(f"--figure-from {args.figure_from}: not a curves JSON ({type(exc).__name__}: {exc})")
        title = (f"{plan['episodes']} episodes a world per point, seeds {plan['seed']}-"
                 f"{plan['seed'] + plan['episodes'] - 1}, {' + '.join(plan['worlds'])}; "
                 "shaded: 95 % Wilson (3/n at zero)")
        print(plot(doc["curves"], plan["axes"], plan["methods"], args.figure_from.with_suffix(".png"), title))
        return 0
    from uavnav_mj.policies.methods import method

    axes = args.axis or list(AXES)
    methods = args.method or list(METHODS)
    worlds = args.world or list(WORLDS)
    for name in methods:
        try:
            method(name)
        except ValueError as exc:
            p.error(f"--method: {exc}")
    if args.episodes < 1:
        p.error(f"--episodes {args.episodes}: expected >= 1")
    if args.workers < 1:
        p.error(f"--workers {args.workers}: expected >= 1")
    try:
        Policy.load(args.policy)
    except (FileNotFoundError, ValueError, OSError) as exc:
        p.error(f"--policy: {exc}")
    plan = {"axes": axes, "methods": methods, "worlds": worlds, "episodes": args.episodes, "seed": args.seed,
            "policy": args.policy, "points": {a: list(AXES[a]) for a in axes}}
    jobs = plan_jobs(axes, methods, worlds, args.episodes, args.seed)
    stream_file = Path(str(args.out) + ".episodes.jsonl")
    done: dict[tuple, dict[str, Any]] = {}
    if args.resume and stream_file.is_file():
        before, rows, _ = read_stream(stream_file)
        if before is not None and before != plan:
            p.error(f"--resume: {stream_file} was written for another plan ({before}); remove it or match it")
        done = {(r["axis"], _key(r["value"]), r["world"], r["method"], r["seed"]): r for r in rows}
    todo = [j for j in jobs if (j[0], _key(j[1]), j[2], j[3], j[4]) not in done]
    started = time.time()
    stream = EpisodeStream(stream_file, plan, done.values())
    try:
        new, interrupted = run_pool(run_job, todo, workers=args.workers, initializer=_init, initargs=(args.policy,),
                                    progress=not args.no_progress, on_result=lambda _, row: stream.write(row))
    finally:
        stream.close()
    rows = [*done.values(), *(r for r in new if r is not None)]
    entries = summarise(rows, axes, methods, worlds)
    doc = {"meta": {"command": " ".join(["python -m uavnav_mj.eval.curves", *(argv if argv is not None else
                                                                               sys.argv[1:])]),
                    "plan": plan, "interrupted": interrupted, "episodes_done": len(rows), "episodes_planned": len(jobs),
                    "wall_time_s": round(time.time() - started, 1), "git_commit": provenance.git_commit(),
                    "versions": provenance.software_versions("proxsuite", "daqp"), **provenance.machine()},
           "curves": entries,
           "collisions": [r for r in rows if r["outcome"] == "collision"],
           "errors": [r for r in rows if r["outcome"] == "error"]}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(doc, indent=1) + "\n")
    print(format_table(entries, methods))
    if not args.no_figure:
        title = (f"{args.episodes} episodes a world per point, seeds {args.seed}-{args.seed + args.episodes - 1}, "
                 f"{' + '.join(worlds)}; shaded: 95 % Wilson (3/n at zero)")
        png = plot(entries, axes, methods, args.out.with_suffix(".png"), title)
        print(f"figure: {png}")
    print(f"{len(rows)}/{len(jobs)} episodes -> {args.out}" + ("  (INTERRUPTED: --resume runs the rest)"
                                                              if interrupted else ""))
    return 1 if interrupted else 0


__all__ = ["AXES", "METHODS", "format_rate", "main", "plan_jobs", "plot", "points", "run_job", "summarise"]

if __name__ == "__main__":
    sys.exit(main())
