"""Training sweeps on Ray (``python -m uavnav_mj.studies.sweep``): three seeds of a tiny configuration run,
resume after the sweep is killed (finished trials skipped, unfinished ones resumed from their
checkpoints), stop gracefully, and write the aggregate table; the table's statistics
(``uavnav_mj.core.stats.iqm``, ``bootstrap_ci``); the tuning-seed guard and the one-line errors."""

from __future__ import annotations

import os

os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"  # before Ray is imported: every node on 127.0.0.1

import importlib.util  # noqa: E402
import json  # noqa: E402
import signal  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from helpers import alive as _alive
from helpers import one_line_error as _one_line_error  # noqa: E402
from helpers import ray_processes_of as _ray_processes_of
from helpers import raylet_children as _raylet_children
from helpers import reaped, wait_while_running

from uavnav_mj.core.stats import bootstrap_ci, iqm  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.xdist_group("sweep")  # with pytest -n 2: one worker runs these, in turn
HAVE = all(importlib.util.find_spec(m) is not None for m in ("ray", "torch", "stable_baselines3"))
needs_extras = pytest.mark.skipif(not HAVE, reason="needs the ray and train extras")
TINY = ["--steps", "2000", "--learning-starts", "200", "--checkpoint-every", "500", "--set", "net_arch=32x32",
        "--eval-episodes", "5", "--seeds", "0,1,2"]




# ---------------------------------------------------------------------------------- statistics
def test_iqm_is_the_mean_of_the_middle_half():
    scipy_stats = pytest.importorskip("scipy.stats")
    rng = np.random.default_rng(3)
    for n in (4, 8, 40):  # n divisible by 4: the 25 %-trimmed mean
        x = rng.normal(size=n)
        assert iqm(x) == pytest.approx(scipy_stats.trim_mean(x, 0.25))
    assert iqm([1.0, 2.0, 3.0]) == pytest.approx((1 + 4 * 2 + 3) / 6)  # straddling values count in part
    assert iqm([7.0]) == 7.0 and iqm([1.0, 3.0]) == 2.0
    assert iqm([0.9, 0.95, 0.97, 0.0]) == pytest.approx((0.9 + 0.95) / 2)  # one failed seed barely moves it
    np.testing.assert_allclose(iqm(np.array([[1.0, 2.0, 3.0, 4.0], [4.0, 3.0, 2.0, 1.0]])), [2.5, 2.5])
    with pytest.raises(ValueError, match="no values"):
        iqm([])


def test_bootstrap_interval_is_reproducible_and_covers_at_its_level():
    values = [0.6, 0.7, 0.9]
    assert bootstrap_ci(values, seed=1) == bootstrap_ci(values, seed=1)
    lo, hi = bootstrap_ci(values, np.mean)
    assert 0.6 <= lo < np.mean(values) < hi <= 0.9
    assert bootstrap_ci([0.5, 0.5, 0.5]) == (0.5, 0.5)
    # coverage of the mean of N(0, 1) samples of 30: about 95 % (the percentile bootstrap runs a little low)
    rng = np.random.default_rng(0)
    hits = 0
    for k in range(200):
        lo, hi = bootstrap_ci(rng.normal(size=30), np.mean, reps=2000, seed=k)
        hits += lo <= 0.0 <= hi
    assert 0.88 <= hits / 200 <= 0.99, hits
    with pytest.raises(ValueError, match="level"):
        bootstrap_ci(values, level=95)


# ---------------------------------------------------------------------------------- the table
def _result(label, seed, success, steps, ratio, train=0.5):
    return {"label": label, "seed": seed, "status": "done", "config": {"seed": seed, "reward": label},
            "test": {"success_rate": success, "mean_steps": steps, "time_over_lower_bound": ratio, "wall_time_s": 10.0},
            "train": {"success_rate": train, "wall_time_s": 50.0}, "wall_time_s": 60.0}


