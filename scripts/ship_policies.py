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
import re
import shutil
from pathlib import Path

from uavnav_mj.policies.policy import META_FILE, WEIGHTS_FILE
from uavnav_mj.train.runs import ensemble_of_runs, finished_policy

ROOT = Path(__file__).resolve().parents[1]

NAMES = ("mptd3-pbrs-random", "mptd3-pbrs-fixed", "mptd3-baseline-random")


_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")
_LOG = re.compile(r"(?:-member\d+)?-(?:episodes\.csv|metadata\.json)")


def policy_dest(name: str) -> Path:
    """``assets/policies/<name>``; ``ValueError`` unless ``name`` is a plain folder name."""
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise ValueError(f"policy name {name!r}: expected a plain folder name (letters, digits, '.', '_' and '-', "
                         "starting with a letter or a digit)")
    return ROOT / "assets" / "policies" / name


def _check_runs(runs: list[Path], dest: Path) -> None:
    """Every run has the logs that ship beside its policy, and none lies inside ``dest`` (which is replaced)."""
    for run in runs:
        missing = [f for f in ("episodes.csv", "metadata.json") if not (run / f).is_file()]
        if missing:
            raise ValueError(f"{run}: no {' or '.join(missing)} to ship beside its policy")
        if dest.resolve() == run.resolve() or dest.resolve() in run.resolve().parents:
            raise ValueError(f"{run} lies inside {dest}, which shipping replaces")


def _replace(dest: Path, write) -> None:
    """Fill a fresh folder beside ``dest`` with ``write(folder)``, then swap it in for ``dest``: a failure
    while writing leaves ``dest`` as it was."""
    new, old = dest.with_name(f".{dest.name}.new"), dest.with_name(f".{dest.name}.old")
    for d in (new, old):
        if d.exists():
            shutil.rmtree(d)
    try:
        write(new)
    except BaseException:
        shutil.rmtree(new, ignore_errors=True)
        raise
    if dest.exists():
        dest.rename(old)
    new.rename(dest)
    shutil.rmtree(old, ignore_errors=True)


def _ship_logs(name: str, runs: list[Path], stems: list[str]) -> None:
    """Each run's episode log and metadata as ``<stem>-*``, after removing the logs shipped before under
    ``name`` (a single run's ``<name>-*`` or an ensemble's ``<name>-member<i>-*``)."""
    logs = ROOT / "docs" / "results" / "training"
    logs.mkdir(parents=True, exist_ok=True)
    for f in logs.iterdir():
        if f.name.startswith(name) and _LOG.fullmatch(f.name[len(name):]):
            f.unlink()
    for run, stem in zip(runs, stems):
        shutil.copy(run / "episodes.csv", logs / f"{stem}-episodes.csv")
        shutil.copy(run / "metadata.json", logs / f"{stem}-metadata.json")


def ship_ensemble(runs: list[Path], name: str) -> Path:
    """Ship the runs as one ensemble policy ``name``: ``assets/policies/<name>/`` is replaced by it."""
    dest = policy_dest(name)
    _check_runs(runs, dest)
    policy = ensemble_of_runs(runs, name)
    _replace(dest, policy.save)
    _ship_logs(name, runs, [f"{name}-member{i}" for i in range(len(runs))])
    return dest


def ship(run: Path, name: str | None = None) -> Path:
    """Ship one run's policy as ``name`` (default: the run's own): ``assets/policies/<name>/`` is replaced."""
    _, meta = finished_policy(run)
    name = meta["name"] if name is None else name
    dest = policy_dest(name)
    _check_runs([run], dest)
    shipped = json.loads((run / "policy" / META_FILE).read_text())
    if name != shipped.get("name"):
        shipped = {**shipped, "name": name, "trained_as": shipped.get("name")}

    def write(folder: Path) -> None:
        folder.mkdir(parents=True)
        shutil.copy(run / "policy" / WEIGHTS_FILE, folder / WEIGHTS_FILE)
        (folder / META_FILE).write_text(json.dumps(shipped, indent=1) + "\n")

    _replace(dest, write)
    _ship_logs(name, [run], [name])
    return dest


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("names", nargs="*",
                   help=f"run folders under --runs (default, without --ensemble: {' '.join(NAMES)})")
    p.add_argument("--runs", type=Path, default=ROOT / "runs")
    p.add_argument("--as", dest="as_name", default=None, metavar="NAME",
                   help="ship the one run given under this name; with --ensemble, the ensemble's name")
    p.add_argument("--ensemble", action="store_true", help="ship the runs as one mean-action ensemble named --as")
    args = p.parse_args(argv)
    try:
        if args.ensemble:
            if args.as_name is None or len(args.names) < 2:
                p.error(f"--ensemble: give two or more runs and --as NAME, got {len(args.names)} run(s) and "
                        f"--as {args.as_name}")
            dest = ship_ensemble([args.runs / n for n in args.names], args.as_name)
            print(f"{args.as_name}: {len(args.names)} members shipped to {dest.relative_to(ROOT)}")
            return
        names = args.names or list(NAMES)
        if args.as_name is not None and len(names) != 1:
            p.error(f"--as {args.as_name}: give exactly one run, got {len(names)}")
        for name in names:
            print(f"{name}: shipped to {ship(args.runs / name, args.as_name).relative_to(ROOT)}")
    except (ValueError, OSError) as exc:
        p.error(str(exc))


if __name__ == "__main__":
    main()
