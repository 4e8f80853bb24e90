"""The benchmark's command line: ``python -m uavnav_mj.eval`` (or ``uavnav-eval``).

With no arguments: the main shipped policy's test in ``Train-v0`` and every method of
:mod:`uavnav_mj.policies.methods` in ``DenseStatic-v0`` and ``DenseDynamic-v0``, 100 seeded episodes each,
printed in the layout of the paper's tables with the paper's numbers beside ours, and written as
JSON (``results/benchmark.json`` unless ``--json`` says otherwise).

Episode ``i`` of every (world, method) uses seed ``--seed + i``: all methods meet the same worlds,
starts and targets. Episodes run in ``--workers`` processes and are collected by index, so the
results do not depend on the number of workers. An exception inside an episode becomes an error
row. Every finished episode's row is appended to ``<json>.episodes.jsonl`` (one JSON line each,
flushed) as it finishes; Ctrl-C or SIGTERM (or any crash of the run) still writes the JSON of every
finished episode, marked ``interrupted``, and even a SIGKILL loses only the running episodes:
``--resume`` reads the stream (or the JSON), skips the finished (world, method, seed) tasks, runs
the rest and writes the JSON an uninterrupted run would have written (wall time and the other
``meta`` timings aside). Collisions and clearance are ground truth from the physics
(``UavNavEnv(track_clearance=True)``), never what a filter believes.

Your own pieces: ``--filter module:factory`` benchmarks ``factory()`` (any
:class:`uavnav_mj.task.filters.VelocityFilter`) as the method ``user:module:factory`` (or
``--filter-name``); ``--policy`` takes a shipped policy's name, a policy directory or a
Stable-Baselines3 TD3 / SAC model ``.zip``; from Python, :func:`benchmark` runs any callable
policy and any filter factory or method name.
"""

from __future__ import annotations

import argparse
import logging
import os
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Any

from uavnav_mj.core import provenance
from uavnav_mj.eval import results
from uavnav_mj.eval.episodes import (
    DEFAULT_SEED,
    DENSE_WORLDS,
    Task,
    add_condition_arguments,
    conditions_of,
    evaluate,
    plan,
)
from uavnav_mj.eval.plugins import filter_method
from uavnav_mj.eval.results import (
    EpisodeStream,
    _stream_rows,
    plan_differences,
    policy_digest,
    previous_run,
    stream_path,
    write_json,
)
from uavnav_mj.eval.tables import format_table, software_versions
from uavnav_mj.policies.methods import method, method_names
from uavnav_mj.policies.policy import DEFAULT_POLICY, Policy
from uavnav_mj.scaleout.executors import EXECUTORS, RAY_EXTRA, InlineExecutor, ProcessExecutor, make_executor
from uavnav_mj.worlds.catalog import WORLDS, world_name, world_names

log = logging.getLogger(__name__)


