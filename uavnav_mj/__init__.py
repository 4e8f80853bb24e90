"""uavnav_mj: safe, time-efficient quadrotor navigation on MuJoCo physics.

Importing the package registers the Gymnasium environments (namespace ``uavnav_mj``):

* ``uavnav_mj/Train-v0``: 1000 x 1000 m, 20 static + 5 moving cylinders, re-sampled every episode
* ``uavnav_mj/TrainFixed-v0``: as Train with one fixed obstacle layout
* ``uavnav_mj/DenseStatic-v0``: 100 x 100 m, 40 + 10 cylinders in the middle band, static target
* ``uavnav_mj/DenseDynamic-v0``: 100 x 100 m, 40 + 10 cylinders, target moving in the central 80 x 80
* ``uavnav_mj/TrainClustered-v0``: as Train, plus two 100 x 100 m patches with a test world's cylinders
* ``uavnav_mj/TrainEdges-v0``: as TrainClustered, the patches often against the walls, starts in them
* ``uavnav_mj/TrainWalls-v0``: as TrainEdges, starts often 3-8 m from a wall, the target moving at 1 m/s
* ``uavnav_mj/TrainFields-v0``: as TrainWalls, a start at a wall beside a patch against that wall
* ``uavnav_mj/TrainCross-v0``: as TrainFields, patches as dense as the test worlds', missions across one
* ``uavnav_mj/TrainCorners-v0``: as TrainCross, the patches in corners of the arena
* ``uavnav_mj/TrainConfined-v0``: as TrainCorners, each patch's moving cylinders kept in their patch
* ``uavnav_mj/TrainFourCorners-v0``: as TrainCorners, a dense field in each of the four corners
* ``uavnav_mj/TrainCornersPrecise-v0``: as TrainCorners, a mission ending within the dense worlds' 2 m
  of the target (TrainCorners: 10 m)
* ``uavnav_mj/TrainArrival-v0``: as TrainCornersPrecise, half the missions across a field flown from
  beyond it to a target 3-8 m from the wall behind it

The subpackages, lowest first; a module imports only from its own subpackage and those before it
(``tests/test_layers.py`` checks it from the folders, lazy imports included, and that no import
cycle exists):

=========  ======================================================================================
core       names, paths, parameters, geometry, outcomes, statistics, provenance
worlds     procedural layouts and the cylinders' and target's motion
sim        MuJoCo scene, attitude controller, simulator with LiDAR, rendering
task       observation, rewards, the velocity-filter hook and the Gymnasium environment
safety     CLF-CBF-QP filters, the shield, the vehicle model, collision forensics
policies   the NumPy policy and its loaders, the method registry, the path reference
scaleout   executors: inline, process pool, Ray
train      MPTD3 training (``python -m uavnav_mj.train``)
eval       the benchmark (``python -m uavnav_mj.eval``), stress, video
studies    training sweeps and filter tuning on Ray
=========  ======================================================================================
"""

from __future__ import annotations

import os
import sys

import gymnasium


def _default_gl_backend() -> None:
    """On a headless Linux machine with no ``MUJOCO_GL`` set, set it to an offscreen backend:
    ``osmesa`` if libOSMesa is there, else ``egl`` (and ``PYOPENGL_PLATFORM`` to match while
    PyOpenGL is not loaded yet). MuJoCo reads ``MUJOCO_GL`` when it is first imported and defaults
    to GLFW, which needs a display; ``uavnav_mj.sim.render`` reads it again when it opens a context,
    and falls back to the other backends, so this also helps when MuJoCo was imported first."""
    if os.environ.get("MUJOCO_GL") or not sys.platform.startswith("linux"):
        return
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return
    import ctypes.util

    order = [("osmesa", "OSMesa"), ("egl", "EGL")]
    loaded = getattr(sys.modules.get("OpenGL.platform"), "PLATFORM", None)
    if loaded is not None:  # PyOpenGL is loaded already, for one platform only (MuJoCo's import fails on another)
        order = order[:1] if type(loaded).__name__ == "OSMesaPlatform" else order[1:]
    elif os.environ.get("PYOPENGL_PLATFORM", "").strip().lower() == "egl":  # PyOpenGL is told to use EGL
        order.reverse()
    for name, lib in order:
        if ctypes.util.find_library(lib):
            os.environ["MUJOCO_GL"] = name
            if "OpenGL.platform" not in sys.modules:
                os.environ.setdefault("PYOPENGL_PLATFORM", name)
            return


_default_gl_backend()

__version__ = "0.1.0"

ENV_IDS = {
    "uavnav_mj/Train-v0": "Train",
    "uavnav_mj/TrainFixed-v0": "TrainFixed",
    "uavnav_mj/DenseStatic-v0": "DenseStatic",
    "uavnav_mj/DenseDynamic-v0": "DenseDynamic",
    "uavnav_mj/TrainClustered-v0": "TrainClustered",
    "uavnav_mj/TrainEdges-v0": "TrainEdges",
    "uavnav_mj/TrainWalls-v0": "TrainWalls",
    "uavnav_mj/TrainFields-v0": "TrainFields",
    "uavnav_mj/TrainCross-v0": "TrainCross",
    "uavnav_mj/TrainCorners-v0": "TrainCorners",
    "uavnav_mj/TrainConfined-v0": "TrainConfined",
    "uavnav_mj/TrainFourCorners-v0": "TrainFourCorners",
    "uavnav_mj/TrainCornersPrecise-v0": "TrainCornersPrecise",
    "uavnav_mj/TrainArrival-v0": "TrainArrival",
}

for _env_id, _world in ENV_IDS.items():
    if _env_id not in gymnasium.registry:
        # The mission-time limit is enforced by the env itself (in seconds, since the decision
        # rate varies) and reported as truncation.
        gymnasium.register(id=_env_id, entry_point="uavnav_mj.task.env:UavNavEnv", kwargs={"world": _world})

__all__ = ["ENV_IDS", "__version__"]
