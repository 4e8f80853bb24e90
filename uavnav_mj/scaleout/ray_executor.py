"""Ray as an executor of :func:`uavnav_mj.scaleout.executors.run_pool`: ``python -m uavnav_mj.eval --executor ray``.

Every item (a benchmark episode, a sweep's trial) is one Ray task of one CPU. The tasks run on a
local Ray instance started for the run (bound to 127.0.0.1, stopped at the end) or on a running
cluster (``address``, e.g. ``ray start --head`` on one machine and ``ray start --address`` on the
others). Each worker process is set up once per run by the run's ``initializer(*initargs)`` (for
the benchmark: the policy and the methods, shipped once through Ray's object store), as in a
process pool, so results do not depend on where an episode ran.

A worker process or a node that dies mid-run has its tasks retried by Ray (``max_retries``, for
system failures only: an exception inside an episode is an error row, never retried). The results
are collected by item index and :func:`uavnav_mj.scaleout.executors.run_pool` keeps the first result of each
index, so a retried task is neither lost nor counted twice. On a cluster, every node's software
versions (and a digest of this package's source) are checked against the driver's before anything
runs: a node that would compute other numbers is a one-line error.

Ray is imported only here, and only when a run starts: without it installed, the rest of the
package works, and asking for this executor is a one-line error naming the ``ray`` extra.
"""

from __future__ import annotations

import hashlib
import logging
import os
import signal
import sys
import threading
import uuid
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

from uavnav_mj.core import provenance

log = logging.getLogger(__name__)

RAY_EXTRA = "pip install 'uavnav_mj[ray]'"
LOOPBACK_ENV = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"
"""Set to ``0`` before Ray is imported for a local instance: Ray then takes 127.0.0.1 as this
node's address and binds every component to it (not to the machine's network interface)."""
LOCAL_OBJECT_STORE_BYTES = 128 * 2**20
"""Object store of a local instance: the benchmark ships a policy and rows, never large arrays."""
DEFAULT_MAX_RETRIES = 3
PROBE_TIMEOUT_S = 300.0
VERSIONED = ("proxsuite", "daqp", "numba", "dm-control")
"""Checked on every node beside ``provenance.CORE``: the packages an episode's numbers depend on."""


class RayExecutorError(RuntimeError):
    """The cluster cannot be used: not reachable, no CPUs, or nodes with other software versions."""


def require_ray():
    """The ``ray`` module; ``ModuleNotFoundError`` naming the ``ray`` extra when it is missing."""
    try:
        import ray
    except ImportError as exc:
        raise ModuleNotFoundError(f"the Ray executor needs ray, which is not installed ({exc}); install the ray "
                                  f"extra: {RAY_EXTRA}", name="ray") from None
    return ray


class _Loopback:
    """While in force, Ray takes 127.0.0.1 as this machine's address (:data:`LOOPBACK_ENV` = 0, in
    the environment that the instance's processes inherit, and in Ray's constant read from it on
    import, in case Ray was imported before); :meth:`restore` undoes both, so that this process can
    still connect to a cluster on other machines later."""

    def __init__(self, env_before: str | None) -> None:
        self.env = env_before
        os.environ[LOOPBACK_ENV] = "0"
        from ray._private import ray_constants

        self.constant = ray_constants.ENABLE_RAY_CLUSTER
        ray_constants.ENABLE_RAY_CLUSTER = False  # services.get_node_ip_address reads it at each call

    def restore(self) -> None:
        from ray._private import ray_constants

        ray_constants.ENABLE_RAY_CLUSTER = self.constant
        _set_env(LOOPBACK_ENV, self.env)


def _set_env(name: str, value: str | None) -> None:
    if value is None:
        os.environ.pop(name, None)
    else:
        os.environ[name] = value


def source_digest() -> str:
    """sha256 of this package's Python sources: equal on two machines that run the same code."""
    h = hashlib.sha256()
    for path in sorted(Path(__file__).resolve().parent.glob("*.py")):
        h.update(path.name.encode() + b"\0" + path.read_bytes())
    return h.hexdigest()


def node_versions() -> dict[str, str]:
    """What an episode's numbers depend on, on this machine: Python, the core packages, the solvers
    and the package's source digest."""
    return {**provenance.software_versions(*VERSIONED), "uavnav_mj_source": source_digest()}


def version_differences(driver: dict[str, str], node: dict[str, str]) -> list[str]:
    """``key: driver vs node`` for every entry that differs."""
    return [f"{k} {driver.get(k)} here, {node.get(k)} there" for k in dict.fromkeys([*driver, *node])
            if driver.get(k) != node.get(k)]


# ---------------------------------------------------------------------------------- in the workers
_STATE: dict[str, Any] = {"token": None}


