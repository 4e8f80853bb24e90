"""The benchmark: ``python -m uavnav_mj.eval`` (or ``uavnav-eval``) and :func:`benchmark` from Python.

The episode runner and the paper's tables (``runner``), stress conditions for the filters
(``stress``) and headless episode videos (``video``)."""

from uavnav_mj.eval.runner import (
    DEFAULT_SEED,
    DENSE_WORLDS,
    PAPER,
    BenchmarkResult,
    benchmark,
    evaluate,
    filter_method,
    main,
    summaries,
    summarise,
)

__all__ = ["DEFAULT_SEED", "DENSE_WORLDS", "PAPER", "BenchmarkResult", "benchmark", "evaluate", "filter_method",
           "main", "summaries", "summarise"]
