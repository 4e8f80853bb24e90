"""Trajectory and safety plots of the README.

    .venv/bin/python scripts/make_plots.py [--policy mptd3-pbrs-random] [--seed 1000]

* ``docs/trajectories.png``: every method's path from the same start (seed ``--seed``) in
  ``DenseStatic-v0`` and ``DenseDynamic-v0``; cylinders drawn where they were at the start
  (moving ones hatched), the target's start (and, for the moving target, its path).
* ``docs/safety_trace.png``: one ``lidar-cbf`` episode in ``DenseDynamic-v0``: the ground-truth
  clearance, the filter's smallest barrier value h, and the intervention |v* - v_des| at every
  10 Hz decision.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

from uavnav_mj.eval import make_env  # noqa: E402
from uavnav_mj.policies.methods import METHODS, method  # noqa: E402
from uavnav_mj.policies.policy import Policy  # noqa: E402


def fly(world: str, name: str, policy: Policy, seed: int) -> dict:
    m = method(name)
    env = make_env(world, m, policy)  # the benchmark's env: the policy's observation and action variants
    obs, info = env.reset(seed=seed)
    xy, r, _ = env.obstacles()
    n_static = len(env.layout.static_r)
    path, target, clearance = [info["position"][:2]], [info["target"]], []
    done = False
    while not done:
        obs, _, term, trunc, info = env.step(policy(obs) if m.uses_policy else np.zeros(2))
        done = term or trunc
        path.append(info["position"][:2])
        target.append(info["target"])
        oxy, orad, _ = env.obstacles()
        clearance.append(float(np.min(np.hypot(*(oxy - info["position"][:2]).T) - orad - env.config.r_uav)))
    filt = env.velocity_filter
    stats = getattr(filt, "stats", None)
    return {"path": np.array(path), "target": np.array(target), "obstacles": (xy, r, n_static),
            "outcome": info["outcome"], "time": info["mission_time"], "clearance": np.array(clearance),
            "h": np.array(stats.h_min) if stats else None,
            "intervention": np.array(stats.interventions) if stats else None}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policy", default="mptd3-pbrs-random")
    p.add_argument("--seed", type=int, default=1000)
    args = p.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle

    policy = Policy.load(args.policy)
    fig, axes = plt.subplots(1, 2, figsize=(13, 6.4), dpi=110)
    colors = plt.get_cmap("tab10")
    for ax, world in zip(axes, ("DenseStatic", "DenseDynamic")):
        first = None
        for k, name in enumerate(n for n in METHODS if method(n).policy is None):
            run = fly(world, name, policy, args.seed)
            if first is None:
                first = run
            ax.plot(run["path"][:, 0], run["path"][:, 1], color=colors(k), lw=1.3,
                    label=f"{name}: {run['outcome']} ({run['time']:.0f} s)")
            ax.plot(*run["path"][-1], marker="x" if run["outcome"] != "success" else "o", color=colors(k), ms=6)
        xy, r, n_static = first["obstacles"]
        for i, (c, rad) in enumerate(zip(xy, r)):
            ax.add_patch(Circle(c, rad, color="0.35", alpha=0.6 if i < n_static else 0.3,
                                hatch=None if i < n_static else "///"))
        tgt = first["target"]
        ax.plot(tgt[:, 0], tgt[:, 1], color="green", lw=0.8, ls="--")
        ax.plot(*tgt[0], marker="*", color="green", ms=14)
        ax.plot(*first["path"][0], marker="s", color="black", ms=6)
        ax.set(xlim=(0, 100), ylim=(0, 100), aspect="equal", title=f"{world}-v0, seed {args.seed}",
               xlabel="x (m)", ylabel="y (m)")
        ax.legend(fontsize=7, loc="upper left", framealpha=0.85)
    fig.tight_layout()
    out = ROOT / "docs"
    out.mkdir(exist_ok=True)
    fig.savefig(out / "trajectories.png")
    plt.close(fig)

    run = fly("DenseDynamic", "lidar-cbf", policy, args.seed)
    t = np.arange(1, len(run["clearance"]) + 1) * 0.1
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), dpi=110, sharex=True)
    axes[0].plot(t, run["clearance"], lw=1)
    axes[0].axhline(0, color="red", lw=0.8)
    axes[0].set_ylabel("clearance (m)\nground truth")
    axes[1].plot(t, run["h"][: len(t)], lw=1)
    axes[1].axhline(0, color="red", lw=0.8)
    axes[1].set_ylabel("min h over the\nfilter's circles (m^2)")
    axes[2].plot(t, run["intervention"][: len(t)], lw=1)
    axes[2].set_ylabel("|v* - v_des| (m/s)")
    axes[2].set_xlabel("mission time (s)")
    fig.suptitle(f"lidar-cbf in DenseDynamic-v0, seed {args.seed}: {run['outcome']} after {run['time']:.1f} s")
    fig.tight_layout()
    fig.savefig(out / "safety_trace.png")
    plt.close(fig)
    print(f"wrote {out / 'trajectories.png'} and {out / 'safety_trace.png'}")


if __name__ == "__main__":
    main()
