"""The optional parts of the package and what they need: a module of an extra fails at import, in
one line naming the extra to install, instead of deep inside a function.

=========  ==============================================  ==========================================
extra      packages                                         modules that need it at import
=========  ==============================================  ==========================================
``train``  torch, Stable-Baselines3 (TensorBoard, plots)    ``uavnav_mj.train.td3``, ``.buffers``
``video``  imageio, imageio-ffmpeg                          ``uavnav_mj.eval.video``
``ray``    Ray (with Tune)                                  imported when a Ray run starts
=========  ==============================================  ==========================================
"""

from __future__ import annotations

import importlib

EXTRAS = {
    "train": ("torch", "stable_baselines3"),
    "video": ("imageio", "imageio_ffmpeg"),
    "ray": ("ray",),
}
"""Each extra of ``pyproject.toml`` and the packages its modules import."""


def install_hint(extra: str) -> str:
    """The command that installs ``extra``."""
    return f"pip install 'uavnav_mj[{extra}]'"


def require(extra: str, what: str) -> None:
    """Raise ``ModuleNotFoundError`` in one line, naming ``what`` (a module or a command), the package that
    is missing and the extra that brings it, unless every package of ``extra`` imports."""
    if extra not in EXTRAS:
        raise ValueError(f"extra {extra!r} is not one of {tuple(EXTRAS)}")
    for package in EXTRAS[extra]:
        try:
            importlib.import_module(package)
        except ImportError as exc:
            raise ModuleNotFoundError(f"{what} needs the {extra!r} extra: {package} is not installed ({exc}); "
                                      f"install it with {install_hint(extra)}", name=package) from None


__all__ = ["EXTRAS", "install_hint", "require"]
