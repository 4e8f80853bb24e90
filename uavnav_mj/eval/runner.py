"""The benchmark: ``python -m uavnav_mj.eval``.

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
import importlib
import json
import logging
import math
import os
import pickle
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from multiprocessing import get_context
from pathlib import Path
from typing import Any, NamedTuple, Protocol

import numpy as np

from uavnav_mj.core import provenance
from uavnav_mj.core.config import WORLDS, world_name
from uavnav_mj.core.outcomes import OUTCOMES
from uavnav_mj.core.stats import wilson
from uavnav_mj.policies.methods import DEFAULT_METHODS, OURS_METHODS, Method, method, method_names, run_episode
from uavnav_mj.policies.policy import DEFAULT_POLICY, Policy
from uavnav_mj.task.filters import VelocityFilter

log = logging.getLogger(__name__)

OUTCOME_KEYS = OUTCOMES
"""The outcomes counted per table row (``uavnav_mj.core.outcomes.OUTCOMES``)."""
DENSE_WORLDS = ("DenseStatic", "DenseDynamic")
DEFAULT_SEED = 1000
TRAIN_TEST_METHODS = ["rl-1hz", *(n for n in OURS_METHODS if method(n).decision_hz == 1.0)]
"""The default run's rows in a training world: each policy's test, as trained (1 Hz)."""
STREAM_SUFFIX = ".episodes.jsonl"
"""The stream of finished rows beside the JSON: ``results/benchmark.json.episodes.jsonl``."""
TIMING_KEYS = ("qp_times_us", "filter_times_us")
"""Per-decision timings of a row: in the stream and the rows :func:`evaluate` returns, not in the JSON."""

Task = tuple[str, str, int]
"""(world, method, seed)"""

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


# ---------------------------------------------------------------------------------- user filters
def resolve_factory(spec: str) -> Callable[[], Any]:
    """The callable named by ``"module:attribute"`` (the attribute may be dotted, ``mod:Class.make``).
    Raises ``ValueError`` in one line: a malformed spec, a module that is not found or fails to
    import, a missing attribute, or one that is not callable."""
    if not isinstance(spec, str) or spec.count(":") != 1 or not all(spec.split(":")):
        raise ValueError(f"{spec!r} is not MODULE:FACTORY (e.g. mypkg.filters:make_filter)")
    module_name, attr = spec.split(":")
    try:
        obj: Any = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name and (module_name == exc.name or module_name.startswith(exc.name + ".")):
            raise ValueError(f"module {module_name!r} not found (not installed, not in the working directory "
                             "and not on PYTHONPATH)") from None
        raise ValueError(f"importing {module_name!r} failed: {type(exc).__name__}: {exc}") from None
    except Exception as exc:
        raise ValueError(f"importing {module_name!r} failed: {type(exc).__name__}: {exc}") from None
    path = module_name
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise ValueError(f"{path!r} has no attribute {part!r}")
        obj, path = getattr(obj, part), f"{path}.{part}"
    if not callable(obj):
        raise ValueError(f"{path} is a {type(obj).__name__}, not callable; expected a factory: "
                         "factory() -> VelocityFilter")
    return obj


class UserFilterFactory:
    """A method's ``factory(backend)`` made of a user's ``factory() -> VelocityFilter``: the callable
    itself or its import spec ``"module:factory"`` (imported again in each worker process, so a
    spec needs nothing picklable). The backend is ignored. A factory that raises, or returns
    something without ``reset()`` and ``__call__``, raises ``ValueError`` in one line."""

    def __init__(self, factory: str | Callable[[], Any]) -> None:
        if isinstance(factory, str):
            self.spec: str | None = factory
            self._factory: Callable[[], Any] | None = resolve_factory(factory)
        elif callable(factory):
            self.spec, self._factory = None, factory
        else:
            raise ValueError(f"filter factory {factory!r} is neither callable nor a MODULE:FACTORY string")

    @property
    def label(self) -> str:
        if self.spec is not None:
            return self.spec
        f = self._factory
        return f"{getattr(f, '__module__', '?')}:{getattr(f, '__qualname__', type(f).__name__)}"

    def __getstate__(self) -> dict[str, Any]:
        return {"spec": self.spec, "_factory": None if self.spec is not None else self._factory}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.spec, self._factory = state["spec"], state["_factory"]

    def __call__(self, backend: str = "daqp") -> VelocityFilter:
        if self._factory is None:
            self._factory = resolve_factory(self.spec)
        try:
            filt = self._factory()
        except Exception as exc:
            raise ValueError(f"factory() raised {type(exc).__name__}: {exc}") from None
        if not isinstance(filt, VelocityFilter):
            raise ValueError(f"factory() returned {type(filt).__name__}; expected a VelocityFilter: an object "
                             "with reset() and __call__(FilterInput) -> v* of shape (2,)")
        return filt


def filter_method(factory: str | Callable[[], Any], name: str | None = None, decision_hz: float = 10.0) -> Method:
    """The benchmark method of a user's filter: ``factory()`` (or the ``"module:factory"`` it names)
    filters the policy's v_des at ``decision_hz``. Its name is ``name`` or ``user:<module>:<factory>``.
    Not registered: pass it to :func:`evaluate` in ``methods`` (:func:`benchmark` does)."""
    fac = UserFilterFactory(factory)
    name = name or f"user:{fac.label}"
    if not name or any(c.isspace() for c in name):
        raise ValueError(f"filter name {name!r}: expected a non-empty name without whitespace")
    if name in method_names():
        raise ValueError(f"filter name {name!r} is a registered method's; choose another")
    if not (isinstance(decision_hz, (int, float)) and math.isfinite(decision_hz) and decision_hz > 0):
        raise ValueError(f"decision_hz={decision_hz!r} must be a finite number > 0")
    return Method(name, float(decision_hz), True, fac, f"user filter {fac.label}")


# ---------------------------------------------------------------------------------- the pool
def _pool_init(initializer: Callable[..., None] | None, initargs: tuple) -> None:
    # Ctrl-C reaches the whole process group: the parent alone handles it (and stops the workers)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if initializer is not None:
        initializer(*initargs)


def _stop_workers(pool: ProcessPoolExecutor) -> None:
    """Stop the running episodes at once: an interrupted run keeps only what has finished."""
    terminate = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:
        terminate()
    else:
        for proc in list((getattr(pool, "_processes", None) or {}).values()):
            proc.terminate()
    pool.shutdown(wait=False, cancel_futures=True)


class Backend(Protocol):
    """Where :func:`run_pool` runs its items: this process (:class:`InlineBackend`), a pool of
    spawned processes (:class:`ProcessBackend`) or Ray tasks (``uavnav_mj.scaleout.ray_backend.RayBackend``).

    ``run`` calls ``fn(item)`` for every item, in workers each set up once by
    ``initializer(*initargs)``, and ``finish(index, result)`` here, in the calling thread, as each
    finishes (in any order). On any exception in here (``KeyboardInterrupt`` included) it stops
    its workers at once, still hands over what finished meanwhile, and raises."""

    name: str

    def run(self, fn: Callable[[Any], Any], items: list[Any], initializer: Callable[..., None] | None,
            initargs: tuple, finish: Callable[[int, Any], None]) -> None: ...

    def describe(self) -> dict[str, Any]:
        """What ran the items, for the results' ``meta`` (JSON)."""
        ...


