"""Whether two benchmark runs flew the same episodes: every field of every row equal (videos and
tracebacks aside), method names matched through the 1.0 renames. A refactor must leave it at 0.

    .venv/bin/python scripts/same_episodes.py BEFORE.json AFTER.json
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from uavnav_mj.core import resultfiles
from uavnav_mj.policies.methods import METHOD_ALIASES

SKIP = {"video", "traceback", "method"}


def rows(path: Path) -> dict[tuple, dict]:
    doc = resultfiles.read_json(path)
    return {(e["world"], METHOD_ALIASES.get(e["method"], e["method"]), e["seed"]): {k: v for k, v in e.items()
                                                                                     if k not in SKIP}
            for e in doc["episodes"]}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("before", type=Path)
    p.add_argument("after", type=Path)
    args = p.parse_args(argv)
    try:
        a, b = rows(args.before), rows(args.after)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        p.error(f"not a benchmark JSON with episodes ({type(exc).__name__}: {exc})")
    if a.keys() != b.keys():
        print(f"different tasks: {len(a.keys() - b.keys())} only before, {len(b.keys() - a.keys())} only after")
        return 1
    diff = [k for k in a if a[k] != b[k]]
    print(f"{len(a)} episodes, {len(diff)} differ (every field of the row but the method's name)")
    for k in diff[:10]:
        print(" ", k, {f: (a[k].get(f), b[k].get(f)) for f in set(a[k]) | set(b[k]) if a[k].get(f) != b[k].get(f)})
    return 1 if diff else 0


if __name__ == "__main__":
    sys.exit(main())
