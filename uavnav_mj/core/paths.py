"""Where the package's data lives, for editable and regular installs alike.

The top-level ``assets/`` folder of the repository is installed as the package
``uavnav_mj.assets`` (see ``pyproject.toml``), so ``importlib.resources`` finds it either way.
"""

from __future__ import annotations

from importlib import resources
from importlib.resources.abc import Traversable


def asset_path(*parts: str) -> Traversable:
    """A file under ``assets/``, e.g. ``asset_path("quadrotor.xml")``."""
    path = resources.files("uavnav_mj.assets").joinpath(*parts)
    if not path.is_file():
        raise FileNotFoundError(f"asset {'/'.join(parts)!r} not found under {resources.files('uavnav_mj.assets')}")
    return path
