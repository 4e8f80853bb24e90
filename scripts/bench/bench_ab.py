"""Simulation speed of two commits side by side: ``scripts/bench/bench_sim.py`` of each, alternated.

    python scripts/bench/bench_ab.py --base REV [--rounds 3] [--decisions 1000]

``REV`` is checked out into a temporary git worktree; each round runs the base's bench_sim and then
this tree's (each with its own package first on ``PYTHONPATH``), so slow phases of a shared machine
hit both alike. Prints the median decisions/s of each per world and rate, and their ratio.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def run_bench(tree: Path, decisions: int) -> dict[tuple[str, str], float]:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    script = tree / "scripts" / "bench" / "bench_sim.py"
    if not script.is_file():  # a commit from before scripts/bench/
        script = tree / "scripts" / "bench_sim.py"
    out = subprocess.run([sys.executable, str(script), "--decisions", str(decisions)],
                         capture_output=True, text=True, env=env, cwd=tree, check=True).stdout
    rows = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 3 and not line.startswith("#") and parts[1].isdigit():
            rows[(parts[0], parts[1])] = float(parts[2])
    if not rows:
        raise RuntimeError(f"bench_sim in {tree} printed no rows:\n{out}")
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", required=True, help="the commit to compare against (e.g. HEAD~3)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--decisions", type=int, default=1000)
    args = ap.parse_args()
    if args.rounds < 1 or args.decisions < 1:
        ap.error(f"--rounds and --decisions must be >= 1, got {args.rounds} and {args.decisions}")
    try:
        rev = subprocess.run(["git", "rev-parse", "--verify", args.base + "^{commit}"], cwd=ROOT,
                             capture_output=True, text=True, check=True).stdout.strip()
    except subprocess.CalledProcessError:
        ap.error(f"--base {args.base!r}: not a commit of this repository")
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "base"
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(base), rev], cwd=ROOT, check=True)
        try:
            runs: dict[str, list[dict]] = {"base": [], "this": []}
            for _ in range(args.rounds):
                runs["base"].append(run_bench(base, args.decisions))
                runs["this"].append(run_bench(ROOT, args.decisions))
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(base)], cwd=ROOT, check=False)
    print(f"# decisions/s, median of {args.rounds} alternated rounds; base {rev[:10]}")
    print(f"{'world':<14}{'Hz':>4}{'base':>10}{'this':>10}{'this/base':>11}")
    for key in runs["base"][0]:
        b = statistics.median(r[key] for r in runs["base"])
        t = statistics.median(r[key] for r in runs["this"])
        print(f"{key[0]:<14}{key[1]:>4}{b:>10.0f}{t:>10.0f}{t / b:>11.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
