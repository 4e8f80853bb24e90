"""Shipped policies: an actor's weights as a plain ``.npz`` plus JSON metadata, evaluated in NumPy.

Loading never unpickles anything (``np.load(..., allow_pickle=False)`` and ``json``), so a policy
file from a stranger cannot run code. :meth:`Policy.load` also reads the actor of a
Stable-Baselines3 TD3 or SAC model ``.zip`` the same way (:func:`load_sb3_zip`): only the weights
(``policy.pth`` through ``torch.load(..., weights_only=True)``) and the readable JSON entries of the
zip's ``data`` file; its pickled entries are never decoded. The metadata records the environment configuration the
policy was trained in; :meth:`Policy.check_env` compares the parts of it that define what the
policy's observation and action *mean* (speed, rate and sensing limits, quadrotor, controller)
with the environment it is about to drive, and raises on any mismatch. The world (arena size,
obstacles, target motion) and the decision rate may differ: zero-shot transfer to other worlds
and the 10 Hz query are what the benchmark measures.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import math
import re
import zipfile
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from uavnav_mj.core.config import OBSERVATIONS, EnvConfig
from uavnav_mj.task.observation import bounds as observation_bounds
from uavnav_mj.task.observation import obs_dim

FORMAT = "uavnav_mj.policy/1"
WEIGHTS_FILE = "actor.npz"
META_FILE = "policy.json"
MEMBERS_KEY = "members"
"""``policy.json`` of an :class:`EnsemblePolicy`: the sub-folders of its members."""
DEFAULT_POLICY = "mptd3-pbrs-random"

SB3_FORMAT = "sb3-zip"
"""``metadata["format"]`` of a policy read from a Stable-Baselines3 model zip."""

# EnvConfig fields that fix what the observation and the action mean.
INTERFACE_FIELDS = ("dt", "v_max", "a_max", "omega_max", "r_cap", "altitude", "r_uav", "gains", "observation",
                    "action")
LATER_FIELDS = {"observation": "paper", "action": "paper"}
"""Interface fields added after policies were shipped, and what a policy without them was trained with."""

ACTION_DIM = 2
"""The environment's action size (``observation.obs_dim(variant)`` is the observation's)."""
OBS_DIMS = sorted({obs_dim(variant) for variant in OBSERVATIONS})
"""The observation sizes of the variants (an SB3 zip's actor must map one of them)."""


def _leaky_relu(x: np.ndarray) -> np.ndarray:
    return np.where(x >= 0.0, x, 0.01 * x)


ACTIVATIONS = {
    "relu": lambda x: np.maximum(x, 0.0),
    "tanh": np.tanh,
    "elu": lambda x: np.where(x > 0.0, x, np.expm1(np.minimum(x, 0.0))),
    "leaky_relu": _leaky_relu,
    "sigmoid": lambda x: 0.5 * (1.0 + np.tanh(0.5 * x)),
    "silu": lambda x: x * 0.5 * (1.0 + np.tanh(0.5 * x)),
}
"""Hidden-layer activations a policy may use (torch's defaults: LeakyReLU slope 0.01, ELU alpha 1)."""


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


POLICY_ALIASES = {"ours-zeroshot": "mptd3-corners-ensemble", "ours-ego": "mptd3-corners-ego",
                  "ours-corners": "mptd3-corners"}
"""Names of shipped policies before 1.0 -> their names now: committed results that name the old
ones still load (``Policy.load("ours-zeroshot")`` is the ensemble)."""


def shipped_policy_dir(name: str) -> Path:
    """The folder of the shipped policy ``name`` (or of the policy an old name in :data:`POLICY_ALIASES` means)."""
    return _policies_root() / POLICY_ALIASES.get(name, name)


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


def _interface_diffs(a: Mapping[str, Any], b: Mapping[str, Any]) -> list[str]:
    """The ``INTERFACE_FIELDS`` in which two environment configurations (as dicts) differ, or that one
    lacks (the fields added later taken as the paper's where absent)."""
    a, b = {**LATER_FIELDS, **a}, {**LATER_FIELDS, **b}
    return [f for f in INTERFACE_FIELDS if f not in a or f not in b or _values_differ(a[f], b[f])]


class Policy:
    """A deterministic MLP actor ``obs (18,) or (29,) -> action in [-1, 1]^2`` (hidden layers with
    ``activation``, ReLU unless the metadata says otherwise; tanh out)."""

    def __init__(self, weights: list[np.ndarray], biases: list[np.ndarray], metadata: dict[str, Any],
                 activation: str | None = None) -> None:
        activation = activation or str(metadata.get("activation", "relu"))
        if activation not in ACTIVATIONS:
            raise ValueError(f"activation {activation!r} is not one of {sorted(ACTIVATIONS)}")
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
        self.activation = activation
        self._act = ACTIVATIONS[activation]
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
            x = self._act(x) if i < last else np.tanh(x)
        return x

    def digest(self) -> str:
        """sha256 of the weights and the activation: the same digest, the same actor."""
        h = hashlib.sha256(self.activation.encode())
        for w, b in zip(self.weights, self.biases):
            h.update(np.ascontiguousarray(w, dtype=np.float64).tobytes())
            h.update(np.ascontiguousarray(b, dtype=np.float64).tobytes())
        return h.hexdigest()

    def __getstate__(self) -> dict[str, Any]:  # the activation function is looked up again on unpickling
        return {k: v for k, v in self.__dict__.items() if k != "_act"}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._act = ACTIVATIONS[self.activation]

    # -- files -----------------------------------------------------------------------------------
    def save(self, directory: str | Path) -> Path:
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        arrays = {}
        for i, (w, b) in enumerate(zip(self.weights, self.biases)):
            arrays[f"w{i}"] = w.astype(np.float32)
            arrays[f"b{i}"] = b.astype(np.float32)
        np.savez(directory / WEIGHTS_FILE, **arrays)
        meta = {**self.metadata, "format": FORMAT, "layers": [list(w.shape) for w in self.weights],
                "activation": self.activation}
        (directory / META_FILE).write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")
        return directory

    @classmethod
    def load(cls, path: str | Path) -> Policy:
        """Load from a directory holding ``actor.npz`` and ``policy.json`` (or an :class:`EnsemblePolicy`'s
        ``policy.json`` and member folders), a shipped policy's name, or a Stable-Baselines3 TD3 / SAC
        model ``.zip`` (:func:`load_sb3_zip`). A missing policy raises
        ``FileNotFoundError``, a malformed one ``ValueError``, each in one line naming the file."""
        directory = Path(path)
        if directory.suffix == ".zip" or zipfile.is_zipfile(directory):
            return load_sb3_zip(directory)
        if directory.is_file():
            raise ValueError(f"policy {str(path)!r} is a file but not a zip; expected a policy directory "
                             f"({META_FILE} + {WEIGHTS_FILE}), a shipped policy's name or {_SB3_EXPECTED}")
        if not (directory / META_FILE).is_file():
            shipped = shipped_policy_dir(str(path))
            if not (shipped / META_FILE).is_file():
                raise FileNotFoundError(
                    f"policy {str(path)!r}: no {META_FILE} there and no shipped policy of that name "
                    f"(shipped: {shipped_policies()})"
                )
            directory = shipped
        try:
            meta = json.loads((directory / META_FILE).read_text())
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ValueError(f"{directory / META_FILE}: not readable JSON ({exc})") from None
        if not isinstance(meta, dict) or meta.get("format") != FORMAT:
            got = meta.get("format") if isinstance(meta, dict) else type(meta).__name__
            raise ValueError(f"{directory / META_FILE}: format {got!r}, expected {FORMAT!r}")
        if MEMBERS_KEY in meta:
            return EnsemblePolicy.load_members(directory, meta)
        try:
            with np.load(directory / WEIGHTS_FILE, allow_pickle=False) as npz:
                n = len(meta["layers"])
                weights = [npz[f"w{i}"] for i in range(n)]
                biases = [npz[f"b{i}"] for i in range(n)]
        except FileNotFoundError:
            raise FileNotFoundError(f"policy {str(path)!r}: {directory / WEIGHTS_FILE} is missing") from None
        except (OSError, KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"{directory / WEIGHTS_FILE}: expected arrays w0, b0, ... for the layers of "
                             f"{META_FILE} ({type(exc).__name__}: {exc})") from None
        try:
            return cls(weights, biases, meta)
        except ValueError as exc:
            raise ValueError(f"{directory}: {exc}") from None

    @classmethod
    def from_sb3(cls, model: Any, metadata: dict[str, Any]) -> Policy:
        """Extract the deterministic actor of an SB3 TD3 model (``Flatten`` features, ``Linear``/ReLU, tanh)."""
        from torch import nn

        layers = [m for m in model.actor.mu.modules() if isinstance(m, nn.Linear)]
        weights = [m.weight.detach().cpu().numpy().T for m in layers]
        biases = [m.bias.detach().cpu().numpy() for m in layers]
        return cls(weights, biases, metadata)

    # -- compatibility ---------------------------------------------------------------------------
    def env_options(self) -> dict[str, Any]:
        """The environment options the policy's observation and action need (``observation``,
        ``action``: what it was trained with; the paper's for policies that predate them or record
        no environment), to pass to ``UavNavEnv``."""
        trained = self.metadata.get("env_config")
        trained = {**LATER_FIELDS, **(trained if isinstance(trained, Mapping) else {})}
        if self.metadata.get("format") == SB3_FORMAT:
            # a zip records no environment: its observation space's bounds name the variant where it has
            # them (each variant's differ), else a size that only one variant has
            if self.metadata.get("observation") in OBSERVATIONS:
                trained["observation"] = self.metadata["observation"]
            elif self.obs_dim != obs_dim("paper"):
                trained["observation"] = next(v for v in OBSERVATIONS if obs_dim(v) == self.obs_dim)
        return {name: trained[name] for name in LATER_FIELDS}

    def check_env(self, config: EnvConfig) -> None:
        """Raise ``ValueError`` if ``config`` gives the observation or action another meaning.

        A policy read from an SB3 zip records no environment configuration: only its observation
        and action sizes are checked (they were checked against the zip's spaces on loading), and
        the observation variant that the zip's saved bounds name, where they name one."""
        size = obs_dim(config.observation)
        if self.obs_dim != size or self.action_dim != ACTION_DIM:
            raise ValueError(f"policy {self.name!r} maps {self.obs_dim} observations to {self.action_dim} actions; "
                             f"the environment (observation={config.observation!r}) has {size} and {ACTION_DIM}")
        if self.metadata.get("format") == SB3_FORMAT:
            named = self.metadata.get("observation")
            if named is not None and named != config.observation:
                raise ValueError(f"policy {self.name!r} was trained on observation={named!r} (its zip's bounds say "
                                 f"so); the environment gives observation={config.observation!r}")
            return
        trained = self.metadata.get("env_config")
        if not isinstance(trained, Mapping):
            raise ValueError(f"policy {self.name!r} has no env_config in its metadata")
        current = config_to_dict(config)
        trained = {**LATER_FIELDS, **trained}
        diffs = [f"{field}: policy {trained.get(field)!r} vs env {current[field]!r}"
                 for field in _interface_diffs(trained, current)]
        if diffs:
            raise ValueError(f"policy {self.name!r} was trained for another environment interface: " + "; ".join(diffs))


class EnsemblePolicy(Policy):
    """The mean action of two or more policies of one interface (the same observation, action and
    environment interface: :meth:`Policy.check_env` holds for each where it holds for the first).

    On disk, a policy directory whose ``policy.json`` lists ``members``, the sub-folders that hold
    each member as a policy directory; :meth:`Policy.load` reads either kind."""

    def __init__(self, members: list[Policy], metadata: dict[str, Any]) -> None:
        members = list(members)
        if len(members) < 2:
            raise ValueError(f"an ensemble needs at least 2 member policies, got {len(members)}")
        first = members[0]
        for i, m in enumerate(members):
            if isinstance(m, EnsemblePolicy) or not isinstance(m, Policy):
                raise ValueError(f"member {i} ({m!r}) is not a single Policy")
            if not isinstance(m.metadata.get("env_config"), Mapping):
                raise ValueError(f"member {i} ({m.name!r}) records no env_config (an SB3 zip?): its interface "
                                 "cannot be checked against the others'")
            if (m.obs_dim, m.action_dim) != (first.obs_dim, first.action_dim):
                raise ValueError(f"member {i} ({m.name!r}) maps {m.obs_dim} observations to {m.action_dim} actions, "
                                 f"member 0 ({first.name!r}) {first.obs_dim} to {first.action_dim}")
            diffs = _interface_diffs(first.metadata["env_config"], m.metadata["env_config"])
            if diffs:
                raise ValueError(f"member {i} ({m.name!r}) has another environment interface than member 0 "
                                 f"({first.name!r}): {', '.join(diffs)} differ")
        self.members = members
        self.metadata = {**metadata, "env_config": first.metadata["env_config"],
                         MEMBERS_KEY: [f"member{i}" for i in range(len(members))]}
        self.activation = first.activation
        self.obs_dim, self.action_dim = first.obs_dim, first.action_dim

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return np.mean([m(obs) for m in self.members], axis=0)

    def digest(self) -> str:
        """sha256 of the members' digests, in their order."""
        h = hashlib.sha256(b"mean-ensemble")
        for m in self.members:
            h.update(m.digest().encode())
        return h.hexdigest()

    def __getstate__(self) -> dict[str, Any]:
        return dict(self.__dict__)

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)

    def save(self, directory: str | Path) -> Path:
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        for sub, m in zip(self.metadata[MEMBERS_KEY], self.members):
            m.save(directory / sub)
        meta = {**self.metadata, "format": FORMAT}
        (directory / META_FILE).write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")
        return directory

    @classmethod
    def load_members(cls, directory: Path, meta: dict[str, Any]) -> EnsemblePolicy:
        """The ensemble whose ``policy.json`` in ``directory`` is ``meta``: each listed member from its sub-folder."""
        subs = meta[MEMBERS_KEY]
        if not isinstance(subs, list) or not all(isinstance(x, str) and x and Path(x).name == x for x in subs):
            raise ValueError(f"{directory / META_FILE}: {MEMBERS_KEY} must list sub-folder names, got {subs!r}")
        root = directory.resolve()
        outside = [x for x in subs if (directory / x).resolve().parent != root]
        if outside:
            raise ValueError(f"{directory / META_FILE}: member folders {outside} lead outside the ensemble's folder")
        missing = [x for x in subs if not (directory / x / META_FILE).is_file()]
        if missing:
            raise FileNotFoundError(f"ensemble {str(directory)!r}: member folders {missing} hold no {META_FILE}")
        try:
            return cls([Policy.load(directory / x) for x in subs], meta)
        except ValueError as exc:
            raise ValueError(f"{directory}: {exc}") from None


