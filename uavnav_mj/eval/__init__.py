"""The benchmark: ``python -m uavnav_mj.eval`` (or ``uavnav-eval``) and :func:`benchmark` from Python.

=============  ===================================================================================
``api``        :func:`benchmark`: any policy and filter, from Python
``cli``        the command line: the paper's tables, JSON, resume, video
``episodes``   the plan of (world, method, seed) tasks and :func:`evaluate`, which runs them
``plugins``    a user's filter factory as a method (``--filter module:factory``)
``tables``     summary rows with Wilson intervals, the paper's figures beside ours
``results``    the JSON, the stream of finished episodes, what a resumed run reads back
``reports``    the report scripts' helpers: paired mission-time ratios, the paper's Tables I-II
``stress``     attackers, sensing faults and faster cylinders for the filters
``video``      headless episode videos
=============  ===================================================================================
"""

from uavnav_mj.eval.api import BenchmarkResult, benchmark
from uavnav_mj.eval.cli import main
from uavnav_mj.eval.episodes import DEFAULT_SEED, DENSE_WORLDS, Task, evaluate, make_env, plan
from uavnav_mj.eval.plugins import filter_method
from uavnav_mj.eval.results import TIMING_KEYS, EpisodeStream, policy_digest, read_stream, write_json
from uavnav_mj.eval.tables import PAPER, format_table, paper_figures, software_versions, summaries, summarise

__all__ = ["DEFAULT_SEED", "DENSE_WORLDS", "PAPER", "TIMING_KEYS", "BenchmarkResult", "EpisodeStream", "Task",
           "benchmark", "evaluate", "filter_method", "format_table", "main", "make_env", "paper_figures", "plan",
           "policy_digest", "read_stream", "software_versions", "summaries", "summarise", "write_json"]
