"""Result cards: one submission's results under one protocol version, checked against a JSON Schema
(``card.schema.json``, shipped with the package) when written and again when read.

    python -m uavnav_mj.eval --protocol v1 [--full] --card CARD.json --policy P [--filter MOD:FACTORY]
    python -m uavnav_mj.eval --protocol v1 --card CARD.json --method lidar-cbf

A card holds the protocol version, the submission's name and digest, the code's commit, the
package versions, the machine, and every metric with its interval per (world, condition). A card
from a dirty tree, or of a protocol this code does not know, is refused when written and when read.
Two cards of one submission from one commit, on one machine, differ only in ``created``,
``wall_time_s`` and the ``timing`` of each result (the filter's latency, a measurement of the
machine). A card is also checked against the protocol it names: its run size, seeds and cells.
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from uavnav_mj.core import provenance
from uavnav_mj.core.stats import bootstrap_ci, rate
from uavnav_mj.eval.episodes import evaluate, plan
from uavnav_mj.eval.plugins import filter_method, resolve_factory
from uavnav_mj.eval.protocol import Protocol, protocol
from uavnav_mj.eval.results import EpisodeStream, plan_differences, read_stream
from uavnav_mj.eval.tables import software_versions
from uavnav_mj.policies.methods import Method, method
from uavnav_mj.policies.policy import Policy

CARD_FORMAT = 1
POOLED = "all"
"""The ``world`` of the results that pool every world of the protocol (intervals from the pooled episodes)."""
OUTCOME_CODES = {"success": "S", "collision": "C", "out_of_bounds": "O", "timeout": "T", "error": "E"}
"""One letter per episode outcome in a result's ``outcomes``."""
VOLATILE = ("created", "wall_time_s")
"""Top-level fields that differ between two runs of one submission on one commit (and each result's ``timing``)."""


class CardError(ValueError):
    """A card that cannot be used: one line naming the file and the field."""


def schema() -> dict[str, Any]:
    """The JSON Schema of a card."""
    return json.loads(resources.files("uavnav_mj.eval").joinpath("card.schema.json").read_text())


def validate(card: Any, source: str = "card") -> dict[str, Any]:
    """``card`` if it satisfies the schema and names a known protocol; ``CardError`` naming
    ``source`` and the first offending field otherwise."""
    import jsonschema

    errors = sorted(jsonschema.Draft202012Validator(schema()).iter_errors(card), key=lambda e: list(e.absolute_path))
    if errors:
        e = errors[0]
        where = "/".join(str(p) for p in e.absolute_path) or "(top level)"
        raise CardError(f"{source}: field {where}: {e.message}")
    try:
        p = protocol(card["protocol"])
    except ValueError as exc:
        raise CardError(f"{source}: field protocol: {exc}") from None
    episodes = p.episodes(card["run"] == "full")
    if card.get("episodes_per_cell") != episodes or card.get("seeds") != [p.seed, p.seed + episodes - 1]:
        raise CardError(f"{source}: field episodes_per_cell/seeds: {card.get('episodes_per_cell')} episodes on seeds "
                        f"{card.get('seeds')}, but a {card['run']} run of {p.version} has {episodes} on "
                        f"{[p.seed, p.seed + episodes - 1]}")
    cells = {(r["world"], r["condition"]) for r in card["results"]}
    expected = {(w, c) for w in (*p.worlds, POOLED) for c in p.conditions}
    if cells != expected:
        raise CardError(f"{source}: field results: the cells {sorted(cells - expected)} are not {p.version}'s, "
                        f"and {sorted(expected - cells)} are missing")
    for r in card["results"]:
        if "outcomes" in r and not (len(r["outcomes"]) == len(r.get("mission_times", [])) == r["episodes"]):
            raise CardError(f"{source}: field results/outcomes: {r['world']} {r['condition']} holds "
                            f"{len(r['outcomes'])} outcomes for {r['episodes']} episodes")
    return card


# ---------------------------------------------------------------------------------- submissions
@dataclass(frozen=True)
class Submission:
    """What runs: a name, the benchmark method it runs as, the policy that drives it, and how it was given."""

    name: str
    method: Method
    policy: Any
    record: dict[str, Any]


