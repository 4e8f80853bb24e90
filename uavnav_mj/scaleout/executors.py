"""Executors: where the items of a run (benchmark episodes, sweep trials) run.

:class:`InlineExecutor` runs them in this process, :class:`ProcessExecutor` in a pool of spawned
processes, and :class:`uavnav_mj.scaleout.ray_executor.RayExecutor` as Ray tasks on a local instance
or a cluster. :func:`run_pool` drives any of them: results come back by item index, so they never
depend on where an item ran, and a run that is interrupted keeps what finished.
"""

from __future__ import annotations

import logging
import signal
import sys
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from multiprocessing import get_context
from typing import Any, Protocol

log = logging.getLogger(__name__)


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


class Executor(Protocol):
    """Where :func:`run_pool` runs its items: this process (:class:`InlineExecutor`), a pool of
    spawned processes (:class:`ProcessExecutor`) or Ray tasks (``uavnav_mj.scaleout.ray_executor.RayExecutor``).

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


class InlineExecutor:
    """Every item in this process, in order."""

    name = "inline"

    def run(self, fn, items, initializer, initargs, finish) -> None:
        if initializer is not None:
            initializer(*initargs)
        for i, item in enumerate(items):
            finish(i, fn(item))

    def describe(self) -> dict[str, Any]:
        return {"name": "local", "processes": 0}


class ProcessExecutor:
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


EXECUTORS = ("local", "ray")
"""``--executor`` choices: this process or a process pool (default), or Ray tasks (the ``ray`` extra)."""
RAY_EXTRA = "pip install 'uavnav_mj[ray]'"


def make_executor(name: str, workers: int = 1, address: str | None = None) -> Executor | None:
    """The executor called ``name`` (:data:`EXECUTORS`): ``"local"`` gives ``None`` (:func:`run_pool`
    then picks this process or a process pool by ``workers``); ``"ray"`` a
    ``uavnav_mj.scaleout.ray_executor.RayExecutor`` on the cluster at ``address`` (``None``: a local Ray
    instance of ``workers`` CPUs, started on first use). Raises ``ValueError`` for another name and
    ``ModuleNotFoundError`` naming the ``ray`` extra when Ray is not installed, in one line."""
    if name == "local":
        if address is not None:
            raise ValueError(f"a Ray address ({address!r}) needs the ray executor")
        return None
    if name != "ray":
        raise ValueError(f"executor {name!r} is not one of {EXECUTORS}")
    from uavnav_mj.scaleout.ray_executor import RayExecutor, require_ray

    require_ray()
    return RayExecutor(address=address, num_cpus=workers)


def run_pool(fn: Callable[[Any], Any], items: Iterable[Any], *, workers: int = 1, processes: bool | None = None,
             initializer: Callable[..., None] | None = None, initargs: tuple = (), progress: bool = False,
             on_result: Callable[[int, Any], None] | None = None,
             executor: Executor | None = None) -> tuple[list[Any], bool]:
    """``fn(item)`` for every item: in this process, or in ``workers`` spawned processes (with
    ``processes``; default: when ``workers > 1``), each set up once by ``initializer(*initargs)``;
    or on ``executor`` (:class:`Executor`, e.g. Ray tasks), which then decides where.

    Returns ``(results, interrupted)``: the results in item order, ``None`` for an item that did not
    finish. ``on_result(index, result)`` runs here as each finishes (e.g. to stream it to disk),
    once per index: a result that an executor delivers again for an index (a retried task) is
    dropped. ``KeyboardInterrupt`` (Ctrl-C; in :func:`main` also SIGTERM) or a failure of the pool
    (a worker killed, past an executor's retries) stops the run: running items are abandoned (their
    workers terminated), the finished ones are kept, ``interrupted`` is true. ``fn``,
    ``initializer`` and ``initargs`` must be picklable to run in processes (module-level functions)."""
    items = list(items)
    results: list[Any] = [None] * len(items)
    got = [False] * len(items)
    interrupted = False
    if not items:
        return results, interrupted
    if executor is None:
        executor = ProcessExecutor(workers) if (workers > 1 if processes is None else processes) else InlineExecutor()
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
        executor.run(fn, items, initializer, initargs, finish)
    except KeyboardInterrupt:
        interrupted = True
    except Exception as exc:  # e.g. a worker process killed: keep what finished
        interrupted = True
        log.error("run stopped by %s: %s", type(exc).__name__, exc)
    finally:
        if bar is not None:
            bar.close()
    return results, interrupted


Backend = Executor
"""The name of :class:`Executor` before 1.0 (kept for code written against it)."""

__all__ = ["EXECUTORS", "RAY_EXTRA", "Executor", "InlineExecutor", "ProcessExecutor", "make_executor", "run_pool"]