def test_aggregate_gives_mean_iqm_and_intervals_per_configuration():
    from uavnav_mj.studies.sweep import aggregate, markdown

    results = [_result("a", 2, 0.9, 100.0, 1.2), _result("a", 0, 0.6, 130.0, None), _result("a", 1, 0.8, 110.0, 1.3),
               _result("b", 0, 1.0, 90.0, 1.1), None, {"label": "b", "seed": 1, "status": "error", "error": "x"}]
    rows = aggregate(results)
    assert [r["configuration"] for r in rows] == ["a", "b"] and rows[0]["seeds"] == [0, 1, 2]
    a = rows[0]["success_rate"]
    assert a["values"] == [0.6, 0.8, 0.9] and a["mean"] == pytest.approx(0.7666666)
    assert a["iqm"] == pytest.approx((0.6 + 4 * 0.8 + 0.9) / 6)
    assert a["mean_ci95"] == list(bootstrap_ci(a["values"], np.mean)) and 0.6 <= a["iqm_ci95"][0] <= a["iqm_ci95"][1]
    assert rows[0]["time_over_lower_bound"]["values"] == [1.3, 1.2]  # a seed with no success has no ratio
    assert rows[1]["seeds"] == [0] and rows[1]["success_rate"]["iqm_ci95"] == [1.0, 1.0]
    text = markdown(rows, {"trials_done": 4, "trials_planned": 5, "command": "c", "steps": 10, "seeds": [0, 1, 2],
                           "eval": {"world": "Train", "seed": 5000, "episodes": 5}})
    line = next(li for li in text.splitlines() if li.startswith("| `a`"))
    assert "| 0, 1, 2 | 76.7 [" in line and "% | 78.3 [" in line and "with 1 seeds" in text
    assert line.endswith("| 1.0 min |")  # training 50 s + test 10 s


def test_a_resumed_trial_counts_its_whole_training_time():
    from uavnav_mj.studies.sweep import aggregate

    resumed = _result("a", 0, 0.9, 100.0, 1.2)
    resumed["train"]["wall_time_s"], resumed["test"]["wall_time_s"] = 3000.0, 60.0  # its last task: 60 s
    plain = _result("a", 1, 0.9, 100.0, 1.2)
    plain["train"]["wall_time_s"], plain["test"]["wall_time_s"] = 2000.0, 40.0
    assert aggregate([resumed, plain])[0]["wall_time_s"] == (3060.0 + 2040.0) / 2


# ---------------------------------------------------------------------------------- errors
def test_sweep_cli_refuses_held_out_seeds_and_bad_grids_in_one_line(tmp_path, capsys):
    from uavnav_mj.studies.sweep import main, trial_cpus
    from uavnav_mj.studies.tune import check_tuning_seeds

    assert check_tuning_seeds(5000, 100) == range(5000, 5100)
    assert trial_cpus({"config": {"collector": "inline"}}) == 1
    assert trial_cpus({"config": {"collector": "process"}}) == 2
    for argv, needle in (
            (["--eval-seed", "1000"], "seeds 1000-1099 are outside the tuning seeds 5000-9999 (the benchmark's seeds"),
            (["--eval-seed", "9990", "--eval-episodes", "20"], "seeds 9990-10009 are outside the tuning seeds"),
            (["--grid", "seed=1,2"], "'seed' is not a TrainConfig field one can sweep"),
            (["--grid", "reward=pbrs,nope"], "reward='nope' must be one of"),
            (["--grid", "net_arch=64xx"], "net_arch='64xx': expected WIDTHxWIDTH"),
            (["--set", "steps=5"], "--set steps=...: use --steps"),
            (["--seeds", "0,a"], "--seeds '0,a': expected comma-separated integers")):
        with pytest.raises(SystemExit) as exc:
            main([*argv, "--out", str(tmp_path / "s")])
        assert exc.value.code == 2
        _one_line_error(capsys, needle)


# ---------------------------------------------------------------------------------- running


