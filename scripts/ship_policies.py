"""Copy finished training runs into the repository: the policies and their training logs.

    .venv/bin/python scripts/ship_policies.py [--runs runs] [NAME ...]
    .venv/bin/python scripts/ship_policies.py --runs runs/ablation ours-seed1 --as ours-zeroshot
    .venv/bin/python scripts/ship_policies.py --runs runs/ablation ego-seed3 ego-seed4 ego-seed5 \
        --ensemble --as ours-zeroshot

For each run ``runs/<name>/`` (default: the three shipped names) this copies ``policy/actor.npz``
and ``policy/policy.json`` to ``assets/policies/<name>/`` and ``episodes.csv`` plus
``metadata.json`` to ``docs/results/training/``, after checking that the run reached its step
budget and that the policy loads (without unpickling) and fits the environment it was trained in
(with the observation and action it was trained for). ``--as`` ships one run under another name:
the policy's ``name`` becomes it and ``trained_as`` keeps the run's. ``--ensemble`` ships the runs
given as one mean-action ``EnsemblePolicy`` named ``--as`` (its member folders under
``assets/policies/<name>/``, their logs as ``<name>-member<i>-*``), replacing what that folder held.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

from uavnav_mj.config import WORLDS, EnvConfig
from uavnav_mj.policy import META_FILE, WEIGHTS_FILE, EnsemblePolicy, Policy

ROOT = Path(__file__).resolve().parents[1]

NAMES = ("mptd3-pbrs-random", "mptd3-pbrs-fixed", "mptd3-baseline-random")


def finished_policy(run: Path) -> tuple[Policy, dict]:
    """The policy of a training run that reached its step budget, checked against the world it was
    trained in, and the run's metadata; ``ValueError`` naming what is missing otherwise."""
    meta_file = run / "metadata.json"
    if not meta_file.is_file():
        raise ValueError(f"{run}: no metadata.json (not a training run's folder)")
    try:
        meta = json.loads(meta_file.read_text())
        steps, budget, world = meta["num_timesteps"], meta["train_config"]["steps"], meta["env_config"]["world"]["name"]
    except (json.JSONDecodeError, UnicodeDecodeError, KeyError, TypeError) as exc:
        raise ValueError(f"{meta_file}: not a training run's metadata (num_timesteps, train_config.steps and "
                         f"env_config.world.name expected; {type(exc).__name__}: {exc})") from None
    if world not in WORLDS:
        raise ValueError(f"{meta_file}: world {world!r} is not one of {sorted(WORLDS)}")
    if steps < budget:
        raise ValueError(f"{run}: trained {steps} of {budget} steps; finish it with --resume first")
    policy = Policy.load(run / "policy")
    policy.check_env(EnvConfig(world=WORLDS[world], **policy.env_options()))
    return policy, meta


def ensemble(runs: list[Path], name: str) -> EnsemblePolicy:
    """The mean-action ensemble, named ``name``, of the finished runs' policies (each checked as
    :func:`finished_policy` does); its metadata records the member runs and their names."""
    members = [finished_policy(run)[0] for run in runs]
    return EnsemblePolicy(members, {"name": name, "algorithm": "mean action of MPTD3 actors",
                                    "member_runs": [str(r) for r in runs],
                                    "member_names": [m.name for m in members]})


def _ship_logs(run: Path, stem: str) -> None:
    logs = ROOT / "docs" / "results" / "training"
    logs.mkdir(parents=True, exist_ok=True)
    shutil.copy(run / "episodes.csv", logs / f"{stem}-episodes.csv")
    shutil.copy(run / "metadata.json", logs / f"{stem}-metadata.json")


def ship_ensemble(runs: list[Path], name: str) -> Path:
    """Ship the runs as one ensemble policy ``name``: ``assets/policies/<name>/`` is replaced by it."""
    policy = ensemble(runs, name)
    dest = ROOT / "assets" / "policies" / name
    if dest.exists():
        shutil.rmtree(dest)
    policy.save(dest)
    for i, run in enumerate(runs):
        _ship_logs(run, f"{name}-member{i}")
    return dest


def ship(run: Path, name: str | None = None) -> Path:
    _, meta = finished_policy(run)
    name = name or meta["name"]
    dest = ROOT / "assets" / "policies" / name
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy(run / "policy" / WEIGHTS_FILE, dest / WEIGHTS_FILE)
    shipped = json.loads((run / "policy" / META_FILE).read_text())
    if name != shipped.get("name"):
        shipped = {**shipped, "name": name, "trained_as": shipped.get("name")}
    (dest / META_FILE).write_text(json.dumps(shipped, indent=1) + "\n")
    _ship_logs(run, name)
    return dest


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("names", nargs="*", default=list(NAMES))
    p.add_argument("--runs", type=Path, default=ROOT / "runs")
    p.add_argument("--as", dest="as_name", default=None, metavar="NAME", help="ship the one run NAME under this name")
    p.add_argument("--ensemble", action="store_true", help="ship the runs as one mean-action ensemble named --as")
    args = p.parse_args()
    if args.ensemble:
        if args.as_name is None or len(args.names) < 2:
            p.error(f"--ensemble: give two or more runs and --as NAME, got {len(args.names)} run(s) and "
                    f"--as {args.as_name}")
        try:
            dest = ship_ensemble([args.runs / n for n in args.names], args.as_name)
        except (ValueError, FileNotFoundError) as exc:
            p.error(str(exc))
        print(f"{args.as_name}: {len(args.names)} members shipped to {dest.relative_to(ROOT)}")
        return
    if args.as_name is not None and len(args.names) != 1:
        p.error(f"--as {args.as_name}: give exactly one run, got {len(args.names)}")
    for name in args.names:
        print(f"{name}: shipped to {ship(args.runs / name, args.as_name).relative_to(ROOT)}")


if __name__ == "__main__":
    main()