class InlineBackend:
    """Every item in this process, in order."""

    name = "inline"

    def run(self, fn, items, initializer, initargs, finish) -> None:
        if initializer is not None:
            initializer(*initargs)
        for i, item in enumerate(items):
            finish(i, fn(item))

    def describe(self) -> dict[str, Any]:
        return {"name": "local", "processes": 0}


class ProcessBackend:
    """``workers`` spawned processes (``ProcessPoolExecutor``); ``fn``, ``initializer`` and
    ``initargs`` must be picklable (module-level functions)."""

    name = "processes"

    def __init__(self, workers: int) -> None:
        self.workers = max(1, int(workers))

    def run(self, fn, items, initializer, initargs, finish) -> None:
        pool = ProcessPoolExecutor(self.workers, mp_context=get_context("spawn"), initializer=_pool_init,
                                   initargs=(initializer, initargs))
        try:
            index = {pool.submit(fn, item): i for i, item in enumerate(items)}
            pending = set(index)
            try:
                while pending:
                    finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in finished:
                        finish(index[fut], fut.result())
            except BaseException:
                for fut in pending:  # finished while we were stopping: keep them
                    if fut.done() and not fut.cancelled() and fut.exception() is None:
                        finish(index[fut], fut.result())
                raise
        except BaseException:
            _stop_workers(pool)
            raise
        pool.shutdown(wait=True)

    def describe(self) -> dict[str, Any]:
        return {"name": "local", "processes": self.workers}


