"""Headless video: frame counts in simulated time, non-blank frames, mp4 round trip, clean shutdown, and
legibility (markers, palette, legend, heads-up line, outcome)."""

from __future__ import annotations

import dataclasses
import re
import subprocess
import sys

import numpy as np
import pytest

from uavnav_mj.eval.video import EpisodeRecorder, choose_backend, outcome_text, parse_video_name, record_episode
from uavnav_mj.policies.methods import method, run_episode
from uavnav_mj.task.env import UavNavEnv
from uavnav_mj.worlds.catalog import DENSE_STATIC

SHORT = dataclasses.replace(DENSE_STATIC, name="Short", mission_time=3.0)


@pytest.mark.parametrize("decision_hz", [1.0, 10.0])
def test_frames_follow_simulated_time_and_decode_back(tmp_path, decision_hz):
    env = UavNavEnv(SHORT, decision_hz=decision_hz, velocity_filter=method("lidar-cbf").make_filter())
    rec = EpisodeRecorder(tmp_path / "ep.mp4", fps=10.0, size=(160, 128))
    try:
        row = run_episode(env, None, 0, frame_hook=rec)
    finally:
        path = rec.finish()
    assert row["outcome"] == "timeout" and row["mission_time"] == pytest.approx(3.0)
    # t = 0, 0.1, ..., 3.0 s whatever the decision rate, then the last frame held 1.5 s (at 10 fps)
    assert rec.hold_frames == 15 and rec.frames == 31 + 15
    video = _decode(path, 160, 128)
    assert video.shape == (46, 128, 160, 3)
    assert video.std() > 10.0  # not blank
    assert np.abs(video[-15:].astype(int) - video[-1]).mean() < 1.0  # held (up to H.264 noise)
    assert env.substep_callback is None  # the recorder let go of the env


def _decode(path, width: int, height: int) -> np.ndarray:
    """All frames of an mp4, decoded by the ffmpeg binary that imageio-ffmpeg ships."""
    import imageio_ffmpeg

    cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-i", str(path), "-f", "rawvideo", "-pix_fmt", "rgb24", "-"]
    out = subprocess.run(cmd, capture_output=True, check=True, timeout=120).stdout
    return np.frombuffer(out, np.uint8).reshape(-1, height, width, 3)


def test_recording_does_not_change_the_result(tmp_path):
    m = method("goal-cbf")
    env = UavNavEnv(SHORT, decision_hz=10.0, velocity_filter=m.make_filter(), track_clearance=True)
    plain = run_episode(env, None, 3)
    recorded, _, _ = record_episode(env, None, 3, tmp_path / "r.mp4", size=(160, 128))
    for key in ("outcome", "mission_time", "decisions", "min_clearance", "intervention_mean"):
        assert plain[key] == recorded[key]


def _pixels(frame: np.ndarray, rgb, tol: int = 40) -> np.ndarray:
    """Mask of the pixels within ``tol`` (per channel) of the colour ``rgb`` (0..255)."""
    return np.all(np.abs(frame.astype(int) - np.asarray(rgb, int)) <= tol, axis=-1)


def _record_steps(tmp_path, steps: int = 10, **kwargs) -> tuple[EpisodeRecorder, UavNavEnv]:
    env = UavNavEnv(SHORT, decision_hz=10.0, velocity_filter=method("lidar-cbf").make_filter(), track_clearance=True)
    rec = EpisodeRecorder(tmp_path / "Short-lidar-cbf-seed1.mp4", **kwargs)
    _, info = env.reset(seed=1)
    rec(env, info)
    for _ in range(steps):
        _, _, _, _, info = env.step(np.array([0.5, 0.0]))
        rec(env, info)
    rec.finish()
    return rec, env


