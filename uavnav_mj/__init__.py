"""uavnav_mj: safe, time-efficient quadrotor navigation on MuJoCo physics.

Importing the package registers the Gymnasium environments (namespace ``uavnav_mj``):

* ``uavnav_mj/Train-v0``: 1000 x 1000 m, 20 static + 5 moving cylinders, re-sampled every episode
* ``uavnav_mj/TrainFixed-v0``: as Train with one fixed obstacle layout
* ``uavnav_mj/DenseStatic-v0``: 100 x 100 m, 40 + 10 cylinders in the middle band, static target
* ``uavnav_mj/DenseDynamic-v0``: 100 x 100 m, 40 + 10 cylinders, target moving in the central 80 x 80

Layers. A module imports only from its own layer and the layers above it in this table (checked
by ``tests/test_layers.py``, lazy imports inside functions included). The ``core`` and ``control``
layers never import MuJoCo, torch or Stable-Baselines3.

=========  ======================================================================================
layer      modules
=========  ======================================================================================
core       names paths outcomes geometry stats provenance readme config layout motion observation
           rewards controller filters
physics    scene fastloop simulator render
task       env
control    vehicle shield cbf forensics methods policy stress
benchmark  video eval demo td3 buffers train
=========  ======================================================================================
"""

from __future__ import annotations

import os
import sys

import gymnasium


def _default_gl_backend() -> None:
    """MuJoCo reads MUJOCO_GL once, when it is first imported, and defaults to GLFW, which needs
    a display. On a headless machine, pick an offscreen backend before that happens (EGL if its
    library is there, else OSMesa), unless the user chose one or MuJoCo is already imported."""
    if os.environ.get("MUJOCO_GL") or "mujoco" in sys.modules or not sys.platform.startswith("linux"):
        return
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return
    import ctypes.util

    for name, lib in (("egl", "EGL"), ("osmesa", "OSMesa")):
        if ctypes.util.find_library(lib):
            os.environ["MUJOCO_GL"] = name
            os.environ.setdefault("PYOPENGL_PLATFORM", name)
            return


_default_gl_backend()

__version__ = "0.1.0"

ENV_IDS = {
    "uavnav_mj/Train-v0": "Train",
    "uavnav_mj/TrainFixed-v0": "TrainFixed",
    "uavnav_mj/DenseStatic-v0": "DenseStatic",
    "uavnav_mj/DenseDynamic-v0": "DenseDynamic",
}

for _env_id, _world in ENV_IDS.items():
    if _env_id not in gymnasium.registry:
        # The mission-time limit is enforced by the env itself (in seconds, since the decision
        # rate varies) and reported as truncation.
        gymnasium.register(id=_env_id, entry_point="uavnav_mj.env:UavNavEnv", kwargs={"world": _world})

__all__ = ["ENV_IDS", "__version__"]
