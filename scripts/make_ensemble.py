"""Build a mean-action ensemble of finished training runs' policies (``uavnav_mj.policy.EnsemblePolicy``).

    .venv/bin/python scripts/make_ensemble.py --name ours-ensemble --out runs/ablation/ego-ensemble/policy \
        runs/ablation/ego-seed0 runs/ablation/ego-seed1 runs/ablation/ego-seed2

Each run must have reached its step budget, and its policy must fit the environment it was trained in
(as ``scripts/ship_policies.py`` checks); the members must share one interface. The ensemble's
``policy.json`` records its members' runs and names, and each member's own metadata is kept in its
sub-folder.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from uavnav_mj.config import WORLDS, EnvConfig
from uavnav_mj.policy import EnsemblePolicy, Policy


def member(run: Path) -> Policy:
    """The finished run's policy, checked against the environment it was trained in."""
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
    return policy


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("runs", type=Path, nargs="+", help="training run folders (runs/...), two or more")
    p.add_argument("--name", required=True, help="the ensemble's policy name")
    p.add_argument("--out", type=Path, required=True, help="the policy folder to write")
    args = p.parse_args()
    out = args.out.resolve()
    inside = [str(r) for r in args.runs if out == r.resolve() or r.resolve() in out.parents]
    if inside:
        p.error(f"--out {args.out} lies inside the member run {inside[0]}: it would overwrite that run's files")
    try:
        members = [member(run) for run in args.runs]
        ensemble = EnsemblePolicy(members, {"name": args.name, "algorithm": "mean action of MPTD3 actors",
                                            "member_runs": [str(r) for r in args.runs],
                                            "member_names": [m.name for m in members]})
    except (ValueError, FileNotFoundError) as exc:
        p.error(str(exc))
    print(f"{args.name}: {len(members)} members -> {ensemble.save(args.out)}")


if __name__ == "__main__":
    main()
