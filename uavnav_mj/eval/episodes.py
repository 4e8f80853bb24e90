"""The episodes of a run: the plan of (world, method, seed) tasks, the benchmark's environment of a
method, and :func:`evaluate`, which runs the tasks on an executor and returns one row per episode.

Episode ``i`` of every (world, method) uses seed ``seed + i``: all methods meet the same worlds,
starts and targets. An exception inside an episode becomes an error row. Collisions and clearance
are ground truth from the physics (``UavNavEnv(track_clearance=True)``), never what a filter believes.
"""

from __future__ import annotations

import os
import pickle
import traceback
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from uavnav_mj.policies.methods import DEFAULT_METHODS, OURS_METHODS, Method, method, run_episode
from uavnav_mj.policies.policy import Policy
from uavnav_mj.scaleout.executors import Executor, make_executor, run_pool

DENSE_WORLDS = ("DenseStatic", "DenseDynamic")
DEFAULT_SEED = 1000
TRAIN_TEST_METHODS = ["rl-1hz", *(n for n in OURS_METHODS if method(n).decision_hz == 1.0)]
"""The default run's rows in a training world: each policy's test, as trained (1 Hz)."""

Task = tuple[str, str, int]
"""(world, method, seed)"""
CONDITIONS = ("range_noise", "range_dropout", "sensing_latency", "obstacle_speed_max")
"""The sensing faults and the cylinders' top speed a run may set for every episode (``EnvConfig``
fields; ``--range-noise`` etc. on the command line): recorded in the plan and in each row."""


def check_conditions(conditions: Mapping[str, Any] | None) -> dict[str, Any]:
    """The conditions that differ from the nominal ones (0, or ``None`` for the speed), checked:
    ``ValueError`` in one line naming an unknown one or a bad value."""
    out = {}
    for key, value in dict(conditions or {}).items():
        if key not in CONDITIONS:
            raise ValueError(f"condition {key!r} is not one of {CONDITIONS}")
        if value is None or (value == 0 and key != "obstacle_speed_max" and not isinstance(value, bool)):
            continue
        out[key] = value
    if out:
        from uavnav_mj.core.config import EnvConfig
        from uavnav_mj.worlds.catalog import DENSE_STATIC

        EnvConfig(world=DENSE_STATIC, **out)  # raises naming the value and what was expected
    return out


def add_condition_arguments(parser) -> None:
    """The benchmark's ``--range-noise``, ``--range-dropout``, ``--sensing-latency`` and
    ``--obstacle-speed-max`` on an ``argparse`` parser (or group); :func:`conditions_of` reads them."""
    parser.add_argument("--range-noise", type=float, default=0.0, metavar="M",
                        help="Gaussian noise on every LiDAR return, standard deviation in m (default 0)")
    parser.add_argument("--range-dropout", type=float, default=0.0, metavar="P",
                        help="probability that a return is lost and reads r_cap, per return (default 0)")
    parser.add_argument("--sensing-latency", type=int, default=0, metavar="N",
                        help="the scan delivered is N sensing updates old: one a decision, or one per filter "
                        "call for a method whose filter runs faster (default 0)")
    parser.add_argument("--obstacle-speed-max", type=float, default=None, metavar="M/S",
                        help="the moving cylinders' top speed in m/s (default: the world's, 2)")


def conditions_of(args) -> dict[str, Any]:
    """The conditions of parsed :func:`add_condition_arguments`, checked (:func:`check_conditions`)."""
    return check_conditions({"range_noise": args.range_noise, "range_dropout": args.range_dropout,
                             "sensing_latency": args.sensing_latency, "obstacle_speed_max": args.obstacle_speed_max})


_WORKER: dict[str, Any] = {}


def _init_worker(policy: Any, methods: Mapping[str, Method], video_dir: str | None,
                 video_options: dict[str, Any] | None = None, conditions: dict[str, Any] | None = None) -> None:
    os.environ.setdefault("MUJOCO_GL", "egl")
    _WORKER.clear()
    _WORKER["policy"] = Policy.load(policy) if isinstance(policy, (str, Path)) else policy
    _WORKER["policies"] = {}
    _WORKER["methods"] = dict(methods)
    _WORKER["envs"] = {}
    _WORKER["video_dir"] = video_dir
    _WORKER["video_options"] = dict(video_options or {})
    _WORKER["conditions"] = dict(conditions or {})


