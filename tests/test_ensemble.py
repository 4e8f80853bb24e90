"""EnsemblePolicy: the mean action of policies of one interface, saved and loaded as one policy."""

import json
import pickle

import numpy as np
import pytest

from uavnav_mj.core.config import EnvConfig
from uavnav_mj.eval import policy_digest
from uavnav_mj.policies.policy import META_FILE, EnsemblePolicy, Policy
from uavnav_mj.worlds.catalog import WORLDS


def _members() -> list[Policy]:
    base = Policy.load("ours-ego")  # a single policy
    rng = np.random.default_rng(0)
    other = Policy([w + rng.normal(0, 0.05, w.shape) for w in base.weights], base.biases,
                   {**base.metadata, "name": "perturbed"})
    return [base, other]


def test_the_mean_of_the_members_actions_saved_and_loaded_bit_for_bit(tmp_path):
    members = _members()
    ens = EnsemblePolicy(members, {"name": "pair"})
    obs = np.random.default_rng(1).uniform(-1, 1, (50, members[0].obs_dim))
    np.testing.assert_array_equal(ens(obs), (members[0](obs) + members[1](obs)) / 2)
    assert not np.allclose(ens(obs), members[0](obs))  # the members differ: the mean is neither
    ens.save(tmp_path / "pair")
    loaded = Policy.load(tmp_path / "pair")
    assert isinstance(loaded, EnsemblePolicy) and loaded.name == "pair" and len(loaded.members) == 2
    # members are saved as float32, as every policy: the loaded ensemble acts as its float32 members do
    f32 = [Policy([w.astype(np.float32) for w in m.weights], [b.astype(np.float32) for b in m.biases], m.metadata)
           for m in members]
    np.testing.assert_array_equal(loaded(obs), np.mean([m(obs) for m in f32], axis=0))
    assert policy_digest(loaded) == policy_digest(Policy.load(tmp_path / "pair")) != policy_digest(members[0])
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(loaded))(obs), loaded(obs))  # for eval's workers
    loaded.check_env(EnvConfig(world=WORLDS["DenseStatic"], **loaded.env_options()))
    with pytest.raises(ValueError, match="observation"):
        loaded.check_env(EnvConfig(world=WORLDS["DenseStatic"]))  # the paper's observation: another meaning


def test_members_of_another_interface_or_too_few_are_refused(tmp_path):
    base, _ = _members()
    with pytest.raises(ValueError, match="at least 2"):
        EnsemblePolicy([base], {"name": "one"})
    with pytest.raises(ValueError, match="observation"):
        EnsemblePolicy([base, Policy.load("ours-corners")], {"name": "mixed"})  # ego and metric
    with pytest.raises(ValueError, match="not a single Policy"):
        EnsemblePolicy([base, EnsemblePolicy(_members(), {"name": "inner"})], {"name": "nested"})
    pair = EnsemblePolicy(_members(), {"name": "pair"}).save(tmp_path / "pair")
    meta = json.loads((pair / META_FILE).read_text())
    (pair / META_FILE).write_text(json.dumps({**meta, "members": ["member0", "../elsewhere"]}))
    with pytest.raises(ValueError, match="sub-folder names"):
        Policy.load(pair)
    (pair / META_FILE).write_text(json.dumps({**meta, "members": ["member0", "member7"]}))
    with pytest.raises(FileNotFoundError, match="member7"):
        Policy.load(pair)
    (pair / "loop").symlink_to(pair)  # a member folder that is the ensemble itself: refused, not recursed
    (pair / META_FILE).write_text(json.dumps({**meta, "members": ["member0", "loop"]}))
    with pytest.raises(ValueError, match="lead outside"):
        Policy.load(pair)


def _finished_runs(tmp_path) -> list:
    """Two training-run folders as ``uavnav_mj.train.runs.finished_policy`` reads them: the policy, the metadata
    of a run that reached its budget, and an episode log ("step" then the run's index)."""
    runs = []
    for i, m in enumerate(_members()):
        run = tmp_path / f"run{i}"
        m.save(run / "policy")
        (run / "metadata.json").write_text(json.dumps({"num_timesteps": 600000, "train_config": {"steps": 600000},
                                                       "env_config": {"world": {"name": "TrainCorners"}}}))
        (run / "episodes.csv").write_text(f"step\n{i}\n")
        runs.append(run)
    return runs


