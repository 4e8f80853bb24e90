"""Run reports: ``python -m uavnav_mj.eval ... --report DIR [--video-failures N]`` writes
``DIR/index.html`` beside the run's JSON.

The page holds the run's summary tables, one row per episode (filtered by outcome with a menu),
and for every failure a top-down plot of its flight: the obstacles (moving ones with their
velocity at the end), the path, the start and the target, the LiDAR returns of the last decision
grouped into the filter's clusters, and the point of impact, with its collision report and
hindsight verdict. The episodes are replayed from their seeds to draw them (a seeded episode
replays exactly); the first ``N`` failures are also filmed, headless.
"""

from __future__ import annotations

import html
import json
import urllib.parse
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from uavnav_mj.core.geometry import range_points
from uavnav_mj.eval.episodes import make_env, policy_for
from uavnav_mj.eval.tables import format_table
from uavnav_mj.policies.methods import Method, method, run_episode
from uavnav_mj.safety.cbf import cluster_returns
from uavnav_mj.safety.params import LIDAR_PARAMS

FAILURES = ("collision", "out_of_bounds", "timeout", "error")


class FlightLog:
    """A ``frame_hook`` that keeps the flown path, decision by decision; :meth:`finish` takes the rest
    of what a plot needs (obstacles, target, last scan) once, from the final state."""

    def __init__(self, inner=None) -> None:
        self.inner, self.path, self.scan, self.obstacles, self.target = inner, [], None, None, None
        self.arena = (0.0, 0.0)
        self.diverged = False

    def __call__(self, env, info) -> None:
        u = env.unwrapped if hasattr(env, "unwrapped") else env
        self.path.append(np.array(u.position[:2], dtype=float))
        if self.inner is not None:
            self.inner(env, info)

    def finish(self, env) -> None:
        u = env.unwrapped if hasattr(env, "unwrapped") else env
        self.target = np.array(u.target, dtype=float)
        self.arena = (u.config.world.width, u.config.world.height)
        self.obstacles = u.obstacles()
        scan = u.scan
        self.scan = (np.array(u.position[:2]), scan.ring, scan.ring_azimuths, u.config.r_cap)


def replay(row: Mapping[str, Any], policy: Any, methods: Mapping[str, Method],
           conditions: Mapping[str, Any] | None = None, video: Path | None = None) -> FlightLog:
    """Fly the row's episode again (same world, method, seed, and the conditions it records) and log
    it; ``log.diverged`` says whether the replay ended otherwise than the row."""
    conditions = row.get("conditions", {}) if conditions is None else conditions
    m = methods.get(row["method"]) or method(row["method"])
    pol = policy_for(m, policy)
    env = make_env(row["world"], m, pol, conditions=conditions)
    recorder = None
    if video is not None:
        from uavnav_mj.eval.video import EpisodeRecorder

        recorder = EpisodeRecorder(video, method=row["method"], seed=row["seed"])
    log = FlightLog(recorder)
    try:
        again = run_episode(env, pol, row["seed"], frame_hook=log)
        log.finish(env)
        log.diverged = (again["outcome"], again["decisions"]) != (row["outcome"], row.get("decisions"))
    finally:
        if recorder is not None:
            recorder.finish()
        env.close()
    return log


