"""What the decision rules of ``ours-zeroshot``'s design rounds share (``docs/research/ours.md``; the rule
scripts ``scripts/research/filter_rule.py``, ``bearing_rule.py`` and ``corners_rule.py``): the success floor
in ``Train-v0``, the command line that reads a round's result files, and the verdict line of a two-seed
round. Each rule itself (what it compares, and when it adopts) stays in its script, beside the round
it was written for.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

from uavnav_mj.core import resultfiles

RAW_FLOOR = 0.97
"""The issue's floor: a configuration's raw success at 1 Hz on ``Train-v0``'s tuning episodes (issue 12)."""


def rule_arguments(doc: str, seeds: tuple[int, ...], case: str | Callable[[argparse.Namespace], str],
                   results: Path, extra: dict[str, dict] | None = None):
    """A rule script's ``--dir`` (default ``results``) and ``--seeds`` (default ``seeds``), and the ``extra``
    options (name: ``add_argument`` keywords), parsed from the command line: ``(parser, args, load)``,
    where ``load(name)`` gives the episode rows of ``--dir``/name (plain or ``.gz``), or a usage error
    naming ``ours_report.sh CASE``, which makes the file (``case``: a string, or a function of the
    parsed arguments)."""
    p = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    p.add_argument("--dir", type=Path, default=results)
    p.add_argument("--seeds", type=int, nargs="+", default=list(seeds))
    for name, kwargs in (extra or {}).items():
        p.add_argument(name, **kwargs)
    args = p.parse_args()

    def load(name: str) -> list[dict]:
        path = args.dir / name
        if not resultfiles.exists(path):
            p.error(f"{path}: no such file (run: bash scripts/research/ours_report.sh "
                    f"{case(args) if callable(case) else case})")
        return resultfiles.read_json(path)["episodes"]

    return p, args, load


def print_two_seed_verdict(seeds: list[int], rule_seeds: tuple[int, ...], adopted: bool) -> None:
    """The last line of a two-seed round's rule script (rounds 11-15, 17 and 18): its verdict, or that the
    seeds given are not the rule's."""
    if tuple(sorted(seeds)) != rule_seeds:
        print(f"partial report over seeds {sorted(seeds)}: the rule's verdict needs seeds "
              + " and ".join(map(str, rule_seeds)))
    else:
        print("verdict: " + ("adopted (train seed 2, then ship by the issue's rule)" if adopted else "not adopted"))