def test_make_ensemble_builds_from_finished_runs_and_refuses_clearly(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).parents[1] / "scripts" / "make_ensemble.py"
    runs = [str(run) for run in _finished_runs(tmp_path)]

    def make(*args):
        return subprocess.run([sys.executable, str(script), *args], capture_output=True, text=True)

    out = make("--name", "pair", "--out", str(tmp_path / "pair"), *runs)
    assert out.returncode == 0, out.stderr
    pair = Policy.load(tmp_path / "pair")
    assert isinstance(pair, EnsemblePolicy) and pair.metadata["member_runs"] == runs
    out = make("--name", "pair", "--out", str(tmp_path / "run0" / "policy"), *runs)  # would overwrite a member
    assert out.returncode == 2 and "inside the member run" in out.stderr
    (tmp_path / "run1" / "metadata.json").write_text(json.dumps({"num_timesteps": 100}))
    out = make("--name", "pair", "--out", str(tmp_path / "again"), *runs)
    assert out.returncode == 2 and "not a training run's metadata" in out.stderr and "Traceback" not in out.stderr


def test_a_finished_runs_policy_and_the_ensemble_of_finished_runs(tmp_path):
    from uavnav_mj.train.runs import ensemble_of_runs, finished_policy

    runs = _finished_runs(tmp_path)
    policy, meta = finished_policy(runs[0])
    assert meta["num_timesteps"] == 600000 and policy.digest() == Policy.load(runs[0] / "policy").digest()
    pair = ensemble_of_runs(runs, "pair")
    assert isinstance(pair, EnsemblePolicy) and pair.name == "pair"
    assert pair.metadata["member_runs"] == [str(r) for r in runs] and len(pair.metadata["member_names"]) == 2
    (runs[1] / "metadata.json").write_text(json.dumps({"num_timesteps": 1, "train_config": {"steps": 600000},
                                                       "env_config": {"world": {"name": "TrainCorners"}}}))
    with pytest.raises(ValueError, match="trained 1 of 600000 steps"):
        ensemble_of_runs(runs, "pair")


def test_ship_policies_ships_runs_as_one_ensemble_replacing_the_folder(tmp_path, monkeypatch, capsys):
    """``ship_policies.py --ensemble --as NAME``: the folder becomes the ensemble (a single policy's
    stale actor.npz gone), its members act as the runs' policies, and each run's logs ship beside it,
    the name's earlier logs removed. A bad name, too few runs or a run without its log is refused by
    name, and the folder shipped before is left as it was."""
    from helpers import load_script

    ship_policies = load_script("ship_policies")
    monkeypatch.setattr(ship_policies, "ROOT", tmp_path)  # nothing is written into the repository
    runs = _finished_runs(tmp_path)
    old = tmp_path / "assets" / "policies" / "pair"
    _members()[0].save(old)  # what the name shipped before: one policy
    logs = tmp_path / "docs" / "results" / "training"
    logs.mkdir(parents=True)
    (logs / "pair-episodes.csv").write_text("the single policy's log\n")
    dest = ship_policies.ship_ensemble(runs, "pair")
    assert dest == old and not (dest / "actor.npz").exists()
    pair = Policy.load(dest)
    assert isinstance(pair, EnsemblePolicy) and pair.name == "pair"
    assert pair.digest() == EnsemblePolicy([Policy.load(r / "policy") for r in runs], {"name": "x"}).digest()
    assert sorted(f.name for f in logs.iterdir()) == [f"pair-member{i}-{f}" for i in (0, 1)
                                                      for f in ("episodes.csv", "metadata.json")]
    assert (logs / "pair-member1-episodes.csv").read_text() == "step\n1\n"
    assert sorted(f.name for f in old.parent.iterdir()) == ["pair"]  # no temporary folder left

    def refused(*args: str) -> str:
        with pytest.raises(SystemExit) as exc:
            ship_policies.main(["--runs", str(tmp_path), *args])
        assert exc.value.code == 2
        return capsys.readouterr().err

    assert "two or more runs" in refused("run0", "--ensemble", "--as", "one")
    assert "two or more runs" in refused("--ensemble", "--as", "one")  # not the paper's default runs
    for bad in ("", ".", "..", "../../runs", str(tmp_path / "elsewhere")):
        assert f"policy name {bad!r}" in refused("run0", "run1", "--ensemble", "--as", bad), bad
    assert "policy name ''" in refused("run0", "--as", "")  # one run: not shipped under the run's own name
    (tmp_path / "run1" / "episodes.csv").unlink()
    assert "run1: no episodes.csv" in refused("run0", "run1", "--ensemble", "--as", "pair")
    assert isinstance(Policy.load(dest), EnsemblePolicy) and (tmp_path / "run0").is_dir()  # all as it was
    solo = ship_policies.ship(tmp_path / "run0", "pair")  # one run shipped over the ensemble
    assert sorted(f.name for f in solo.iterdir()) == ["actor.npz", "policy.json"]
    assert Policy.load(solo).name == "pair" and not isinstance(Policy.load(solo), EnsemblePolicy)
    assert sorted(f.name for f in logs.iterdir()) == ["pair-episodes.csv", "pair-metadata.json"]