def load_policy(spec: Any) -> Any:
    """A submission's policy: a callable, a shipped name, a folder, an SB3 ``.zip`` or ``module:attribute``."""
    if callable(spec):
        return spec
    text = str(spec)
    if ":" in text and not Path(text).exists():
        return resolve_factory(text)
    return Policy.load(text)


def submission(p: Protocol, *, policy: Any = None, filter: Any = None, method_name: str | None = None,
               name: str | None = None) -> Submission:
    """The submission of a registered method (``method_name``: it flies its own bound policy, or
    ``policy``), or of a policy with an optional filter factory, run at the protocol's decision rate."""
    from uavnav_mj.policies.policy import DEFAULT_POLICY

    if method_name is not None:
        if filter is not None:
            raise ValueError("a submission is a registered method or a filter factory, not both")
        m = method(method_name)
        filter_rate = m.filter_hz or m.decision_hz
        has_filter = m.make_filter() is not None
        if m.decision_hz not in p.policy_rates or (has_filter and filter_rate != p.decision_hz):
            raise ValueError(f"method {m.name!r} queries its policy at {m.decision_hz:g} Hz"
                             + (f" and filters at {filter_rate:g} Hz" if has_filter else "")
                             + f"; {p.version} queries a policy at {' or '.join(f'{r:g}' for r in p.policy_rates)} Hz "
                             f"and runs a filter at {p.decision_hz:g} Hz")
        pol = load_policy(m.policy or policy or DEFAULT_POLICY) if m.uses_policy else None
        label = name or m.name
        rec = {"name": label, "kind": "method", "method": m.name, "decision_hz": m.decision_hz,
               "policy": _policy_label(pol, m.policy or policy or DEFAULT_POLICY) if pol is not None else None,
               "policy_sha256": _digest(pol), "filter": None}
        return Submission(label, Method(label, m.decision_hz, m.uses_policy, m.factory, m.summary,
                                        filter_hz=m.filter_hz, safety=m.safety), pol, _with_digest(rec))
    if policy is None:
        raise ValueError("a submission needs a policy (or a registered method)")
    pol = load_policy(policy)
    if filter is None:
        label = name or _policy_label(pol, policy)
        m = Method(label, p.decision_hz, True, method("rl-10hz").factory, "the submitted policy alone")
        kind, filt = "policy", None
    else:
        m = filter_method(filter, name, p.decision_hz)
        label, kind, filt = m.name, "policy+filter", m.factory.label
    rec = {"name": label, "kind": kind, "method": None, "decision_hz": p.decision_hz,
           "policy": _policy_label(pol, policy),
           "policy_sha256": _digest(pol), "filter": filt}
    return Submission(label, m, pol, _with_digest(rec))


def _policy_label(pol: Any, spec: Any) -> str:
    if isinstance(pol, Policy):
        return pol.name
    return spec if isinstance(spec, str) else f"{getattr(pol, '__module__', '?')}:{getattr(pol, '__qualname__', '?')}"


def _digest(pol: Any) -> str | None:
    return pol.digest() if isinstance(pol, Policy) else None


def _with_digest(rec: dict[str, Any]) -> dict[str, Any]:
    """The submission's digest: sha256 of what identifies it (the policy's weights where known, its
    label otherwise, and the method or filter)."""
    key = json.dumps({k: rec.get(k) for k in ("kind", "method", "policy", "policy_sha256", "filter")}, sort_keys=True)
    return {**rec, "digest": hashlib.sha256(key.encode()).hexdigest()}


# ---------------------------------------------------------------------------------- metrics
def _mean(values: list[float], p: Protocol) -> dict[str, Any] | None:
    if not values:
        return None
    lo, hi = bootstrap_ci(values, np.mean, reps=p.bootstrap_resamples, seed=p.bootstrap_seed)
    return {"mean": round(float(np.mean(values)), 4), "ci95": [round(lo, 4), round(hi, 4)], "n": len(values)}


