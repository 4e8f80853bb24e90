"""The benchmark runner (``python -m uavnav_mj.eval`` and :func:`uavnav_mj.eval.benchmark`): JSON,
worker independence, interruption (Ctrl-C, SIGTERM) and resume, user filters and policies, and
one-line errors for bad input."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest
from helpers import one_line_error as _one_line_error
from helpers import reaped, wait_while_running
from helpers import strip_timings as _strip
from helpers import untimed as _untimed

ROOT = Path(__file__).resolve().parents[1]


def _toy_policy(tmp_path):
    from uavnav_mj.core.config import EnvConfig
    from uavnav_mj.policies.policy import Policy, config_to_dict
    from uavnav_mj.worlds.catalog import TRAIN

    rng = np.random.default_rng(0)
    shapes = [(18, 8), (8, 2)]
    return str(Policy([rng.normal(size=s) * 0.1 for s in shapes], [np.zeros(s[1]) for s in shapes],
                      {"name": "toy", "env_config": config_to_dict(EnvConfig(world=TRAIN))}).save(tmp_path / "pol"))


def test_eval_cli_one_episode_writes_valid_json(tmp_path):
    from uavnav_mj.core.provenance import cpu_model, git_commit
    from uavnav_mj.eval import main

    policy = _toy_policy(tmp_path)
    out = tmp_path / "r.json"
    rc = main(["--world", "DenseStatic", "--method", "goal-cbf", "--method", "clf-cbf-qp", "--episodes", "1",
               "--workers", "1", "--policy", policy, "--json", str(out), "--no-progress"])
    assert rc == 0
    doc = json.loads(out.read_text())
    assert {r["method"] for r in doc["results"]} == {"goal-cbf", "clf-cbf-qp"}
    for r in doc["results"]:
        assert r["episodes"] == 1 and r["success"] + r["collision"] + r["out_of_bounds"] + r["timeout"] == 1
        assert r["versions"]["mujoco"] == "4.0.1" and r["seeds"] == [1000]
        for key in ("min_clearance_m", "qp_infeasible", "qp_solve_us_p50", "qp_solve_us_p99", "intervention_mean"):
            assert key in r
    assert doc["meta"]["interrupted"] is False and len(doc["episodes"]) == 2
    assert doc["meta"]["cpu"] == cpu_model() != "unknown"  # floating point, hence a long flight, depends on the CPU
    assert doc["meta"]["git_commit"] == git_commit()  # a file made by older code may not replay with today's
    # every finished row was streamed beside the JSON, with its per-decision timings
    lines = [json.loads(line) for line in (tmp_path / "r.json.episodes.jsonl").read_text().splitlines()]
    assert lines[0]["plan"] == doc["meta"]["plan"] and len(lines) == 3
    assert _strip(lines[1:]) == doc["episodes"] and all(len(r["qp_times_us"]) == r["decisions"] for r in lines[1:])


def test_eval_results_do_not_depend_on_the_number_of_workers(tmp_path):
    from uavnav_mj.eval import evaluate, plan

    tasks = plan(["DenseDynamic"], ["goal-cbf", "rl-10hz"], 2, 2, 7)
    one, _ = evaluate(tasks, _toy_policy(tmp_path), workers=1)
    two, _ = evaluate(tasks, _toy_policy(tmp_path), workers=2)
    assert _strip(one) == _strip(two)
    assert [(r["method"], r["seed"]) for r in one] == [(m, s) for _, m, s in tasks]


def test_a_method_bound_to_a_policy_flies_it_whatever_the_run_policy_is(tmp_path):
    """The ensemble's rows: a method bound to a shipped policy (``Method.policy``) flies that policy,
    with its env options, beside rows of the run's policy on the same seeds; the default plan gives
    ours the paper's seeds."""
    from uavnav_mj.eval import DEFAULT_SEED, evaluate, plan, summaries
    from uavnav_mj.policies.methods import OURS_METHODS, method, register_method, unregister_method

    register_method("bound-test", method("rl-1hz").factory, "rl-1hz flying mptd3-pbrs-fixed", decision_hz=1.0,
                    policy="mptd3-pbrs-fixed")
    try:
        tasks = [("DenseStatic", "bound-test", 1003), ("DenseStatic", "rl-1hz", 1003)]
        rows, _ = evaluate(tasks, _toy_policy(tmp_path))
        reference, _ = evaluate(tasks[1:], "mptd3-pbrs-fixed")
        assert {**rows[0], "method": "rl-1hz"} == reference[0] and rows[1] != reference[0]
        assert [s["policy"] for s in summaries(rows, "toy")] == ["mptd3-pbrs-fixed", "toy"]
    finally:
        unregister_method("bound-test")
    default = plan(["Train", "DenseDynamic"], None, 3, 2, DEFAULT_SEED)
    seeds = {}
    for world, name, seed in default:
        seeds.setdefault((world, name), []).append(seed)
    assert seeds[("Train", "ensemble-rl-1hz")] == seeds[("Train", "rl-1hz")] == [1000, 1001]
    for name in OURS_METHODS:
        assert seeds[("DenseDynamic", name)] == seeds[("DenseDynamic", "rl-1hz")] == [1000, 1001, 1002]