def test_overlay_markers_and_legend_are_drawn(tmp_path):
    frame = _record_steps(tmp_path, size=(640, 480))[0].last_frame
    width = frame.shape[1]
    # the UAV marker (yellow disc, black rim) is ~13 px wide in the top view of the 100 m arena
    uav = _pixels(frame, (255, 209, 0))
    ys, xs = np.nonzero(uav[:, 150:])
    assert uav[:, 150:].sum() > 60 and xs.max() - xs.min() >= 8 and ys.max() - ys.min() >= 8
    # the target: magenta, a colour no obstacle has
    magenta = _pixels(frame, (235, 20, 209), tol=50)
    assert magenta[:, 150:].sum() > 5
    # the legend, left of the arena: a swatch for each of these colours, and white text
    left = frame[:, :140]
    for rgb in ((82, 82, 92), (38, 107, 235), (235, 20, 209), (255, 209, 0), (13, 153, 51)):  # static ... trail
        assert _pixels(left, rgb, tol=30).sum() >= 25, rgb
    assert (left.min(axis=-1) > 200).sum() > 200  # the labels
    # the heads-up line at the top: white text on the dark box, over most of the width
    top = frame[:22]
    text = top.min(axis=-1) > 200
    assert text.sum() > 300 and np.nonzero(text.any(axis=0))[0].max() > 0.6 * width


def test_chase_view_legend_lets_the_scene_through():
    """Over the scene (no margin in the chase view) the legend's box is translucent, as drawn."""
    from uavnav_mj.sim.render import Hud, SceneRenderer

    env = UavNavEnv(SHORT, decision_hz=10.0)
    env.reset(seed=2)
    samples = int(env.model.vis.quality.offsamples)
    r = SceneRenderer(env.model, 640, 480)
    assert env.model.vis.quality.offsamples == samples  # the renderer's choice (none in software) is its own
    try:
        plain = r.render(env.data, "chase", env.config).astype(int)
        with_legend = r.render(env.data, "chase", env.config, hud=Hud(line="")).astype(int)
    finally:
        r.close()
    ys, xs = np.nonzero(np.abs(with_legend - plain).max(-1) > 0)
    assert ys.min() > 380 and xs.min() < 10 and xs.max() < 200  # only the legend, bottom left
    box = (slice(ys.min() + 1, ys.max()), slice(xs.min() + 1, xs.max()))
    lit = plain[box].sum(-1) > 150  # the floor and the obstacles behind the box (not the black sky)
    ratio = with_legend[box].sum(-1)[lit & (with_legend[box].min(-1) < 200)] / plain[box].sum(-1)[
        lit & (with_legend[box].min(-1) < 200)]
    assert lit.mean() > 0.3 and 0.4 < np.median(ratio) < 0.6  # the box is 50 % black: the scene shows through
    assert (with_legend[box].min(-1) > 200).sum() > 100  # white labels


def test_no_hud_draws_no_text(tmp_path):
    frame = _record_steps(tmp_path, steps=2, size=(640, 480), hud=False)[0].last_frame
    assert (frame.min(axis=-1) > 200).sum() == 0  # nothing white: the floor is (195, 200, 188) lit
    assert _pixels(frame, (255, 209, 0)).sum() > 60  # the UAV marker is not text: still drawn


def test_the_outcome_is_held_at_the_end(tmp_path):
    rec = EpisodeRecorder(tmp_path / "o.mp4", size=(320, 240), fps=5.0, playback_fps=10.0, hold=2.0)
    env = UavNavEnv(SHORT, decision_hz=10.0, velocity_filter=method("lidar-cbf").make_filter())
    try:
        row = run_episode(env, None, 0, frame_hook=rec)
    finally:
        rec.finish()
    assert row["outcome"] == "timeout"
    assert rec.hold_frames == 20 and rec.frames == 16 + 20  # t = 0, 0.2, ..., 3.0 s, then 2 s at 10 fps
    video = _decode(rec.path, 320, 240)
    assert len(video) == 36
    last_sim, held = video[15].astype(int), video[16].astype(int)
    # the banner ("TIMEOUT at 3.0 s", white on grey) covers a band across the middle of the frame
    changed = np.abs(held - last_sim).max(axis=-1) > 60
    assert changed.sum() > 2000 and changed[:, 100:220].mean() > 0.1
    assert outcome_text("collision", 12.34) == "COLLISION at 12.3 s"
    assert outcome_text("collision", 5.0, crash=True) == "CRASH (ALTITUDE) at 5.0 s"
    assert outcome_text("out_of_bounds", 7.0) == "OUT OF BOUNDS at 7.0 s"


