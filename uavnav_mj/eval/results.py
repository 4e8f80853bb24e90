"""The benchmark's files: the JSON of a run, the stream of finished episodes beside it
(``<json>.episodes.jsonl``, one line each, flushed as each finishes) and what a resumed run reads back."""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from uavnav_mj.eval.episodes import Task
from uavnav_mj.eval.tables import summaries
from uavnav_mj.policies.policy import Policy

STREAM_SUFFIX = ".episodes.jsonl"
"""The stream of finished rows beside the JSON: ``results/benchmark.json.episodes.jsonl``."""
TIMING_KEYS = ("qp_times_us", "filter_times_us")
"""Per-decision timings of a row: in the stream and the rows :func:`uavnav_mj.eval.evaluate` returns, not in the
JSON."""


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


ROW_KEYS = frozenset({"world", "method", "seed", "outcome"})
"""The keys every streamed episode row has (a line without them is skipped)."""


def read_stream(path: Path, keys: frozenset[str] = ROW_KEYS) -> tuple[dict[str, Any] | None, list[dict[str, Any]], int]:
    """(plan, rows, lines skipped) of a stream; a line cut short by a kill, or a row without all of
    ``keys``, is skipped."""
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
            elif isinstance(item, dict) and keys <= item.keys():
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


__all__ = ["STREAM_SUFFIX", "TIMING_KEYS", "EpisodeStream", "plan_differences", "policy_digest",
           "previous_run", "read_stream", "stream_path", "write_json"]