def cell_metrics(rows: list[dict[str, Any]], p: Protocol) -> tuple[dict[str, Any], dict[str, Any]]:
    """(metrics, timing) of one (world, condition)'s episode rows."""
    done = [r for r in rows if r["outcome"] != "error"]
    n = max(1, len(rows))  # an episode that errored counts as a failure: it never helps a submission's rates
    count = {k: sum(r["outcome"] == k for r in done) for k in ("success", "collision", "timeout", "out_of_bounds")}
    succ = [r for r in done if r["outcome"] == "success"]
    bound = [r["mission_time"] / (r["start_distance"] / p.v_max) for r in succ if r.get("start_distance", 0) > 0]
    inter = [r["intervention_mean"] for r in done if "intervention_mean" in r]
    clear = [r["min_clearance"] for r in done if r.get("min_clearance") is not None and np.isfinite(r["min_clearance"])]
    metrics = {**{k: rate(v, n) for k, v in count.items()}, "errors": len(rows) - len(done),
               "mission_time_s": _mean([r["mission_time"] for r in succ], p), "time_over_bound": _mean(bound, p),
               "min_clearance_m": round(float(min(clear)), 4) if clear else None,
               "intervention_mean": round(float(np.mean(inter)), 4) if inter else None}
    times = np.concatenate([np.asarray(r.get("filter_times_us", []), dtype=float) for r in done]) if done else []
    timing = {"filter_us_p50": round(float(np.percentile(times, 50)), 1) if len(times) else None,
              "filter_us_p99": round(float(np.percentile(times, 99)), 1) if len(times) else None}
    return metrics, timing


# ---------------------------------------------------------------------------------- running
def card_stream_path(card_path: Path | str) -> Path:
    """Where a protocol run writing ``card_path`` streams its finished episodes:
    ``<card_path>.episodes.jsonl`` (removed once the card is written)."""
    return Path(str(card_path) + ".episodes.jsonl")


def run_protocol(p: Protocol, sub: Submission, *, full: bool = False, workers: int = 1, executor: Any = None,
                 progress: bool = False, allow_dirty: bool = False, stream: Path | str | None = None,
                 resume: bool = False) -> dict[str, Any]:
    """Run ``sub`` under ``p`` and return its card (validated). A dirty tree is refused before anything
    runs (``allow_dirty``: for tests, the card then says ``dirty`` and reading it refuses it).

    ``stream``: a JSON-lines file every finished episode is appended to as it finishes (its first
    line the run's plan: protocol, run, submission and commit). With ``resume``, the episodes an
    earlier run of the same plan left there are kept and only the rest are run, so a full run
    killed after an hour loses at most the episodes in flight; a stream of another plan is refused.
    The card's ``wall_time_s`` then adds the earlier run's time up to its last finished episode."""
    commit = provenance.git_commit()
    dirty = bool(commit and commit.endswith("-dirty"))
    if dirty and not allow_dirty:
        raise CardError(f"the checkout is dirty ({commit}): a card records the code it came from; commit first")
    started = time.time()
    episodes = p.episodes(full)
    run_plan = {"protocol": p.version, "run": "full" if full else "quick", "submission": sub.record,
                "commit": commit}
    kept: dict[tuple, dict[str, Any]] = {}
    if stream is not None and resume and Path(stream).is_file():
        before, rows_before, _ = read_stream(Path(stream))
        diffs = plan_differences(before or {}, run_plan)
        if diffs:
            raise CardError(f"{stream}: field plan: the stream is from another run ({'; '.join(diffs)}); "
                            "remove it or drop --resume")
        kept = {(r.get("protocol_condition"), r["world"], r["method"], r["seed"]): r for r in rows_before}
    base = max((float(r.get("protocol_elapsed_s", 0.0)) for r in kept.values()), default=0.0)
    out = None if stream is None else EpisodeStream(Path(stream), run_plan, kept.values())

    def on_row(row: dict[str, Any], cond_name: str) -> None:
        row["protocol_condition"] = cond_name
        row["protocol_elapsed_s"] = round(base + time.time() - started, 1)
        if out is not None:
            out.write(row)

    results = []
    try:
        for cond_name, cond in p.conditions.items():
            tasks = plan(list(p.worlds), [sub.name], episodes, episodes, p.seed)
            done = {t: kept[(cond_name, *t)] for t in tasks if (cond_name, *t) in kept}
            rows, interrupted = evaluate(tasks, sub.policy, workers, methods={sub.name: sub.method},
                                         progress=progress, conditions=dict(cond), executor=executor, done=done,
                                         on_row=lambda row, c=cond_name: on_row(row, c))
            if interrupted:
                raise KeyboardInterrupt(f"the {cond_name} run was interrupted: no card is written for a partial run"
                                        + (f"; --resume runs the rest from {stream}" if stream is not None else ""))
            for world in (*p.worlds, POOLED):
                cell = [r for r in rows if world == POOLED or r["world"] == world]
                metrics, timing = cell_metrics(cell, p)
                entry = {"world": world, "condition": cond_name, "episodes": len(cell), "metrics": metrics,
                         "timing": timing}
                if world != POOLED:  # per seed, in seed order: what a paired comparison of two cards needs
                    cell = sorted(cell, key=lambda r: r["seed"])
                    entry["outcomes"] = "".join(OUTCOME_CODES[r["outcome"]] for r in cell)
                    entry["mission_times"] = [round(float(r.get("mission_time", 0.0)), 2) for r in cell]
                results.append(entry)
    finally:
        if out is not None:
            out.close()
    card = {"card_format": CARD_FORMAT, "protocol": p.version, "run": "full" if full else "quick",
            "episodes_per_cell": episodes, "seeds": [p.seed, p.seed + episodes - 1], "submission": sub.record,
            "code": {"commit": commit.removesuffix("-dirty") if commit else None, "dirty": dirty},
            "versions": software_versions(), "machine": provenance.machine(),
            "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "wall_time_s": round(base + time.time() - started, 1),
            "results": results}
    if kept:
        card["resumed_episodes"] = len(kept)
    return validate(card, "the new card")


