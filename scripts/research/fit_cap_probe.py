"""One tuning episode of a round-2 filter method flown with its fit cap (``CBFParams.max_fit_radius``)
changed, beside the shipped cap: the probe that explained stage 2's one collision (round 21), a
22.46 m cylinder above the 20 m cap, flown around as points at rest.

    .venv/bin/python scripts/research/fit_cap_probe.py --world TrainCorners --method rl-1hz-lidar-cbf \\
        --policy mptd3-corners-intervention --seed 6475 --cap 50

Tuning seeds only (5000-9999). A probe, not a change of design: the cap stays 20 m.
"""

from __future__ import annotations

import argparse
import dataclasses

from uavnav_mj.eval import make_env
from uavnav_mj.policies.methods import method, run_episode
from uavnav_mj.policies.policy import Policy
from uavnav_mj.studies.tune import check_tuning_seeds


def fly(world: str, method_name: str, policy, seed: int, cap: float | None) -> dict:
    """The episode's row, with the filter's fit cap set to ``cap`` (None: as shipped)."""
    env = make_env(world, method_name, policy)
    filt = getattr(env.velocity_filter, "inner", env.velocity_filter)
    if cap is not None:
        filt.params = dataclasses.replace(filt.params, max_fit_radius=cap)
    return run_episode(env, policy, seed)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--world", required=True)
    p.add_argument("--method", required=True, help="a method whose filter has CBFParams (lidar-cbf and its kin)")
    p.add_argument("--policy", default=None, help="the policy (default: the one the method is bound to)")
    p.add_argument("--seed", type=int, required=True)
    p.add_argument("--cap", type=float, required=True, help="the fit cap to try, m")
    args = p.parse_args(argv)
    try:
        check_tuning_seeds(args.seed, 1)
        m = method(args.method)
        name = args.policy or m.policy
        policy = Policy.load(name) if m.uses_policy and name is not None else None
        rows = [(label, fly(args.world, m.name, policy, args.seed, cap))
                for label, cap in (("shipped cap", None), (f"cap {args.cap:g} m", args.cap))]
    except (ValueError, FileNotFoundError, AttributeError) as exc:
        p.error(str(exc))
    for label, row in rows:
        print(f"{label}: {row['outcome']} at {row['mission_time']:.2f} s, min clearance {row['min_clearance']:.3f} m, "
              f"decisions with no admissible command {row.get('shield_unsafe')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
