"""The Ray executor of the benchmark (``python -m uavnav_mj.eval --executor ray``, ``uavnav_mj.scaleout.ray_executor``):
rows equal to the process pool's, a simulated two-node cluster on this machine (``ray.cluster_utils.Cluster``)
over which the tasks spread, a killed node or worker losing no episode and counting none twice, every
address on the loopback, SIGTERM, and the one-line errors (Ray missing, nodes with other software)."""

from __future__ import annotations

import os

os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"  # before Ray is imported: every node on 127.0.0.1

import importlib.util  # noqa: E402
import ipaddress  # noqa: E402
import json  # noqa: E402
import signal  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from helpers import one_line_error as _one_line_error
from helpers import ray_processes_of as _ray_processes_of
from helpers import reaped, wait_while_running
from helpers import strip_timings as _strip  # noqa: E402
from helpers import untimed as _untimed

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.xdist_group("ray")  # with pytest -n 2: one worker runs these, in turn
HAVE_RAY = importlib.util.find_spec("ray") is not None
needs_ray = pytest.mark.skipif(not HAVE_RAY, reason="the ray extra is not installed")
NODE = {"num_cpus": 1, "object_store_memory": 80 * 2**20}
FAST_FAILURE_DETECTION = {"health_check_period_ms": 500, "health_check_timeout_ms": 500,
                          "health_check_failure_threshold": 3}


def _toy_policy():
    from uavnav_mj.core.config import EnvConfig
    from uavnav_mj.policies.policy import Policy, config_to_dict
    from uavnav_mj.worlds.catalog import TRAIN

    rng = np.random.default_rng(0)
    shapes = [(18, 8), (8, 2)]
    return Policy([rng.normal(size=s) * 0.1 for s in shapes], [np.zeros(s[1]) for s in shapes],
                  {"name": "toy", "env_config": config_to_dict(EnvConfig(world=TRAIN))})








@pytest.fixture(scope="module")
def cluster():
    """Two Ray nodes of one CPU each on this machine; the driver connects through the backend."""
    from ray.cluster_utils import Cluster

    c = Cluster(initialize_head=True, head_node_args={**NODE, "include_dashboard": False,
                                                      "_system_config": FAST_FAILURE_DETECTION})
    c.add_node(**NODE)
    c.wait_for_nodes()
    yield c
    import ray

    ray.shutdown()
    c.shutdown()


def _descendants(roots: set[int]) -> set[int]:
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(entry.name))
    out, todo = set(), list(roots)
    while todo:
        pid = todo.pop()
        if pid not in out:
            out.add(pid)
            todo += children.get(pid, [])
    return out


def _listening_addresses(pids: set[int]) -> list[str]:
    """The local address of every listening TCP socket held by ``pids``."""
    inodes = set()
    for pid in pids:
        try:
            for fd in os.listdir(f"/proc/{pid}/fd"):
                link = os.readlink(f"/proc/{pid}/fd/{fd}")
                if link.startswith("socket:["):
                    inodes.add(int(link[8:-1]))
        except OSError:
            continue
    out = []
    for table, width in (("/proc/net/tcp", 8), ("/proc/net/tcp6", 32)):
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] != "0A" or int(fields[9]) not in inodes:  # 0A: LISTEN
                continue
            raw = bytes.fromhex(fields[1].split(":")[0])
            # /proc prints each 32-bit word in host (little-endian) order
            words = b"".join(raw[i:i + 4][::-1] for i in range(0, len(raw), 4))
            ip = ipaddress.ip_address(words) if width == 8 else ipaddress.IPv6Address(words)
            out.append(str(getattr(ip, "ipv4_mapped", None) or ip))
    return out


# ---------------------------------------------------------------------------------- two-node cluster
# These come first: a process that ran a local Ray instance and then connects to another cluster gets
# OwnerDiedError for its objects on the other nodes (Ray 2.60), so the local-instance tests come after.
@needs_ray
def test_every_ray_node_and_listening_socket_is_on_the_loopback(cluster):
    import ray

    from uavnav_mj.scaleout.ray_executor import RayExecutor

    backend = RayExecutor(address=cluster.address)
    backend.start()
    try:
        nodes = ray.nodes()
        assert len(nodes) == 2 and {n["NodeManagerAddress"] for n in nodes} == {"127.0.0.1"}
        assert cluster.address.startswith("127.0.0.1:")
        assert ray.get_runtime_context().gcs_address.startswith("127.0.0.1:")
        assert {n["address"] for n in backend.describe()["nodes"]} == {"127.0.0.1"}
        roots = {info.process.pid for node in [cluster.head_node, *cluster.worker_nodes]
                 for infos in node.all_processes.values() for info in infos}
        addresses = _listening_addresses(_descendants(roots))
        assert len(addresses) >= 4  # GCS, raylets, object managers, ...
        assert set(addresses) == {"127.0.0.1"}, addresses
    finally:
        backend.stop()