BACKENDS = ("local", "ray")
"""``--backend`` choices: the process pool (default), or Ray tasks (the ``ray`` extra)."""
RAY_EXTRA = "pip install 'uavnav_mj[ray]'"


def make_backend(name: str, workers: int = 1, address: str | None = None) -> Backend | None:
    """The backend called ``name`` (:data:`BACKENDS`): ``"local"`` gives ``None`` (:func:`run_pool`
    then picks this process or a process pool by ``workers``); ``"ray"`` a
    ``uavnav_mj.scaleout.ray_backend.RayBackend`` on the cluster at ``address`` (``None``: a local Ray
    instance of ``workers`` CPUs, started on first use). Raises ``ValueError`` for another name and
    ``ModuleNotFoundError`` naming the ``ray`` extra when Ray is not installed, in one line."""
    if name == "local":
        if address is not None:
            raise ValueError(f"a Ray address ({address!r}) needs the ray backend")
        return None
    if name != "ray":
        raise ValueError(f"backend {name!r} is not one of {BACKENDS}")
    from uavnav_mj.scaleout.ray_backend import RayBackend, require_ray

    require_ray()
    return RayBackend(address=address, num_cpus=workers)


def run_pool(fn: Callable[[Any], Any], items: Iterable[Any], *, workers: int = 1, processes: bool | None = None,
             initializer: Callable[..., None] | None = None, initargs: tuple = (), progress: bool = False,
             on_result: Callable[[int, Any], None] | None = None,
             backend: Backend | None = None) -> tuple[list[Any], bool]:
    """``fn(item)`` for every item: in this process, or in ``workers`` spawned processes (with
    ``processes``; default: when ``workers > 1``), each set up once by ``initializer(*initargs)``;
    or on ``backend`` (:class:`Backend`, e.g. Ray tasks), which then decides where.

    Returns ``(results, interrupted)``: the results in item order, ``None`` for an item that did not
    finish. ``on_result(index, result)`` runs here as each finishes (e.g. to stream it to disk),
    once per index: a result that a backend delivers again for an index (a retried task) is
    dropped. ``KeyboardInterrupt`` (Ctrl-C; in :func:`main` also SIGTERM) or a failure of the pool
    (a worker killed, past a backend's retries) stops the run: running items are abandoned (their
    workers terminated), the finished ones are kept, ``interrupted`` is true. ``fn``,
    ``initializer`` and ``initargs`` must be picklable to run in processes (module-level functions)."""
    items = list(items)
    results: list[Any] = [None] * len(items)
    got = [False] * len(items)
    interrupted = False
    if not items:
        return results, interrupted
    if backend is None:
        backend = ProcessBackend(workers) if (workers > 1 if processes is None else processes) else InlineBackend()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(items), unit="ep", mininterval=1.0, file=sys.stderr)

    def finish(i: int, result: Any) -> None:
        if got[i]:  # delivered twice (a retried task): counted once
            log.warning("item %d delivered again; the second result is dropped", i)
            return
        got[i] = True
        results[i] = result
        if on_result is not None:
            on_result(i, result)
        if bar is not None:
            bar.update()

    try:
        backend.run(fn, items, initializer, initargs, finish)
    except KeyboardInterrupt:
        interrupted = True
    except Exception as exc:  # e.g. a worker process killed: keep what finished
        interrupted = True
        log.error("run stopped by %s: %s", type(exc).__name__, exc)
    finally:
        if bar is not None:
            bar.close()
    return results, interrupted


# ---------------------------------------------------------------------------------- workers
_WORKER: dict[str, Any] = {}


