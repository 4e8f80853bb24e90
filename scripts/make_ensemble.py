"""Build a mean-action ensemble of finished training runs' policies (``uavnav_mj.policies.policy.EnsemblePolicy``).

    .venv/bin/python scripts/make_ensemble.py --name ours-ensemble --out runs/ablation/ego-ensemble/policy \
        runs/ablation/ego-seed0 runs/ablation/ego-seed1 runs/ablation/ego-seed2

Each run must have reached its step budget, and its policy must fit the environment it was trained in
(``uavnav_mj.train.runs.finished_policy``, which ``scripts/ship_policies.py`` applies too); the members must
share one interface. The ensemble's ``policy.json`` records its members' runs and names, and each member's
own metadata is kept in its sub-folder.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from uavnav_mj.train.runs import ensemble_of_runs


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
        ensemble = ensemble_of_runs(args.runs, args.name)
    except (ValueError, FileNotFoundError) as exc:
        p.error(str(exc))
    print(f"{args.name}: {len(ensemble.members)} members -> {ensemble.save(args.out)}")


if __name__ == "__main__":
    main()
