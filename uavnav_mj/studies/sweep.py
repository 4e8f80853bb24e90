"""Training sweeps on Ray: ``python -m uavnav_mj.studies.sweep``.

A grid of training configurations (``--grid FIELD=V1,V2``, any :class:`uavnav_mj.train.trainer.TrainConfig`
field but the seed; ``--set FIELD=V`` fixes one for all) times ``--seeds``. Every trial is one Ray
task of one CPU (a local Ray instance on 127.0.0.1, or the cluster at ``--ray-address``; trials train
with ``collector=inline`` unless told otherwise, and ``--set collector=process``, whose collector is a
second process, reserves two CPUs per trial) that runs
an ordinary :func:`uavnav_mj.train.trainer.train` into its own folder ``<out>/trials/<config>-seed<k>/``
(episode log, TensorBoard, checkpoints, policy, metadata), then tests the trained policy with
:func:`uavnav_mj.eval.evaluate` in the training world on ``--eval-episodes`` seeds from
``--eval-seed`` (tuning seeds 5000-9999 only: the benchmark's and the acceptance seeds stay held
out), and writes ``result.json`` beside it.

**Stopping and resuming.** A finished trial (its ``result.json`` matches the plan) is skipped by a
re-run. An unfinished one resumes from its last checkpoint (``--checkpoint-every``), wherever it
was stopped: Ctrl-C or SIGTERM (the trials checkpoint at their next rollout and stop; a second
signal stops at once), a killed sweep (the local Ray instance dies with it), or a dead worker or
node (Ray retries the task, which resumes). ``--steps`` may grow between runs: the trials train on.

**The table.** ``<out>/sweep.json`` and ``sweep.md``: per configuration, over the seeds, test
success, mean steps (1 Hz decisions) and mission time over its lower bound (start distance /
v_max, over successful episodes): the mean and the interquartile mean, each with a percentile
bootstrap 95 % interval over seeds (rliable's aggregate, :func:`uavnav_mj.core.stats.iqm`,
:func:`uavnav_mj.core.stats.bootstrap_ci`), and training success. Needs the ``train`` and ``ray``
extras; this module imports without them.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import itertools
import json
import math
import os
import shutil
import signal
import sys
import threading
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from uavnav_mj.core import provenance
from uavnav_mj.core.outcomes import count as count_outcomes
from uavnav_mj.core.stats import bootstrap_ci, iqm
from uavnav_mj.studies.tune import check_tuning_seeds
from uavnav_mj.train.trainer import TrainConfig, TrainingInterrupted, find_checkpoint, read_episodes, training_summary

DEFAULT_OUT = Path("runs/sweep")
DEFAULT_EVAL_SEED = 5000
EVAL_WORLD = "Train"
BOOTSTRAP_REPS = 10_000
BOOTSTRAP_SEED = 0
METRICS = ("success_rate", "mean_steps", "time_over_lower_bound")
STOP_FILE = "STOP"
"""Created in ``<out>`` by a stopping sweep: the trials checkpoint at their next rollout and stop."""
GRID_FIELDS = tuple(f.name for f in dataclasses.fields(TrainConfig) if f.name != "seed")


# ---------------------------------------------------------------------------------- the plan
def parse_value(name: str, text: str) -> Any:
    """``text`` as a value of the TrainConfig field ``name`` (its default's type; a tuple as ``64x64``)."""
    if name not in GRID_FIELDS:
        raise ValueError(f"{name!r} is not a TrainConfig field one can sweep; choose from {', '.join(GRID_FIELDS)}")
    default = getattr(TrainConfig(), name)
    try:
        if isinstance(default, tuple):
            return tuple(int(v) for v in text.lower().split("x"))
        if isinstance(default, bool):
            raise ValueError
        return type(default)(text)
    except ValueError:
        kind = "WIDTHxWIDTH..., e.g. 64x64" if isinstance(default, tuple) else type(default).__name__
        raise ValueError(f"{name}={text!r}: expected {kind}") from None


def parse_assignments(items: Sequence[str], many: bool) -> dict[str, list[Any]]:
    """``["reward=pbrs,baseline", ...]`` -> ``{"reward": ["pbrs", "baseline"]}`` (one value each unless ``many``)."""
    out: dict[str, list[Any]] = {}
    for item in items:
        name, sep, values = item.partition("=")
        name = name.strip().replace("-", "_")
        if not sep or not name or not values:
            raise ValueError(f"{item!r}: expected FIELD=VALUE" + (",VALUE..." if many else ""))
        if name in out:
            raise ValueError(f"{name} is given twice")
        parts = [v.strip() for v in values.split(",")] if many else [values.strip()]
        out[name] = [parse_value(name, v) for v in parts]
        if len(set(out[name])) != len(out[name]):
            raise ValueError(f"{item!r}: a value is repeated")
    return out


def label(overrides: Mapping[str, Any]) -> str:
    """``reward=pbrs buffer=mptd3`` (``default`` for none): the configuration's name in the table."""
    def text(v: Any) -> str:
        return "x".join(map(str, v)) if isinstance(v, tuple) else str(v)

    return " ".join(f"{k}={text(v)}" for k, v in overrides.items()) or "default"


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() or c in "-." else "_" for c in text.replace("=", "-").replace(" ", "_"))


