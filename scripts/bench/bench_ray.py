"""The Ray backend's overhead against the process pool, and its speedup with the worker count.

    .venv/bin/python scripts/bench/bench_ray.py [--rounds 3] [--workers 2] [--episodes 40] [--scaling]
    .venv/bin/python scripts/bench/bench_ray.py --rounds 0 --scaling     # the scaling alone

**Overhead**: the same benchmark tasks (``--world``/``--method``, ``--episodes`` seeded episodes)
through :func:`uavnav_mj.eval.evaluate` with ``--workers`` worker processes (the process pool) and
on a local Ray instance of ``--workers`` CPUs (``--backend ray``), alternately, ``--rounds`` times.
Each measured run is a fresh Python process (imports, worker start-up and all), and each Ray run
starts its own instance: ``ray.init`` is timed apart (a cluster pays it once, not per run), and the
episodes' time for Ray includes starting its worker processes, as the pool's includes spawning its
own. Prints each run, the ratio Ray / pool of the summed episode times, and the ratio with
``ray.init`` included. Ray runs its workers with ``OMP_NUM_THREADS=1`` (one per CPU it hands
out) unless the variable is set, the pool leaves BLAS its default threads; ``--one-thread`` sets
it for both.

**Scaling** (``--scaling``): the same tasks on a simulated cluster (``ray.cluster_utils.Cluster``) of
1 and of 2 nodes of one CPU each on this machine, each in a fresh process; prints the time and
the speedup. Every run's rows are checked equal to the first run's. Everything binds to 127.0.0.1.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"  # before Ray is imported: every node on 127.0.0.1
os.environ.setdefault("MUJOCO_GL", "egl")


def _rows_digest(rows) -> str:
    import hashlib

    from uavnav_mj.eval import TIMING_KEYS

    keep = [{k: v for k, v in r.items() if k not in TIMING_KEYS} for r in rows]
    return hashlib.sha256(json.dumps(keep, sort_keys=True, default=str).encode()).hexdigest()[:16]


def one_run(kind: str, workers: int, world: str, method: str, episodes: int, seed: int) -> dict:
    """One measured run in this (fresh) process: ``pool``, ``ray`` or ``cluster`` (``workers`` nodes)."""
    from uavnav_mj.eval import evaluate, plan
    from uavnav_mj.policies.policy import DEFAULT_POLICY, Policy

    policy = Policy.load(DEFAULT_POLICY)
    tasks = plan([world], [method], episodes, episodes, seed)
    out: dict = {"kind": kind, "workers": workers, "episodes": len(tasks)}
    cluster = None
    if kind == "pool":
        from uavnav_mj.scaleout.executors import ProcessExecutor

        t = time.perf_counter()  # a process pool even for one worker (evaluate would run that in this process)
        rows, interrupted = evaluate(tasks, policy, workers, executor=ProcessExecutor(workers))
        out["episodes_s"] = time.perf_counter() - t
        out["startup_s"] = 0.0
    else:
        from uavnav_mj.scaleout.ray_executor import RayExecutor

        t = time.perf_counter()
        if kind == "cluster":
            from ray.cluster_utils import Cluster

            node = {"num_cpus": 1, "object_store_memory": 80 * 2**20}
            cluster = Cluster(initialize_head=True, head_node_args={**node, "include_dashboard": False})
            for _ in range(workers - 1):
                cluster.add_node(**node)
            cluster.wait_for_nodes()
            backend = RayExecutor(address=cluster.address, check_versions=False)
        else:
            backend = RayExecutor(num_cpus=workers)
        backend.start()
        out["startup_s"] = time.perf_counter() - t
        try:
            t = time.perf_counter()
            rows, interrupted = evaluate(tasks, policy, workers, executor=backend)
            out["episodes_s"] = time.perf_counter() - t
            info = backend.describe()
            out["nodes"] = len(info["nodes"])
            out["tasks_per_node"] = sorted(info["tasks_per_node"].values())
        finally:
            backend.stop()
            if cluster is not None:
                cluster.shutdown()
    if interrupted or any(r["outcome"] == "error" for r in rows):
        raise SystemExit(f"{kind}: the run was interrupted or has error rows")
    out["rows"] = _rows_digest(rows)
    return out


def _child(kind: str, workers: int, args) -> dict:
    cmd = [sys.executable, __file__, "--child", kind, "--workers", str(workers), "--world", args.world,
           "--method", args.method, "--episodes", str(args.episodes), "--seed", str(args.seed)]
    env = {**os.environ, **({"OMP_NUM_THREADS": "1"} if args.one_thread else {})}
    done = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=1800)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--world", default="DenseStatic")
    p.add_argument("--method", default="goal-cbf")
    p.add_argument("--episodes", type=int, default=40)
    p.add_argument("--seed", type=int, default=5000)
    p.add_argument("--scaling", action="store_true", help="also the 1- and 2-node simulated cluster")
    p.add_argument("--one-thread", action="store_true",
                   help="OMP_NUM_THREADS=1 for both (Ray sets it in its workers unless it is set; the pool does not)")
    p.add_argument("--child", choices=("pool", "ray", "cluster"), help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.child:
        print(json.dumps(one_run(args.child, args.workers, args.world, args.method, args.episodes, args.seed)))
        return 0
    print(f"{args.episodes} episodes of {args.method} in {args.world} (seeds {args.seed}...), {args.workers} workers, "
          f"{args.rounds} rounds, alternating; {os.cpu_count()} cores"
          + ("; OMP_NUM_THREADS=1 for both" if args.one_thread else ""))
    runs = []
    for k in range(args.rounds):
        for kind in ("pool", "ray") if k % 2 == 0 else ("ray", "pool"):
            r = _child(kind, args.workers, args)
            runs.append(r)
            print(f"  round {k + 1} {kind:5s} episodes {r['episodes_s']:6.2f} s  start-up {r['startup_s']:5.2f} s"
                  + (f"  tasks per node {r['tasks_per_node']}" if "tasks_per_node" in r else ""), flush=True)
    digests = {r["rows"] for r in runs}
    if runs:
        pool = sum(r["episodes_s"] for r in runs if r["kind"] == "pool")
        ray_ = sum(r["episodes_s"] for r in runs if r["kind"] == "ray")
        ray_init = sum(r["startup_s"] for r in runs if r["kind"] == "ray")
        print(f"rows identical in every run: {len(digests) == 1}")
        print(f"Ray / pool, episodes: {ray_ / pool:.3f}   (Ray {ray_:.1f} s, pool {pool:.1f} s, "
              f"{args.rounds} runs each)")
        print(f"Ray / pool, with ray.init: {(ray_ + ray_init) / pool:.3f}   "
              f"(ray.init {ray_init / args.rounds:.2f} s a run)")
    if args.scaling:
        print("simulated cluster (ray.cluster_utils.Cluster, 1 CPU per node):")
        times = {}
        for n in (1, 2):
            r = _child("cluster", n, args)
            times[n] = r["episodes_s"]
            digests = digests or {r["rows"]}  # --rounds 0: the first cluster run is the reference
            print(f"  {n} node(s): episodes {r['episodes_s']:6.2f} s  tasks per node {r['tasks_per_node']}  "
                  f"rows identical {r['rows'] in digests}", flush=True)
        print(f"speedup 1 -> 2 nodes: {times[1] / times[2]:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