def plot_flight(log: FlightLog, row: Mapping[str, Any], path: Path) -> Path:
    """The top-down plot of one logged flight (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    xy, r, vel = log.obstacles
    fig, ax = plt.subplots(figsize=(5.2, 5.2))
    for (cx, cy), rad, v in zip(xy, r, vel):
        moving = bool(np.hypot(*v) > 0)
        ax.add_patch(plt.Circle((cx, cy), rad, color="#6b8fd6" if moving else "#999999", alpha=0.55, lw=0))
        if moving:
            ax.arrow(cx, cy, v[0], v[1], width=0.08, color="#2a4fa0", length_includes_head=True)
    trail = np.array(log.path)
    ax.plot(trail[:, 0], trail[:, 1], color="#222", lw=1.2, label="path")
    ax.plot(*trail[0], "o", color="#2a9d3a", label="start")
    ax.plot(*log.target, "*", color="#e0a000", ms=14, label="target")
    origin, ranges, azimuths, r_cap = log.scan
    pts = range_points(origin, ranges, azimuths, r_cap)
    if len(pts):
        hit = ranges < r_cap
        for k, idx in enumerate(cluster_returns(pts, ranges[hit], LIDAR_PARAMS.cluster_gap)):
            ax.plot(pts[idx, 0], pts[idx, 1], ".", ms=7, color=f"C{k % 10}")
    if row["outcome"] == "collision":
        ax.plot(*trail[-1], "x", color="#d00", ms=14, mew=3, label="impact")
    width, height = log.arena
    ax.add_patch(plt.Rectangle((0, 0), width, height, fill=False, lw=1, ls="--", color="#555"))
    if max(width, height) <= 150:  # a dense world: all of it
        lo, hi = np.array([-3.0, -3.0]), np.array([width + 3.0, height + 3.0])
    else:  # the flight and the target, in a training world
        box = np.vstack([trail, log.target])
        lo, hi = box.min(axis=0) - 15, box.max(axis=0) + 15
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_title(f"{row['world']} {row['method']} seed {row['seed']}: {row['outcome']}"
                 + ("  (REPLAY DIVERGED: not this episode)" if log.diverged else ""), fontsize=9)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _verdict(row: Mapping[str, Any]) -> str:
    h = (row.get("collision_report") or {}).get("hindsight")
    if not h:
        return "no hindsight search for this method" if row["outcome"] == "collision" else ""
    return ("avoidable: an escape existed in hindsight" if h.get("avoidable")
            else "unavoidable: no escape found in hindsight") + f" ({json.dumps(h)[:300]})"


PAGE = """<!doctype html><html lang="en"><head><meta charset="utf-8"><title>run report</title>
<style>body {{ font-family: system-ui, sans-serif; margin: 1.5em; }} pre {{ background: #f6f6f6; padding: .6em;
overflow-x: auto; font-size: 12px; }} table {{ border-collapse: collapse; font-size: 12px; }}
td, th {{ border-bottom: 1px solid #ddd; padding: 2px 8px; }} .failure {{ border-top: 2px solid #ccc;
margin-top: 1.2em; }}</style></head><body>
<h1>Run report</h1><p><code>{command}</code></p>
<h2>Summary</h2>{tables}
<h2>Episodes</h2>
<label>outcome <select id="outcome"><option value="">all</option>{options}</select></label>
<table id="episodes"><thead><tr><th>world</th><th>method</th><th>seed</th><th>outcome</th><th>mission time s</th>
<th>min clearance m</th></tr></thead><tbody>{episode_rows}</tbody></table>
<h2>Failures ({n_failures})</h2>{failures}
<script>
document.getElementById("outcome").addEventListener("change", e => {{
  for (const tr of document.querySelectorAll("#episodes tbody tr"))
    tr.style.display = !e.target.value || tr.dataset.outcome === e.target.value ? "" : "none";
}});
</script></body></html>
"""


def write_report(out: Path, doc: Mapping[str, Any], rows: Sequence[Mapping[str, Any]], policy: Any,
                 methods: Mapping[str, Method], conditions: Mapping[str, Any] | None = None,
                 video_failures: int = 0, max_plots: int = 50) -> Path:
    """``out/index.html`` of a finished run (``doc``: its JSON; ``rows``: its episode rows)."""
    out.mkdir(parents=True, exist_ok=True)
    by_world: dict[str, list] = {}
    for g in doc["results"]:
        by_world.setdefault(g["world"], []).append(g)
    tables = "".join(f"<pre>{html.escape(format_table(w, gs))}</pre>" for w, gs in by_world.items())
    outcomes = sorted({r["outcome"] for r in rows})
    options = "".join(f'<option value="{html.escape(o)}">{html.escape(o)}</option>' for o in outcomes)
    episode_rows = "".join(
        f'<tr data-outcome="{html.escape(r["outcome"])}"><td>{html.escape(r["world"])}</td>'
        f'<td>{html.escape(r["method"])}</td><td>{r["seed"]}</td><td>{html.escape(r["outcome"])}</td>'
        f'<td>{r.get("mission_time", float("nan")):.1f}</td><td>{r.get("min_clearance", float("nan")):.2f}</td></tr>'
        for r in rows)
    failed = [r for r in rows if r["outcome"] in FAILURES]
    sections = []
    for k, r in enumerate(failed):
        name = f"{r['world']}-{r['method']}-seed{r['seed']}"
        parts = [f'<div class="failure" id="{html.escape(name)}"><h3>{html.escape(name)}: '
                 f'{html.escape(r["outcome"])}</h3>']
        link = urllib.parse.quote(name)  # user:mod:factory would read as a URL scheme
        if r["outcome"] == "error":
            parts.append(f"<pre>{html.escape(str(r.get('error')))}</pre>")
        elif k < max_plots:
            video = out / f"{name}.mp4" if k < video_failures else None
            try:
                log = replay(r, policy, methods, r.get("conditions", conditions or {}), video)
                plot_flight(log, r, out / f"{name}.png")
                parts.append(f'<img src="./{link}.png" alt="top-down plot of {html.escape(name)}">')
                if log.diverged:
                    parts.append("<p><b>The replay ended otherwise than the run: the plot is not this episode.</b></p>")
                if video is not None:
                    parts.append(f'<p><video src="./{link}.mp4" controls width="480"></video></p>')
            except Exception as exc:  # a report is best effort: the run's JSON is already written
                parts.append(f"<p>replay failed: {html.escape(type(exc).__name__)}: {html.escape(str(exc))}</p>")
        if r.get("collision_report"):
            parts.append(f"<p>{html.escape(_verdict(r))}</p><pre>"
                         f"{html.escape(json.dumps(r['collision_report'], indent=1)[:4000])}</pre>")
        parts.append("</div>")
        sections.append("".join(parts))
    if len(failed) > max_plots:
        sections.append(f"<p>{len(failed) - max_plots} more failures are listed without plots.</p>")
    page = PAGE.format(command=html.escape(doc["meta"].get("command", "")), tables=tables, options=options,
                       episode_rows=episode_rows, n_failures=len(failed), failures="".join(sections))
    path = out / "index.html"
    path.write_text(page)
    return path


__all__ = ["FlightLog", "plot_flight", "replay", "write_report"]
