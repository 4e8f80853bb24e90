"""Tuning the filter's gains on Ray Tune: ``python -m uavnav_mj.studies.tune``.

The search space is :data:`SEARCH_SPACE`, declared here and nowhere else: a few gains of our
filter ``lidar-cbf`` (``uavnav_mj.policies.methods.LIDAR_PARAMS`` fields as ``cbf.<field>``,
``uavnav_mj.policies.methods.SHIELD_PARAMS`` fields as ``shield.<field>``), each a ``(kind, low, high)``
range. Every trial is one Ray Tune trial of one CPU that benchmarks the filter with those gains on
the shipped policy's v_des through :func:`uavnav_mj.eval.evaluate` (ground-truth outcomes) and
reports :func:`objective`: **collisions first, then mission time** (``collisions + errors`` plus
the mean over episodes of mission time / the world's time limit, which is below 1, so one
collision more always loses to any mission time).

**Seeds**: tuning runs on the tuning seeds 5000-9999 only (:data:`TUNING_SEEDS`); the benchmark's
seeds (1000-1999) and the acceptance seeds (>= 20000) stay held out, and asking for any other seed
is a one-line error (:func:`check_tuning_seeds`; the sweep's evaluation uses it too).

The result is a preset JSON (``--out``/preset.json: the best trial's gains, what they change
against the shipped preset, its objective) beside the search that produced it (search.json:
every trial's gains and metrics, the space, seeds, search seed, versions, the command). Benchmark
a preset with ``python -m uavnav_mj.eval --filter uavnav_mj.studies.tune:preset_filter`` (the file named by
``UAVNAV_PRESET``, default ``docs/results/tune/preset.json``). Needs the ``ray`` extra
(``pip install 'uavnav_mj[ray]'``); this module imports without it.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import json
import math
import os
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from uavnav_mj.core import provenance

TUNING_SEEDS = range(5000, 10000)
"""The only seeds tuning (and the sweep's evaluation) may use."""
HELD_OUT = "the benchmark's seeds 1000-1999 and the acceptance seeds >= 20000 are held out"

SEARCH_SPACE: dict[str, tuple[str, float, float]] = {
    "cbf.k_cbf": ("uniform", 0.2, 0.6),
    "cbf.k_clf": ("uniform", 1.5, 3.5),
    "cbf.moving_margin": ("uniform", 0.3, 0.9),
    "shield.clearance": ("uniform", 0.15, 0.4),
}
"""``"cbf.<CBFParams field>"`` or ``"shield.<ShieldParams field>"`` -> ``(kind, low, high)``,
kind ``"uniform"`` or ``"loguniform"``. The shipped values (``LIDAR_PARAMS``: k_cbf 0.4, k_clf 2.5,
moving_margin 0.6; ``SHIELD_PARAMS``: clearance 0.25) lie inside, and the search evaluates them
first, as the reference."""

KINDS = ("uniform", "loguniform")
DEFAULT_WORLDS = ("DenseStatic", "DenseDynamic")
DEFAULT_OUT = Path("docs/results/tune")
PRESET_ENV = "UAVNAV_PRESET"
TUNED_METHOD = "lidar-cbf-tuned"


def check_tuning_seeds(first: int, count: int, what: str = "tuning") -> range:
    """``range(first, first + count)`` if it lies inside :data:`TUNING_SEEDS`, else ``ValueError``
    in one line."""
    if not (isinstance(first, int) and isinstance(count, int)) or count < 1:
        raise ValueError(f"{what}: seed {first!r} and count {count!r} must be integers, count >= 1")
    seeds = range(first, first + count)
    if seeds[0] < TUNING_SEEDS.start or seeds[-1] >= TUNING_SEEDS.stop:
        raise ValueError(f"{what}: seeds {seeds[0]}-{seeds[-1]} are outside the tuning seeds "
                         f"{TUNING_SEEDS.start}-{TUNING_SEEDS.stop - 1} ({HELD_OUT})")
    return seeds


# ---------------------------------------------------------------------------------- the space
def _params():
    from uavnav_mj.policies.methods import LIDAR_PARAMS, SHIELD_PARAMS

    return {"cbf": LIDAR_PARAMS, "shield": SHIELD_PARAMS}


def check_space(space: Mapping[str, tuple[str, float, float]] = SEARCH_SPACE) -> None:
    """Every key names a field of the presets, every range is ``(kind, low, high)`` with
    ``0 < low < high`` for log-uniform; ``ValueError`` in one line otherwise."""
    params = _params()
    for key, spec in space.items():
        group, _, field = key.partition(".")
        if group not in params or field not in {f.name for f in dataclasses.fields(params[group])}:
            raise ValueError(f"search space key {key!r}: expected cbf.<CBFParams field> or shield.<ShieldParams field>")
        if not (isinstance(spec, tuple) and len(spec) == 3 and spec[0] in KINDS):
            raise ValueError(f"search space {key}={spec!r}: expected (kind, low, high), kind one of {KINDS}")
        _, low, high = spec
        if not (math.isfinite(low) and math.isfinite(high) and low < high) or (spec[0] == "loguniform" and low <= 0):
            raise ValueError(f"search space {key}={spec!r}: expected finite low < high (> 0 for loguniform)")


def shipped_gains(space: Mapping[str, Any] = SEARCH_SPACE) -> dict[str, dict[str, float]]:
    """The shipped presets' values of the searched fields, as ``{"cbf": {...}, "shield": {...}}``."""
    params = _params()
    out: dict[str, dict[str, float]] = {"cbf": {}, "shield": {}}
    for key in space:
        group, _, field = key.partition(".")
        out[group][field] = float(getattr(params[group], field))
    return out


def tune_space(space: Mapping[str, tuple[str, float, float]] = SEARCH_SPACE) -> dict[str, dict[str, Any]]:
    """:data:`SEARCH_SPACE` as Ray Tune distributions, nested as :func:`shipped_gains`."""
    from ray import tune

    out: dict[str, dict[str, Any]] = {"cbf": {}, "shield": {}}
    for key, (kind, low, high) in space.items():
        group, _, field = key.partition(".")
        out[group][field] = getattr(tune, kind)(low, high)
    return out


# ---------------------------------------------------------------------------------- one trial
class TunedFactory:
    """``factory(solver)`` of our filter (``lidar-cbf``) with some gains changed: ``cbf`` fields
    replace ``LIDAR_PARAMS``', ``shield`` fields ``SHIELD_PARAMS``'. Picklable; a field that does not
    exist or a value the parameters refuse is a ``ValueError`` in one line when it is built."""

    def __init__(self, cbf: Mapping[str, float] | None = None, shield: Mapping[str, float] | None = None) -> None:
        self.cbf, self.shield = dict(cbf or {}), dict(shield or {})

    def params(self):
        params = _params()
        try:
            return (dataclasses.replace(params["cbf"], **self.cbf),
                    dataclasses.replace(params["shield"], **self.shield))
        except TypeError as exc:
            raise ValueError(f"gains {self.cbf} / {self.shield}: {exc}") from None

    def __call__(self, solver: str = "daqp"):
        from uavnav_mj.policies.methods import ours
        from uavnav_mj.safety.cbf import SafetyFilter
        from uavnav_mj.safety.shield import Shield

        cbf, shield = self.params()
        return SafetyFilter(cbf, **ours(solver, shield=Shield(shield)))


def tuned_method(gains: Mapping[str, Mapping[str, float]], name: str = TUNED_METHOD):
    """The benchmark method (``uavnav_mj.policies.methods.Method``, not registered) of ``lidar-cbf`` with ``gains``."""
    from uavnav_mj.policies.methods import Method

    factory = TunedFactory(gains.get("cbf"), gains.get("shield"))
    factory.params()  # fail now, in one line
    return Method(name, 10.0, True, factory, f"lidar-cbf with {dict(gains)}")


def objective(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Collisions first, then mission time: ``collisions + errors + mean(mission time / time
    limit)`` over the episodes (an error counts as a collision and the whole time limit); the
    time term is below 1, so fewer collisions always win. Returns it with its parts."""
    from uavnav_mj.worlds.catalog import WORLDS

    if not rows:
        raise ValueError("objective of no episodes")
    outcomes = [r["outcome"] for r in rows]
    fractions = [1.0 if r["outcome"] == "error" else r["mission_time"] / WORLDS[r["world"]].mission_time
                 for r in rows]
    ok = [r for r in rows if r["outcome"] != "error"]
    collisions, errors = outcomes.count("collision"), outcomes.count("error")
    return {"objective": collisions + errors + float(sum(fractions) / len(fractions)), "collisions": collisions,
            "errors": errors, "episodes": len(rows), "success": outcomes.count("success"),
            "out_of_bounds": outcomes.count("out_of_bounds"), "timeout": outcomes.count("timeout"),
            "mean_mission_time_s": float(sum(r["mission_time"] for r in ok) / len(ok)) if ok else None,
            "min_clearance_m": min((r["min_clearance"] for r in ok), default=None)}


def evaluate_gains(gains: Mapping[str, Mapping[str, float]], worlds: Sequence[str] = DEFAULT_WORLDS,
                   episodes: int = 5, seed: int = TUNING_SEEDS.start, policy: Any = None) -> dict[str, Any]:
    """:func:`objective` of ``lidar-cbf`` with ``gains`` over ``episodes`` seeded episodes of each
    world (seeds ``seed`` ...; tuning seeds only), in this process."""
    from uavnav_mj.eval import evaluate, plan
    from uavnav_mj.policies.policy import DEFAULT_POLICY

    check_tuning_seeds(seed, episodes)
    m = tuned_method(gains)
    tasks = plan(list(worlds), [m.name], episodes, episodes, seed)
    rows, interrupted = evaluate(tasks, DEFAULT_POLICY if policy is None else policy, workers=1,
                                 methods={m.name: m})
    if interrupted:
        raise KeyboardInterrupt
    return objective(rows)


def _trial(config: dict[str, Any]) -> None:
    """One Ray Tune trial: the gains of ``config`` on its ``settings``' episodes, reported to Tune."""
    from ray import tune

    s = config["settings"]
    tune.report(evaluate_gains({"cbf": config["cbf"], "shield": config["shield"]}, s["worlds"], s["episodes"],
                               s["seed"], s["policy"]))


# ---------------------------------------------------------------------------------- the search
def search(trials: int = 4, worlds: Sequence[str] = DEFAULT_WORLDS, episodes: int = 5,
           seed: int = TUNING_SEEDS.start, search_seed: int = 0, policy: str | None = None,
           storage: Path = Path("runs/tune"), address: str | None = None, num_cpus: int | None = None,
           progress: bool = True) -> dict[str, Any]:
    """A Ray Tune random search of ``trials`` trials over :data:`SEARCH_SPACE`, the shipped gains
    first (as the reference), each trial one CPU; returns the search record (see :func:`main`)."""
    from ray import tune
    from ray.tune.search.basic_variant import BasicVariantGenerator

    from uavnav_mj.policies.policy import DEFAULT_POLICY
    from uavnav_mj.scaleout.ray_executor import RayExecutor
    from uavnav_mj.worlds.catalog import world_name

    check_space()
    check_tuning_seeds(seed, episodes)
    if not isinstance(trials, int) or trials < 1:
        raise ValueError(f"trials={trials!r} must be an integer >= 1")
    worlds = [world_name(w) for w in worlds]
    policy = policy or DEFAULT_POLICY
    settings = {"worlds": worlds, "episodes": episodes, "seed": seed, "policy": policy}
    # Tune's workers find the trainable by name (under ``python -m uavnav_mj.studies.tune`` this is __main__)
    here = importlib.import_module("uavnav_mj.studies.tune") if __name__ == "__main__" else sys.modules[__name__]
    executor = RayExecutor(address=address, num_cpus=num_cpus)  # a local instance on 127.0.0.1, or the cluster
    executor.start()
    started = time.time()
    try:
        tuner = tune.Tuner(
            tune.with_resources(here._trial, {"cpu": 1}),
            param_space={**tune_space(), "settings": settings},
            tune_config=tune.TuneConfig(metric="objective", mode="min", num_samples=trials,
                                        search_alg=BasicVariantGenerator(points_to_evaluate=[shipped_gains()],
                                                                         random_state=search_seed)),
            run_config=tune.RunConfig(name=f"search-{time.strftime('%Y%m%d-%H%M%S')}",
                                      storage_path=str(Path(storage).resolve()), verbose=1 if progress else 0))
        grid = tuner.fit()
    finally:
        executor.stop()
    shipped = shipped_gains()
    records = []
    for k, result in enumerate(grid):
        gains = {"cbf": dict(result.config["cbf"]), "shield": dict(result.config["shield"])}
        metrics = {key: result.metrics.get(key) for key in ("objective", "collisions", "errors", "episodes", "success",
                                                            "out_of_bounds", "timeout", "mean_mission_time_s",
                                                            "min_clearance_m", "time_total_s")}
        records.append({"trial": k, "gains": gains, "shipped": gains == shipped, "metrics": metrics,
                        "error": None if result.error is None else f"{type(result.error).__name__}: {result.error}"})
    finished = [r for r in records if r["error"] is None and r["metrics"]["objective"] is not None]
    if not finished:
        raise RuntimeError("no trial finished: " + "; ".join(str(r["error"]) for r in records))
    best = min(finished, key=lambda r: r["metrics"]["objective"])
    return {"settings": settings, "trials": records, "best": best["trial"], "search_seed": search_seed,
            "wall_time_s": round(time.time() - started, 1)}


LABEL = ("small demonstration of the tuning machinery ({trials} trials x {episodes} episodes on tuning seeds "
         "{first}-{last}); NOT a tuned preset: the shipped LIDAR_PARAMS / SHIELD_PARAMS stay as they are")


def write_results(out: Path, record: Mapping[str, Any], command: str) -> tuple[Path, Path]:
    """``out``/search.json (the search: space, seeds, every trial) and ``out``/preset.json (the best
    trial's gains), both labelled with what they are; plus search.md, the trials as a table."""
    from uavnav_mj.core.provenance import git_commit
    from uavnav_mj.eval import policy_digest
    from uavnav_mj.policies.policy import Policy
    from uavnav_mj.scaleout.ray_executor import node_versions

    s = record["settings"]
    n = len(s["worlds"]) * s["episodes"]
    label = LABEL.format(trials=len(record["trials"]), episodes=n, first=s["seed"], last=s["seed"] + s["episodes"] - 1)
    best = record["trials"][record["best"]]
    shipped = shipped_gains()
    seeds = {"worlds": s["worlds"], "first": s["seed"], "last": s["seed"] + s["episodes"] - 1,
             "per_world": s["episodes"], "range": f"{TUNING_SEEDS.start}-{TUNING_SEEDS.stop - 1} (tuning seeds)"}
    common = {"label": label, "command": command, "policy": s["policy"],
              "policy_sha256": policy_digest(Policy.load(s["policy"])), "seeds": seeds,
              "objective": "collisions + errors + mean(mission time / time limit): collisions first, then time",
              "versions": {**node_versions(), "ray": _version("ray")}, "git_commit": git_commit(),
              **provenance.machine(),
              "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    search_doc = {**common, "search_space": {k: list(v) for k, v in SEARCH_SPACE.items()},
                  "search": {"algorithm": "random search (Ray Tune BasicVariantGenerator), the shipped values first",
                             "trials": len(record["trials"]), "seed": record["search_seed"],
                             "wall_time_s": record["wall_time_s"]},
                  "shipped": shipped, "trials": record["trials"], "best_trial": record["best"]}
    changes = {g: {k: [shipped[g][k], v] for k, v in best["gains"][g].items() if v != shipped[g][k]} for g in shipped}
    preset_doc = {**common, "search": "search.json", "trial": best["trial"],
                  "base": {"cbf": "uavnav_mj.policies.methods.LIDAR_PARAMS",
                           "shield": "uavnav_mj.policies.methods.SHIELD_PARAMS"},
                  "cbf": best["gains"]["cbf"], "shield": best["gains"]["shield"],
                  "changes_from_shipped": changes, "metrics": best["metrics"]}
    out.mkdir(parents=True, exist_ok=True)
    lines = [f"# Tuning search: {label}", "", f"`{command}`", "",
             f"Objective: {common['objective']}; {n} episodes per trial ({s['episodes']} per world of "
             f"{', '.join(s['worlds'])}, seeds {seeds['first']}-{seeds['last']}), policy `{s['policy']}`.", "",
             "| trial | " + " | ".join(f"`{k}`" for k in SEARCH_SPACE) + " | collisions | errors | success | "
             "mean mission time s | objective |",
             "|---|" + "---|" * (len(SEARCH_SPACE) + 5)]
    for r in record["trials"]:
        g = r["gains"]
        vals = " | ".join(f"{g[k.partition('.')[0]][k.partition('.')[2]]:.3f}" for k in SEARCH_SPACE)
        m = r["metrics"]
        name = (f"{r['trial']}{' (shipped)' if r['shipped'] else ''}"
                f"{' **best**' if r['trial'] == record['best'] else ''}")
        lines.append(f"| {name} | {vals} | {m['collisions']} | {m['errors']} | {m['success']}/{m['episodes']} | "
                     f"{_fmt(m['mean_mission_time_s'], '.1f')} | {_fmt(m['objective'], '.4f')} |")
    paths = (out / "search.json", out / "preset.json", out / "search.md")
    for path, text in zip(paths, (json.dumps(search_doc, indent=1) + "\n", json.dumps(preset_doc, indent=1) + "\n",
                                  "\n".join(lines) + "\n")):
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(text)
        tmp.replace(path)
    return paths[0], paths[1]


def _fmt(v: Any, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def _version(dist: str) -> str | None:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(dist)
    except PackageNotFoundError:
        return None


def load_preset(path: str | Path) -> TunedFactory:
    """The filter factory of a preset JSON written by :func:`write_results`; ``ValueError`` in one
    line for a file that is not one."""
    try:
        doc = json.loads(Path(path).read_text())
        factory = TunedFactory(doc["cbf"], doc["shield"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{path}: not a tuning preset ({type(exc).__name__}: {exc})") from None
    factory.params()
    return factory


def preset_filter():
    """``python -m uavnav_mj.eval --filter uavnav_mj.studies.tune:preset_filter``: our filter with the gains
    of the preset JSON named by ``UAVNAV_PRESET`` (default ``docs/results/tune/preset.json``)."""
    return load_preset(os.environ.get(PRESET_ENV, str(DEFAULT_OUT / "preset.json")))()


# ---------------------------------------------------------------------------------- CLI
def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m uavnav_mj.studies.tune", description=__doc__.split("\n\n")[0])
    p.add_argument("--trials", type=int, default=4, help="trials of the random search, the shipped gains first "
                   "(default 4)")
    p.add_argument("--episodes", type=int, default=5, help="episodes per world and trial (default 5)")
    p.add_argument("--world", action="append", metavar="WORLD",
                   help=f"repeatable (default: {' and '.join(DEFAULT_WORLDS)})")
    p.add_argument("--seed", type=int, default=TUNING_SEEDS.start,
                   help=f"seed of episode 0 (default {TUNING_SEEDS.start}; tuning seeds "
                   f"{TUNING_SEEDS.start}-{TUNING_SEEDS.stop - 1} only)")
    p.add_argument("--search-seed", type=int, default=0, help="seed of the random search (default 0)")
    p.add_argument("--policy", default=None, help="the policy whose v_des the filter filters (default: the main "
                   "shipped one)")
    p.add_argument("--out", type=Path, default=Path("runs/tune"),
                   help="where preset.json, search.json and search.md go (default runs/tune)")
    p.add_argument("--storage", type=Path, default=Path("runs/tune"), help="Ray Tune's own files (default runs/tune)")
    p.add_argument("--ray-address", default=None, metavar="ADDR",
                   help="a running Ray cluster (default: a local instance on 127.0.0.1, stopped at the end)")
    p.add_argument("--num-cpus", type=int, default=None, help="CPUs of the local Ray instance (default: all cores)")
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    if args.trials < 1:
        p.error(f"--trials must be >= 1, got {args.trials}")
    try:
        check_tuning_seeds(args.seed, args.episodes, "--seed/--episodes")
        from uavnav_mj.worlds.catalog import world_name

        worlds = [world_name(w) for w in (args.world or DEFAULT_WORLDS)]
        if args.policy is not None:
            from uavnav_mj.policies.policy import Policy

            Policy.load(args.policy)
    except (ValueError, FileNotFoundError, OSError) as exc:
        p.error(str(exc))
    try:
        from uavnav_mj.scaleout.ray_executor import require_ray

        require_ray()
        import ray.tune  # noqa: F401  (the tune extra of Ray: pandas, pyarrow, ...)
    except ModuleNotFoundError as exc:
        p.error(f"{exc}; install the ray extra: pip install 'uavnav_mj[ray]'" if "uavnav_mj[ray]" not in str(exc)
                else str(exc))
    os.environ.setdefault("MUJOCO_GL", "egl")
    from uavnav_mj.scaleout.ray_executor import RayExecutorError

    try:
        record = search(args.trials, worlds, args.episodes, args.seed, args.search_seed, args.policy, args.storage,
                        args.ray_address, args.num_cpus, progress=not args.no_progress)
    except (RayExecutorError, RuntimeError) as exc:
        p.error(str(exc))
    command = " ".join(["python -m uavnav_mj.studies.tune", *(argv if argv is not None else sys.argv[1:])])
    search_path, preset_path = write_results(args.out, record, command)
    best = record["trials"][record["best"]]
    m = best["metrics"]
    print(f"best of {len(record['trials'])} trials: trial {best['trial']}"
          f"{' (the shipped gains)' if best['shipped'] else ''}, {m['collisions']} collisions, {m['errors']} errors, "
          f"mean mission time {_fmt(m['mean_mission_time_s'], '.1f')} s over {m['episodes']} episodes -> "
          f"{preset_path} (search: {search_path})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