def test_eval_records_errors_and_keeps_episodes_when_interrupted(tmp_path, monkeypatch):
    import uavnav_mj.eval.episodes as ev
    from uavnav_mj.eval import write_json

    real = ev.run_episode
    calls = []

    def flaky(env, policy, seed, frame_hook=None, explain=False):
        calls.append(seed)
        if seed == 1:
            raise RuntimeError("boom in episode 1")
        if seed == 3:
            raise KeyboardInterrupt
        return real(env, policy, seed, frame_hook, explain)

    monkeypatch.setattr(ev, "run_episode", flaky)
    tasks = ev.plan(["DenseStatic"], ["goal-cbf"], 5, 5, 0)
    streamed = []
    rows, interrupted = ev.evaluate(tasks, _toy_policy(tmp_path), workers=1, on_row=streamed.append)
    assert interrupted and [r["seed"] for r in rows] == [0, 1, 2] and streamed == rows
    assert rows[1]["outcome"] == "error" and "boom in episode 1" in rows[1]["error"]
    doc = write_json(tmp_path / "partial.json", rows, {"policy": "toy", "versions": {}})
    assert doc["results"][0]["errors"] == 1 and doc["results"][0]["episodes"] == 3
    # the finished tasks are not run again
    calls.clear()
    monkeypatch.setattr(ev, "run_episode", lambda env, policy, seed, frame_hook=None, explain=False: (
        calls.append(seed) or real(env, policy, seed, frame_hook, explain)))
    rest, interrupted = ev.evaluate(tasks, None, workers=1, done={("DenseStatic", "goal-cbf", r["seed"]): r
                                                                  for r in rows if r["seed"] != 1})
    assert not interrupted and calls == [1, 3, 4] and [r["seed"] for r in rest] == [0, 1, 2, 3, 4]


def test_eval_cli_takes_gymnasium_ids_and_names_bad_input(tmp_path, capsys):
    from uavnav_mj.eval import main

    out = tmp_path / "one.json"
    assert main(["--world", "uavnav_mj/DenseStatic-v0", "--method", "clf-qp", "--episodes", "1", "--workers", "1",
                 "--json", str(out), "--no-progress"]) == 0
    assert json.loads(out.read_text())["results"][0]["world"] == "DenseStatic"
    capsys.readouterr()
    for argv, needle in ((["--world", "Dense"], "world 'Dense' is not one of"),
                         (["--policy", str(tmp_path / "missing")], "--policy: policy"),
                         (["--method", "lidar"], "method='lidar' is not one of ('rl-1hz', 'rl-10hz'"),
                         (["--filter-name", "x"], "1 --filter-name for 0 --filter")):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
        _one_line_error(capsys, needle)


# ---------------------------------------------------------------------------------- user filters
FILTERS = '''
import numpy as np


class Straight:
    """Straight at the target at full speed: no statistics, only reset() and __call__."""

    def reset(self):
        pass

    def __call__(self, inp):
        e = inp.target - inp.position
        return e * (inp.v_max / max(float(np.hypot(*e)), 1e-9))


def straight():
    return Straight()


NOT_CALLABLE = 3


def boom():
    raise RuntimeError("no filter today")


def wrong():
    return 3
'''


