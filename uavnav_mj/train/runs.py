"""A finished training run's folder (``python -m uavnav_mj.train --out RUN``: ``RUN/policy/``,
``metadata.json``, ``episodes.csv``), read back: its policy, checked against the world it was trained in,
and the mean-action ensemble of several runs. ``scripts/ship_policies.py`` and ``make_ensemble.py`` build
on it. Imports without the ``train`` extra (no torch)."""

from __future__ import annotations

import json
from pathlib import Path

from uavnav_mj.core.config import EnvConfig
from uavnav_mj.policies.policy import EnsemblePolicy, Policy
from uavnav_mj.worlds.catalog import WORLDS


def finished_policy(run: Path) -> tuple[Policy, dict]:
    """The policy of a training run that reached its step budget, checked against the world it was
    trained in (with the observation and action it was trained for), and the run's metadata;
    ``ValueError`` naming what is missing otherwise."""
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


def ensemble_of_runs(runs: list[Path], name: str) -> EnsemblePolicy:
    """The mean-action ensemble, named ``name``, of the finished runs' policies (each checked as
    :func:`finished_policy` does); its metadata records the member runs and their names."""
    members = [finished_policy(run)[0] for run in runs]
    return EnsemblePolicy(members, {"name": name, "algorithm": "mean action of MPTD3 actors",
                                    "member_runs": [str(r) for r in runs],
                                    "member_names": [m.name for m in members]})
