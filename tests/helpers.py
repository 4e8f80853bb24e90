"""Helpers shared by the test modules (plain functions; tests/ is on sys.path under pytest)."""

from __future__ import annotations

import importlib.util
import time
from contextlib import contextmanager
from pathlib import Path

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"
"""The repository's ``scripts/`` folder."""

TIMING = ("qp_solve_us_p50", "qp_solve_us_p99", "filter_us_p50", "filter_us_p99")
"""Summary fields that depend on the wall clock."""


def load_script(name: str):
    """The script ``scripts/NAME.py`` (``research/filter_rule``: a probe of the design rounds) loaded by path as
    a module, for a test of the script's own code: scripts are not package API (what they share lives in
    the package). Its ``__file__`` is the script, to run it as a command."""
    path = SCRIPTS / f"{name}.py"
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def strip_timings(rows):
    """Episode rows without their per-decision timings."""
    return [{k: v for k, v in r.items() if k not in ("qp_times_us", "filter_times_us")} for r in rows]


def untimed(doc):
    """A result JSON's results and episodes without what depends on the wall clock."""
    return ([{k: v for k, v in r.items() if k not in TIMING} for r in doc["results"]], doc["episodes"])


def one_line_error(capsys, needle):
    """The CLI's error: no traceback, ``needle`` in its last line; returns that line."""
    err = capsys.readouterr().err
    assert "Traceback" not in err
    last = err.strip().splitlines()[-1]
    assert needle in last, err
    return last


def ray_processes_of(driver_pid: int) -> list[int]:
    """Processes of the Ray session that ``driver_pid`` started (their command lines name its session dir)."""
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                cmd = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            except OSError:
                continue
            if "session_" in cmd and f"_{driver_pid} " in cmd.replace("/", " ") + " ":
                out.append(int(entry.name))
    return out


def raylet_children(session: list[int]) -> tuple[list[int], list[int]]:
    """(task workers, agents) of the Ray session whose processes are ``session``: the raylet's children
    named ``ray::<task>`` and ``ray::...Agent`` (Ray renames them, so their command lines do not
    name the session)."""
    raylets = {pid for pid in session if "raylet/raylet" in Path(f"/proc/{pid}/cmdline").read_bytes().decode(
        errors="replace")}
    workers, agents = [], []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            cmd = (entry / "cmdline").read_bytes().decode(errors="replace")
        except (OSError, ValueError, IndexError):
            continue
        if ppid in raylets and cmd.startswith("ray::"):
            (agents if "Agent" in cmd else workers).append(int(entry.name))
    return workers, agents


def alive(pid: int) -> bool:
    """``pid`` runs (exists and is not a zombie)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return False


@contextmanager
def reaped(proc):
    """``proc`` (a ``subprocess.Popen``), killed and waited for on the way out if it still runs."""
    try:
        yield proc
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate(timeout=60)


def wait_while_running(proc, done, timeout: float, poll: float = 0.05) -> None:
    """Until ``done()`` holds, ``proc`` exits or ``timeout`` s pass, whichever comes first."""
    deadline = time.time() + timeout
    while time.time() < deadline and proc.poll() is None and not done():
        time.sleep(poll)