def _init_worker(policy: Any, methods: Mapping[str, Method], video_dir: str | None,
                 video_options: dict[str, Any] | None = None) -> None:
    os.environ.setdefault("MUJOCO_GL", "egl")
    _WORKER.clear()
    _WORKER["policy"] = Policy.load(policy) if isinstance(policy, (str, Path)) else policy
    _WORKER["policies"] = {}
    _WORKER["methods"] = dict(methods)
    _WORKER["envs"] = {}
    _WORKER["video_dir"] = video_dir
    _WORKER["video_options"] = dict(video_options or {})


def make_env(world: str, m: Method | str, policy: Any = None, track_clearance: bool = True):
    """The benchmark's environment of method ``m`` in ``world``: its decision rate, a fresh filter of
    it (at its ``filter_hz`` where it has one) and ground-truth clearance tracking (which
    doubles the cost of a policy-only episode; turn it off where ``min_clearance`` is not
    wanted). When the method uses the policy, the env takes the policy's ``env_options()`` (its
    observation and action variants) and a ``policy`` with ``check_env`` is checked against it."""
    from uavnav_mj.task.env import UavNavEnv

    m = method(m) if isinstance(m, str) else m
    options = policy.env_options() if policy is not None and m.uses_policy and hasattr(policy, "env_options") else {}
    if m.filter_hz is not None:
        options["filter_hz"] = m.filter_hz
    env = UavNavEnv(world, decision_hz=m.decision_hz, velocity_filter=m.make_filter(),
                    track_clearance=track_clearance, **options)
    if policy is not None and m.uses_policy and hasattr(policy, "check_env"):
        policy.check_env(env.config)
    return env


def _policy_for(m: Method) -> Any:
    """The policy that drives ``m`` in this worker: the shipped one it is bound to (:attr:`Method.policy`,
    loaded once), else the run's."""
    if m.policy is None:
        return _WORKER["policy"]
    cache = _WORKER["policies"]
    if m.policy not in cache:
        cache[m.policy] = Policy.load(m.policy)
    return cache[m.policy]


def _env_for(world: str, m: Method):
    key = (world, m.name)
    envs = _WORKER["envs"]
    if key not in envs:
        envs[key] = make_env(world, m, _policy_for(m))
    return envs[key]


def _run_task(job: tuple[str, str, int, bool]) -> dict[str, Any]:
    world, name, seed, record = job
    row: dict[str, Any] = {"world": world, "method": name, "seed": seed}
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


def summaries(rows: list[dict[str, Any]], policy: str | None = None,
              versions: dict[str, str] | None = None) -> list[dict[str, Any]]:
    """:func:`summarise` of every (world, method) group of ``rows``, in order of first appearance,
    each with ``versions`` and the policy that drove it added: ``policy``, or the shipped policy a
    registered method is bound to (:attr:`Method.policy`)."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["world"], r["method"]), []).append(r)
    bound = {n: method(n).policy for n in method_names()}
    return [{**summarise(g), "policy": bound.get(g[0]["method"]) or policy, "versions": versions}
            for g in groups.values()]


def _mean(values: list[float]) -> float | None:
    return float(np.mean(values)) if values else None


def _fmt(v, spec: str) -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def paper_figures(world: str, name: str) -> tuple | None:
    """The paper's figures for method ``name`` in ``world`` (``PAPER``), if it reports any: ours-zeroshot's
    rows stand beside those of the paper's method they bind (``ours-rl-1hz`` beside ``rl-1hz``)."""
    paper = PAPER.get(world, {})
    return paper.get(name.removeprefix("ours-") if name in OURS_METHODS else name)


