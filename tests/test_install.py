"""The light core install: the environments, the NumPy policy, the filters and eval need neither torch
nor Stable-Baselines3; the extras (train, video, all, dev) bring the rest."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXTRA_PACKAGES = ("torch", "stable-baselines3", "tensorboard", "matplotlib", "imageio", "imageio-ffmpeg", "ray")


def _run(*args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "osmesa")}
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=env, timeout=300, cwd=ROOT)


def test_core_works_with_torch_and_sb3_unimportable():
    """Every module but td3/buffers imports, DenseStatic-v0 steps through the lidar-cbf filter with
    the shipped NumPy policy, one eval episode runs, and training refuses in one line."""
    done = _run("scripts/check_core.py", "--block-extras")
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.startswith("core install OK: "), done.stdout


def test_the_block_is_real():
    """The check above could pass by accident if blocking did nothing: the training modules fail under it."""
    code = "import sys; sys.modules['torch'] = None; import uavnav_mj.train.td3"
    done = _run("-c", code)
    assert done.returncode != 0 and "ModuleNotFoundError" in done.stderr and "torch" in done.stderr


def _name(requirement: str) -> str:
    for sep in "=<>![;~ ":
        requirement = requirement.split(sep)[0]
    return requirement.lower()


def test_core_dependencies_leave_the_extras_out():
    tomllib = pytest.importorskip("tomllib")
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    core = {_name(r) for r in project["dependencies"]}
    assert core == {"mujoco", "dm-control", "gymnasium", "numpy", "proxsuite", "daqp", "tqdm", "numba", "scipy",
                    "jsonschema"}
    extras = project["optional-dependencies"]
    assert {"train", "video", "all", "dev"} <= set(extras)
    assert {_name(r) for r in extras["train"]} == {"torch", "stable-baselines3", "tensorboard", "matplotlib"}
    assert {_name(r) for r in extras["video"]} == {"imageio", "imageio-ffmpeg"}
    assert any(r.startswith("uavnav_mj[") and {"train", "video"} <= set(r[10:r.index("]")].split(","))
               for r in extras["all"])
    assert not core & set(EXTRA_PACKAGES)
    setup = (ROOT / "scripts" / "setup.sh").read_text()
    assert 'pip install -q -e ".[all,dev,docs]"' in setup  # the README's setup installs everything


def test_core_modules_do_not_import_the_extras_when_they_are_installed():
    """Blocking hides an optional ``try: import torch``; here the extras are installed and must stay unloaded."""
    code = ("import importlib, pkgutil, sys, uavnav_mj\n"
            "for m in pkgutil.iter_modules(uavnav_mj.__path__, 'uavnav_mj.'):\n"
            "    if m.name not in ('uavnav_mj.train.td3', 'uavnav_mj.train.buffers', 'uavnav_mj.__main__'):\n"
            "        importlib.import_module(m.name)\n"
            "print(sorted(n for n in ('torch', 'stable_baselines3', 'tensorboard', 'matplotlib', 'imageio', 'ray')"
            " if n in sys.modules))\n")
    done = _run("-c", code)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_a_wheel_would_carry_every_shipped_policy_file():
    """Every file under assets/policies matches a package-data glob of pyproject.toml, the members of an
    ensemble (a folder deeper) included: a non-editable install would otherwise lose them."""
    import fnmatch

    tomllib = pytest.importorskip("tomllib")
    setuptools = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    globs = setuptools["package-data"]["uavnav_mj.assets"]
    policies = (ROOT / "assets" / "policies").rglob("*")
    files = [p.relative_to(ROOT / "assets").as_posix() for p in policies if p.is_file()]
    assert any(f.count("/") == 3 for f in files)  # an ensemble's members are there to check
    left = [f for f in files if not any(fnmatch.fnmatchcase(f, g) and f.count("/") == g.count("/") for g in globs)]
    assert not left, f"not in any package-data glob {globs}: {left[:5]}"