def test_hud_names_world_method_seed_and_state(tmp_path):
    rec, env = _record_steps(tmp_path, steps=10, size=(320, 240))
    assert rec.title == "Short | lidar-cbf | seed 1"  # parsed from the file name
    line = rec.hud_line(env)
    assert line.startswith("Short | lidar-cbf | seed 1 | t 1.0 s | speed ")
    assert re.search(r"\| min clearance \d+\.\d\d m$", line), line
    # given explicitly, method and seed win over the file name; a label is added
    env2 = UavNavEnv(SHORT, decision_hz=10.0)
    rec2 = EpisodeRecorder(tmp_path / "Short-x-seed5.mp4", size=(320, 240), method="rl-10hz", seed=9,
                           label="ablation A")
    env2.reset(seed=9)
    rec2(env2)
    rec2.finish()
    assert rec2.title == "Short | rl-10hz | seed 9 | ablation A"
    assert "min clearance" not in rec2.hud_line(env2)  # the env does not track it


def test_video_name_parsing():
    assert parse_video_name("v/DenseDynamic-lidar-cbf-seed1000.mp4", "DenseDynamic") == ("lidar-cbf", 1000)
    assert parse_video_name("DenseStatic-user:pkg.mod:make-seed7.mp4", "DenseStatic") == ("user:pkg.mod:make", 7)
    assert parse_video_name("DenseStatic-lidar-cbf-seed7.mp4", "DenseDynamic") == (None, None)
    assert parse_video_name("dense-static-lidar-cbf.mp4", "DenseStatic") == (None, None)


def test_palette_keeps_target_and_obstacles_apart():
    from uavnav_mj.core import names
    from uavnav_mj.sim.render import (
        ACTIVE_RAY_RGBA,
        CIRCLE_RGBA,
        FLOOR_RGBA,
        MOVING_RGBA,
        STATIC_RGBA,
        TARGET_RGBA,
        TRAIL_RGBA,
        UAV_RGBA,
    )

    palette = {"static": STATIC_RGBA, "moving": MOVING_RGBA, "target": TARGET_RGBA, "uav": UAV_RGBA,
               "trail": TRAIL_RGBA, "active ray": ACTIVE_RAY_RGBA, "circle": CIRCLE_RGBA}
    # as seen: a translucent colour over the floor
    seen = {k: c[3] * np.array(c[:3]) + (1 - c[3]) * np.array(FLOOR_RGBA[:3]) for k, c in palette.items()}
    for a, ca in seen.items():
        for b, cb in seen.items():
            if a < b:
                assert np.linalg.norm(ca - cb) > 0.35, (a, b, ca, cb)
    env = UavNavEnv(SHORT)
    env.reset(seed=0)
    m = env.model
    assert np.allclose(m.material("static_obstacle").rgba, STATIC_RGBA)
    assert np.allclose(m.material("dynamic_obstacle").rgba, MOVING_RGBA)
    assert np.allclose(m.site(names.TARGET_SITE).rgba[:3], TARGET_RGBA[:3])


