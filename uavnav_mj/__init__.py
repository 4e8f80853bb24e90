"""uavnav_mj: safe, time-efficient quadrotor navigation on MuJoCo physics.

Importing the package registers the Gymnasium environments (namespace ``uavnav_mj``) and
nothing heavier: MuJoCo and the rest load on first use.

The public API, at the top level:

* :class:`UavNavEnv` (``gymnasium.make("uavnav_mj/DenseStatic-v0")`` makes one) and the worlds:
  :data:`ENV_IDS`, :func:`world_ids`, each world's tags in :data:`TAGS`;
* :func:`benchmark` (and its :class:`BenchmarkResult`): any policy and filter through the
  benchmark's seeded episodes, ground-truth outcomes and Wilson intervals;
* :class:`Policy`: a shipped or saved policy, or a Stable-Baselines3 TD3 / SAC zip;
* :class:`SafetyFilter` (the CLF-CBF-QP filters), the filter protocol :class:`VelocityFilter`
  and its input :class:`FilterInput`;
* :func:`register_method` and :func:`method_names`: your filter as a benchmark method.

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

def world_ids(tag: str | None = None) -> tuple[str, ...]:
    """The Gymnasium ids of the worlds, in :data:`ENV_IDS` order; with ``tag`` (one of :data:`TAGS`),
    those that carry it: ``world_ids("benchmark")`` is Train, DenseStatic and DenseDynamic."""
    from uavnav_mj.worlds.catalog import world_names

    names = set(world_names(tag))
    return tuple(env_id for env_id, world in ENV_IDS.items() if world in names)


_LAZY = {
    "TAGS": "uavnav_mj.worlds.catalog",
    "UavNavEnv": "uavnav_mj.task.env",
    "benchmark": "uavnav_mj.eval.api",
    "BenchmarkResult": "uavnav_mj.eval.api",
    "Policy": "uavnav_mj.policies.policy",
    "SafetyFilter": "uavnav_mj.safety.cbf",
    "VelocityFilter": "uavnav_mj.task.filters",
    "FilterInput": "uavnav_mj.task.filters",
    "register_method": "uavnav_mj.policies.methods",
    "method_names": "uavnav_mj.policies.methods",
}


def __getattr__(name: str):
    """The public API, imported on first use (``import uavnav_mj`` stays as light as Gymnasium)."""
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'uavnav_mj' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})


__all__ = ["ENV_IDS", "TAGS", "BenchmarkResult", "FilterInput", "Policy", "SafetyFilter", "UavNavEnv",
           "VelocityFilter", "__version__", "benchmark", "method_names", "register_method", "world_ids"]
