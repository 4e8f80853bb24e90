"""scripts/mission_report.py: a result file's outcomes counted by the mission each episode's seed draws."""

import json
import subprocess
import sys
from pathlib import Path

from uavnav_mj.task.env import UavNavEnv

SCRIPT = Path(__file__).parents[1] / "scripts" / "mission_report.py"


def test_outcomes_are_counted_by_each_seeds_mission(tmp_path):
    env = UavNavEnv("TrainArrival")
    seeds = list(range(5000, 5010))
    kinds = {}
    for s in seeds:
        env.reset(seed=s)
        kinds[s] = env.mission
    outcomes = ["success", "collision"] * 5
    episodes = [{"world": "TrainArrival", "method": "rl-1hz", "seed": s, "outcome": o} for s, o in zip(seeds, outcomes)]
    path = tmp_path / "r.json"
    path.write_text(json.dumps({"episodes": episodes}))
    out = subprocess.run([sys.executable, str(SCRIPT), str(path)], capture_output=True, text=True, check=True).stdout
    for mission in set(kinds.values()):
        mine = [o for s, o in zip(seeds, outcomes) if kinds[s] == mission]
        line = next(ln for ln in out.splitlines() if f"rl-1hz {mission}:" in ln)
        assert f": {mine.count('success')}/{len(mine)} (" in line
        n_coll = mine.count("collision")
        assert (f"collision {n_coll}" in line) == (n_coll > 0)


def test_a_file_that_is_no_result_file_is_a_usage_error(tmp_path):
    for i, (text, message) in enumerate((("{}", "not an evaluation result file"),
                                         ("[1, 2]", "not an evaluation result file"),
                                         ('{"episodes": [{"world": "Train"}]}', "not an evaluation result file"),
                                         ('{"episodes": [{"world": "Mars", "seed": 1, "method": "rl-1hz", '
                                          '"outcome": "success"}]}', "worlds ['Mars']"))):
        path = tmp_path / f"bad{i}.json"
        path.write_text(text)
        r = subprocess.run([sys.executable, str(SCRIPT), str(path)], capture_output=True, text=True)
        assert r.returncode == 2 and message in r.stderr and "Traceback" not in r.stderr, (text, r.stderr)