# ---------------------------------------------------------------------------------- SB3 zips
_SB3_EXPECTED = ("a Stable-Baselines3 TD3 or SAC model zip (policy.pth with actor.mu.* (TD3) or actor.latent_pi.* "
                 "and actor.mu.* (SAC) weights, and its JSON data file)")
_TORCH_ACTIVATION = re.compile(r"torch\.nn\.modules\.activation\.(\w+)")
_SB3_ACTIVATIONS = {"ReLU": "relu", "Tanh": "tanh", "ELU": "elu", "LeakyReLU": "leaky_relu", "Sigmoid": "sigmoid",
                    "SiLU": "silu"}


def _readable(entry: Any) -> Any:
    """An SB3 ``data`` entry as JSON gives it; a pickled entry (``":serialized:"``) keeps only its
    readable fields (SB3 writes them beside the pickle), never the pickle itself."""
    if isinstance(entry, dict) and ":serialized:" in entry:
        return {k: v for k, v in entry.items() if k != ":serialized:"}
    return entry


def _box(entry: Any) -> tuple[list[int] | None, np.ndarray | None, np.ndarray | None]:
    """(shape, low, high) of a gymnasium Box from its readable fields (None where not given)."""
    entry = _readable(entry)
    if not isinstance(entry, dict):
        return None, None, None
    shape = entry.get("_shape")

    def array(text: Any) -> np.ndarray | None:
        if not isinstance(text, str):
            return None
        try:
            return np.array(text.replace("[", " ").replace("]", " ").split(), dtype=np.float64)
        except ValueError:
            return None

    return (list(shape) if isinstance(shape, list) else None), array(entry.get("low")), array(entry.get("high"))