def format_table(world: str, groups: list[dict[str, Any]]) -> str:
    width = max([19, *(len(g["method"]) + 1 for g in groups)])
    lines = [f"{world}  (ours | paper)",
             f"{'method':<{width}}{'succ':>6}{'coll':>6}{'oob':>5}{'t.o.':>6}{'err':>4}"
             f"{'succ 95% CI':>14}{'coll 95% CI':>14}"
             f"{'time s':>8}{'steps':>8}{'clear m':>8}{'infeas':>7} | {'succ':>5}{'coll':>5}{'oob':>5}{'t.o.':>5}"
             f"{'steps':>8}"]
    for g in groups:
        p = paper_figures(world, g["method"])
        ours = (f"{g['method']:<{width}}{g['success']:>6}{g['collision']:>6}{g['out_of_bounds']:>5}"
                f"{g['timeout']:>6}"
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
             backend: str | Backend | None = None) -> tuple[list[dict[str, Any]], bool]:
    """Run the tasks; returns (rows in task order, interrupted).

    ``policy``: a shipped name or path (:meth:`Policy.load`), a loaded :class:`Policy`, any callable
    ``obs -> action``, or ``None`` (only methods that ignore the policy then run). ``methods``: the
    :class:`Method` of any task's method that is not registered (a user filter,
    :func:`filter_method`). ``done``: rows of tasks that already finished (a resumed run): they are
    not run again and come back in their place. ``on_row(row)`` is called here with each new row as
    it finishes. ``backend``: ``None`` or ``"local"`` (this process with one worker, else a pool
    of ``workers`` processes), ``"ray"`` (Ray tasks on a local Ray instance of ``workers`` CPUs,
    :func:`make_backend`) or a :class:`Backend`; the rows do not depend on it.

    With ``video_dir``, the first ``video_episodes`` episodes of each (world, method) are filmed
    into ``video_dir`` as ``{world}-{method}-seed{seed}.mp4`` (their rows gain ``"video"``);
    ``video_options`` are keyword arguments of :class:`uavnav_mj.eval.video.EpisodeRecorder` (camera,
    size, fps, ...). Filming only reads the simulation: every row is what it would be without it."""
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
    if isinstance(backend, str):
        backend = make_backend(backend, workers)
    # Recording runs in worker processes even with one worker: they import MuJoCo with the GL
    # backend chosen for them, whatever this process imported.
    processes = workers > 1 or video_dir is not None
    if backend is None and processes and jobs:
        _picklable(policy, f"policy {policy!r}")
        for m in table.values():
            _picklable(m, f"method {m.name!r} (its filter factory)")
    # The workers find the task by name: under ``python -m uavnav_mj.eval`` this module is
    # ``__main__``, whose functions Ray ships by value, each with globals of its own (the set-up
    # would then fill one _WORKER and the task read another).
    here = importlib.import_module("uavnav_mj.eval.runner") if __name__ == "__main__" else sys.modules[__name__]
    new, interrupted = run_pool(
        here._run_task, jobs, workers=workers, processes=processes, initializer=here._init_worker,
        initargs=(policy, table, video_dir, video_options), progress=progress,
        on_result=None if on_row is None else (lambda _, row: on_row(row)), backend=backend)
    finished = {(j[0], j[1], j[2]): row for j, row in zip(jobs, new) if row is not None}
    rows = []
    for task in tasks:
        row = done.get(task, finished.get(task))
        if row is not None:
            rows.append(row)
    return rows, interrupted


class BenchmarkResult(NamedTuple):
    rows: list[dict[str, Any]]
    """One per episode, in (world, method, seed) order (with the per-decision timings)."""
    summaries: list[dict[str, Any]]
    """One per (world, method): the JSON's ``results`` (:func:`summarise`)."""
    interrupted: bool


