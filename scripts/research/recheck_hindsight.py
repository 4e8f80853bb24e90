"""Run the hindsight search again for every collision of a policy-driven safety method in result files.

    .venv/bin/python scripts/research/recheck_hindsight.py docs/results/acceptance-ours [FILE_OR_DIR ...] [--policy P]

Each collision row that carries a hindsight search is flown again from its seed (``eval.make_env``,
``methods.run_episode`` with ``explain``), which must reproduce it (a collision at the same mission
time), and the search's new answer is printed beside the stored one. Until the replay carried the
heading log (``uavnav_mj.safety.forensics.replay``), a policy's collision was replayed without the
headings its actions set where the filter's v* was zero, so the stored answers may differ.
The policy is the method's own (``ours-lidar-cbf``: ``ours-zeroshot``), else ``--policy``, else the
one the file's ``meta`` names. A method without a policy (``goal-cbf``) replayed faithfully
before and is skipped. A collision that does not reproduce comes from other code than today's (the
file's ``meta.git_commit``, in files made since it was recorded, says which).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from uavnav_mj.core import resultfiles
from uavnav_mj.eval import make_env
from uavnav_mj.policies.methods import method, run_episode
from uavnav_mj.policies.policy import Policy


def collisions(paths: list[Path]) -> list[tuple[Path, str, dict]]:
    """(file, the file's policy, row) for each policy-driven collision row with a hindsight search."""
    files = [f for p in paths for f in (resultfiles.files(p) if p.is_dir() else [p])]
    out = []
    for f in files:
        data = resultfiles.read_json(f)
        episodes = data.get("episodes") if isinstance(data, dict) else None
        if not isinstance(episodes, list):
            continue
        for row in episodes:
            report = row.get("collision_report") if isinstance(row, dict) else None
            if report and report.get("hindsight"):
                try:
                    driven = method(row["method"]).uses_policy
                except ValueError as exc:  # a method registered only by the script that made the file
                    raise ValueError(f"{f}: seed {row.get('seed')}: {exc}") from None
                if driven:
                    out.append((f, data.get("meta", {}).get("policy"), row))
    return out


def _escape(h: dict | None) -> str:
    if h is None:
        return "no search"
    e = h["escape"]
    return f"unavoidable ({h['tried']} tried)" if e is None else \
        f"{e['manoeuvre']} {e['seconds_before_impact']} s before ({h['tried']} tried)"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("paths", type=Path, nargs="+", help="result JSONs, or folders of them")
    p.add_argument("--policy", help="the policy of rows whose method has none of its own (default: the file's)")
    args = p.parse_args()
    for path in args.paths:
        if not (path.is_dir() or resultfiles.exists(path)):
            p.error(f"{path}: no such file or folder")
    try:
        rows = collisions(args.paths)
    except ValueError as exc:
        p.error(str(exc))
    if not rows:
        p.error("no policy-driven collision with a hindsight search in " + ", ".join(map(str, args.paths)))
    for f, file_policy, row in rows:
        m = method(row["method"])
        name = m.policy or args.policy or file_policy
        if name is None:
            p.error(f"{f}: seed {row['seed']} of {m.name}: the file names no policy; give one with --policy")
        try:
            policy = Policy.load(name)
        except (ValueError, FileNotFoundError) as exc:
            p.error(f"{f}: policy {name!r}: {exc}")
        again = run_episode(make_env(row["world"], m, policy), policy, row["seed"], explain=True)
        same = again["outcome"] == "collision" and again["mission_time"] == row["mission_time"]
        print(f"{row['world']} {m.name} seed {row['seed']} ({f.name}): collision at {row['mission_time']} s "
              f"{'reproduced' if same else 'NOT reproduced: ' + again['outcome'] + ' at ' + str(again['mission_time'])}"
              f"; stored: {_escape(row['collision_report']['hindsight'])}; "
              f"now: {_escape(again.get('collision_report', {}).get('hindsight'))}")


if __name__ == "__main__":
    main()