def make_env(world: str, m: Method | str, policy: Any = None, track_clearance: bool = True,
             conditions: Mapping[str, Any] | None = None):
    """The benchmark's environment of method ``m`` in ``world``: its decision rate, a fresh filter of
    it (at its ``filter_hz`` where it has one) and ground-truth clearance tracking (which
    doubles the cost of a policy-only episode; turn it off where ``min_clearance`` is not
    wanted). When the method uses the policy, the env takes the policy's ``env_options()`` (its
    observation and action variants) and a ``policy`` with ``check_env`` is checked against it.
    ``conditions``: sensing faults and the cylinders' top speed (:data:`CONDITIONS`)."""
    from uavnav_mj.task.env import UavNavEnv

    m = method(m) if isinstance(m, str) else m
    options = policy.env_options() if policy is not None and m.uses_policy and hasattr(policy, "env_options") else {}
    if m.filter_hz is not None:
        options["filter_hz"] = m.filter_hz
    options.update(check_conditions(conditions))
    env = UavNavEnv(world, decision_hz=m.decision_hz, velocity_filter=m.make_filter(),
                    track_clearance=track_clearance, **options)
    if policy is not None and m.uses_policy and hasattr(policy, "check_env"):
        policy.check_env(env.config)
    return env


def policy_for(m: Method, run_policy: Any, cache: dict[str, Any] | None = None) -> Any:
    """The policy that drives ``m``: ``None`` for a method that ignores the policy, the shipped one it
    is bound to (:attr:`Method.policy`, loaded once into ``cache`` when one is given), else the run's."""
    if not m.uses_policy:
        return None
    if m.policy is None:
        return run_policy
    if cache is None:
        return Policy.load(m.policy)
    if m.policy not in cache:
        cache[m.policy] = Policy.load(m.policy)
    return cache[m.policy]


def _policy_for(m: Method) -> Any:
    """The policy that drives ``m`` in this worker (:func:`policy_for`, the worker's cache); the
    run's policy even for a method that ignores it (``make_env`` reads only its options then)."""
    return _WORKER["policy"] if not m.uses_policy else policy_for(m, _WORKER["policy"], _WORKER["policies"])


def _env_for(world: str, m: Method):
    key = (world, m.name)
    envs = _WORKER["envs"]
    if key not in envs:
        envs[key] = make_env(world, m, _policy_for(m), conditions=_WORKER.get("conditions"))
    return envs[key]


def _run_task(job: tuple[str, str, int, bool]) -> dict[str, Any]:
    world, name, seed, record = job
    row: dict[str, Any] = {"world": world, "method": name, "seed": seed}
    if _WORKER.get("conditions"):
        row["conditions"] = dict(_WORKER["conditions"])
    try:
        m = _WORKER["methods"][name]
        env = _env_for(world, m)
        policy = _policy_for(m) if m.uses_policy else None
        if policy is None and m.uses_policy:
            raise ValueError(f"method {name!r} needs a policy")
        if record:
            from uavnav_mj.eval.video import EpisodeRecorder

            rec = EpisodeRecorder(Path(_WORKER["video_dir"]) / f"{world}-{name}-seed{seed}.mp4",
                                  **_WORKER["video_options"])
            try:
                row.update(run_episode(env, policy, seed, frame_hook=rec, explain=m.safety))
            finally:
                row["video"] = str(rec.finish())
        else:
            row.update(run_episode(env, policy, seed, explain=m.safety))
    except Exception as exc:  # one episode's failure is a row, not the end of the run
        row.update({"outcome": "error", "error": f"{type(exc).__name__}: {exc}",
                    "traceback": traceback.format_exc(limit=5)})
    return row


def plan(worlds: list[str], methods: list[str] | None, episodes: int, train_episodes: int,
         seed: int) -> list[Task]:
    tasks = []
    for world in worlds:
        names = methods or (TRAIN_TEST_METHODS if world in ("Train", "TrainFixed") else list(DEFAULT_METHODS))
        n = train_episodes if world in ("Train", "TrainFixed") and methods is None else episodes
        tasks += [(world, name, seed + i) for name in names for i in range(n)]
    return tasks


def _load_policy(policy: Any) -> Any:
    return Policy.load(policy) if isinstance(policy, (str, Path)) else policy


