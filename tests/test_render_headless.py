"""Headless rendering with no GL settings: each case runs in a fresh interpreter whose environment
has no MUJOCO_GL, PYOPENGL_PLATFORM, DISPLAY or WAYLAND_DISPLAY, as on a bare server."""

from __future__ import annotations

import ctypes.util
import json
import os
import subprocess
import sys

import pytest

from uavnav_mj.sim.render import backend_order

GL_VARS = ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY", "WAYLAND_DISPLAY", "MUJOCO_EGL_DEVICE_ID")
HAS_OSMESA = ctypes.util.find_library("OSMesa") is not None

RENDER = """
import json, sys
import numpy as np
{prelude}
gl_context = sys.modules.get("mujoco.rendering.classic.gl_context")  # set if MuJoCo is imported already
mujoco_default = gl_context.GLContext.__module__ if gl_context else None
import gymnasium as gym
import uavnav_mj
env = gym.make("uavnav_mj/DenseStatic-v0", render_mode="rgb_array", render_size=({w}, {h}))
env.reset(seed=0)
frame = env.render()
colours = len(np.unique(frame.reshape(-1, 3), axis=0))
print(json.dumps({{"shape": list(frame.shape), "std": float(frame.std()), "colours": colours,
                  "backend": env.unwrapped.render_backend, "mujoco_gl": __import__("os").environ.get("MUJOCO_GL"),
                  "mujoco_default": mujoco_default}}))
"""
# env is deliberately not closed: the renderer must also let go cleanly at interpreter exit


def bare_env(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in GL_VARS}
    env.update(extra)
    return env


def run_python(code: str, **extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], env=bare_env(**extra), capture_output=True, text=True,
                          timeout=300)


def render_in_fresh_interpreter(prelude: str, size: tuple[int, int], **extra: str) -> dict:
    proc = run_python(RENDER.format(prelude=prelude, w=size[0], h=size[1]), **extra)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Exception ignored" not in proc.stderr and "Traceback" not in proc.stderr, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


def assert_real_image(out: dict, size: tuple[int, int]) -> None:
    assert out["shape"] == [size[1], size[0], 3]
    # the floor, obstacles of two colours, the arena outline, the UAV marker, the target
    assert out["std"] > 10.0 and out["colours"] >= 6, out


@pytest.mark.parametrize("prelude, size", [
    ("", (640, 480)),  # import uavnav_mj first
    ("import mujoco", (640, 480)),  # MuJoCo first: it has already read MUJOCO_GL (unset: GLFW)
    ("import mujoco", (1920, 1080)),  # wider and taller than the scene's 1280 x 960 framebuffer
])
def test_env_render_picks_a_working_offscreen_backend(prelude, size):
    out = render_in_fresh_interpreter(prelude, size)
    assert_real_image(out, size)
    assert out["backend"] == ("osmesa" if HAS_OSMESA else "egl"), out
    assert out["mujoco_gl"] == out["backend"]
    if prelude:
        # the case this guards: MuJoCo picked GLFW, which cannot start without a display
        assert out["mujoco_default"] == "mujoco.glfw", out


# libOSMesa "missing": ctypes neither finds nor loads it (a simulated machine without libosmesa6)
NO_OSMESA = """
import ctypes, ctypes.util
_find, _init = ctypes.util.find_library, ctypes.CDLL.__init__
ctypes.util.find_library = lambda name: None if name == "OSMesa" else _find(name)
def _cdll(self, name, *a, **k):
    if name and "OSMesa" in str(name):
        raise OSError(str(name) + ": cannot open shared object file: No such file or directory")
    _init(self, name, *a, **k)
ctypes.CDLL.__init__ = _cdll
"""
# PyOpenGL already loaded for GLX by someone else: OSMesa can no longer work in this process
GLX_FIRST = "import os\nos.environ['PYOPENGL_PLATFORM'] = 'glx'\nimport OpenGL.GL\ndel os.environ['PYOPENGL_PLATFORM']"