def write_card(path: Path | str, card: Mapping[str, Any], allow_dirty: bool = False) -> Path:
    """Validate ``card`` and write it (atomically); a card from a dirty tree is refused (``allow_dirty``: tests)."""
    path = Path(path)
    validate(dict(card), str(path))
    if card["code"]["dirty"] and not allow_dirty:
        raise CardError(f"{path}: field code/dirty: the card comes from a dirty tree; it is not written")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(card, indent=1) + "\n")
    tmp.replace(path)
    return path


def read_card(path: Path | str, allow_dirty: bool = False) -> dict[str, Any]:
    """The card in ``path``, validated; ``CardError`` in one line naming the file and the field, for
    an unreadable file, a schema violation, an unknown protocol or a card from a dirty tree."""
    from uavnav_mj.core import resultfiles

    path = Path(path)
    try:
        card = resultfiles.read_json(path)  # CARD.json or CARD.json.gz
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise CardError(f"{path}: not a readable JSON file ({exc})") from None
    validate(card, str(path))
    if card["code"]["dirty"] and not allow_dirty:
        raise CardError(f"{path}: field code/dirty: the card was written from a dirty tree; it is refused")
    return card


def episode_rows(card: Mapping[str, Any], condition: str = "nominal") -> list[dict[str, Any]]:
    """The card's episodes of ``condition`` as rows (world, seed, outcome, mission_time), for
    :func:`uavnav_mj.eval.compare.compare_rows`; ``CardError`` for a card without them."""
    names = {v: k for k, v in OUTCOME_CODES.items()}
    first = card["seeds"][0] if "seeds" in card else 0
    out = []
    for r in card["results"]:
        if r["condition"] != condition or r["world"] == POOLED:
            continue
        if "outcomes" not in r:
            raise CardError(f"card of {card['submission']['name']!r}: field results/outcomes: it holds no "
                            "per-episode outcomes (a card from before they were recorded)")
        out += [{"world": r["world"], "seed": first + i, "outcome": names[c], "mission_time": t}
                for i, (c, t) in enumerate(zip(r["outcomes"], r["mission_times"]))]
    return out


def stable_part(card: Mapping[str, Any]) -> dict[str, Any]:
    """The card without what differs between two runs of one submission on one commit."""
    out = {k: v for k, v in card.items() if k not in VOLATILE}
    out["results"] = [{k: v for k, v in r.items() if k != "timing"} for r in card["results"]]
    return out


__all__ = ["CARD_FORMAT", "POOLED", "CardError", "Submission", "cell_metrics", "load_policy", "read_card",
           "episode_rows", "run_protocol",
           "schema", "stable_part", "submission", "validate", "write_card"]