def _state(out: Path) -> dict[str, tuple[bool, int | None]]:
    """trial folder -> (has result.json, step of its checkpoint)."""
    states = {}
    for folder in sorted((out / "trials").glob("*")) if (out / "trials").is_dir() else []:
        ckpt = folder / "checkpoint" / "state.json"
        try:
            step = json.loads(ckpt.read_text())["num_timesteps"] if ckpt.is_file() else None
        except (OSError, ValueError):
            step = None
        states[folder.name] = ((folder / "result.json").is_file(), step)
    return states


@needs_extras
def test_a_killed_sweep_resumes_unfinished_trials_skips_finished_ones_and_writes_its_table(tmp_path):
    out = tmp_path / "sweep"
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "osmesa")}
    cmd = [sys.executable, "-m", "uavnav_mj.studies.sweep", *TINY, "--out", str(out), "--num-cpus", "2",
           "--no-progress"]
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)

    def one_done_one_checkpointed():  # early (<= 1000 of 2000 steps)
        states = _state(out).values()
        return any(done for done, _ in states) and any(not done and step and step <= 1000 for done, step in states)

    with reaped(proc):
        wait_while_running(proc, one_done_one_checkpointed, 400, poll=0.1)
        assert proc.poll() is None, proc.communicate()[1][-3000:]
        assert one_done_one_checkpointed(), f"after 400 s no finished trial beside a cut one: {_state(out)}"
        session = _ray_processes_of(proc.pid)
        assert session, "no Ray processes found: the clean-up check would prove nothing"
        trials, agents = _raylet_children(session)
        proc.kill()  # SIGKILL: no clean-up at all
        for pid in trials:  # the trials' processes die at once too, as in a crash: left running while Ray
            try:            # notices its driver's death, a trial could still finish (seen once under load)
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        proc.communicate(timeout=60)
    deadline = time.time() + 30  # the rest of the local instance dies with its driver (Ray's fate sharing)
    while _ray_processes_of(proc.pid) and time.time() < deadline:
        time.sleep(0.2)
    assert not _ray_processes_of(proc.pid)  # GCS, raylet, monitor, log monitor, dashboard
    for pid in agents:  # Ray 2.60's dashboard and runtime-env agents can outlive a SIGKILLed local
        if _alive(pid):  # instance here (seen for minutes, re-parented to init): not ours to prove, but
            os.kill(pid, signal.SIGKILL)  # the test leaves no process behind
    # only now is the disk final: a trial's worker may finish (and write its result) until it dies
    before = _state(out)
    finished = {name for name, (done, _) in before.items() if done}
    cut = {name: step for name, (done, step) in before.items() if not done and step and step < 2000}
    assert finished and cut
    mtimes = {name: (out / "trials" / name / "result.json").stat().st_mtime_ns for name in finished}

    again = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr[-3000:]
    assert f"3/3 trials done ({len(finished)} from before, 0 failed)" in again.stdout
    for name in finished:  # not run again
        assert (out / "trials" / name / "result.json").stat().st_mtime_ns == mtimes[name]
    for name in cut:  # resumed from its checkpoint: each episode logged once, steps in order
        folder = out / "trials" / name
        meta = json.loads((folder / "metadata.json").read_text())
        assert meta["resumed"] is True and meta["num_timesteps"] == 2000
        from uavnav_mj.train.trainer import read_episodes

        rows = read_episodes(folder / "episodes.csv")
        assert [int(r["episode"]) for r in rows] == list(range(1, len(rows) + 1))
        assert [int(r["step"]) for r in rows] == sorted(int(r["step"]) for r in rows)
        assert json.loads((folder / "result.json").read_text())["train"]["resumed"] is True
    doc = json.loads((out / "sweep.json").read_text())
    (row,) = doc["configurations"]
    assert row["configuration"] == "default" and row["seeds"] == [0, 1, 2]
    assert len(row["success_rate"]["values"]) == 3 and row["mean_steps"]["mean"] > 0
    meta = doc["meta"]
    assert meta["trials_done"] == 3 and meta["trials_skipped"] == len(finished) and not meta["interrupted"]
    assert meta["eval"] == {"world": "Train", "seed": 5000, "episodes": 5} and meta["seeds"] == [0, 1, 2]
    assert {"torch", "ray", "mujoco"} <= set(meta["versions"]) and meta["set"]["net_arch"] == [32, 32]
    assert meta["set"]["collector"] == "inline"  # one process per trial: the one CPU its task holds
    for t in doc["trials"]:
        assert t["test"]["seeds"] == [5000, 5004] and t["test"]["episodes"] == 5
    assert "| `default` | 0, 1, 2 |" in (out / "sweep.md").read_text()
    # a third run has nothing left to do
    third = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert third.returncode == 0 and "3/3 trials done (3 from before, 0 failed)" in third.stdout


