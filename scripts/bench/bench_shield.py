"""The shield's margin profile, compiled against the NumPy reference, side by side in one run.

Random states like a dense world's (10 obstacles within reach, 41 candidates with 5 backups each,
the 20 instants of the 2 s horizon), the same inputs to both; prints microseconds per call and
the ratio. Run it with nothing else on the machine.

    .venv/bin/python scripts/bench/bench_shield.py [--calls 300] [--obstacles 10]
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from uavnav_mj.safety import shieldloop
from uavnav_mj.safety.shield import Obstacles, Shield


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--calls", type=int, default=300)
    p.add_argument("--obstacles", type=int, default=10)
    args = p.parse_args(argv)
    if not shieldloop.AVAILABLE:
        p.error(f"no compiled shield here: {shieldloop.REASON}")
    rng = np.random.default_rng(0)
    n = args.obstacles
    cases = []
    for _ in range(20):
        obs = Obstacles(rng.uniform(30, 70, (n, 2)), rng.uniform(1, 3, n), rng.uniform(0, 2, n) * (rng.random(n) < 0.3))
        cands = np.concatenate([rng.uniform(-5, 5, (40, 2)), np.zeros((1, 2))])
        cases.append((rng.uniform(40, 60, 2), rng.uniform(-5, 5, 2), cands, obs, rng.uniform(-5, 5, (3, 2))))
    times: dict[bool, list[float]] = {True: [], False: []}
    for _ in range(3):  # interleaved rounds, so a busy spell hits both
        for compiled in (True, False):
            sh = Shield(compiled=compiled)
            started = time.perf_counter()
            for i in range(args.calls):
                pos, vel, cands, obs, extra = cases[i % len(cases)]
                sh.margin_profile(pos, vel, cands, obs, (100.0, 100.0), 0.35, 0.1, sh.backups_for(cands, extra))
            times[compiled].append((time.perf_counter() - started) / args.calls * 1e6)
    fast, ref = min(times[True]), min(times[False])
    print(f"margin profile, 41 candidates x 5 backups x 20 instants x {n} obstacles (best of 3 rounds):")
    print(f"  compiled {fast:8.1f} us   NumPy {ref:8.1f} us   ratio {ref / fast:.1f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