@needs_ray
def test_cli_on_two_nodes_spreads_the_episodes_and_writes_the_local_runs_json(cluster, tmp_path):
    from uavnav_mj.eval import main

    common = ["--world", "DenseStatic", "--method", "clf-qp", "--method", "goal-cbf", "--episodes", "3",
              "--seed", "5000", "--no-progress"]
    local, spread = tmp_path / "local.json", tmp_path / "ray.json"
    assert main([*common, "--workers", "1", "--json", str(local)]) == 0
    assert main([*common, "--backend", "ray", "--ray-address", cluster.address, "--json", str(spread)]) == 0
    a, b = json.loads(local.read_text()), json.loads(spread.read_text())
    assert _untimed(a) == _untimed(b)
    info = b["meta"]["executor"]
    assert info["name"] == "ray" and info["address"] == cluster.address and len(info["nodes"]) == 2
    per_node = info["tasks_per_node"]
    assert len(per_node) == 2 and all(n >= 1 for n in per_node.values()) and sum(per_node.values()) == 6
    lines = (tmp_path / "ray.json.episodes.jsonl").read_text().splitlines()
    assert len(lines) == 1 + 6  # the plan and each episode once


@needs_ray
def test_a_node_killed_mid_run_loses_no_episode_and_counts_none_twice(cluster, tmp_path):
    from uavnav_mj.eval import EpisodeStream, evaluate, plan, read_stream
    from uavnav_mj.scaleout.ray_executor import RayExecutor

    doomed = cluster.add_node(**NODE)
    cluster.wait_for_nodes()
    tasks = plan(["DenseStatic"], ["goal-cbf"], 6, 6, 5000)  # ~1 s each
    local, _ = evaluate(tasks, _toy_policy(), workers=1)
    backend = RayExecutor(address=cluster.address)
    stream = EpisodeStream(tmp_path / "s.jsonl", {"plan": "test"})
    killed = []

    def on_row(row):
        stream.write(row)
        # the doomed node has just finished an episode and, with more queued, is running the next one
        if not killed and backend.tasks_per_node.get(doomed.node_id, 0) >= 1:
            cluster.remove_node(doomed, allow_graceful=False)
            killed.append(time.time())

    rows, interrupted = evaluate(tasks, _toy_policy(), workers=1, executor=backend, on_row=on_row)
    stream.close()
    assert killed, f"the third node ran no episode: {backend.tasks_per_node}"
    assert not interrupted and _strip(rows) == _strip(local)
    _, streamed, skipped = read_stream(tmp_path / "s.jsonl")
    assert skipped == 0 and sorted(r["seed"] for r in streamed) == [s for _, _, s in tasks]  # each once
    assert len(backend.describe()["nodes"]) == 3 and sum(backend.tasks_per_node.values()) == len(tasks)
    # a backend started at once, while the cluster may still list the dead node alive, probes the two
    # live ones and drops the dead one instead of failing
    again = RayExecutor(address=cluster.address, check_versions=True)
    again.start()
    try:
        assert sorted(n["node_id"] for n in again.nodes) == sorted(
            n.node_id for n in [cluster.head_node, *cluster.worker_nodes])
    finally:
        again.stop()


@needs_ray
def test_nodes_with_other_software_are_a_one_line_error(cluster, tmp_path, monkeypatch, capsys):
    import uavnav_mj.scaleout.ray_executor as rb
    from uavnav_mj.eval import main

    assert rb.version_differences({"numpy": "2.4.6", "a": "1"}, {"numpy": "1.26.0", "a": "1"}) == [
        "numpy 2.4.6 here, 1.26.0 there"]
    real = rb.node_versions()
    monkeypatch.setattr(rb, "node_versions", lambda: {**real, "mujoco": "0.0.1"})  # the driver's view only
    with pytest.raises(SystemExit) as exc:
        main(["--world", "DenseStatic", "--method", "clf-qp", "--episodes", "1", "--executor", "ray",
              "--ray-address", cluster.address, "--json", str(tmp_path / "x.json"), "--no-progress"])
    assert exc.value.code == 2
    _one_line_error(capsys, f"runs other software: mujoco 0.0.1 here, {real['mujoco']} there")
    assert not (tmp_path / "x.json.episodes.jsonl").exists()  # refused before anything was written