def _egl_works() -> bool:
    return run_python("from uavnav_mj.sim.render import probe\nprobe('egl')", MUJOCO_GL="egl").returncode == 0


@pytest.mark.parametrize("prelude", [NO_OSMESA, NO_OSMESA + "\nimport os\nos.environ['MUJOCO_GL'] = 'glfw'",
                                     GLX_FIRST])
def test_falls_back_to_egl_when_osmesa_cannot_work(prelude):
    if not _egl_works():
        pytest.skip("EGL does not render on this machine")
    out = render_in_fresh_interpreter(prelude, (640, 480))
    assert_real_image(out, (640, 480))
    assert out["backend"] == "egl", out


def test_when_every_backend_fails_the_error_names_each_cause():
    code = GLX_FIRST + (
        "\nfrom uavnav_mj.sim.render import GLBackendError\nimport gymnasium as gym, uavnav_mj\n"
        "env = gym.make('uavnav_mj/DenseStatic-v0', render_mode='rgb_array')\nenv.reset(seed=0)\n"
        "try:\n    env.render()\nexcept GLBackendError as exc:\n    print(exc)\n    raise SystemExit(3)\n"
    )
    proc = run_python(code, MUJOCO_EGL_DEVICE_ID="99")  # no EGL device has that number
    assert proc.returncode == 3, proc.stderr[-3000:]
    msg = proc.stdout
    # uavnav_mj saw PyOpenGL loaded for GLX/EGL and chose egl first; osmesa is still tried
    assert "MUJOCO_GL='egl'; tried egl, osmesa" in msg, msg
    assert "osmesa: PyOpenGL is already loaded in this process for its 'linux' platform" in msg, msg
    assert "egl: RuntimeError: The MUJOCO_EGL_DEVICE_ID environment variable must be an integer" in msg, msg
    assert "could not start an offscreen renderer" not in msg  # the old generic message


def test_eval_video_works_without_gl_settings(tmp_path):
    """``python -m uavnav_mj.eval --video DIR`` on a bare headless machine."""
    videos = tmp_path / "v"
    cmd = [sys.executable, "-m", "uavnav_mj.eval", "--world", "DenseStatic", "--method", "goal-cbf", "--episodes", "1",
           "--workers", "1", "--no-progress", "--json", str(tmp_path / "r.json"), "--video", str(videos),
           "--video-size", "320x240"]
    proc = subprocess.run(cmd, env=bare_env(), capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    meta = json.loads((tmp_path / "r.json").read_text())["meta"]
    assert meta["video"]["gl_backend"] == ("osmesa" if HAS_OSMESA else "egl")
    (mp4,) = videos.iterdir()
    assert mp4.name == "DenseStatic-goal-cbf-seed1000.mp4" and mp4.stat().st_size > 10_000


def test_backend_order(monkeypatch):
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    assert backend_order() == ("osmesa", "egl")
    monkeypatch.setenv("MUJOCO_GL", "egl")
    assert backend_order() == ("egl", "osmesa")
    monkeypatch.setenv("MUJOCO_GL", "GLX")
    assert backend_order() == ("glfw", "osmesa", "egl")
    monkeypatch.setenv("MUJOCO_GL", "disable")  # not a backend: the offscreen ones are still tried
    assert backend_order() == ("osmesa", "egl")


def test_a_named_backend_that_is_not_one_is_refused():
    import mujoco

    from uavnav_mj.sim.render import GLBackendError, SceneRenderer

    m = mujoco.MjModel.from_xml_string("<mujoco/>")
    with pytest.raises(GLBackendError, match=r"nosuchgl: not a backend \(expected osmesa, egl or glfw\)"):
        SceneRenderer(m, 32, 32, backend="nosuchgl")
    with pytest.raises(ValueError, match="must be > 0"):
        SceneRenderer(m, 0, 32)