@pytest.fixture
def user_filters(tmp_path, monkeypatch):
    (tmp_path / "my_filters_mod.py").write_text(FILTERS)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]))
    yield "my_filters_mod"
    sys.modules.pop("my_filters_mod", None)


def test_eval_cli_benchmarks_a_user_filter_and_benchmark_runs_it_from_python(tmp_path, user_filters, capsys):
    from uavnav_mj.eval import benchmark, main

    out = tmp_path / "user.json"
    common = ["--world", "DenseStatic", "--episodes", "2", "--json", str(out), "--no-progress"]
    # in two worker processes: they import the module by its spec
    assert main([*common, "--filter", f"{user_filters}:straight", "--workers", "2"]) == 0
    doc = json.loads(out.read_text())
    assert [r["method"] for r in doc["results"]] == [f"user:{user_filters}:straight"]
    rows = doc["episodes"]
    assert [r["seed"] for r in rows] == [1000, 1001] and all(r["outcome"] != "error" for r in rows)
    assert all("qp_solves" not in r for r in rows)  # a filter without statistics: none in the row
    assert doc["results"][0]["qp_solve_us_p50"] is None
    assert main([*common, "--filter", f"{user_filters}:straight", "--filter-name", "straight", "--workers",
                 "1"]) == 0
    named = json.loads(out.read_text())["episodes"]
    assert [r["method"] for r in named] == ["straight"] * 2
    assert [{**r, "method": "x"} for r in named] == [{**r, "method": "x"} for r in rows]
    capsys.readouterr()

    import my_filters_mod

    res = benchmark(policy=lambda obs: np.zeros(2), filter=[my_filters_mod.straight, "goal-cbf"],
                    worlds=["uavnav_mj/DenseStatic-v0"], episodes=2)
    assert not res.interrupted
    assert [s["method"] for s in res.summaries] == [f"user:{user_filters}:straight", "goal-cbf"]
    assert _strip(res.rows[:2]) == rows  # the same episodes as the CLI's
    assert res.summaries[1]["qp_solves"] > 0 and res.summaries[0]["episodes"] == 2
    with pytest.raises(ValueError, match="cannot be sent to worker processes"):
        benchmark(policy=lambda obs: np.zeros(2), filter="clf-qp", worlds=["DenseStatic"], episodes=1, workers=2)
    with pytest.raises(ValueError, match="method='nope' is not one of"):
        benchmark(filter="nope", episodes=1)


def test_eval_cli_names_every_bad_filter_in_one_line(user_filters, capsys):
    from uavnav_mj.eval import main

    for spec, needle in (("nocolon", "'nocolon': 'nocolon' is not MODULE:FACTORY"),
                         ("no_such_module_xyz:f", "module 'no_such_module_xyz' not found"),
                         (f"{user_filters}:missing", f"'{user_filters}' has no attribute 'missing'"),
                         (f"{user_filters}:NOT_CALLABLE", f"{user_filters}.NOT_CALLABLE is a int, not callable"),
                         (f"{user_filters}:boom", "factory() raised RuntimeError: no filter today"),
                         (f"{user_filters}:wrong", "factory() returned int; expected a VelocityFilter")):
        with pytest.raises(SystemExit) as exc:
            main(["--filter", spec, "--world", "DenseStatic", "--episodes", "1"])
        assert exc.value.code == 2
        line = _one_line_error(capsys, needle)
        assert line.startswith(f"python -m uavnav_mj.eval: error: --filter '{spec}'")
    with pytest.raises(SystemExit):
        main(["--filter", f"{user_filters}:straight", "--filter-name", "lidar-cbf"])
    _one_line_error(capsys, "'lidar-cbf' is a registered method's")


