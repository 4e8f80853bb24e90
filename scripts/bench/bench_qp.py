"""QP solvers side by side on random instances of the filter's QP: correctness and solve time.

    .venv/bin/python scripts/bench/bench_qp.py [--instances 3000] [--seed 0]

Instances: UAV and target anywhere in a 100 x 100 m arena, v_des up to 5 m/s, 0-4 obstacle
circles (radius 0-3 m, 0.3-8 m away, moving up to 2 m/s), speed polygon on or off, CLF slack
penalty 10 or 1e3. An LP (SciPy HiGHS) decides feasibility; the KKT conditions certify optima.
Printed per solver: certified optima, false "infeasible" reports, uncertified results
(iteration limit), wrong answers, and solve time p50 / p99.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from scipy.optimize import linprog, nnls

from uavnav_mj.safety.cbf import SOLVERS, CBFParams, Circle, SafetyFilter, solve_qp
from uavnav_mj.task.filters import FilterInput


def instance(rng: np.random.Generator):
    pos, target, v_des = rng.uniform(2, 98, 2), rng.uniform(2, 98, 2), rng.uniform(-5, 5, 2)
    circles = []
    for _ in range(rng.integers(0, 5)):
        a, d = rng.uniform(0, 2 * math.pi), rng.uniform(0.3, 8.0)
        circles.append(Circle(pos + d * np.array([math.cos(a), math.sin(a)]), rng.uniform(0, 3),
                              rng.uniform(-2, 2, 2), rng.uniform(-1, 1)))
    params = CBFParams(speed_polygon=bool(rng.integers(2)), lambda_slack=float(rng.choice([10.0, 1e3])))
    inp = FilterInput(time=0.0, period=0.1, position=pos, velocity=np.zeros(2), yaw=0.0, v_des=v_des,
                      ring_ranges=np.full(24, 50.0), ring_angles=np.zeros(24), r_cap=50.0, v_max=5.0,
                      target=target, target_velocity=np.array([rng.uniform(-1, 1), 0.0]), target_speed_max=1.0,
                      arena=(100.0, 100.0), r_uav=0.35, oracle_obstacle_xy=np.zeros((0, 2)),
                      oracle_obstacle_r=np.zeros(0), oracle_obstacle_vel=np.zeros((0, 2)))
    H, f, A, b, _, _ = SafetyFilter(params).qp(inp, v_des, circles)
    return H, f, A, b


def kkt_ok(H, f, A, b, x, tol=1e-6) -> bool:
    slack = b - A @ x
    if np.any(slack < -tol * (1 + np.abs(b))):
        return False
    active = slack <= 1e-7 * (1 + np.abs(b))
    grad = H @ x + f
    if not active.any():
        return bool(np.all(np.abs(grad) <= tol * (1 + np.abs(f).max())))
    _, resid = nnls(A[active].T, -grad)
    return resid <= tol * (1 + np.abs(grad).max() + np.abs(A).max())


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--instances", type=int, default=3000)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    rng = np.random.default_rng(args.seed)
    stats = {b: {"optimal": 0, "false_infeasible": 0, "uncertified": 0, "wrong": 0, "t": []} for b in SOLVERS}
    n_feasible = 0
    for _ in range(args.instances):
        H, f, A, b = instance(rng)
        feasible = linprog(np.zeros(4), A_ub=A, b_ub=b, bounds=[(None, None)] * 4, method="highs").status == 0
        n_feasible += feasible
        for solver in SOLVERS:
            sol = solve_qp(H, f, A, b, solver)
            s = stats[solver]
            s["t"].append(sol.seconds * 1e6)
            if sol.ok:
                s["optimal" if feasible and kkt_ok(H, f, A, b, sol.x) else "wrong"] += 1
            elif sol.status == "infeasible":
                s["false_infeasible"] += int(feasible)
            else:
                s["uncertified"] += 1
    print(f"{args.instances} instances, {n_feasible} feasible (LP)")
    print(f"{'solver':<10}{'optimal':>8}{'false inf':>10}{'uncert.':>8}{'wrong':>6}{'p50 us':>8}{'p99 us':>8}")
    for solver, s in stats.items():
        t = np.asarray(s["t"])
        print(f"{solver:<10}{s['optimal']:>8}{s['false_infeasible']:>10}{s['uncertified']:>8}{s['wrong']:>6}"
              f"{np.percentile(t, 50):>8.1f}{np.percentile(t, 99):>8.1f}")
    d, q = (np.percentile(stats[b]["t"], 50) for b in SOLVERS)
    print(f"proxsuite / daqp solve time (p50): {q / d:.1f}x")


if __name__ == "__main__":
    main()