# ---------------------------------------------------------------------------------- on a local instance
@needs_ray
def test_ray_rows_equal_the_process_pools_and_the_local_instance_is_loopback_and_stopped():
    import ray

    from uavnav_mj.eval import evaluate, plan
    from uavnav_mj.scaleout.ray_executor import LOOPBACK_ENV, RayExecutor

    tasks = plan(["DenseDynamic"], ["goal-cbf", "clf-qp", "rl-10hz"], 2, 2, 5000)
    pool, interrupted = evaluate(tasks, _toy_policy(), workers=2)
    assert not interrupted
    before = os.environ.pop(LOOPBACK_ENV)
    try:
        backend = RayExecutor(num_cpus=2)
        streamed = []
        rows, interrupted = evaluate(tasks, _toy_policy(), workers=2, executor=backend, on_row=streamed.append)
        assert not interrupted and _strip(rows) == _strip(pool) and len(streamed) == len(tasks)
        assert [(r["method"], r["seed"]) for r in rows] == [(m, s) for _, m, s in tasks]
        info = backend.describe()
        assert info["cpus"] == 2 and [n["address"] for n in info["nodes"]] == ["127.0.0.1"]
        assert sum(info["tasks_per_node"].values()) == len(tasks)
        # the instance was started for the run and stopped after it; the loopback setting undone
        assert not ray.is_initialized() and LOOPBACK_ENV not in os.environ
        # the string form, as the CLI and benchmark() users pass it
        rows, _ = evaluate(tasks[:2], _toy_policy(), workers=1, executor="ray")
        assert _strip(rows) == _strip(pool[:2])
    finally:
        os.environ[LOOPBACK_ENV] = before


def _crash_once(i: int) -> int:
    """Kills its worker process the first time it runs item 0 or 3; leaves one mark per attempt."""
    marks = Path(os.environ["UAVNAV_TEST_MARKS"])
    first = not any(marks.glob(f"{i}-*"))
    (marks / f"{i}-{os.getpid()}-{time.monotonic_ns()}").touch()
    if first and i in (0, 3):
        os._exit(1)
    return i * i


@needs_ray
def test_a_worker_killed_mid_task_is_retried_and_its_result_counted_once(tmp_path, monkeypatch):
    import ray.cloudpickle

    from uavnav_mj.scaleout.executors import run_pool
    from uavnav_mj.scaleout.ray_executor import RayExecutor

    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the workers cannot import this file
    marks = tmp_path / "marks"
    marks.mkdir()
    monkeypatch.setenv("UAVNAV_TEST_MARKS", str(marks))  # the local instance's workers inherit it
    seen = []
    results, interrupted = run_pool(_crash_once, range(6), executor=RayExecutor(num_cpus=2),
                                    on_result=lambda i, r: seen.append(i))
    assert not interrupted and results == [i * i for i in range(6)] and sorted(seen) == list(range(6))
    attempts = {i: len(list(marks.glob(f"{i}-*"))) for i in range(6)}
    assert attempts == {0: 2, 1: 1, 2: 1, 3: 2, 4: 1, 5: 1}
    # without retries the crash ends the run: what finished is kept, the rest is None
    for mark in marks.iterdir():
        mark.unlink()
    results, interrupted = run_pool(_crash_once, range(6), executor=RayExecutor(num_cpus=1, max_retries=0))
    assert interrupted and results[0] is None and all(r in (None, i * i) for i, r in enumerate(results))


class _Twice:
    """A backend that delivers every result twice, the second one wrong (a retried task's late duplicate)."""

    name = "twice"

    def run(self, fn, items, initializer, initargs, finish):
        for i, item in enumerate(items):
            finish(i, fn(item))
            finish(i, -1)

    def describe(self):
        return {"name": "twice"}


def test_run_pool_keeps_the_first_result_of_each_index():
    from uavnav_mj.scaleout.executors import run_pool

    seen = []
    results, interrupted = run_pool(abs, [-1, -2, -3], executor=_Twice(), on_result=lambda i, r: seen.append((i, r)))
    assert not interrupted and results == [1, 2, 3] and seen == [(0, 1), (1, 2), (2, 3)]




