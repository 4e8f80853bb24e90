"""Copy finished training runs into the repository: the policies and their training logs.

    .venv/bin/python scripts/ship_policies.py [--runs runs] [NAME ...]
    .venv/bin/python scripts/ship_policies.py --runs runs/ablation ours-seed1 --as ours-zeroshot

For each run ``runs/<name>/`` (default: the three shipped names) this copies ``policy/actor.npz``
and ``policy/policy.json`` to ``assets/policies/<name>/`` and ``episodes.csv`` plus
``metadata.json`` to ``docs/results/training/``, after checking that the run reached its step
budget and that the policy loads (without unpickling) and fits the environment it was trained in
(with the observation and action it was trained for). ``--as`` ships one run under another name:
the policy's ``name`` becomes it and ``trained_as`` keeps the run's.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

from uavnav_mj.config import WORLDS, EnvConfig
from uavnav_mj.policy import META_FILE, WEIGHTS_FILE, Policy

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
    logs = ROOT / "docs" / "results" / "training"
    logs.mkdir(parents=True, exist_ok=True)
    shutil.copy(run / "episodes.csv", logs / f"{name}-episodes.csv")
    shutil.copy(run / "metadata.json", logs / f"{name}-metadata.json")
    return dest


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("names", nargs="*", default=list(NAMES))
    p.add_argument("--runs", type=Path, default=ROOT / "runs")
    p.add_argument("--as", dest="as_name", default=None, metavar="NAME", help="ship the one run NAME under this name")
    args = p.parse_args()
    if args.as_name is not None and len(args.names) != 1:
        p.error(f"--as {args.as_name}: give exactly one run, got {len(args.names)}")
    for name in args.names:
        print(f"{name}: shipped to {ship(args.runs / name, args.as_name).relative_to(ROOT)}")


if __name__ == "__main__":
    main()
