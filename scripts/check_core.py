"""Check that the core install (``pip install uavnav_mj``, no extras) does its job without torch or SB3.

    python scripts/check_core.py [--block-extras] [--expect-core-only]

Imports every module of the package but the training-only ones (``td3``, ``buffers``), makes and
steps ``uavnav_mj/DenseStatic-v0`` with the ``lidar-cbf`` filter and the shipped NumPy policy
``mptd3-pbrs-random``, evaluates one episode with ``python -m uavnav_mj.eval`` (no video) and
checks that ``python -m uavnav_mj.train`` refuses in one line naming the ``train`` extra.

``--block-extras`` makes the extras' packages (torch, Stable-Baselines3, TensorBoard, Matplotlib,
imageio) unimportable first, to run the check in a full install (tests/test_install.py);
``--expect-core-only`` fails unless they are really absent (a core-only virtual environment,
``.ci/run``). Prints one line and exits 0 on success; exits 1 with the reason otherwise.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import importlib.util
import io
import json
import pkgutil
import sys
import tempfile
import traceback
from pathlib import Path

EXTRA_PACKAGES = {"train": ("torch", "stable_baselines3"), "video": ("imageio", "imageio_ffmpeg")}
EXTRAS = ("torch", "stable_baselines3", "tensorboard", "matplotlib", "imageio", "imageio_ffmpeg", "ray")
"""Top-level packages of the train and video extras."""
EXTRA_ONLY = {"uavnav_mj.train.td3": "train", "uavnav_mj.train.buffers": "train", "uavnav_mj.eval.video": "video"}
"""Modules that need an extra to import (``uavnav_mj.train`` itself imports without it): without it,
each must fail at import in one line naming its extra."""


def _importable(package: str) -> bool:
    """Whether ``package`` is installed and not blocked (``--block-extras`` sets ``sys.modules[name] = None``)."""
    if package in sys.modules:
        return sys.modules[package] is not None
    return importlib.util.find_spec(package) is not None


def check() -> str:
    import gymnasium
    import numpy as np

    import uavnav_mj

    modules = sorted(m.name for m in pkgutil.walk_packages(uavnav_mj.__path__, "uavnav_mj.")
                     if not m.name.startswith("uavnav_mj.assets"))
    core = [m for m in modules if m not in EXTRA_ONLY and not m.endswith("__main__")]
    for name in core:
        importlib.import_module(name)
    for name, extra in EXTRA_ONLY.items():
        if not all(_importable(p) for p in EXTRA_PACKAGES[extra]):
            try:
                importlib.import_module(name)
            except ModuleNotFoundError as exc:
                if f"uavnav_mj[{extra}]" not in str(exc) or "\n" in str(exc):
                    raise AssertionError(f"import {name} without the {extra} extra: {exc!r}") from None
            else:
                raise AssertionError(f"import {name} worked without the {extra} extra")

    from uavnav_mj.policies.methods import method
    from uavnav_mj.policies.policy import Policy

    m = method("lidar-cbf")
    env = gymnasium.make("uavnav_mj/DenseStatic-v0", decision_hz=m.decision_hz, velocity_filter=m.make_filter())
    policy = Policy.load("mptd3-pbrs-random")
    obs, _ = env.reset(seed=0)
    action = policy(obs)
    if action.shape != (2,) or not np.all(np.abs(action) <= 1.0):
        raise AssertionError(f"policy action {action!r}: expected 2 entries in [-1, 1]")
    obs, _, _, _, info = env.step(action)
    if obs.shape != (18,) or not np.all(np.isfinite(info["v_star"])):
        raise AssertionError(f"step: observation {obs.shape}, v_star {info['v_star']!r}")
    env.close()

    from uavnav_mj import eval as uav_eval
    from uavnav_mj import train

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "benchmark.json"
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            code = uav_eval.main(["--world", "DenseStatic", "--method", "lidar-cbf", "--episodes", "1",
                                  "--workers", "1", "--json", str(out), "--no-progress"])
        if code not in (0, None) or not out.is_file():
            raise AssertionError(f"python -m uavnav_mj.eval exited {code} without {out}")
        episodes = sum(g["episodes"] for g in json.loads(out.read_text())["results"])
        if episodes != 1:
            raise AssertionError(f"eval wrote {episodes} episodes, expected 1")

        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            try:
                train.main(["--steps", "10", "--out", str(Path(tmp) / "run"), "--no-progress"])
            except SystemExit as exc:
                code = exc.code
            else:
                code = 0
        last = err.getvalue().strip().splitlines()[-1] if err.getvalue().strip() else ""
        if code != 2 or "uavnav_mj[train]" not in last or "Traceback" in err.getvalue():
            raise AssertionError(f"python -m uavnav_mj.train without the train extra: exit {code}, {err.getvalue()!r}")

    leaked = [name for name in EXTRAS if sys.modules.get(name) is not None]
    if leaked:
        raise AssertionError(f"imported an extra's package: {leaked}")
    return f"core install OK: {len(core)} modules, DenseStatic-v0 stepped with lidar-cbf, one eval episode"


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--block-extras", action="store_true", help="make the extras' packages unimportable first")
    p.add_argument("--expect-core-only", action="store_true", help="fail if an extra's package is installed")
    args = p.parse_args()
    if args.expect_core_only:
        present = [name for name in EXTRAS if importlib.util.find_spec(name) is not None]
        if present:
            print(f"not a core-only install: {', '.join(present)} installed", file=sys.stderr)
            return 1
    if args.block_extras:
        for name in EXTRAS:
            sys.modules[name] = None  # "import torch" now raises ImportError
    try:
        print(check())
    except Exception as exc:  # noqa: BLE001 (the check's verdict, after the traceback that explains it)
        traceback.print_exc()
        print(f"core install check failed: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
