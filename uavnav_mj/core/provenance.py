"""Software versions, the code's commit and the machine beside every result (training metadata, benchmark JSON).

The CPU is part of a result's provenance: MuJoCo and numpy pick SIMD kernels by CPU, so the same
code, seed and policy can round differently on another CPU, and a long chaotic flight then ends
otherwise, while on one machine every run repeats bit for bit (what was measured:
``docs/performance.md``)."""

from __future__ import annotations

import json
import platform
import subprocess
from importlib.metadata import version
from pathlib import Path

CORE = ("uavnav_mj", "mujoco", "gymnasium", "numpy")


def software_versions(*extra: str) -> dict[str, str]:
    """Python and the installed versions of the core packages plus ``extra`` distributions, read
    from the package metadata (nothing is imported). Keys use underscores (``stable_baselines3``)."""
    out = {"python": platform.python_version()}
    for dist in (*CORE, *extra):
        out[dist.replace("-", "_")] = version(dist)
    return out


def git_commit() -> str | None:
    """The commit of the checkout this package runs from, with ``-dirty`` where tracked files differ
    from it (untracked files are not counted), or ``None`` where the package is not a tracked part of a
    git checkout (an installed wheel, even one inside some other checkout) or git cannot say. A result
    file made by other code than today's may not replay with today's: the commit says which code it was."""
    here = Path(__file__).resolve().parent

    def git(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(["git", *args], capture_output=True, text=True, timeout=10, cwd=here)

    try:
        tracked = git("ls-files", "--error-unmatch", Path(__file__).name)
        head = git("rev-parse", "HEAD")
        status = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.SubprocessError):
        return None
    if tracked.returncode != 0 or head.returncode != 0 or status.returncode != 0:
        return None
    return head.stdout.strip() + ("-dirty" if status.stdout.strip() else "")


def cpu_model() -> str:
    """The CPU's model name (Linux: ``/proc/cpuinfo``; elsewhere ``platform.processor()``, then
    ``platform.machine()``), or ``"unknown"``."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def machine() -> dict[str, str]:
    """Where a result was made: ``{"host": the network name, "cpu": cpu_model()}``."""
    return {"host": platform.node(), "cpu": cpu_model()}


def write_episode_report(path: str | Path, command: str, args: dict, episodes: list[dict]) -> None:
    """Write a script's episode report as JSON to ``path`` (its folders made): the command that made
    it, its arguments, the versions, the CPU and the episodes (a line break between the JSON objects,
    so that a diff reads episode by episode; an episode's nested objects break too)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    doc = {"command": command, "args": args, "versions": software_versions(), "git_commit": git_commit(),
           "cpu": cpu_model(), "episodes": episodes}
    path.write_text(json.dumps(doc, separators=(",", ":")).replace("},{", "},\n{") + "\n")