def test_renderer_closes_cleanly_at_exit(tmp_path):
    code = (
        "import dataclasses, numpy as np\n"
        "from uavnav_mj.worlds.catalog import DENSE_STATIC\n"
        "from uavnav_mj.task.env import UavNavEnv\n"
        "from uavnav_mj.eval.video import record_episode\n"
        "w = dataclasses.replace(DENSE_STATIC, name='S', mission_time=1.0)\n"
        f"record_episode(UavNavEnv(w), None, 0, r'{tmp_path / 'x.mp4'}', size=(64, 48))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "Exception ignored" not in proc.stderr and "Error" not in proc.stderr, proc.stderr


def test_no_backend_error_names_every_backend(monkeypatch):
    import uavnav_mj.eval.video as video

    monkeypatch.setattr(video, "BACKENDS", ("nosuchgl",))
    monkeypatch.setenv("MUJOCO_GL", "alsonotgl")
    with pytest.raises(RuntimeError, match="backends tried: alsonotgl, nosuchgl"):
        choose_backend()


def test_bad_recorder_arguments():
    with pytest.raises(ValueError, match="multiples of 16"):
        EpisodeRecorder("x.mp4", size=(100, 100))
    with pytest.raises(ValueError, match="camera="):
        EpisodeRecorder("x.mp4", camera="side")


def test_eval_video_records_first_episode_without_changing_results(tmp_path, capsys):
    """``python -m uavnav_mj.eval --video DIR`` end to end: the first episode of each world and method
    is filmed at the requested size and frame rate, and every row equals the unrecorded run's."""
    import json

    from uavnav_mj import eval as ev

    common = ["--world", "DenseDynamic", "--method", "goal-cbf", "--method", "oracle-cbf", "--episodes", "2",
              "--workers", "1", "--no-progress"]
    assert ev.main([*common, "--json", str(tmp_path / "plain.json")]) == 0
    videos = tmp_path / "videos"
    assert ev.main([*common, "--json", str(tmp_path / "filmed.json"), "--video", str(videos),
                    "--video-size", "160x128", "--video-fps", "5"]) == 0
    capsys.readouterr()
    plain = json.loads((tmp_path / "plain.json").read_text())["episodes"]
    filmed_doc = json.loads((tmp_path / "filmed.json").read_text())
    filmed = filmed_doc["episodes"]
    assert filmed_doc["meta"]["video"]["size"] == [160, 128]
    keys = ("world", "method", "seed", "outcome", "mission_time", "decisions", "min_clearance", "qp_solves",
            "intervention_mean")
    assert [[r[k] for k in keys] for r in plain] == [[r[k] for k in keys] for r in filmed]
    assert sorted(p.name for p in videos.iterdir()) == ["DenseDynamic-goal-cbf-seed1000.mp4",
                                                        "DenseDynamic-oracle-cbf-seed1000.mp4"]
    for row in filmed:
        if row["seed"] != 1000:
            assert "video" not in row
            continue
        frames = _decode(row["video"], 160, 128)
        # a frame at t = 0, 0.2, ... up to the end of the episode, then the last held 1.5 s (at 5 fps)
        assert len(frames) == int(round(row["mission_time"], 6) * 5 + 1e-6) + 1 + 8
        assert frames.std() > 10.0


def test_eval_rejects_bad_video_arguments(capsys):
    from uavnav_mj import eval as ev

    for bad, msg in ((["--video-size", "100x100"], "multiples of 16"), (["--video-size", "big"], "WIDTHxHEIGHT"),
                     (["--video-episodes", "0"], "--video-episodes must be >= 1")):
        with pytest.raises(SystemExit):
            ev.main(["--video", "v", *bad])
        assert msg in capsys.readouterr().err


def test_trail_is_thinned_but_follows_the_uav():
    from uavnav_mj.sim.render import extend_trail

    trail: list[tuple[float, float]] = []
    xs = np.linspace(0.0, 10.0, 1001)  # 1 cm steps along x
    for x in xs:
        extend_trail(trail, (float(x), 0.0), 0.5)
    assert trail[-1] == (10.0, 0.0)  # the newest point is always the UAV's
    gaps = np.diff([p[0] for p in trail[:-1]])
    # a point is kept when the next one would be 0.5 m or more from the last kept point
    assert len(trail) == 22 and np.all(gaps > 0.48) and np.all(gaps < 0.5)


def test_render_wider_than_the_default_framebuffer():
    from uavnav_mj.task.env import UavNavEnv

    env = UavNavEnv("DenseStatic", render_mode="rgb_array", render_size=(1440, 816))
    env.reset(seed=0)
    frame = env.render()
    env.close()
    assert frame.shape == (816, 1440, 3) and frame.std() > 0


def test_readme_render_snippet_works_without_mujoco_gl():
    """MuJoCo reads MUJOCO_GL at import; importing uavnav_mj first picks an offscreen backend."""
    import os
    import subprocess
    import sys

    code = ("import gymnasium as gym, uavnav_mj\n"
            "env = gym.make('uavnav_mj/DenseDynamic-v0', decision_hz=10, render_mode='rgb_array')\n"
            "env.reset(seed=0)\nf = env.render()\nassert f.shape == (480, 640, 3) and f.std() > 0, f.shape\n")
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY")}
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
