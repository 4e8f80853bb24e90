"""Headless video: frame counts in simulated time, non-blank frames, mp4 round trip, clean shutdown."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

from uavnav_mj.config import DENSE_STATIC
from uavnav_mj.env import UavNavEnv
from uavnav_mj.methods import method, run_episode
from uavnav_mj.video import EpisodeRecorder, choose_backend, record_episode

SHORT = dataclasses.replace(DENSE_STATIC, name="Short", mission_time=3.0)


@pytest.mark.parametrize("decision_hz", [1.0, 10.0])
def test_frames_follow_simulated_time_and_decode_back(tmp_path, decision_hz):
    env = UavNavEnv(SHORT, decision_hz=decision_hz, velocity_filter=method("lidar-cbf").make_filter())
    row, path, frames = record_episode(env, None, 0, tmp_path / "ep.mp4", fps=10.0, size=(160, 128))
    assert row["outcome"] == "timeout" and row["mission_time"] == pytest.approx(3.0)
    assert frames == 31  # t = 0, 0.1, ..., 3.0 s, whatever the decision rate
    video = _decode(path, 160, 128)
    assert video.shape == (31, 128, 160, 3)
    assert video.std() > 10.0  # not blank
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


def test_overlay_is_drawn(tmp_path):
    env = UavNavEnv(SHORT, decision_hz=10.0, velocity_filter=method("lidar-cbf").make_filter())
    rec = EpisodeRecorder(tmp_path / "o.mp4", size=(320, 240))
    env.reset(seed=1)
    rec(env)
    for _ in range(10):
        env.step(np.zeros(2))
    rec.finish()
    frame = rec._last_frame
    green = (frame[..., 1] > 150) & (frame[..., 0] < 80) & (frame[..., 2] < 100)  # the target marker
    assert green.sum() > 5


def test_renderer_closes_cleanly_at_exit(tmp_path):
    code = (
        "import dataclasses, numpy as np\n"
        "from uavnav_mj.config import DENSE_STATIC\n"
        "from uavnav_mj.env import UavNavEnv\n"
        "from uavnav_mj.video import record_episode\n"
        "w = dataclasses.replace(DENSE_STATIC, name='S', mission_time=1.0)\n"
        f"record_episode(UavNavEnv(w), None, 0, r'{tmp_path / 'x.mp4'}', size=(64, 48))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "Exception ignored" not in proc.stderr and "Error" not in proc.stderr, proc.stderr


def test_no_backend_error_names_every_backend(monkeypatch):
    import uavnav_mj.video as video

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
        # a frame at t = 0, 0.2, ... up to the end of the episode
        assert len(frames) == int(round(row["mission_time"], 6) * 5 + 1e-6) + 1
        assert frames.std() > 10.0


def test_eval_rejects_bad_video_arguments(capsys):
    from uavnav_mj import eval as ev

    for bad, msg in ((["--video-size", "100x100"], "multiples of 16"), (["--video-size", "big"], "WIDTHxHEIGHT"),
                     (["--video-episodes", "0"], "--video-episodes must be >= 1")):
        with pytest.raises(SystemExit):
            ev.main(["--video", "v", *bad])
        assert msg in capsys.readouterr().err


def test_trail_is_thinned_but_follows_the_uav():
    from uavnav_mj.render import extend_trail

    trail: list[tuple[float, float]] = []
    xs = np.linspace(0.0, 10.0, 1001)  # 1 cm steps along x
    for x in xs:
        extend_trail(trail, (float(x), 0.0), 0.5)
    assert trail[-1] == (10.0, 0.0)  # the newest point is always the UAV's
    gaps = np.diff([p[0] for p in trail[:-1]])
    # a point is kept when the next one would be 0.5 m or more from the last kept point
    assert len(trail) == 22 and np.all(gaps > 0.48) and np.all(gaps < 0.5)


def test_render_wider_than_the_default_framebuffer():
    from uavnav_mj.env import UavNavEnv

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
