"""Shipped policies: an actor's weights as a plain ``.npz`` plus JSON metadata, evaluated in NumPy.

Loading never unpickles anything (``np.load(..., allow_pickle=False)`` and ``json``), so a policy
file from a stranger cannot run code. The metadata records the environment configuration the
policy was trained in; :meth:`Policy.check_env` compares the parts of it that define what the
policy's observation and action *mean* (speed, rate and sensing limits, quadrotor, controller)
with the environment it is about to drive, and raises on any mismatch. The world (arena size,
obstacles, target motion) and the decision rate may differ: zero-shot transfer to other worlds
and the 10 Hz query are what the benchmark measures.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from uavnav_mj.config import EnvConfig

FORMAT = "uavnav_mj.policy/1"
WEIGHTS_FILE = "actor.npz"
META_FILE = "policy.json"
DEFAULT_POLICY = "mptd3-pbrs-random"

# EnvConfig fields that fix what the observation and the action mean.
INTERFACE_FIELDS = ("dt", "v_max", "a_max", "omega_max", "r_cap", "altitude", "r_uav", "gains")


def config_to_dict(cfg: Any) -> Any:
    """A JSON-able dict of a (nested) config dataclass; tuples become lists."""
    if dataclasses.is_dataclass(cfg) and not isinstance(cfg, type):
        out = {"__type__": type(cfg).__name__}
        out.update({f.name: config_to_dict(getattr(cfg, f.name)) for f in dataclasses.fields(cfg)})
        return out
    if isinstance(cfg, (tuple, list)):
        return [config_to_dict(v) for v in cfg]
    return cfg


def _policies_root() -> Path:
    return Path(str(resources.files("uavnav_mj.assets").joinpath("policies")))


def shipped_policy_dir(name: str) -> Path:
    return _policies_root() / name


def shipped_policies() -> list[str]:
    root = _policies_root()
    return sorted(p.name for p in root.iterdir() if (p / META_FILE).is_file()) if root.is_dir() else []


def _values_differ(a: Any, b: Any) -> bool:
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        return a.keys() != b.keys() or any(_values_differ(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) != len(b) or any(_values_differ(x, y) for x, y in zip(a, b))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return not math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)
    return a != b


class Policy:
    """A deterministic MLP actor ``obs (18,) -> action in [-1, 1]^2`` (ReLU hidden layers, tanh out)."""

    def __init__(self, weights: list[np.ndarray], biases: list[np.ndarray], metadata: dict[str, Any]) -> None:
        if len(weights) != len(biases) or not weights:
            raise ValueError(f"a policy needs matching weight and bias lists, got {len(weights)} and {len(biases)}")
        for i, (w, b) in enumerate(zip(weights, biases)):
            if w.ndim != 2 or b.shape != (w.shape[1],):
                raise ValueError(f"layer {i}: weight {w.shape} and bias {b.shape} do not form a (in, out) layer")
            if i and w.shape[0] != weights[i - 1].shape[1]:
                raise ValueError(
                    f"layer {i} takes {w.shape[0]} inputs but layer {i - 1} gives {weights[i - 1].shape[1]}")
        self.weights = [np.ascontiguousarray(w, dtype=np.float64) for w in weights]
        self.biases = [np.ascontiguousarray(b, dtype=np.float64) for b in biases]
        self.metadata = metadata
        self.obs_dim = self.weights[0].shape[0]
        self.action_dim = self.weights[-1].shape[1]

    @property
    def name(self) -> str:
        return str(self.metadata.get("name", "?"))

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float64)
        if x.shape[-1] != self.obs_dim:
            raise ValueError(f"observation has {x.shape[-1]} entries, the policy expects {self.obs_dim}")
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases)):
            x = x @ w + b
            x = np.maximum(x, 0.0) if i < last else np.tanh(x)
        return x

    # -- files -----------------------------------------------------------------------------------
    def save(self, directory: str | Path) -> Path:
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        arrays = {}
        for i, (w, b) in enumerate(zip(self.weights, self.biases)):
            arrays[f"w{i}"] = w.astype(np.float32)
            arrays[f"b{i}"] = b.astype(np.float32)
        np.savez(directory / WEIGHTS_FILE, **arrays)
        meta = {**self.metadata, "format": FORMAT, "layers": [list(w.shape) for w in self.weights]}
        (directory / META_FILE).write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")
        return directory

    @classmethod
    def load(cls, path: str | Path) -> Policy:
        """Load from a directory holding ``actor.npz`` and ``policy.json``, or a shipped policy's name."""
        directory = Path(path)
        if not (directory / META_FILE).is_file():
            shipped = shipped_policy_dir(str(path))
            if not (shipped / META_FILE).is_file():
                raise FileNotFoundError(
                    f"policy {str(path)!r}: no {META_FILE} there and no shipped policy of that name "
                    f"(shipped: {shipped_policies()})"
                )
            directory = shipped
        meta = json.loads((directory / META_FILE).read_text())
        if meta.get("format") != FORMAT:
            raise ValueError(f"{directory / META_FILE}: format {meta.get('format')!r}, expected {FORMAT!r}")
        with np.load(directory / WEIGHTS_FILE, allow_pickle=False) as npz:
            n = len(meta["layers"])
            weights = [npz[f"w{i}"] for i in range(n)]
            biases = [npz[f"b{i}"] for i in range(n)]
        return cls(weights, biases, meta)

    @classmethod
    def from_sb3(cls, model: Any, metadata: dict[str, Any]) -> Policy:
        """Extract the deterministic actor of an SB3 TD3 model (``Flatten`` features, ``Linear``/ReLU, tanh)."""
        from torch import nn

        layers = [m for m in model.actor.mu.modules() if isinstance(m, nn.Linear)]
        weights = [m.weight.detach().cpu().numpy().T for m in layers]
        biases = [m.bias.detach().cpu().numpy() for m in layers]
        return cls(weights, biases, metadata)

    # -- compatibility ---------------------------------------------------------------------------
    def check_env(self, config: EnvConfig) -> None:
        """Raise ``ValueError`` if ``config`` gives the observation or action another meaning."""
        trained = self.metadata.get("env_config")
        if not isinstance(trained, Mapping):
            raise ValueError(f"policy {self.name!r} has no env_config in its metadata")
        current = config_to_dict(config)
        diffs = [
            f"{field}: policy {trained.get(field)!r} vs env {current[field]!r}"
            for field in INTERFACE_FIELDS
            if field not in trained or _values_differ(trained[field], current[field])
        ]
        if diffs:
            raise ValueError(f"policy {self.name!r} was trained for another environment interface: " + "; ".join(diffs))