# ---------------------------------------------------------------------------------- SIGTERM, resume
def test_eval_sigterm_keeps_finished_episodes_and_resume_completes_the_run(tmp_path, capsys):
    from uavnav_mj.eval import main

    common = ["--world", "DenseStatic", "--method", "goal-cbf", "--episodes", "4", "--no-progress"]
    cut = tmp_path / "cut.json"
    stream = tmp_path / "cut.json.episodes.jsonl"
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "osmesa")}
    proc = subprocess.Popen([sys.executable, "-m", "uavnav_mj.eval", *common, "--workers", "2", "--json", str(cut)],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    with reaped(proc):  # the plan and one row
        wait_while_running(proc, lambda: stream.is_file() and len(stream.read_text().splitlines()) >= 2, 240)
        assert proc.poll() is None, proc.communicate()
        sent = time.time()
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert time.time() - sent < 30  # the running episodes were abandoned, not waited for
    doc = json.loads(cut.read_text())
    assert doc["meta"]["interrupted"] is True and "Traceback" not in err
    finished = len(doc["episodes"])
    assert 1 <= finished < 4 and doc["meta"]["tasks_done"] == finished

    # as if a SIGKILL had come instead: no JSON, and the stream's last line cut short
    cut.unlink()
    with stream.open("a") as f:
        f.write('{"world": "DenseStatic", "meth')
    assert main([*common, "--workers", "1", "--json", str(cut), "--resume"]) == 0
    assert f"{finished} of 4 tasks done" in capsys.readouterr().err
    resumed = json.loads(cut.read_text())
    assert resumed["meta"]["interrupted"] is False and resumed["meta"]["tasks_resumed"] == finished
    whole = tmp_path / "whole.json"
    assert main([*common, "--workers", "1", "--json", str(whole)]) == 0
    assert _untimed(resumed) == _untimed(json.loads(whole.read_text()))
    # a finished run resumes to the same JSON without running anything
    assert main([*common, "--workers", "1", "--json", str(cut), "--resume"]) == 0
    assert _untimed(json.loads(cut.read_text())) == _untimed(resumed)
    assert "4 of 4 tasks done" in capsys.readouterr().err


def test_eval_resume_names_what_differs_in_the_plan(tmp_path, capsys):
    from uavnav_mj.eval import EpisodeStream, main, policy_digest
    from uavnav_mj.policies.policy import Policy

    out = tmp_path / "r.json"
    plan = {"worlds": ["DenseStatic"], "methods": ["goal-cbf"], "filters": {}, "episodes": 3, "train_episodes": 3,
            "seed": 1000, "tasks": 3, "policy": "mptd3-pbrs-random",
            "policy_sha256": policy_digest(Policy.load("mptd3-pbrs-random"))}
    EpisodeStream(tmp_path / "r.json.episodes.jsonl", plan).close()  # what an earlier run of 3 episodes left
    with pytest.raises(SystemExit) as exc:
        main(["--world", "DenseStatic", "--method", "goal-cbf", "--episodes", "2", "--json", str(out), "--resume"])
    assert exc.value.code == 2
    _one_line_error(capsys, f"--resume: {out} is from another plan: episodes 3 there, 2 here; train_episodes 3 "
                            "there, 2 here; tasks 3 there, 2 here")
    out.write_text("not json")
    with pytest.raises(SystemExit):
        main(["--world", "DenseStatic", "--method", "goal-cbf", "--episodes", "2", "--json", str(out), "--resume"])
    _one_line_error(capsys, f"--resume: {out} is not a benchmark JSON")


# ---------------------------------------------------------------------------------- SB3 policies
def _train(cls, tmp_path, **kwargs):
    import gymnasium as gym

    import uavnav_mj  # noqa: F401  (registers the environments)

    env = gym.make("uavnav_mj/Train-v0")
    model = cls("MlpPolicy", env, learning_starts=100, batch_size=32, buffer_size=1000, seed=0, device="cpu",
                **kwargs)
    model.learn(200)
    path = tmp_path / f"{cls.__name__.lower()}.zip"
    model.save(path)
    obs = [env.reset(seed=s)[0] for s in range(10)]
    obs += [env.observation_space.sample() for _ in range(10)]
    env.close()
    return model, path, np.array(obs, dtype=np.float32)


@pytest.mark.parametrize("algo", ["TD3", "SAC"])
def test_sb3_zip_policy_acts_like_predict(tmp_path, algo):
    import stable_baselines3 as sb3
    from torch import nn

    from uavnav_mj.core.config import EnvConfig
    from uavnav_mj.policies.policy import Policy
    from uavnav_mj.worlds.catalog import DENSE_STATIC

    # SAC with a readable custom activation; TD3 with SB3's default one (ReLU, named nowhere in the zip)
    kwargs = {"net_arch": [32, 16], "activation_fn": nn.Tanh} if algo == "SAC" else {"net_arch": [64, 64]}
    model, path, obs = _train(getattr(sb3, algo), tmp_path, policy_kwargs=kwargs)
    policy = Policy.load(path)
    assert policy.metadata["algorithm"] == algo and policy.name == algo.lower()
    assert policy.activation == ("tanh" if algo == "SAC" else "relu")
    expected = np.array([model.predict(o, deterministic=True)[0] for o in obs])
    got = np.array([policy(o) for o in obs])
    assert got.shape == (20, 2) and np.abs(expected).max() > 1e-3
    np.testing.assert_allclose(got, expected, atol=1e-5, rtol=0)
    policy.check_env(EnvConfig(world=DENSE_STATIC, decision_hz=10.0))
    if algo == "TD3":  # and through the CLI, one episode
        from uavnav_mj.eval import main

        out = tmp_path / "zip.json"
        assert main(["--world", "DenseStatic", "--method", "rl-10hz", "--episodes", "1", "--workers", "1",
                     "--policy", str(path), "--json", str(out), "--no-progress"]) == 0
        doc = json.loads(out.read_text())
        assert doc["meta"]["policy"] == "td3" and doc["episodes"][0]["outcome"] != "error"


def test_an_sb3_zip_names_its_observation_variant_by_its_bounds(tmp_path):
    import gymnasium as gym
    import stable_baselines3 as sb3

    import uavnav_mj  # noqa: F401  (registers the environments)
    from uavnav_mj.core.config import EnvConfig
    from uavnav_mj.policies.policy import Policy
    from uavnav_mj.worlds.catalog import DENSE_STATIC

    # "paper", "metric" and "ego" all have 18 entries: only the saved bounds tell them apart
    for variant in ("ego", "metric", "paper"):
        env = gym.make("uavnav_mj/Train-v0", observation=variant, action="speed")
        model = sb3.TD3("MlpPolicy", env, learning_starts=10, buffer_size=100, seed=0, device="cpu",
                        policy_kwargs={"net_arch": [8]})
        model.learn(20)
        model.save(tmp_path / f"{variant}.zip")
        env.close()
        policy = Policy.load(tmp_path / f"{variant}.zip")
        assert policy.metadata["observation"] == variant and policy.env_options()["observation"] == variant
        if variant != "paper":
            with pytest.raises(ValueError, match="observation"):
                policy.check_env(EnvConfig(world=DENSE_STATIC))


def test_malformed_policy_zips_are_one_line_errors(tmp_path, capsys, monkeypatch):
    import io

    import torch

    from uavnav_mj.eval import main, make_env
    from uavnav_mj.policies.policy import Policy

    def zip_with(name, **files):
        path = tmp_path / name
        with zipfile.ZipFile(path, "w") as zf:
            for member, data in files.items():
                zf.writestr(member, data)
        return path

    def state(sd):
        buf = io.BytesIO()
        torch.save(sd, buf)
        return buf.getvalue()

    good_data = json.dumps({"policy_kwargs": {}})
    cases = [
        (tmp_path / "text.zip", "not a readable zip"),
        (zip_with("nopth.zip", data=good_data), "no policy.pth in the zip"),
        (zip_with("badjson.zip", data="{", **{"policy.pth": state({})}), "its data file is not SB3's JSON"),
        (zip_with("pickle.zip", data=good_data, **{"policy.pth": b"garbage"}), "policy.pth is not a weights-only"),
        (zip_with("critic.zip", data=good_data, **{"policy.pth": state({"critic.qf0.0.weight": torch.zeros(1, 20)})}),
         "policy.pth has no actor weights"),
        (zip_with("shape.zip", data=good_data, **{"policy.pth": state({
            "actor.mu.0.weight": torch.zeros(8, 10), "actor.mu.0.bias": torch.zeros(8),
            "actor.mu.2.weight": torch.zeros(2, 8), "actor.mu.2.bias": torch.zeros(2)})}),
         "maps 10 observations to 2 actions; the environment has 18 or 29 and 2"),
        (zip_with("space.zip", data=json.dumps({"action_space": {":type:": "Box", ":serialized:": "AAAA",
                                                                 "_shape": [3]}}),
                  **{"policy.pth": state({"actor.mu.0.weight": torch.zeros(3, 18),
                                          "actor.mu.0.bias": torch.zeros(3)})}),
         "action_space has shape (3,), the environment's is (2,)"),
    ]
    (tmp_path / "text.zip").write_text("not a zip")
    for path, needle in cases:
        with pytest.raises(ValueError, match="expected|environment") as exc:
            Policy.load(path)
        msg = str(exc.value)
        assert str(path) in msg and needle in msg and "\n" not in msg, msg
        with pytest.raises(SystemExit) as sys_exit:
            main(["--policy", str(path), "--world", "DenseStatic", "--episodes", "1"])
        assert sys_exit.value.code == 2
        _one_line_error(capsys, f"--policy: {path}")
    (tmp_path / "file.txt").write_text("x")
    with pytest.raises(ValueError, match="is a file but not a zip"):
        Policy.load(tmp_path / "file.txt")
    # the core install has no torch: a zip is then one line too
    good = zip_with("good.zip", data=good_data, **{"policy.pth": state({
        "actor.mu.0.weight": torch.zeros(2, 18), "actor.mu.0.bias": torch.zeros(2)})})
    assert Policy.load(good)(np.zeros(18)).shape == (2,)
    # a zip records no environment: 29 entries can only be the motion observation, and the benchmark builds it
    motion = Policy.load(zip_with("motion.zip", data=good_data, **{"policy.pth": state({
        "actor.mu.0.weight": torch.zeros(2, 29), "actor.mu.0.bias": torch.zeros(2)})}))
    assert Policy.load(good).env_options()["observation"] == "paper"
    assert motion.env_options()["observation"] == "metric-motion"
    assert make_env("DenseStatic", "rl-1hz", motion).observation_space.shape == (29,)
    monkeypatch.setitem(sys.modules, "torch", None)
    with pytest.raises(ValueError, match=r"good\.zip: reading a Stable-Baselines3 zip needs torch"):
        Policy.load(good)



def test_a_method_with_a_filter_rate_gets_an_env_that_runs_the_filter_at_it():
    """``rl-1hz-lidar-cbf``: the policy's decisions at 1 Hz, lidar-cbf at 10 Hz within each."""
    from uavnav_mj.eval import make_env
    from uavnav_mj.policies.methods import OURS_POLICY
    from uavnav_mj.policies.policy import Policy

    policy = Policy.load(OURS_POLICY)
    env = make_env("DenseStatic", "rl-1hz-lidar-cbf", policy, track_clearance=False)
    assert (env.config.decision_hz, env.config.filter_hz, env.config.filter_calls) == (1.0, 10.0, 10)
    assert env.config.observation == policy.env_options()["observation"]
    obs, _ = env.reset(seed=5000)
    _, _, _, _, info = env.step(policy(obs))
    assert info["mission_time"] == pytest.approx(1.0) and info["decisions"] == 1


def test_git_commit_names_the_checkout_and_is_none_without_git(monkeypatch):
    from uavnav_mj.core import provenance

    head = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                          cwd=Path(provenance.__file__).parent)
    got = provenance.git_commit()
    if head.returncode == 0:  # a checkout (CI clones one): the commit, dirty or not
        assert got is not None and got.removesuffix("-dirty") == head.stdout.strip() and len(head.stdout.strip()) == 40
    else:
        assert got is None

    real_run = subprocess.run

    def untracked(cmd, **kwargs):  # the package is not tracked by the checkout around it (an installed wheel)
        if cmd[:2] == ["git", "ls-files"]:
            return subprocess.CompletedProcess(cmd, 1, "", "error: pathspec did not match")
        return real_run(cmd, **kwargs)

    monkeypatch.setattr(subprocess, "run", untracked)
    assert provenance.git_commit() is None

    def no_git(*args, **kwargs):
        raise FileNotFoundError("git")

    monkeypatch.setattr(subprocess, "run", no_git)
    assert provenance.git_commit() is None
