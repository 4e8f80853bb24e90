"""Top-down pictures of the worlds for the documentation (``docs/worlds.md``), with the project's renderer.

    MUJOCO_GL=osmesa .venv/bin/python scripts/world_pictures.py [--out docs/img] [--seed 1000] [--size 720]

Each world is reset with ``--seed`` (the benchmark's first seed) and drawn by
:class:`uavnav_mj.sim.render.SceneRenderer` in its top view, as ``python -m uavnav_mj.eval --video``
draws a frame: static cylinders grey, moving ones blue, the target magenta (its success disc
around it), the UAV yellow with its heading, a heads-up line and the legend. Writes
``world-<name>.png`` for the worlds of the benchmark, of the paper and of the shipped policy
(Train, TrainFixed, DenseStatic, DenseDynamic, TrainCorners), and for TrainCorners also
``world-TrainCorners-field.png``, one of its dense corner fields cut from a larger frame (in the
whole arena a 1-3 m cylinder is a pixel wide). PNGs are written as 256-colour palettes (Pillow, from
the ``train`` extra's Matplotlib), a few KB each. Rendering only reads the simulation.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

WORLDS = ("Train", "TrainFixed", "DenseStatic", "DenseDynamic", "TrainCorners")
"""The worlds that matter: the benchmark's and the paper's, and the one the shipped policy trained in."""


def _save(frame: np.ndarray, path: Path) -> int:
    from PIL import Image

    img = Image.fromarray(frame).quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    img.save(path, optimize=True)
    return path.stat().st_size


def _frame(env, size: int, line: str):
    from uavnav_mj.sim.render import Hud, SceneRenderer

    renderer = SceneRenderer(env.unwrapped.model, size, size)
    try:
        return renderer.render(env.unwrapped.data, "top", env.unwrapped.config, hud=Hud(line=line)), renderer.backend
    finally:
        renderer.close()


def _field_crop(env, size: int, zoom: int) -> np.ndarray:
    """The dense patch farthest from the UAV's start and the target, cut from a ``zoom`` times
    larger top view (the UAV and target markers are sized for the whole arena, so the picture shows
    a patch they are not in)."""
    from uavnav_mj.sim.render import TOP_VIEW_MARGIN, SceneRenderer

    u = env.unwrapped
    w, h = u.config.world.width, u.config.world.height
    points = np.array([u.position[:2], u.target])
    centres = 0.5 * (u.layout.patches[:, :2] + u.layout.patches[:, 2:])
    far = int(np.argmax([np.min(np.hypot(*(points - c).T)) for c in centres]))
    x0, y0, x1, y1 = (float(v) for v in u.layout.patches[far])
    big = size * zoom
    renderer = SceneRenderer(u.model, big, big)
    try:
        frame = renderer.render(u.data, "top", u.config)
    finally:
        renderer.close()
    mpp = TOP_VIEW_MARGIN * max(w, h) / big  # metres per pixel of the big frame (the renderer's scale)
    pad = 5.0  # m around the patch
    col = lambda x: int(round(big / 2 + (x - w / 2) / mpp))  # noqa: E731
    row = lambda y: int(round(big / 2 - (y - h / 2) / mpp))  # noqa: E731
    c0, c1 = max(0, col(x0 - pad)), min(big, col(x1 + pad))
    r0, r1 = max(0, row(y1 + pad)), min(big, row(y0 - pad))
    return frame[r0:r1, c0:c1]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "img")
    p.add_argument("--seed", type=int, default=1000)
    p.add_argument("--size", type=int, default=720, help="frame width and height, px (default 720)")
    p.add_argument("--zoom", type=int, default=8, help="TrainCorners' field: from a frame this many times larger")
    args = p.parse_args()
    import gymnasium as gym

    import uavnav_mj  # noqa: F401  (registers the ids)

    args.out.mkdir(parents=True, exist_ok=True)
    for world in WORLDS:
        env = gym.make(f"uavnav_mj/{world}-v0")
        env.reset(seed=args.seed)
        u = env.unwrapped
        cfg = u.config.world
        line = (f"uavnav_mj/{world}-v0 | seed {args.seed} | {cfg.width:g} x {cfg.height:g} m | "
                f"target radius {cfg.success_radius:g} m")
        frame, backend = _frame(env, args.size, line)
        path = args.out / f"world-{world}.png"
        print(f"{path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}: {_save(frame, path) / 1e3:.0f} KB "
              f"({backend})")
        if world == "TrainCorners":
            crop = _field_crop(env, args.size, args.zoom)
            path = args.out / f"world-{world}-field.png"
            print(f"{path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}: "
                  f"{_save(crop, path) / 1e3:.0f} KB, {crop.shape[1]} x {crop.shape[0]} px")
        env.close()


if __name__ == "__main__":
    main()