def plan_trials(grid: Mapping[str, Sequence[Any]], base: Mapping[str, Any], seeds: Sequence[int], out: Path,
                eval_episodes: int, eval_seed: int = DEFAULT_EVAL_SEED, eval_world: str = EVAL_WORLD
                ) -> list[dict[str, Any]]:
    """One spec per (configuration, seed), configurations in grid order, seeds inner. Raises
    ``ValueError`` in one line for a configuration TrainConfig refuses or evaluation seeds outside
    the tuning seeds."""
    check_tuning_seeds(eval_seed, eval_episodes, "--eval-seed/--eval-episodes")
    if not seeds or len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds {list(seeds)!r}: expected distinct integers")
    overlap = set(grid) & set(base)
    if overlap:
        raise ValueError(f"{', '.join(sorted(overlap))}: both swept and set")
    specs = []
    names = list(grid)
    for values in itertools.product(*(grid[n] for n in names)):
        overrides = dict(zip(names, values))
        for seed in seeds:
            cfg = TrainConfig(**{**base, **overrides, "seed": int(seed)})  # ValueError names the field
            name = label(overrides)
            specs.append({"label": name, "seed": int(seed), "config": _jsonable(dataclasses.asdict(cfg)),
                          "folder": str(Path(out) / "trials" / f"{_slug(name)}-seed{seed}"),
                          "stop_file": str(Path(out) / STOP_FILE),
                          "eval": {"world": eval_world, "seed": eval_seed, "episodes": eval_episodes}})
    return specs


def _jsonable(d: Mapping[str, Any]) -> dict[str, Any]:
    return json.loads(json.dumps(d))