@needs_ray
def test_sigterm_on_the_ray_backend_keeps_the_finished_episodes_and_stops_the_instance(tmp_path):
    out, stream = tmp_path / "cut.json", tmp_path / "cut.json.episodes.jsonl"
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "osmesa")}
    proc = subprocess.Popen([sys.executable, "-m", "uavnav_mj.eval", "--world", "DenseStatic", "--method",
                             "goal-cbf", "--episodes", "40", "--seed", "5000", "--executor", "ray", "--workers", "1",
                             "--json", str(out), "--no-progress"], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    with reaped(proc):
        wait_while_running(proc, lambda: stream.is_file() and len(stream.read_text().splitlines()) >= 2, 180)
        assert proc.poll() is None, proc.communicate()
        assert _ray_processes_of(proc.pid), "no Ray processes found for the run: the check below would prove nothing"
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM, err
    doc = json.loads(out.read_text())
    assert doc["meta"]["interrupted"] is True and 1 <= len(doc["episodes"]) < 40 and "Traceback" not in err
    assert {r["outcome"] for r in doc["episodes"]} == {"success"}  # real episodes, not error rows
    deadline = time.time() + 30
    while _ray_processes_of(proc.pid) and time.time() < deadline:
        time.sleep(0.2)
    assert not _ray_processes_of(proc.pid)
@needs_ray
def test_a_loopback_address_is_connected_to_with_the_loopback_setting(monkeypatch):
    """Ray replaces 127.0.0.1 in an address by the machine's network address unless the loopback
    setting is in force; the backend puts it in force for loopback addresses (and only for them)."""
    import ray
    from ray._private import ray_constants, services

    from uavnav_mj.scaleout.ray_executor import LOOPBACK_ENV, RayExecutor, RayExecutorError, is_loopback

    assert [is_loopback(a) for a in ("127.0.0.1:6379", "localhost:6379", "ray://127.0.0.1:10001", "[::1]:6379",
                                     "10.1.2.3:6379", "auto", "head.example:6379")] == [True] * 4 + [False] * 3
    monkeypatch.delenv(LOOPBACK_ENV)
    monkeypatch.delenv("RAY_AUTH_MODE", raising=False)  # (a local instance started before sets it)
    monkeypatch.setattr(ray_constants, "ENABLE_RAY_CLUSTER", True)  # as in a process that imported Ray without it
    seen = []

    def fake_init(address=None, **kwargs):  # what the connection would use, without connecting
        seen.append((address, ray_constants.ENABLE_RAY_CLUSTER, os.environ.get(LOOPBACK_ENV),
                     services.resolve_ip_for_localhost("127.0.0.1") if not ray_constants.ENABLE_RAY_CLUSTER else None))
        raise ConnectionError("not really")

    monkeypatch.setattr(ray, "init", fake_init)
    for address in ("127.0.0.1:6399", "10.1.2.3:6379"):
        with pytest.raises(RayExecutorError, match="export RAY_AUTH_MODE=token"):
            RayExecutor(address=address).start()
    assert seen == [("127.0.0.1:6399", False, "0", "127.0.0.1"), ("10.1.2.3:6379", True, None, None)]
    assert ray_constants.ENABLE_RAY_CLUSTER is True and LOOPBACK_ENV not in os.environ  # undone


def test_ray_missing_and_misused_options_are_one_line_errors(tmp_path, monkeypatch, capsys):
    from uavnav_mj.eval import main
    from uavnav_mj.scaleout.executors import make_executor

    monkeypatch.setitem(sys.modules, "ray", None)  # as if not installed: importing it raises ImportError
    with pytest.raises(ModuleNotFoundError, match=r"install the ray extra: pip install 'uavnav_mj\[ray\]'"):
        make_executor("ray")
    for argv, needle in ((["--executor", "ray"], "--executor ray: the Ray executor needs ray, which is not installed"),
                         (["--ray-address", "127.0.0.1:6379"], "--ray-address needs --executor ray"),
                         (["--executor", "dask"], "invalid choice: 'dask'")):
        with pytest.raises(SystemExit) as exc:
            main([*argv, "--json", str(tmp_path / "x.json")])
        assert exc.value.code == 2
        last = _one_line_error(capsys, needle)
        if argv[1] == "ray":
            assert "pip install 'uavnav_mj[ray]'" in last


def test_the_local_backend_does_not_import_ray(tmp_path):
    code = ("import sys; from uavnav_mj.eval import main\n"
            f"rc = main(['--world', 'DenseStatic', '--method', 'clf-qp', '--episodes', '2', '--workers', '2',"
            f" '--json', {str(tmp_path / 'r.json')!r}, '--no-progress'])\n"
            "print(rc, 'ray' in sys.modules)\n")
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "osmesa")}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300,
                          cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "0 False"
    assert json.loads((tmp_path / "r.json").read_text())["meta"]["executor"] == {"name": "local", "processes": 2}


