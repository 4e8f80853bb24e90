"""Software versions recorded beside every result (training metadata, benchmark JSON)."""

from __future__ import annotations

import platform
from importlib.metadata import version

CORE = ("uavnav_mj", "mujoco", "gymnasium", "numpy")


def software_versions(*extra: str) -> dict[str, str]:
    """Python and the installed versions of the core packages plus ``extra`` distributions, read
    from the package metadata (nothing is imported). Keys use underscores (``stable_baselines3``)."""
    out = {"python": platform.python_version()}
    for dist in (*CORE, *extra):
        out[dist.replace("-", "_")] = version(dist)
    return out
