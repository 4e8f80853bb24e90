"""The benchmark from Python: :func:`benchmark` (also ``uavnav_mj.benchmark``)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

from uavnav_mj.eval.episodes import DEFAULT_SEED, DENSE_WORLDS, _load_policy, evaluate, plan
from uavnav_mj.eval.plugins import filter_method
from uavnav_mj.eval.tables import software_versions, summaries
from uavnav_mj.policies.methods import DEFAULT_METHODS, method, method_names
from uavnav_mj.policies.policy import DEFAULT_POLICY, Policy
from uavnav_mj.worlds.catalog import world_name


class BenchmarkResult(NamedTuple):
    rows: list[dict[str, Any]]
    """One per episode, in (world, method, seed) order (with the per-decision timings)."""
    summaries: list[dict[str, Any]]
    """One per (world, method): the JSON's ``results`` (:func:`summarise`)."""
    interrupted: bool


def benchmark(policy: Any = None, filter: Any = None, worlds: Sequence[str] | None = None, episodes: int = 100,
              seed: int = DEFAULT_SEED, workers: int = 1, *, filter_name: str | None = None,
              decision_hz: float = 10.0, progress: bool = False,
              conditions: dict[str, Any] | None = None) -> BenchmarkResult:
    """The benchmark from Python: ``episodes`` seeded episodes (seeds ``seed``, ``seed + 1``, ...) of
    every world and filter. Returns ``(rows, summaries, interrupted)``.

    * ``policy``: any callable ``obs (18,) -> action (2,)`` in [-1, 1] (29 entries for ``metric-motion``), a
      :class:`Policy`, a shipped policy's name, a policy directory or an SB3 TD3 / SAC ``.zip`` (``None``: the main
      shipped policy).
    * ``filter``: a method name (``uavnav_mj.policies.methods.method_names()``), a factory ``factory() ->
      VelocityFilter`` (its rows are named ``filter_name`` or ``user:<module>:<factory>`` and it runs at
      ``decision_hz``), or a list of these (``None``: the default methods).
    * ``worlds``: names or Gymnasium ids (``None``: both dense worlds).
    * ``conditions``: sensing faults and the cylinders' top speed for every episode, e.g.
      ``{"range_noise": 0.03, "range_dropout": 0.1, "sensing_latency": 1, "obstacle_speed_max": 3.0}``
      (``uavnav_mj.eval.episodes.CONDITIONS``; units in ``uavnav_mj.core.config.EnvConfig``).
    * ``workers > 1`` runs episodes in spawned processes: the policy and factories must then be
      picklable (module-level, not lambdas). Results do not depend on ``workers``.

    Example (in a notebook)::

        import numpy as np
        from uavnav_mj import benchmark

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
    rows, interrupted = evaluate(tasks, policy, workers, progress=progress, methods=extra, conditions=conditions)
    name = policy.name if isinstance(policy, Policy) else getattr(policy, "__qualname__", type(policy).__name__)
    return BenchmarkResult(rows, summaries(rows, name, software_versions()), interrupted)


__all__ = ["BenchmarkResult", "benchmark"]