# ---------------------------------------------------------------------------------- one trial
class StopFile:
    """:func:`uavnav_mj.train.trainer.train`'s stop flag: set once ``path`` exists."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    def is_set(self) -> bool:
        return self.path.exists()


def read_result(spec: Mapping[str, Any]) -> dict[str, Any] | None:
    """The trial's ``result.json`` if it is the result of this very spec (configuration, seed and
    evaluation), else ``None``."""
    path = Path(spec["folder"]) / "result.json"
    try:
        result = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    same = all(result.get(k) == spec[k] for k in ("label", "seed", "config", "eval"))
    return result if same else None


def test_metrics(rows: list[dict[str, Any]], v_max: float) -> dict[str, Any]:
    """Test figures of one policy, as ``scripts/train_report.py`` reports them: success, mean
    steps (1 Hz decisions; all episodes and successful ones) and, over successful episodes, the
    mean of mission time / (start distance / v_max)."""
    ok = [r for r in rows if r["outcome"] != "error"]
    succ = [r for r in ok if r["outcome"] == "success"]
    return {
        "episodes": len(rows), "errors": len(rows) - len(ok), "outcomes": count_outcomes(r["outcome"] for r in ok),
        "success": len(succ), "success_rate": len(succ) / len(ok) if ok else None,
        "mean_steps": float(np.mean([r["decisions"] for r in ok])) if ok else None,
        "mean_steps_success": float(np.mean([r["decisions"] for r in succ])) if succ else None,
        "time_over_lower_bound": float(np.mean([r["mission_time"] / (r["start_distance"] / v_max) for r in succ]))
        if succ else None,
    }


def run_trial(spec: Mapping[str, Any]) -> dict[str, Any]:
    """Train (or resume, or skip) one trial and test it; returns its result with ``status``
    ``done``, ``skipped`` (already done), ``interrupted`` (the stop file appeared) or ``error``
    (with the one-line reason). Runs as a Ray task, or anywhere."""
    cached = read_result(spec)
    if cached is not None:
        return {**cached, "status": "skipped"}
    base = {"label": spec["label"], "seed": spec["seed"], "folder": spec["folder"]}
    stop = StopFile(spec["stop_file"])
    if stop.is_set():
        return {**base, "status": "interrupted", "step": _checkpoint_step(Path(spec["folder"]))}
    try:
        return _train_and_test(spec, stop)
    except TrainingInterrupted as exc:
        return {**base, "status": "interrupted", "step": exc.step}
    except Exception as exc:  # one trial's failure is its row, not the end of the sweep
        return {**base, "status": "error", "error": f"{type(exc).__name__}: {exc}"}


def _train_and_test(spec: Mapping[str, Any], stop: StopFile) -> dict[str, Any]:
    from uavnav_mj.eval import evaluate, plan
    from uavnav_mj.policies.policy import Policy
    from uavnav_mj.train.trainer import train

    folder = Path(spec["folder"])
    cfg = TrainConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in spec["config"].items()})
    resume = find_checkpoint(folder) is not None
    if not resume and folder.exists():  # killed before its first checkpoint: nothing to resume
        shutil.rmtree(folder)
    started = time.time()
    policy_dir = train(cfg, folder, resume=resume, progress=False, stop=stop)
    trained = time.time()
    ev = spec["eval"]
    policy = Policy.load(policy_dir)
    tasks = plan([ev["world"]], ["rl-1hz"], ev["episodes"], ev["episodes"], ev["seed"])
    rows, interrupted = evaluate(tasks, policy, workers=1)
    if interrupted:
        raise RuntimeError("the test episodes were interrupted")
    meta = json.loads((folder / "metadata.json").read_text())
    result = {
        "label": spec["label"], "seed": spec["seed"], "config": spec["config"], "eval": spec["eval"],
        "folder": str(folder), "policy": str(policy_dir),
        "train": {**training_summary(read_episodes(folder / "episodes.csv")),
                  "num_timesteps": meta["num_timesteps"], "wall_time_s": meta["wall_time_s"],
                  "resumed": bool(resume or meta.get("resumed"))},
        "test": {**test_metrics(rows, float(policy.metadata["env_config"]["v_max"])),
                 "seeds": [tasks[0][2], tasks[-1][2]], "wall_time_s": round(time.time() - trained, 1)},
        "wall_time_s": round(time.time() - started, 1), "versions": meta["versions"],
        "git_commit": meta.get("git_commit"), **provenance.machine(),
        "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    tmp = folder / "result.json.tmp"
    tmp.write_text(json.dumps(result, indent=1) + "\n")
    tmp.replace(folder / "result.json")
    return {**result, "status": "done"}


def _checkpoint_step(folder: Path) -> int | None:
    ckpt = find_checkpoint(folder)
    if ckpt is None:
        return None
    return int(json.loads((ckpt / "state.json").read_text())["num_timesteps"])


def _last_step(folder: Path) -> int:
    """The step of the last episode a (running) trial logged, from the tail of its episodes.csv."""
    path = folder / "episodes.csv"
    try:
        with path.open("rb") as f:
            f.seek(max(0, path.stat().st_size - 256))
            lines = f.read().decode(errors="replace").splitlines()
    except OSError:
        return 0
    for line in reversed(lines[1:] if len(lines) > 1 else []):
        head = line.split(",", 1)[0]
        if head.isdigit():
            return int(head)
    return 0


# ---------------------------------------------------------------------------------- the sweep
def trial_cpus(spec: Mapping[str, Any]) -> int:
    """The CPUs a trial occupies: one, and one more for a collector process (``collector=process``)."""
    return 2 if spec["config"].get("collector") == "process" else 1


def run_sweep(specs: list[dict[str, Any]], *, address: str | None = None, num_cpus: int | None = None,
              progress: bool = True, max_retries: int = 3) -> tuple[list[dict[str, Any] | None], bool]:
    """Every trial of ``specs`` as a Ray task of :func:`trial_cpus` CPUs (one unless a trial runs a
    collector process; finished trials are skipped without a task); returns (one result per spec,
    ``None`` for a trial that did not return, interrupted)."""
    from uavnav_mj.scaleout.executors import run_pool
    from uavnav_mj.scaleout.ray_executor import RayExecutor

    results: list[dict[str, Any] | None] = [None] * len(specs)
    todo = []
    for i, spec in enumerate(specs):
        cached = read_result(spec)
        if cached is not None:
            results[i] = {**cached, "status": "skipped"}
        else:
            todo.append(i)
    if not todo:
        return results, False
    # Ray finds the task by name: under ``python -m uavnav_mj.studies.sweep`` this module is __main__
    here = importlib.import_module("uavnav_mj.studies.sweep") if __name__ == "__main__" else sys.modules[__name__]
    monitor = _Progress(specs, results, todo) if progress else None
    try:
        cpus = max(trial_cpus(specs[i]) for i in todo)
        new, interrupted = run_pool(here.run_trial, [specs[i] for i in todo], executor=RayExecutor(
            address=address, num_cpus=max(num_cpus or os.cpu_count() or 1, cpus) if address is None else None,
            max_retries=max_retries, task_cpus=cpus),
            on_result=None if monitor is None else monitor.finished)
    finally:
        if monitor is not None:
            monitor.close()
    for i, result in zip(todo, new):
        results[i] = result
    return results, interrupted


class _Progress:
    """A bar of the sweep's training steps (from the running trials' episode logs, every 2 s)."""

    def __init__(self, specs, results, todo) -> None:
        from tqdm import tqdm

        self.specs, self.todo = specs, todo
        self.total = sum(s["config"]["steps"] for s in specs)
        self.done_steps = {i: s["config"]["steps"] for i, s in enumerate(specs) if results[i] is not None}
        self.bar = tqdm(total=self.total, unit="step", mininterval=2.0, file=sys.stderr, smoothing=0.1)
        self.finished_trials = len(self.done_steps)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._thread.start()

    def finished(self, k: int, result: dict[str, Any]) -> None:
        i = self.todo[k]
        if result.get("status") in ("done", "skipped"):
            self.done_steps[i] = self.specs[i]["config"]["steps"]
            self.finished_trials += 1

    def _loop(self) -> None:
        while not self._stop.wait(2.0):
            self.refresh()

    def refresh(self) -> None:
        steps = sum(self.done_steps.get(i, _last_step(Path(s["folder"]))) for i, s in enumerate(self.specs))
        self.bar.n = min(steps, self.total)
        self.bar.set_postfix(trials=f"{self.finished_trials}/{len(self.specs)}", refresh=False)
        self.bar.refresh()

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        self.refresh()
        self.bar.close()


# ---------------------------------------------------------------------------------- the table
def interval(values: list[float]) -> dict[str, Any]:
    """The values over seeds, their mean and IQM, each with its percentile bootstrap 95 % interval
    (``BOOTSTRAP_REPS`` resamples, generator ``BOOTSTRAP_SEED``); ``None`` for each but an empty
    ``values`` for no values."""
    if not values:
        return {"values": [], "mean": None, "mean_ci95": None, "iqm": None, "iqm_ci95": None}
    return {"values": values, "mean": float(np.mean(values)),
            "mean_ci95": list(bootstrap_ci(values, np.mean, reps=BOOTSTRAP_REPS, seed=BOOTSTRAP_SEED)),
            "iqm": float(iqm(values)), "iqm_ci95": list(bootstrap_ci(values, iqm, reps=BOOTSTRAP_REPS,
                                                                     seed=BOOTSTRAP_SEED))}


def aggregate(results: Sequence[Mapping[str, Any] | None]) -> list[dict[str, Any]]:
    """Per configuration (in plan order), over its finished seeds: :data:`METRICS` of the test,
    training success and wall time, each as values, mean, IQM and bootstrap 95 % intervals."""
    groups: dict[str, list[Mapping[str, Any]]] = {}
    for r in results:
        if r is not None and r.get("status") in ("done", "skipped"):
            groups.setdefault(r["label"], []).append(r)
    rows = []
    for name, group in groups.items():
        group = sorted(group, key=lambda r: r["seed"])
        row: dict[str, Any] = {"configuration": name, "seeds": [r["seed"] for r in group],
                               "config": {k: v for k, v in group[0]["config"].items() if k != "seed"}}
        for metric in METRICS:
            row[metric] = interval([r["test"][metric] for r in group if r["test"][metric] is not None])
        row["train_success_rate"] = interval([r["train"]["success_rate"] for r in group
                                               if r["train"].get("success_rate") is not None])
        # a trial's whole wall time: its training over every run that resumed it (the training
        # metadata's) plus its test, not the result's own, which is its last task's alone
        row["wall_time_s"] = float(np.mean([r["train"]["wall_time_s"] + r["test"]["wall_time_s"] for r in group]))
        rows.append(row)
    return rows


def _ci(stat: Mapping[str, Any], key: str, fmt: str, scale: float = 1.0) -> str:
    value, ci = stat.get(key), stat.get(f"{key}_ci95")
    if value is None:
        return "-"
    return f"{format(value * scale, fmt)} [{format(ci[0] * scale, fmt)}, {format(ci[1] * scale, fmt)}]"


def markdown(rows: list[dict[str, Any]], meta: Mapping[str, Any]) -> str:
    ev = meta["eval"]
    n = min((len(r["seeds"]) for r in rows), default=len(meta["seeds"]))
    lines = [
        f"# Sweep: {meta['trials_done']} of {meta['trials_planned']} trials"
        + (" (INTERRUPTED: partial)" if meta.get("interrupted") else ""), "",
        f"`{meta['command']}`", "",
        f"Each trial: `uavnav_mj.train.train` for {meta['steps']} steps, then {ev['episodes']} test episodes in "
        f"`{ev['world']}-v0` at 1 Hz (seeds {ev['seed']}-{ev['seed'] + ev['episodes'] - 1}, tuning seeds; the same "
        "for every trial). Per configuration over its training seeds: mean and interquartile mean (IQM), "
        f"each with a percentile bootstrap 95 % interval over seeds ({BOOTSTRAP_REPS} resamples, generator seed "
        f"{BOOTSTRAP_SEED}); with {n} seeds a bootstrap has only {math.comb(2 * n - 1, n)} distinct resamples and "
        "never reaches beyond the best and worst seed, so read the intervals as the spread of the seeds, not as "
        "coverage.", "",
        "| configuration | seeds | test success, mean [95 % CI] | IQM [95 % CI] | mean steps, mean [95 % CI] | IQM "
        "| time / lower bound, mean [95 % CI] | IQM | training success, mean | wall time per trial |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        s, m, t = r["success_rate"], r["mean_steps"], r["time_over_lower_bound"]
        train = r["train_success_rate"]
        lines.append(
            f"| `{r['configuration']}` | {', '.join(map(str, r['seeds']))} | {_ci(s, 'mean', '.1f', 100)} % | "
            f"{_ci(s, 'iqm', '.1f', 100)} % | {_ci(m, 'mean', '.1f')} | {_ci(m, 'iqm', '.1f')} | "
            f"{_ci(t, 'mean', '.3f')} | {_ci(t, 'iqm', '.3f')} | "
            f"{'-' if train['mean'] is None else format(100 * train['mean'], '.1f') + ' %'} | "
            f"{r['wall_time_s'] / 60:.1f} min |")
    lines += ["", "Per seed (test success %, mean steps, time / lower bound):", ""]
    for r in rows:
        per = zip(r["seeds"], r["success_rate"]["values"], r["mean_steps"]["values"])
        lines.append(f"* `{r['configuration']}`: "
                     + "; ".join(f"seed {s}: {100 * a:.1f} %, {b:.1f}" for s, a, b in per))
    return "\n".join(lines) + "\n"


def write_tables(out_json: Path, out_md: Path, results: Sequence[Mapping[str, Any] | None],
                 meta: dict[str, Any]) -> dict[str, Any]:
    rows = aggregate(results)
    trials = [{k: r.get(k) for k in ("label", "seed", "status", "folder", "error", "step", "test", "train",
                                     "wall_time_s") if r.get(k) is not None} for r in results if r is not None]
    doc = {"meta": meta, "configurations": rows, "trials": trials}
    for path, text in ((out_json, json.dumps(doc, indent=1) + "\n"), (out_md, markdown(rows, meta))):
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(text)
        tmp.replace(path)
    return doc


def software_versions() -> dict[str, str]:
    extra = [d for d in ("torch", "stable-baselines3", "ray") if _installed(d)]
    return provenance.software_versions(*extra)


def _installed(dist: str) -> bool:
    from importlib.metadata import PackageNotFoundError, version

    try:
        version(dist)
    except PackageNotFoundError:
        return False
    return True


# ---------------------------------------------------------------------------------- CLI
def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m uavnav_mj.studies.sweep", description=__doc__.split("\n\n")[0])
    p.add_argument("--grid", action="append", default=[], metavar="FIELD=V1,V2",
                   help="repeatable: a TrainConfig field and the values to sweep (e.g. reward=pbrs,baseline; "
                   "net_arch=64x64,128x128)")
    p.add_argument("--set", action="append", default=[], metavar="FIELD=V",
                   help="repeatable: a TrainConfig field fixed for every trial (e.g. batch_size=64)")
    p.add_argument("--seeds", default="0,1,2", help="training seeds, comma-separated (default 0,1,2)")
    p.add_argument("--steps", type=int, default=50_000, help="training steps per trial (default 50000)")
    p.add_argument("--learning-starts", type=int, default=None,
                   help=f"random steps before the first update (default min({TrainConfig.learning_starts}, steps/5))")
    p.add_argument("--checkpoint-every", type=int, default=None, help="default: steps/10, at least 1000")
    p.add_argument("--eval-episodes", type=int, default=100, help="test episodes per trial (default 100)")
    p.add_argument("--eval-seed", type=int, default=DEFAULT_EVAL_SEED,
                   help=f"seed of the first test episode (default {DEFAULT_EVAL_SEED}; tuning seeds 5000-9999 only)")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT,
                   help=f"folder of the trials and of sweep.json / sweep.md (default {DEFAULT_OUT})")
    p.add_argument("--table", type=Path, default=None, metavar="DIR",
                   help="write sweep.json and sweep.md here instead of --out (e.g. docs/results/sweep)")
    p.add_argument("--ray-address", default=None, metavar="ADDR",
                   help="a running Ray cluster (default: a local instance on 127.0.0.1, stopped at the end)")
    p.add_argument("--num-cpus", type=int, default=None,
                   help="CPUs of the local Ray instance, i.e. trials at a time (default: all cores)")
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    for name in ("steps", "eval_episodes"):
        if getattr(args, name) < 1:
            p.error(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
    if args.num_cpus is not None and args.num_cpus < 1:
        p.error(f"--num-cpus must be >= 1, got {args.num_cpus}")
    if args.num_cpus is not None and args.ray_address is not None:
        p.error("--num-cpus sizes the local Ray instance: the cluster at --ray-address has its own")
    try:
        seeds = [int(s) for s in args.seeds.split(",") if s.strip()]
    except ValueError:
        p.error(f"--seeds {args.seeds!r}: expected comma-separated integers, e.g. 0,1,2")
    try:
        grid = parse_assignments(args.grid, many=True)
        fixed = {k: v[0] for k, v in parse_assignments(args.set, many=False).items()}
    except ValueError as exc:
        p.error(str(exc))
    for name in ("steps", "learning_starts", "checkpoint_every"):
        if name in fixed:
            p.error(f"--set {name}=...: use --{name.replace('_', '-')}")
    base = {"steps": args.steps, **fixed}
    steps = max([base["steps"], *grid.get("steps", [])])
    base.setdefault("learning_starts", args.learning_starts if args.learning_starts is not None
                    else min(TrainConfig.learning_starts, steps // 5))
    base.setdefault("checkpoint_every", args.checkpoint_every or max(1000, steps // 10))
    base.setdefault("buffer_size", max(steps, 1))  # nothing evicted, and a checkpoint the size of what was seen
    if "collector" in GRID_FIELDS and "collector" not in grid:
        base.setdefault("collector", "inline")  # one process, one CPU per trial (process: two, reserved as such)
    for k in grid:
        base.pop(k, None)
    try:
        specs = plan_trials(grid, base, seeds, args.out, args.eval_episodes, args.eval_seed)
    except ValueError as exc:
        p.error(str(exc))
    try:
        from uavnav_mj.scaleout.ray_executor import require_ray
        from uavnav_mj.train.trainer import require_train_extra

        require_ray()
        require_train_extra()
    except ModuleNotFoundError as exc:
        p.error(str(exc))
    os.environ.setdefault("MUJOCO_GL", "egl")
    args.out.mkdir(parents=True, exist_ok=True)
    stop_file = args.out / STOP_FILE
    stop_file.unlink(missing_ok=True)  # a stop is for the run that asked for it
    received: list[int] = []

    def on_signal(signum, frame):  # first: the trials checkpoint and stop; second: at once
        received.append(signum)
        if len(received) == 1:
            stop_file.touch()
            print(f"{signal.Signals(signum).name}: the trials checkpoint at their next rollout and stop "
                  "(again to stop at once)", file=sys.stderr, flush=True)
        else:
            raise KeyboardInterrupt

    main_thread = threading.current_thread() is threading.main_thread()
    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)} if main_thread else {}
    started = time.time()
    try:
        from uavnav_mj.scaleout.ray_executor import RayExecutorError

        try:
            results, interrupted = run_sweep(specs, address=args.ray_address, num_cpus=args.num_cpus,
                                             progress=not args.no_progress)
        except RayExecutorError as exc:
            p.error(str(exc))
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
        stop_file.unlink(missing_ok=True)
    statuses = [r["status"] if r is not None else "lost" for r in results]
    interrupted = interrupted or bool(received) or any(s in ("interrupted", "lost") for s in statuses)
    from uavnav_mj.core.provenance import git_commit

    meta = {
        "command": " ".join(["python -m uavnav_mj.studies.sweep", *(argv if argv is not None else sys.argv[1:])]),
        "grid": {k: [list(v) if isinstance(v, tuple) else v for v in vs] for k, vs in grid.items()},
        "set": _jsonable(base), "seeds": seeds, "steps": steps, "eval": specs[0]["eval"],
        "trials_planned": len(specs), "trials_done": sum(s in ("done", "skipped") for s in statuses),
        "trials_skipped": statuses.count("skipped"), "trials_failed": statuses.count("error"),
        "interrupted": interrupted, "out": str(args.out), "ray_address": args.ray_address or "local",
        "num_cpus": args.num_cpus, "bootstrap": {"reps": BOOTSTRAP_REPS, "seed": BOOTSTRAP_SEED, "level": 0.95},
        "wall_time_s": round(time.time() - started, 1), "versions": software_versions(), "git_commit": git_commit(),
        **provenance.machine(), "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    table = args.table or args.out
    write_tables(table / "sweep.json", table / "sweep.md", results, meta)
    for r in results:
        if r is not None and r["status"] == "error":
            print(f"trial {r['label']} seed {r['seed']}: {r['error']}", file=sys.stderr)
    print(f"{meta['trials_done']}/{len(specs)} trials done ({meta['trials_skipped']} from before, "
          f"{meta['trials_failed']} failed) in {meta['wall_time_s']} s -> {table / 'sweep.md'}"
          + ("  (INTERRUPTED: run it again to resume)" if interrupted else ""))
    if received:
        return 128 + received[0]
    if interrupted:
        return 130
    return 1 if meta["trials_failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