def _world_arg(text: str) -> str:
    try:
        return world_name(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _method_arg(text: str) -> str:
    try:
        return method(text).name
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


def _protocol_main(p: argparse.ArgumentParser, args: argparse.Namespace, argv: list[str] | None, executor) -> int:
    """``--protocol VERSION --card CARD.json``: one submission through the protocol, one card."""
    from uavnav_mj.eval import cards
    from uavnav_mj.eval.protocol import protocol

    if args.protocol is None or args.card is None:
        p.error("--protocol and --card go together (and --full needs them)")
    others = [flag for flag, given in (("--world", args.world), ("--video", args.video),
                                       ("--seed", args.seed != DEFAULT_SEED), ("--episodes", args.episodes != 100),
                                       ("--train-episodes", args.train_episodes is not None),
                                       ("--json", args.json != Path("results/benchmark.json")),
                                       ("--report", args.report is not None),
                                       ("--range-noise etc.", args.range_noise or args.range_dropout
                                        or args.sensing_latency or args.obstacle_speed_max is not None))
              if given]
    if others:
        p.error(f"--protocol fixes the worlds, seeds and conditions: drop {', '.join(others)}")
    if len(args.method or []) + len(args.filter or []) > 1:
        p.error("--protocol runs one submission: at most one --method or one --filter")
    try:
        proto = protocol(args.protocol)
        if os.getcwd() not in sys.path:
            sys.path.append(os.getcwd())  # a policy or filter module in the working directory
        sub = cards.submission(proto, policy=args.policy, filter=(args.filter or [None])[0],
                               method_name=(args.method or [None])[0], name=args.name)
        stream = cards.card_stream_path(args.card)
        card = cards.run_protocol(proto, sub, full=args.full, workers=args.workers, executor=executor,
                                  progress=not args.no_progress, stream=stream, resume=args.resume)
        cards.write_card(args.card, card)
        stream.unlink(missing_ok=True)  # the card holds what the stream did
    except (ValueError, FileNotFoundError) as exc:
        p.error(str(exc))
    except KeyboardInterrupt as exc:
        print(f"INTERRUPTED: {exc or 'no card written'}; the finished episodes are in "
              f"{cards.card_stream_path(args.card)}: the same command with --resume runs the rest", file=sys.stderr)
        return 130
    nominal = [r for r in card["results"] if r["condition"] == "nominal"]
    for r in card["results"]:
        m = r["metrics"]
        t = m["time_over_bound"]
        print(f"{r['world']:<13} {r['condition']:<17} success {m['success']['k']}/{m['success']['n']}  collisions "
              f"{m['collision']['k']}  time/bound {'-' if t is None else format(t['mean'], '.2f')}")
    print(f"{card['protocol']} {card['run']} run of {card['submission']['name']} ({len(nominal)} worlds, "
          f"{len(card['results'])} cells, {card['wall_time_s']} s) -> {args.card}")
    return 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m uavnav_mj.eval", description=__doc__.split("\n\n")[0])
    p.add_argument("--world", action="append", type=_world_arg, metavar="WORLD",
                   help=f"repeatable; a name ({', '.join(w for w in WORLDS if w not in world_names('experimental'))}, "
                   "or an experimental one kept for reproducibility) or its Gymnasium id, e.g. "
                   "uavnav_mj/DenseStatic-v0 (default: Train and both dense worlds)")
    experimental = method_names("experimental")
    p.add_argument("--method", action="append", type=_method_arg, metavar="METHOD",
                   help=f"repeatable, one of {', '.join(n for n in method_names() if n not in experimental)} "
                   "(or an experimental one kept for reproducibility, or an old name; default: those tagged "
                   "benchmark; rl-1hz and ensemble-rl-1hz in Train; none with --filter)")
    p.add_argument("--filter", action="append", metavar="MODULE:FACTORY",
                   help="repeatable; benchmark FACTORY() of MODULE (any VelocityFilter, see uavnav_mj.task.filters) on "
                   "the policy's v_des at 10 Hz, as the method user:MODULE:FACTORY")
    p.add_argument("--filter-name", action="append", metavar="NAME",
                   help="repeatable; the method name of the n-th --filter in the results")
    proto = p.add_argument_group("the protocol (uavnav_mj.eval.protocol): one submission, one result card")
    proto.add_argument("--protocol", metavar="VERSION", help="run the protocol VERSION (v1) for one submission: "
                       "--policy [--filter MODULE:FACTORY] or one --method; needs --card")
    proto.add_argument("--full", action="store_true", help="with --protocol: the full run (1,000 seeds a world; "
                       "default: the quick run, 100)")
    proto.add_argument("--card", type=Path, metavar="CARD.json", help="with --protocol: where the card is written")
    proto.add_argument("--name", help="with --protocol: the submission's name on the card (default: the method's, "
                       "the filter's or the policy's)")
    faults = p.add_argument_group("sensing faults and faster cylinders (every episode; recorded in the plan and rows)")
    add_condition_arguments(faults)
    p.add_argument("--episodes", type=int, default=100, help="episodes per world and method (default 100)")
    p.add_argument("--train-episodes", type=int, default=None, help="episodes of the default Train test "
                   "(default: --episodes)")
    p.add_argument("--seed", type=int, default=DEFAULT_SEED, help=f"seed of episode 0 (default {DEFAULT_SEED})")
    p.add_argument("--policy", default=DEFAULT_POLICY,
                   help="shipped policy name, a policy directory, or a Stable-Baselines3 TD3 / SAC model .zip")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                   help="worker processes (with --executor ray: the CPUs of the local Ray instance; "
                   "default: all cores)")
    p.add_argument("--executor", "--backend", dest="executor", choices=EXECUTORS, default="local",
                   help="where episodes run (--backend is its name before 1.0): "
                   "local: --workers processes on this machine (default); ray: one Ray task per episode, one "
                   f"CPU each, on a local Ray instance or the cluster at --ray-address (needs {RAY_EXTRA})")
    p.add_argument("--ray-address", default=None, metavar="ADDR",
                   help="with --executor ray: the running cluster to use, e.g. 127.0.0.1:6379 (auto: the one that "
                   "`ray start --head` runs on this machine); default: a new local instance, stopped at the end")
    p.add_argument("--json", type=Path, default=Path("results/benchmark.json"),
                   help="the results (default results/benchmark.json); finished rows stream to "
                   f"JSON{results.STREAM_SUFFIX}")
    p.add_argument("--resume", action="store_true",
                   help="run only the tasks the stream (or the JSON) of an earlier run of the same plan lacks "
                   "(with --protocol: the episodes in CARD.json.episodes.jsonl)")
    p.add_argument("--report", type=Path, default=None, metavar="DIR",
                   help="also write an HTML report of the run to DIR/index.html: the tables, every episode "
                   "(filtered by outcome) and, for each failure, a top-down plot of its replayed flight")
    p.add_argument("--video-failures", type=int, default=0, metavar="N",
                   help="with --report: film the first N failures too (the video extra)")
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
    if args.train_episodes is not None and args.train_episodes < 1:
        p.error(f"--train-episodes must be >= 1, got {args.train_episodes}")
    if args.workers < 1:
        p.error(f"--workers must be >= 1, got {args.workers}")
    if args.ray_address is not None and args.executor != "ray":
        p.error("--ray-address needs --executor ray")
    if args.video is not None and args.ray_address is not None:
        p.error("--video writes its files on the machine that runs each episode: use it without --ray-address")
    try:
        executor = make_executor(args.executor, args.workers, args.ray_address)
    except (ValueError, ModuleNotFoundError) as exc:
        p.error(f"--executor {args.executor}: {exc}")
    if args.video_failures and args.report is None:
        p.error("--video-failures needs --report")
    if args.video_failures < 0:
        p.error(f"--video-failures must be >= 0, got {args.video_failures}")
    if args.video_failures:
        try:
            from uavnav_mj.core.extras import require

            require("video", "--video-failures")
        except ModuleNotFoundError as exc:
            p.error(str(exc))
    if args.protocol is not None or args.card is not None or args.full:
        return _protocol_main(p, args, argv, executor)
    video_options = None
    if args.video is not None:
        video_options = {"camera": args.video_camera, "size": _parse_size(p, args.video_size), "fps": args.video_fps}
        if args.video_episodes < 1:
            p.error(f"--video-episodes must be >= 1, got {args.video_episodes}")
        if args.video_fps <= 0:
            p.error(f"--video-fps must be > 0, got {args.video_fps}")
    filter_names = args.filter_name or []
    if len(filter_names) > len(args.filter or []):
        p.error(f"{len(filter_names)} --filter-name for {len(args.filter or [])} --filter: one name per filter")
    user_methods: dict[str, Any] = {}
    if args.filter:
        if os.getcwd() not in sys.path:
            sys.path.append(os.getcwd())  # a filter module in the working directory (the workers inherit it)
        for k, spec in enumerate(args.filter):
            try:
                m = filter_method(spec, filter_names[k] if k < len(filter_names) else None)
                m.make_filter()  # a factory that fails, fails now, in one line
            except ValueError as exc:
                p.error(f"--filter {spec!r}: {exc}")
            if m.name in user_methods:
                p.error(f"--filter {spec!r}: the name {m.name!r} is taken by another --filter")
            user_methods[m.name] = m
    os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        policy = Policy.load(args.policy)  # fail early on a bad policy, in one line
    except (FileNotFoundError, ValueError, OSError) as exc:
        p.error(f"--policy: {exc}")
    worlds = args.world or ["Train", *DENSE_WORLDS]
    names = [*(args.method or []), *user_methods]
    train_episodes = args.train_episodes or args.episodes
    try:
        conditions = conditions_of(args)
    except ValueError as exc:
        p.error(str(exc))
    tasks = plan(worlds, names or None, args.episodes, train_episodes, args.seed)
    bound: dict[str, Any] = {}
    for name in dict.fromkeys(t[1] for t in tasks):
        m = user_methods.get(name) or method(name)
        if m.policy is not None and m.policy not in bound:
            try:
                bound[m.policy] = Policy.load(m.policy)
            except (FileNotFoundError, ValueError, OSError) as exc:
                p.error(f"--method {name}: its policy {m.policy!r}: {exc}")
    plan_doc = {"worlds": worlds, "methods": list(dict.fromkeys(t[1] for t in tasks)),
                "filters": {n: m.factory.label for n, m in user_methods.items()}, "episodes": args.episodes,
                "train_episodes": train_episodes, "seed": args.seed, "tasks": len(tasks), "policy": policy.name,
                "policy_sha256": policy_digest(policy)}
    if conditions:  # only when set: a nominal run's plan (and its resume) is as before
        plan_doc["conditions"] = conditions
    if bound:  # the shipped policies some methods are bound to (ours-zeroshot's rows)
        plan_doc["bound_policies"] = {n: policy_digest(b) for n, b in bound.items()}
    stream_file = stream_path(args.json)
    done: dict[Task, dict[str, Any]] = {}
    if args.resume:
        try:
            before, rows_before, note = previous_run(args.json)
        except (ValueError, OSError) as exc:
            p.error(f"--resume: {exc}")
        if before is None:
            print(f"--resume: nothing to resume at {args.json} or {stream_file}; running every task", file=sys.stderr)
        else:
            diffs = plan_differences(before, plan_doc)
            if diffs:
                p.error(f"--resume: {args.json} is from another plan: {'; '.join(diffs)}")
            wanted = set(tasks)
            done = {t: r for t, r in rows_before.items() if t in wanted}
            print(f"--resume: {len(done)} of {len(tasks)} tasks done ({note})", file=sys.stderr)
    if executor is not None and len(done) < len(tasks):
        try:
            executor.start()  # a cluster that cannot be reached, or runs other versions, fails now, in one line
        except RuntimeError as exc:
            p.error(f"--executor {args.executor}: {exc}")
    try:
        stream = EpisodeStream(stream_file, plan_doc, (done[t] for t in tasks if t in done))
    except OSError as exc:
        if executor is not None:
            executor.stop()
        p.error(f"--json: cannot write {stream_file}: {exc}")
    if args.video is not None:
        from uavnav_mj.eval.video import choose_backend

        os.environ["MUJOCO_GL"] = choose_backend()  # the workers import MuJoCo with it
    started = time.time()
    got: dict[str, Any] = {"signal": None, "raise": True}

    def on_sigterm(signum, frame):  # SIGTERM stops the run like Ctrl-C: finished episodes are kept
        got["signal"] = signum
        if got["raise"]:
            got["raise"] = False  # once: a second SIGTERM does not cut the clean-up short
            raise KeyboardInterrupt

    handler = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, on_sigterm) if handler else None
    try:
        try:
            rows, interrupted = evaluate(tasks, policy, args.workers, str(args.video) if args.video else None,
                                         video_episodes=args.video_episodes, video_options=video_options,
                                         progress=not args.no_progress, methods=user_methods, done=done,
                                         on_row=stream.write, executor=executor, conditions=conditions)
        except KeyboardInterrupt:  # before or after the episodes ran: what finished is in the stream
            rows, interrupted = [r for _, r in sorted(_stream_rows(stream_file, tasks).items())], True
        got["raise"] = False
        stream.close()
        meta = {
            "command": " ".join(["python -m uavnav_mj.eval", *(argv if argv is not None else sys.argv[1:])]),
            "policy": policy.name,
            "policy_trained": {k: policy.metadata.get(k) for k in ("num_timesteps", "git_commit")},
            "seed": args.seed, "episodes": args.episodes, "workers": args.workers,
            "executor": executor.describe() if executor is not None else (
                ProcessExecutor(args.workers) if args.workers > 1 or args.video else InlineExecutor()).describe(),
            "wall_time_s": round(time.time() - started, 1),
            "interrupted": interrupted, "tasks_planned": len(tasks), "tasks_done": len(rows),
            "tasks_resumed": len(done), "plan": plan_doc, "stream": str(stream_file),
            "video": None if args.video is None else {"dir": str(args.video), "episodes": args.video_episodes,
                                                      **video_options, "gl_backend": os.environ["MUJOCO_GL"]},
            "versions": software_versions(), "git_commit": provenance.git_commit(), **provenance.machine(),
            "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        }
        doc = write_json(args.json, rows, meta)
    finally:
        got["raise"] = False
        if executor is not None:
            executor.stop()  # with the handler still in place: a SIGTERM now is only recorded
        if handler:
            signal.signal(signal.SIGTERM, previous)
    by_world: dict[str, list[dict[str, Any]]] = {}
    for g in doc["results"]:
        by_world.setdefault(g["world"], []).append(g)
    for world, groups in by_world.items():
        print(format_table(world, groups))
        print()
    info = meta["executor"]
    where = (f"{args.workers} workers" if executor is None
             else f"Ray tasks ({info.get('cpus')} CPUs on {len(info.get('nodes') or [])} nodes)")
    if args.report is not None:
        from uavnav_mj.eval.run_report import write_report

        page = write_report(args.report, doc, rows, policy, user_methods, conditions, args.video_failures)
        print(f"report: {page}")
    print(f"{len(rows)}/{len(tasks)} episodes in {meta['wall_time_s']} s with {where} -> {args.json}"
          + (f" (resumed: {len(done)} from before)" if done else "")
          + ("  (INTERRUPTED: partial results; --resume runs the rest)" if interrupted else ""))
    if got["signal"] == signal.SIGTERM:
        return 128 + signal.SIGTERM
    return 130 if interrupted else 0


if __name__ == "__main__":
    sys.exit(main())