def benchmark(policy: Any = None, filter: Any = None, worlds: Sequence[str] | None = None, episodes: int = 100,
              seed: int = DEFAULT_SEED, workers: int = 1, *, filter_name: str | None = None,
              decision_hz: float = 10.0, progress: bool = False) -> BenchmarkResult:
    """The benchmark from Python: ``episodes`` seeded episodes (seeds ``seed``, ``seed + 1``, ...) of
    every world and filter. Returns ``(rows, summaries, interrupted)``.

    * ``policy``: any callable ``obs (18,) -> action (2,)`` in [-1, 1] (29 entries for ``metric-motion``), a
      :class:`Policy`, a shipped policy's name, a policy directory or an SB3 TD3 / SAC ``.zip`` (``None``: the main
      shipped policy).
    * ``filter``: a method name (``uavnav_mj.policies.methods.method_names()``), a factory ``factory() ->
      VelocityFilter`` (its rows are named ``filter_name`` or ``user:<module>:<factory>`` and it runs at
      ``decision_hz``), or a list of these (``None``: the default methods).
    * ``worlds``: names or Gymnasium ids (``None``: both dense worlds).
    * ``workers > 1`` runs episodes in spawned processes: the policy and factories must then be
      picklable (module-level, not lambdas). Results do not depend on ``workers``.

    Example (in a notebook)::

        import numpy as np
        from uavnav_mj.eval.runner import benchmark

        def straight_ahead(obs):
            return np.array([1.0, 0.0])

        res = benchmark(policy=straight_ahead, filter="lidar-cbf", worlds=["DenseStatic"], episodes=5)
        print(res.summaries[0]["success"], [r["outcome"] for r in res.rows])
    """
    if not isinstance(episodes, int) or episodes < 1:
        raise ValueError(f"episodes={episodes!r} must be an integer >= 1")
    if not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers={workers!r} must be an integer >= 1")
    worlds = [world_name(w) for w in (DENSE_WORLDS if worlds is None else ([worlds] if isinstance(worlds, str)
                                                                          else worlds))]
    policy = _load_policy(DEFAULT_POLICY if policy is None else policy)
    if not callable(policy):
        raise ValueError(f"policy={policy!r} is not callable; expected obs -> action, a Policy or a path")
    items = [n for n in DEFAULT_METHODS if method(n).policy is None] if filter is None else (
        list(filter) if isinstance(filter, (list, tuple)) else [filter])
    names, extra = [], {}
    for item in items:
        if isinstance(item, str) and (item in method_names() or ":" not in item):
            names.append(method(item).name)
        else:
            m = filter_method(item, filter_name if len(items) == 1 else None, decision_hz)
            extra[m.name] = m
            names.append(m.name)
    tasks = plan(worlds, names, episodes, episodes, seed)
    rows, interrupted = evaluate(tasks, policy, workers, progress=progress, methods=extra)
    name = policy.name if isinstance(policy, Policy) else getattr(policy, "__qualname__", type(policy).__name__)
    return BenchmarkResult(rows, summaries(rows, name, software_versions()), interrupted)


# ---------------------------------------------------------------------------------- files
def write_json(path: Path, rows: list[dict[str, Any]], meta: dict[str, Any]) -> dict[str, Any]:
    results = summaries(rows, meta["policy"], meta["versions"])
    episodes = [{k: v for k, v in r.items() if k not in TIMING_KEYS} for r in rows]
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


def stream_path(json_path: Path | str) -> Path:
    """Where the rows of the run writing ``json_path`` are streamed: ``<json_path>.episodes.jsonl``."""
    return Path(str(json_path) + STREAM_SUFFIX)


class EpisodeStream:
    """The finished rows of a run, one JSON line each, flushed as each arrives: a header line
    ``{"plan": ...}`` and then the rows. Opening it writes the header and ``rows`` (the rows kept
    from before, on a resume) to a fresh file that replaces any old one."""

    def __init__(self, path: Path, plan: dict[str, Any], rows: Iterable[dict[str, Any]] = ()) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(self.path.name + ".tmp")
        with tmp.open("w") as f:
            f.write(json.dumps({"plan": plan}, default=_json_default) + "\n")
            for row in rows:
                f.write(json.dumps(row, default=_json_default) + "\n")
        tmp.replace(self.path)
        self._file = self.path.open("a")

    def write(self, row: dict[str, Any]) -> None:
        self._file.write(json.dumps(row, default=_json_default) + "\n")
        self._file.flush()

    def close(self) -> None:
        self._file.close()


def read_stream(path: Path) -> tuple[dict[str, Any] | None, list[dict[str, Any]], int]:
    """(plan, rows, lines skipped) of a stream; a line cut short by a kill is skipped."""
    plan_doc, rows, skipped = None, [], 0
    with Path(path).open() as f:
        for k, line in enumerate(f):
            try:
                item = json.loads(line)
            except ValueError:
                skipped += 1
                continue
            if k == 0 and isinstance(item, dict) and "plan" in item:
                plan_doc = item["plan"]
            elif isinstance(item, dict) and {"world", "method", "seed", "outcome"} <= item.keys():
                rows.append(item)
            else:
                skipped += 1
    return plan_doc, rows, skipped