# ---------------------------------------------------------------------------------- Ray Tune
def test_tuning_refuses_seeds_outside_the_tuning_range_in_one_line(capsys):
    from uavnav_mj.studies.tune import SEARCH_SPACE, check_space, evaluate_gains, main, shipped_gains

    check_space()
    for bad, needle in (({"cbf.k_cbf2": ("uniform", 0.1, 0.2)}, "expected cbf.<CBFParams field>"),
                        ({"shield.clearance": ("normal", 0.1, 0.2)}, "expected (kind, low, high)"),
                        ({"cbf.k_cbf": ("loguniform", 0.0, 0.2)}, "expected finite low < high")):
        with pytest.raises(ValueError, match=needle.replace("(", r"\(").replace(")", r"\)")):
            check_space(bad)
    for key, (_, low, high) in SEARCH_SPACE.items():  # the shipped preset lies inside the space
        group, _, field = key.partition(".")
        assert low <= shipped_gains()[group][field] <= high
    with pytest.raises(ValueError, match=r"seeds 20000-20004 are outside the tuning seeds 5000-9999 \(the benchmark"):
        evaluate_gains(shipped_gains(), episodes=5, seed=20000)
    for argv, needle in ((["--seed", "1000"], "--seed/--episodes: seeds 1000-1004 are outside the tuning seeds"),
                         (["--seed", "9998", "--episodes", "3"], "seeds 9998-10000 are outside the tuning seeds")):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
        _one_line_error(capsys, needle)


def test_the_tuned_method_with_the_shipped_gains_is_lidar_cbf():
    from uavnav_mj.eval import evaluate, plan
    from uavnav_mj.studies.tune import TUNED_METHOD, shipped_gains, tuned_method

    m = tuned_method(shipped_gains())
    ours, _ = evaluate(plan(["DenseDynamic"], [m.name], 2, 2, 5000), "mptd3-pbrs-random", methods={m.name: m})
    shipped, _ = evaluate(plan(["DenseDynamic"], ["lidar-cbf"], 2, 2, 5000), "mptd3-pbrs-random")
    assert m.name == TUNED_METHOD and [{**r, "method": "lidar-cbf"} for r in _strip(ours)] == _strip(shipped)
    with pytest.raises(ValueError, match="unexpected keyword argument 'k_cbff'"):
        tuned_method({"cbf": {"k_cbff": 1.0}})
    with pytest.raises(ValueError, match="k_cbf must be a finite number > 0"):
        tuned_method({"cbf": {"k_cbf": -1.0}})


@pytest.mark.skipif(importlib.util.find_spec("ray.tune") is None if HAVE_RAY else True,
                    reason="the ray extra (ray[tune]) is not installed")
def test_a_tiny_tune_search_writes_a_labelled_preset_beside_its_search(tmp_path, monkeypatch, capsys):
    from uavnav_mj.studies.tune import SEARCH_SPACE, load_preset, main, preset_filter, shipped_gains

    out = tmp_path / "tune"
    assert main(["--trials", "2", "--episodes", "1", "--world", "DenseDynamic", "--seed", "5100", "--num-cpus", "2",
                 "--out", str(out), "--storage", str(tmp_path / "ray"), "--no-progress"]) == 0
    assert "best of 2 trials: trial" in capsys.readouterr().out
    search = json.loads((out / "search.json").read_text())
    preset = json.loads((out / "preset.json").read_text())
    assert search["search_space"] == {k: list(v) for k, v in SEARCH_SPACE.items()}
    trials = search["trials"]
    assert len(trials) == 2 and trials[0]["shipped"] and trials[0]["gains"] == shipped_gains()
    assert not trials[1]["shipped"] and all(t["error"] is None and t["metrics"]["episodes"] == 1 for t in trials)
    for t in trials:
        for key, (_, low, high) in SEARCH_SPACE.items():
            group, _, field = key.partition(".")
            assert low <= t["gains"][group][field] <= high
    best = min(trials, key=lambda t: t["metrics"]["objective"])
    assert search["best_trial"] == preset["trial"] == best["trial"]
    assert {"cbf": preset["cbf"], "shield": preset["shield"]} == best["gains"]
    for doc in (search, preset):
        assert "NOT a tuned preset" in doc["label"] and doc["seeds"]["first"] == 5100 and doc["seeds"]["last"] == 5100
        assert doc["versions"]["ray"] and doc["policy"] == "mptd3-pbrs-random"
        assert doc["command"].startswith("python -m uavnav_mj.studies.tune --trials 2")
    assert "| 0 (shipped)" in (out / "search.md").read_text()
    monkeypatch.setenv("UAVNAV_PRESET", str(out / "preset.json"))
    filt = preset_filter()
    assert filt.params.k_cbf == pytest.approx(preset["cbf"]["k_cbf"])
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(ValueError, match="bad.json: not a tuning preset"):
        load_preset(tmp_path / "bad.json")