def _layers(sd: dict[str, Any], prefix: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """The Linear layers ``{prefix}{i}.weight/bias`` of an ``nn.Sequential`` in index order."""
    pattern = re.compile(re.escape(prefix) + r"(\d+)\.weight$")
    idx = sorted(int(m.group(1)) for k in sd if (m := pattern.match(k)))
    return [(sd[f"{prefix}{i}.weight"], sd[f"{prefix}{i}.bias"]) for i in idx]


def load_sb3_zip(path: str | Path) -> Policy:
    """The deterministic actor of a Stable-Baselines3 TD3 or SAC model zip as a :class:`Policy`.

    TD3: ``actor.mu`` (Linear layers with the hidden activation, tanh out). SAC: ``actor.latent_pi``
    then ``actor.mu``, and the tanh of that mean (``predict(..., deterministic=True)``). The hidden
    activation is read from the readable ``policy_kwargs`` in the zip's ``data`` (ReLU, SB3's
    default, when it names none); layer sizes come from the weights' shapes. The zip's spaces must
    be the environment's: Box(18,) (Box(29,) for "metric-motion") observations and Box(2,) actions in [-1, 1]. Raises
    ``FileNotFoundError`` / ``ValueError`` in one line naming the file and what was expected."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"policy {str(path)!r}: no such file (expected {_SB3_EXPECTED})")
    try:
        with zipfile.ZipFile(path) as zf:
            names = set(zf.namelist())
            missing = [n for n in ("policy.pth", "data") if n not in names]
            if missing:
                raise ValueError(f"{path}: no {' or '.join(missing)} in the zip; expected {_SB3_EXPECTED}")
            weights_bytes, data_bytes = zf.read("policy.pth"), zf.read("data")
            version = zf.read("_stable_baselines3_version").decode(errors="replace").strip() if (
                "_stable_baselines3_version" in names) else None
    except (zipfile.BadZipFile, OSError) as exc:
        raise ValueError(f"{path}: not a readable zip ({exc}); expected {_SB3_EXPECTED}") from None
    try:
        data = json.loads(data_bytes)
        if not isinstance(data, dict):
            raise ValueError("not a JSON object")
    except (ValueError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: its data file is not SB3's JSON ({exc}); expected {_SB3_EXPECTED}") from None
    try:
        import torch
    except ImportError:
        raise ValueError(f"{path}: reading a Stable-Baselines3 zip needs torch, which is not installed "
                         "(pip install 'uavnav_mj[train]')") from None
    try:
        sd = torch.load(io.BytesIO(weights_bytes), map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises UnpicklingError, RuntimeError, EOFError, ... on a bad file
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        raise ValueError(f"{path}: policy.pth is not a weights-only state dict ({type(exc).__name__}: {msg}); "
                         f"expected {_SB3_EXPECTED}") from None
    if not isinstance(sd, dict):
        raise ValueError(f"{path}: policy.pth holds a {type(sd).__name__}, not a state dict; expected {_SB3_EXPECTED}")
    sd = {k: v.detach().cpu().numpy().astype(np.float64) for k, v in sd.items() if isinstance(v, torch.Tensor)}

    if any(k.startswith("actor.latent_pi.") for k in sd):
        algorithm = "SAC"
        if data.get("use_sde") or "actor.log_std" in sd:
            raise ValueError(f"{path}: a SAC actor with gSDE (use_sde=True) is not supported; expected "
                             f"{_SB3_EXPECTED}")
        if "actor.mu.weight" not in sd or "actor.mu.bias" not in sd:
            raise ValueError(f"{path}: SAC weights without actor.mu.weight / actor.mu.bias; expected {_SB3_EXPECTED}")
        layers = [*_layers(sd, "actor.latent_pi."), (sd["actor.mu.weight"], sd["actor.mu.bias"])]
    elif any(k.startswith("actor.mu.") for k in sd):
        algorithm = "TD3"
        layers = _layers(sd, "actor.mu.")
    else:
        raise ValueError(f"{path}: policy.pth has no actor weights ({len(sd)} tensors, e.g. "
                         f"{sorted(sd)[:3]}); expected {_SB3_EXPECTED}")
    extractor = [k for k in sd if k.startswith("actor.features_extractor.")]
    if extractor:
        raise ValueError(f"{path}: the actor has a features extractor with weights ({extractor[0]}); expected "
                         "a flat-observation MLP actor")

    kwargs = _readable(data.get("policy_kwargs") or {})
    activation = "relu"
    if isinstance(kwargs, dict) and "activation_fn" in kwargs:
        found = _TORCH_ACTIVATION.search(str(kwargs["activation_fn"]))
        if found is None or found.group(1) not in _SB3_ACTIVATIONS:
            raise ValueError(f"{path}: activation_fn {kwargs['activation_fn']!r} is not supported; expected one of "
                             f"torch.nn.{', torch.nn.'.join(_SB3_ACTIVATIONS)}")
        activation = _SB3_ACTIVATIONS[found.group(1)]

    for key, sizes, bounds in (("observation_space", OBS_DIMS, None), ("action_space", [ACTION_DIM], (-1.0, 1.0))):
        shape, low, high = _box(data.get(key))
        if shape is not None and (len(shape) != 1 or shape[0] not in sizes):
            raise ValueError(f"{path}: {key} has shape {tuple(shape)}, the environment's is "
                             f"{' or '.join(f'({n},)' for n in sizes)}")
        if bounds is not None and low is not None and high is not None and not (
                np.allclose(low, bounds[0]) and np.allclose(high, bounds[1])):
            raise ValueError(f"{path}: {key} bounds {low.tolist()} .. {high.tolist()}, expected "
                             f"[{bounds[0]:g}, {bounds[1]:g}] like the environment's")

    num_timesteps = data.get("num_timesteps")
    meta = {"name": path.stem, "format": SB3_FORMAT, "algorithm": algorithm, "source": str(path),
            "sb3_version": version, "activation": activation,
            "num_timesteps": num_timesteps if isinstance(num_timesteps, int) else None}
    _, low, high = _box(data.get("observation_space"))
    if low is not None and high is not None:
        named = [v for v, (lo, hi) in ((v, observation_bounds(v)) for v in OBSERVATIONS)
                 if lo.shape == low.shape and np.allclose(low, lo) and np.allclose(high, hi)]
        if len(named) == 1:
            meta["observation"] = named[0]
    try:
        policy = Policy([w.T for w, _ in layers], [b for _, b in layers], meta, activation=activation)
    except ValueError as exc:
        raise ValueError(f"{path}: the {algorithm} actor's layers do not chain ({exc}); expected {_SB3_EXPECTED}"
                         ) from None
    if policy.obs_dim not in OBS_DIMS or policy.action_dim != ACTION_DIM:
        raise ValueError(f"{path}: the {algorithm} actor maps {policy.obs_dim} observations to {policy.action_dim} "
                         f"actions; the environment has {' or '.join(map(str, OBS_DIMS))} and {ACTION_DIM}")
    return policy
