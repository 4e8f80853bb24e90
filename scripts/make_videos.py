"""The showcase videos of the documentation, from seeded episodes anyone can reproduce.

    .venv/bin/python scripts/make_videos.py [--out videos] [--policy mptd3-pbrs-random]

(The GL backend is picked by itself: ``MUJOCO_GL`` if set, then osmesa, then egl.) Writes (640 x 480
H.264, a few MB at most each; a heads-up line names world, method and seed, the last frame is held
with the outcome):

* ``train-flight.mp4``: the main policy alone at 1 Hz in ``Train-v0`` (seed 1000), 2 frames per simulated
  second played at 20 fps (10x);
* ``dense-static-lidar-cbf.mp4`` and ``dense-dynamic-lidar-cbf.mp4``: the policy through ``lidar-cbf``
  at 10 Hz (seed 1000), 10 frames per simulated second played at 20 fps (2x);
* ``dense-static-no-filter.mp4``: the same start as ``dense-static-lidar-cbf.mp4`` flown by the
  policy alone at 10 Hz (``rl-10hz``);
* ``dense-static-ours-raw.mp4``: the same start flown zero-shot by our own policy alone at 1 Hz
  (``ours-rl-1hz``, which is bound to ``ours-zeroshot`` whatever ``--policy`` says).

``--clip NAME`` (repeatable) renders only those clips and keeps the others' entries of ``videos.json``.

Each run prints the episode's outcome, and a run into ``videos/`` rewrites the table of the videos in
``docs/benchmark.md`` (the block between ``<!-- videos -->`` markers), so the page says what each shows.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from uavnav_mj.core.readme import replace_block

ROOT = Path(__file__).resolve().parents[1]

CLIPS = (
    # file, world, method, seed, frames per simulated s, playback fps
    ("train-flight.mp4", "Train", "rl-1hz", 1000, 2.0, 20.0),
    ("dense-static-lidar-cbf.mp4", "DenseStatic", "lidar-cbf", 1000, 10.0, 20.0),
    ("dense-dynamic-lidar-cbf.mp4", "DenseDynamic", "lidar-cbf", 1000, 10.0, 20.0),
    ("dense-static-no-filter.mp4", "DenseStatic", "rl-10hz", 1000, 10.0, 20.0),
    ("dense-static-ours-raw.mp4", "DenseStatic", "ours-rl-1hz", 1000, 10.0, 20.0),
)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=ROOT / "videos")
    p.add_argument("--policy", default="mptd3-pbrs-random")
    p.add_argument("--clip", action="append", choices=[c[0] for c in CLIPS],
                   help="render only this clip (repeatable; default: all)")
    args = p.parse_args()
    from uavnav_mj.eval import make_env
    from uavnav_mj.eval.video import record_episode
    from uavnav_mj.policies.methods import method
    from uavnav_mj.policies.policy import Policy

    policy = Policy.load(args.policy)
    listing = args.out / "videos.json"
    kept = json.loads(listing.read_text())["clips"] if args.clip and listing.exists() else {}
    summary = {}
    for name, world, meth, seed, fps, playback in CLIPS:
        if args.clip and name not in args.clip:
            if name in kept:
                summary[name] = kept[name]
            continue
        m = method(meth)
        driver = Policy.load(m.policy) if m.policy else policy
        env = make_env(world, m, driver)  # the benchmark's env of the method, checked against its policy
        row, path, frames = record_episode(env, driver if m.uses_policy else None, seed, args.out / name,
                                           fps=fps, playback_fps=playback, method=meth)
        size = path.stat().st_size / 1e6
        summary[name] = {"world": world, "method": meth, "policy": driver.name, "seed": seed, "outcome": row["outcome"],
                         "mission_time_s": round(row["mission_time"], 1), "frames": frames, "MB": round(size, 2)}
        print(f"{name}: {world} {meth} seed {seed}: {row['outcome']} after {row['mission_time']:.1f} s, "
              f"{frames} frames, {size:.2f} MB")
        env.close()
    listing.write_text(json.dumps({"policy": policy.name, "clips": summary}, indent=1) + "\n")
    if args.out.resolve() == (ROOT / "videos").resolve():
        lines = ["| video | world | method | seed | outcome | mission time | size |", "|---|---|---|---|---|---|---|"]
        for name, c in summary.items():
            lines.append(f"| `videos/{name}` | {c['world']} | `{c['method']}` | {c['seed']} | {c['outcome']} | "
                         f"{c['mission_time_s']} s | {c['MB']} MB |")
        replace_block(ROOT / "docs" / "benchmark.md", "videos", "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