def _picklable(obj: Any, what: str) -> None:
    try:
        pickle.dumps(obj)
    except Exception as exc:
        raise ValueError(f"{what} cannot be sent to worker processes ({type(exc).__name__}: {exc}); use "
                         "workers=1, or a module-level function or class instead of a lambda or closure") from None


def evaluate(tasks: list[Task], policy: Any, workers: int = 1, video_dir: str | None = None,
             video_episodes: int = 1, video_options: dict[str, Any] | None = None, progress: bool = False, *,
             methods: Mapping[str, Method] | None = None, done: Mapping[Task, dict[str, Any]] | None = None,
             on_row: Callable[[dict[str, Any]], None] | None = None,
             executor: str | Executor | None = None, conditions: Mapping[str, Any] | None = None,
             backend: str | Executor | None = None) -> tuple[list[dict[str, Any]], bool]:
    """Run the tasks; returns (rows in task order, interrupted).

    ``policy``: a shipped name or path (:meth:`Policy.load`), a loaded :class:`Policy`, any callable
    ``obs -> action``, or ``None`` (only methods that ignore the policy then run). ``methods``: the
    :class:`Method` of any task's method that is not registered (a user filter,
    :func:`filter_method`). ``done``: rows of tasks that already finished (a resumed run): they are
    not run again and come back in their place. ``on_row(row)`` is called here with each new row as
    it finishes. ``executor``: ``None`` or ``"local"`` (this process with one worker, else a pool
    of ``workers`` processes), ``"ray"`` (Ray tasks on a local Ray instance of ``workers`` CPUs,
    :func:`uavnav_mj.scaleout.executors.make_executor`) or an
    :class:`uavnav_mj.scaleout.executors.Executor`; the rows do not depend on it (``backend`` is its
    name before 1.0). ``conditions``: sensing faults and the cylinders' top speed for every episode
    (:data:`CONDITIONS`, e.g. ``{"range_noise": 0.05}``); each row records them.

    With ``video_dir``, the first ``video_episodes`` episodes of each (world, method) are filmed
    into ``video_dir`` as ``{world}-{method}-seed{seed}.mp4`` (their rows gain ``"video"``);
    ``video_options`` are keyword arguments of :class:`uavnav_mj.eval.video.EpisodeRecorder` (camera,
    size, fps, ...). Filming only reads the simulation: every row is what it would be without it."""
    conditions = check_conditions(conditions)
    if video_episodes < 0:
        raise ValueError(f"video_episodes={video_episodes!r} must be >= 0")
    methods = dict(methods or {})
    table = {name: methods[name] if name in methods else method(name) for name in dict.fromkeys(t[1] for t in tasks)}
    policy = _load_policy(policy)
    done = done or {}
    filmed: dict[tuple[str, str], int] = {}
    jobs = []
    for world, name, seed in tasks:
        film = video_dir is not None and filmed.get((world, name), 0) < video_episodes
        if film:
            filmed[(world, name)] = filmed.get((world, name), 0) + 1
        if (world, name, seed) not in done:
            jobs.append((world, name, seed, film))
    if backend is not None:  # the name before 1.0
        if executor is not None:
            raise ValueError("give executor= or its old name backend=, not both")
        executor = backend
    if isinstance(executor, str):
        executor = make_executor(executor, workers)
    # Recording runs in worker processes even with one worker: they import MuJoCo with the GL
    # backend chosen for them, whatever this process imported.
    processes = workers > 1 or video_dir is not None
    if executor is None and processes and jobs:
        _picklable(policy, f"policy {policy!r}")
        for m in table.values():
            _picklable(m, f"method {m.name!r} (its filter factory)")
    new, interrupted = run_pool(
        _run_task, jobs, workers=workers, processes=processes, initializer=_init_worker,
        initargs=(policy, table, video_dir, video_options, conditions), progress=progress,
        on_result=None if on_row is None else (lambda _, row: on_row(row)), executor=executor)
    finished = {(j[0], j[1], j[2]): row for j, row in zip(jobs, new) if row is not None}
    rows = []
    for task in tasks:
        row = done.get(task, finished.get(task))
        if row is not None:
            rows.append(row)
    return rows, interrupted


__all__ = ["CONDITIONS", "DEFAULT_SEED", "DENSE_WORLDS", "TRAIN_TEST_METHODS", "Task", "add_condition_arguments",
           "check_conditions", "conditions_of", "evaluate", "make_env", "plan", "policy_for"]