def previous_run(json_path: Path) -> tuple[dict[str, Any] | None, dict[Task, dict[str, Any]], str]:
    """What an earlier run writing ``json_path`` left: (its plan, its finished rows by task, a note
    on where they came from). Rows of the stream win over the JSON's (they keep their timings).
    Raises ``ValueError`` in one line for a JSON that cannot be read."""
    plan_doc, rows, notes = None, {}, []
    if json_path.is_file():
        try:
            doc = json.loads(json_path.read_text())
            plan_doc = doc["meta"]["plan"]
            episodes = doc["episodes"]
        except (ValueError, KeyError, TypeError) as exc:
            raise ValueError(f"{json_path} is not a benchmark JSON with meta.plan and episodes "
                             f"({type(exc).__name__}: {exc})") from None
        rows.update({(r["world"], r["method"], r["seed"]): r for r in episodes})
        notes.append(f"{len(episodes)} rows in {json_path}")
    stream = stream_path(json_path)
    if stream.is_file():
        s_plan, s_rows, skipped = read_stream(stream)
        plan_doc = s_plan if s_plan is not None else plan_doc
        rows.update({(r["world"], r["method"], r["seed"]): r for r in s_rows})
        notes.append(f"{len(s_rows)} rows in {stream}" + (f" ({skipped} unreadable lines skipped)" if skipped else ""))
    return plan_doc, rows, "; ".join(notes)


def _stream_rows(path: Path, tasks: list[Task]) -> dict[int, dict[str, Any]]:
    """The stream's rows of ``tasks`` by task index."""
    order = {t: i for i, t in enumerate(tasks)}
    _, rows, _ = read_stream(path)
    return {order[key]: r for r in rows if (key := (r["world"], r["method"], r["seed"])) in order}


def plan_differences(before: Mapping[str, Any], now: Mapping[str, Any]) -> list[str]:
    """What differs between two plans, one ``key: before vs now`` string each."""
    return [f"{k} {before.get(k)!r} there, {now.get(k)!r} here" for k in dict.fromkeys([*before, *now])
            if before.get(k) != now.get(k)]


def policy_digest(policy: Any) -> str | None:
    """:meth:`Policy.digest` (an ensemble's: of its members'), ``None`` for another callable."""
    return policy.digest() if isinstance(policy, Policy) else None


