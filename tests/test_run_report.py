"""Run reports (``python -m uavnav_mj.eval ... --report DIR``): the page lists every episode, and each
failure is replayed from its seed into a plot that ends where the recorded episode ended."""

import json

import numpy as np

from uavnav_mj.eval import main
from uavnav_mj.eval.run_report import replay


def test_a_report_lists_every_episode_and_plots_each_failure_from_its_replay(tmp_path):
    out = tmp_path / "r.json"
    args = ["--world", "DenseDynamic", "--method", "ensemble-rl-1hz", "--episodes", "5", "--seed", "5000",
            "--workers", "1", "--json", str(out), "--report", str(tmp_path / "report"), "--no-progress"]
    assert main(args) == 0
    doc = json.loads(out.read_text())
    page = (tmp_path / "report" / "index.html").read_text()
    failed = [e for e in doc["episodes"] if e["outcome"] != "success"]
    assert page.count('<tr data-outcome="') == 5 and failed, "seeds 5000-5004 hold failures of the raw ensemble"
    for e in failed:
        name = f"{e['world']}-{e['method']}-seed{e['seed']}"
        assert (tmp_path / "report" / f"{name}.png").stat().st_size > 10_000 and f'id="{name}"' in page
    first = failed[0]
    log = replay(first, None, {}, {})  # the bound ensemble flies it; the replay is the episode again
    end = np.array(log.path[-1])
    assert len(log.path) == first["decisions"] + 1  # after reset and after every decision
    assert np.isfinite(end).all()