def _call(fn: Callable[[Any], Any], item: Any, token: str, setup: tuple) -> tuple[str, Any]:
    """One item in a Ray worker: the run's set-up ``(initializer, initargs)`` first, if this process
    has not had it yet (it is shipped once, through the object store), then ``fn(item)``. Returns
    (node id, result)."""
    import ray

    if _STATE["token"] != token:
        initializer, initargs = setup
        if initializer is not None:
            initializer(*initargs)
        _STATE["token"] = token
    return ray.get_runtime_context().get_node_id(), fn(item)


def _probe() -> tuple[str, dict[str, str]]:
    import ray

    return ray.get_runtime_context().get_node_id(), node_versions()


# ---------------------------------------------------------------------------------- the executor
class RayExecutor:
    """:class:`uavnav_mj.scaleout.executors.Executor` on Ray: one task of ``task_cpus`` CPUs per item.

    ``address=None`` starts a local instance of ``num_cpus`` CPUs (default: the machine's) on
    127.0.0.1 at :meth:`start` and stops it at :meth:`stop`; an address (``"auto"``,
    ``"127.0.0.1:6379"``, ``"ray://..."``) connects to that cluster and only disconnects at the end.
    When this process is already connected to Ray (``ray.init`` in a notebook), that connection is
    used and left open. :meth:`run` starts and stops by itself when :meth:`start` was not called."""

    name = "ray"

    def __init__(self, address: str | None = None, num_cpus: int | None = None, *,
                 max_retries: int = DEFAULT_MAX_RETRIES, task_cpus: float = 1.0,
                 check_versions: bool | None = None) -> None:
        if num_cpus is not None and (not isinstance(num_cpus, int) or num_cpus < 1):
            raise ValueError(f"num_cpus={num_cpus!r} must be an integer >= 1")
        if not isinstance(max_retries, int) or max_retries < 0:
            raise ValueError(f"max_retries={max_retries!r} must be an integer >= 0")
        if not task_cpus > 0:
            raise ValueError(f"task_cpus={task_cpus!r} must be > 0")
        self.address, self.num_cpus, self.max_retries, self.task_cpus = address, num_cpus, max_retries, task_cpus
        self.check_versions = check_versions
        self._ray: Any = None
        self._owns_connection = False
        self._local = False
        self._loopback: _Loopback | None = None
        self.nodes: list[dict[str, Any]] = []
        self.tasks_per_node: Counter[str] = Counter()

    # -- connection
    @property
    def started(self) -> bool:
        return self._ray is not None

    def start(self) -> None:
        """Start the local instance or connect to the cluster, and check its nodes. Raises
        :class:`RayExecutorError` in one line when that fails."""
        if self._ray is not None:
            return
        if (self.address is None or is_loopback(self.address)) and not _initialized():
            env_before = os.environ.get(LOOPBACK_ENV)
            os.environ[LOOPBACK_ENV] = "0"  # before Ray's first import, which reads it
            try:
                ray = require_ray()
            except ModuleNotFoundError:
                _set_env(LOOPBACK_ENV, env_before)
                raise
            self._loopback = _Loopback(env_before)
        else:
            ray = require_ray()
        if ray.is_initialized():
            self._ray, self._owns_connection = ray, False
        else:
            main_thread = threading.current_thread() is threading.main_thread()
            previous = signal.getsignal(signal.SIGTERM) if main_thread else None
            kwargs: dict[str, Any] = {"include_dashboard": False, "logging_level": logging.WARNING,
                                      "configure_logging": False}
            try:
                if self.address is None:
                    self._local = True
                    ray.init(address="local", num_cpus=self.num_cpus or os.cpu_count() or 1,
                             object_store_memory=LOCAL_OBJECT_STORE_BYTES, _node_ip_address="127.0.0.1", **kwargs)
                else:
                    kwargs.pop("include_dashboard")
                    ray.init(address=self.address, **kwargs)
            except Exception as exc:
                self._restore_loopback()
                where = "a local Ray instance" if self.address is None else f"the Ray cluster at {self.address}"
                hint = ""
                if self.address is not None and isinstance(exc, ConnectionError) and os.environ.get(
                        "RAY_AUTH_MODE") != "token":
                    hint = (" (a cluster that `ray start` started authenticates with a token: export "
                            "RAY_AUTH_MODE=token, with the cluster's token in ~/.ray/auth_token)")
                raise RayExecutorError(f"cannot start {where}: {type(exc).__name__}: {_first_line(exc)}{hint}") \
                    from None
            finally:
                if main_thread and previous is not None:
                    signal.signal(signal.SIGTERM, previous)  # ray.init puts its own (sys.exit) in place
            self._ray, self._owns_connection = ray, True
        try:
            self._check_cluster()
        except BaseException:
            self.stop()
            raise

    def stop(self) -> None:
        """Stop the local instance, or disconnect; a connection made by someone else stays open."""
        ray, self._ray = self._ray, None
        if ray is not None and self._owns_connection:
            ray.shutdown()
        self._owns_connection = False
        self._restore_loopback()

    def _restore_loopback(self) -> None:
        if self._loopback is not None:
            self._loopback.restore()
            self._loopback = None

    def _check_cluster(self) -> None:
        ray = self._ray
        alive = [n for n in ray.nodes() if n.get("Alive")]
        self.nodes = [{"node_id": n["NodeID"], "address": n["NodeManagerAddress"],
                       "cpus": float(n.get("Resources", {}).get("CPU", 0.0))} for n in alive]
        cpus = sum(n["cpus"] for n in self.nodes)
        if cpus < self.task_cpus:
            raise RayExecutorError(f"the Ray cluster has {cpus:g} CPUs; each task needs {self.task_cpus:g}")
        check = self.check_versions if self.check_versions is not None else not self._local
        if not check:
            return
        from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

        probe = ray.remote(_probe)
        refs = {n["node_id"]: probe.options(
                    num_cpus=0, max_retries=self.max_retries,
                    scheduling_strategy=NodeAffinitySchedulingStrategy(n["node_id"], soft=False)).remote()
                for n in self.nodes if n["cpus"] > 0}
        answers = []
        for node_id, ref in refs.items():
            try:
                answers.append(ray.get(ref, timeout=PROBE_TIMEOUT_S))
            except Exception as exc:
                # a node listed alive a moment ago may have died since (the GCS marks a dead node
                # only after its health checks fail): it runs nothing, so it is dropped, not fatal
                gone = isinstance(exc, ray.exceptions.TaskUnschedulableError)  # "node doesn't exist any more"
                if gone or not any(n["NodeID"] == node_id and n.get("Alive") for n in ray.nodes()):
                    self.nodes = [n for n in self.nodes if n["node_id"] != node_id]
                    continue
                raise RayExecutorError(f"checking the nodes' versions failed: {type(exc).__name__}: "
                                      f"{_first_line(exc)}") from None
        mine = node_versions()
        address = {n["node_id"]: n["address"] for n in self.nodes}
        for node_id, versions in answers:
            diffs = version_differences(mine, versions)
            if diffs:
                raise RayExecutorError(f"node {address.get(node_id, node_id)} ({node_id[:8]}) runs other software: "
                                      f"{'; '.join(diffs)}; install the same versions (and this commit) on every node")

    # -- the run
    def run(self, fn, items, initializer, initargs, finish) -> None:
        opened = not self.started
        self.start()
        ray = self._ray
        pending: list[Any] = []
        try:
            remote = ray.remote(_call).options(num_cpus=self.task_cpus, max_retries=self.max_retries,
                                               retry_exceptions=False)
            token = uuid.uuid4().hex
            setup = ray.put((initializer, initargs))
            index = {}
            for i, item in enumerate(items):
                index[remote.remote(fn, item, token, setup)] = i
            pending = list(index)

            def deliver(ref) -> None:
                node, result = ray.get(ref)  # a task that failed past its retries raises here
                self.tasks_per_node[node] += 1
                finish(index[ref], result)

            try:
                while pending:
                    ready, pending = ray.wait(pending, num_returns=1)
                    more, pending = ray.wait(pending, num_returns=len(pending), timeout=0) if pending else ([], [])
                    for ref in [*ready, *more]:
                        deliver(ref)
            except BaseException:
                if pending:  # finished while we were stopping: keep them
                    ready, pending = ray.wait(pending, num_returns=len(pending), timeout=0)
                    for ref in ready:
                        try:
                            deliver(ref)
                        except Exception:  # a failed task: nothing to keep
                            pass
                raise
        finally:
            for ref in pending:
                try:
                    ray.cancel(ref, force=True)
                except Exception as exc:  # already finished or its worker gone
                    log.debug("cancel: %s", exc)
            if opened:
                self.stop()

    def describe(self) -> dict[str, Any]:
        from importlib.metadata import PackageNotFoundError, version

        try:
            ray_version: str | None = version("ray")
        except PackageNotFoundError:
            ray_version = None
        return {"name": "ray", "address": self.address or "local", "ray": ray_version,
                "cpus": sum(n["cpus"] for n in self.nodes) or None, "task_cpus": self.task_cpus,
                "max_retries": self.max_retries, "nodes": self.nodes,
                "tasks_per_node": dict(self.tasks_per_node)}


def is_loopback(address: str) -> bool:
    """Whether a Ray address (``host:port``, ``ray://host:port``) names this machine's loopback. Ray
    itself replaces such a host by the machine's network address unless the loopback setting is in
    force (``ray._private.services.resolve_ip_for_localhost``), so a cluster started on 127.0.0.1
    is connected to with it."""
    import ipaddress

    host = address.split("://", 1)[-1].rsplit(":", 1)[0].strip("[]")
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _initialized() -> bool:
    ray = sys.modules.get("ray")
    return bool(ray is not None and getattr(ray, "is_initialized", lambda: False)())


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__