@needs_extras
def test_a_trial_stops_at_the_stop_file_with_a_checkpoint_and_resumes(tmp_path):
    from uavnav_mj.studies.sweep import plan_trials, run_trial
    from uavnav_mj.train.trainer import TrainConfig

    (spec,) = plan_trials({}, {"steps": 3000, "learning_starts": 100, "checkpoint_every": 5000, "net_arch": (16, 16),
                               "buffer_size": 3000}, [4], tmp_path, 2)
    stop = Path(spec["stop_file"])
    log = Path(spec["folder"]) / "episodes.csv"

    def stop_once_training():  # a second into training (the log's header is written as it starts)
        deadline = time.time() + 300
        while time.time() < deadline and not log.is_file():
            time.sleep(0.05)
        time.sleep(1.0)
        stop.touch()

    watcher = threading.Thread(target=stop_once_training, daemon=True)
    watcher.start()
    first = run_trial(spec)
    watcher.join(timeout=10)
    assert first["status"] == "interrupted" and 0 < first["step"] < 3000, first
    state = json.loads((Path(spec["folder"]) / "checkpoint" / "state.json").read_text())
    assert state["reason"] == "interrupted" and state["num_timesteps"] == first["step"]
    assert run_trial(spec)["status"] == "interrupted"  # the stop file still there: nothing runs
    stop.unlink()
    done = run_trial(spec)
    assert done["status"] == "done" and done["train"]["num_timesteps"] == 3000 and done["train"]["resumed"]
    assert done["config"]["net_arch"] == [16, 16] and TrainConfig(**{**done["config"], "net_arch": (16, 16)}).seed == 4
    assert run_trial(spec)["status"] == "skipped"
    # another evaluation plan is not this result: re-tested (training is complete, so only exported again)
    other = {**spec, "eval": {**spec["eval"], "episodes": 3}}
    again = run_trial(other)
    assert again["status"] == "done" and again["test"]["episodes"] == 3


@needs_extras
def test_sigterm_stops_the_sweep_with_checkpoints_and_a_partial_table(tmp_path):
    out = tmp_path / "sweep"
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "osmesa")}
    args = [*TINY[2:-2], "--steps", "4000", "--seeds", "0", "--checkpoint-every", "100000"]
    cmd = [sys.executable, "-m", "uavnav_mj.studies.sweep", *args, "--out", str(out), "--num-cpus", "1",
           "--no-progress"]
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    with reaped(proc):
        log = out / "trials" / "default-seed0" / "episodes.csv"
        wait_while_running(proc, log.is_file, 300)  # training has started
        time.sleep(1.0)
        assert proc.poll() is None, proc.communicate()[1][-3000:]
        proc.send_signal(signal.SIGTERM)
        stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM, stderr[-3000:]
    assert "SIGTERM: the trials checkpoint at their next rollout and stop" in stderr and "Traceback" not in stderr
    state = json.loads((out / "trials" / "default-seed0" / "checkpoint" / "state.json").read_text())
    assert state["reason"] == "interrupted" and 0 < state["num_timesteps"] < 4000
    doc = json.loads((out / "sweep.json").read_text())
    assert doc["meta"]["interrupted"] is True and doc["meta"]["trials_done"] == 0
    assert doc["trials"][0]["status"] == "interrupted" and not (out / "STOP").exists()
    assert "(INTERRUPTED: run it again to resume)" in stdout