# ---------------------------------------------------------------------------------- CLI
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


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m uavnav_mj.eval", description=__doc__.split("\n\n")[0])
    p.add_argument("--world", action="append", type=_world_arg, metavar="WORLD",
                   help=f"repeatable; a name ({', '.join(WORLDS)}) or its Gymnasium id, e.g. "
                   "uavnav_mj/DenseStatic-v0 (default: Train and both dense worlds)")
    p.add_argument("--method", action="append", type=_method_arg, metavar="METHOD",
                   help=f"repeatable, one of {', '.join(method_names())} (default: all but lidar-cbf-v1; rl-1hz "
                   "in Train; none with --filter)")
    p.add_argument("--filter", action="append", metavar="MODULE:FACTORY",
                   help="repeatable; benchmark FACTORY() of MODULE (any VelocityFilter, see uavnav_mj.task.filters) on "
                   "the policy's v_des at 10 Hz, as the method user:MODULE:FACTORY")
    p.add_argument("--filter-name", action="append", metavar="NAME",
                   help="repeatable; the method name of the n-th --filter in the results")
    p.add_argument("--episodes", type=int, default=100, help="episodes per world and method (default 100)")
    p.add_argument("--train-episodes", type=int, default=None, help="episodes of the default Train test "
                   "(default: --episodes)")
    p.add_argument("--seed", type=int, default=DEFAULT_SEED, help=f"seed of episode 0 (default {DEFAULT_SEED})")
    p.add_argument("--policy", default=DEFAULT_POLICY,
                   help="shipped policy name, a policy directory, or a Stable-Baselines3 TD3 / SAC model .zip")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                   help="worker processes (with --backend ray: the CPUs of the local Ray instance; default: all cores)")
    p.add_argument("--backend", choices=BACKENDS, default="local",
                   help="local: --workers processes on this machine (default); ray: one Ray task per episode, one "
                   f"CPU each, on a local Ray instance or the cluster at --ray-address (needs {RAY_EXTRA})")
    p.add_argument("--ray-address", default=None, metavar="ADDR",
                   help="with --backend ray: the running cluster to use, e.g. 127.0.0.1:6379 (auto: the one that "
                   "`ray start --head` runs on this machine); default: a new local instance, stopped at the end")
    p.add_argument("--json", type=Path, default=Path("results/benchmark.json"),
                   help=f"the results (default results/benchmark.json); finished rows stream to JSON{STREAM_SUFFIX}")
    p.add_argument("--resume", action="store_true",
                   help="run only the tasks the stream (or the JSON) of an earlier run of the same plan lacks")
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
    if args.ray_address is not None and args.backend != "ray":
        p.error("--ray-address needs --backend ray")
    if args.video is not None and args.ray_address is not None:
        p.error("--video writes its files on the machine that runs each episode: use it without --ray-address")
    try:
        backend = make_backend(args.backend, args.workers, args.ray_address)
    except (ValueError, ModuleNotFoundError) as exc:
        p.error(f"--backend {args.backend}: {exc}")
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
    user_methods: dict[str, Method] = {}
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
    if backend is not None and len(done) < len(tasks):
        try:
            backend.start()  # a cluster that cannot be reached, or runs other versions, fails now, in one line
        except RuntimeError as exc:
            p.error(f"--backend {args.backend}: {exc}")
    try:
        stream = EpisodeStream(stream_file, plan_doc, (done[t] for t in tasks if t in done))
    except OSError as exc:
        if backend is not None:
            backend.stop()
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
                                         on_row=stream.write, backend=backend)
        except KeyboardInterrupt:  # before or after the episodes ran: what finished is in the stream
            rows, interrupted = [r for _, r in sorted(_stream_rows(stream_file, tasks).items())], True
        got["raise"] = False
        stream.close()
        meta = {
            "command": " ".join(["python -m uavnav_mj.eval", *(argv if argv is not None else sys.argv[1:])]),
            "policy": policy.name,
            "policy_trained": {k: policy.metadata.get(k) for k in ("num_timesteps", "git_commit")},
            "seed": args.seed, "episodes": args.episodes, "workers": args.workers,
            "backend": backend.describe() if backend is not None else (
                ProcessBackend(args.workers) if args.workers > 1 or args.video else InlineBackend()).describe(),
            "wall_time_s": round(time.time() - started, 1),
            "interrupted": interrupted, "tasks_planned": len(tasks), "tasks_done": len(rows),
            "tasks_resumed": len(done), "plan": plan_doc, "stream": str(stream_file),
            "video": None if args.video is None else {"dir": str(args.video), "episodes": args.video_episodes,
                                                      **video_options, "backend": os.environ["MUJOCO_GL"]},
            "versions": software_versions(), "git_commit": provenance.git_commit(), **provenance.machine(),
            "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        }
        doc = write_json(args.json, rows, meta)
    finally:
        got["raise"] = False
        if backend is not None:
            backend.stop()  # with the handler still in place: a SIGTERM now is only recorded
        if handler:
            signal.signal(signal.SIGTERM, previous)
    by_world: dict[str, list[dict[str, Any]]] = {}
    for g in doc["results"]:
        by_world.setdefault(g["world"], []).append(g)
    for world, groups in by_world.items():
        print(format_table(world, groups))
        print()
    info = meta["backend"]
    where = (f"{args.workers} workers" if backend is None
             else f"Ray tasks ({info.get('cpus')} CPUs on {len(info.get('nodes') or [])} nodes)")
    print(f"{len(rows)}/{len(tasks)} episodes in {meta['wall_time_s']} s with {where} -> {args.json}"
          + (f" (resumed: {len(done)} from before)" if done else "")
          + ("  (INTERRUPTED: partial results; --resume runs the rest)" if interrupted else ""))
    if got["signal"] == signal.SIGTERM:
        return 128 + signal.SIGTERM
    return 130 if interrupted else 0


if __name__ == "__main__":
    sys.exit(main())
