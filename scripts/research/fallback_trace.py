"""The shield's fallback in one benchmark episode, decision by decision: for every decision with no
admissible command, the pair it flew, that pair's bare margin to the obstacles' likely motion (each
moving on at its present velocity, no growth, no buffer), how many (command, backup) pairs missed the
likely motion, and the flown command's worst-case margin against the sets.

    .venv/bin/python scripts/research/fallback_trace.py --world DenseDynamic \\
        --method intervention-lidar-cbf-tracked --seed 130190 --sensing-latency 1 [--last 40]

The episode is the benchmark's own (``uavnav_mj.eval.make_env``, the same seed and conditions), so its
outcome is the row's; the figures are recomputed with the shield's public methods from the state
before each decision, without changing it. Round 6's collision 130190 was explained with it (an
acceptance seed, replayed to explain its collision, not to tune).
"""

from __future__ import annotations

import argparse

import numpy as np

from uavnav_mj.eval import make_env
from uavnav_mj.eval.episodes import add_condition_arguments, conditions_of
from uavnav_mj.policies.methods import method, run_episode
from uavnav_mj.policies.policy import Policy
from uavnav_mj.safety.shield import Shield


def shield_owner(filt):
    """The filter (inside a method's wrappers, through their ``inner``) that holds the shield."""
    while not isinstance(getattr(filt, "shield", None), Shield):
        if not hasattr(filt, "inner"):
            raise ValueError(f"{filt!r} holds no shield: the method is not one of the shielded filters")
        filt = filt.inner
    return filt


class Recorder:
    """The shield as the filter sees it, recording each decision with no admissible command."""

    def __init__(self, shield: Shield) -> None:
        self.shield = shield
        self.records: list[dict] = []
        self.decisions = 0

    def __getattr__(self, name):  # command, stats, params, reset, ...: the shield's own
        return getattr(self.shield, name)

    def __call__(self, nominal, position, velocity, obstacles, arena, r_uav, v_max, period=0.1):
        shield = self.shield
        flown_before = shield.command.copy()
        d = shield(nominal, position, velocity, obstacles, arena, r_uav, v_max, period)
        self.decisions += 1
        if d.safe:
            return d
        probe = Shield(shield.params, shield.model)  # the state before the decision, to roll out from
        probe.reset(flown_before)
        obs = probe.relevant(np.asarray(position, float), obstacles, v_max)
        cands = probe.candidates(np.asarray(nominal, float), v_max)
        bk = probe.backups_for(cands, probe.evasive_backups(v_max) if shield.params.evasive_backups else None)
        likely = probe.margin_profile(position, velocity, cands, obs.likely(), arena, r_uav, period, bk,
                                      buffers=False).min(axis=2)
        flown = probe.margin_profile(position, velocity, d.command[None], obs.likely(), arena, r_uav, period,
                                     d.backup[None, None], buffers=False).min()
        self.records.append({"decision": self.decisions, "command": d.command.copy(), "backup": d.backup.copy(),
                             "likely_margin": float(flown), "pairs_missing_likely": int((likely >= 0.0).sum()),
                             "pairs": int(likely.size), "set_margin": float(d.margin)})
        return d


def trace(world: str, method_name: str, seed: int, policy=None, conditions: dict | None = None) -> tuple[list, dict]:
    """(one record per decision with no admissible command, the episode's row)."""
    env = make_env(world, method_name, policy, conditions=conditions)
    owner = shield_owner(env.velocity_filter)
    recorder = Recorder(owner.shield)
    owner.shield = recorder
    try:
        row = run_episode(env, policy, seed)
    finally:
        owner.shield = recorder.shield
    return recorder.records, row


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--world", required=True)
    p.add_argument("--method", required=True)
    p.add_argument("--policy", default=None, help="default: the policy the method is bound to")
    p.add_argument("--seed", type=int, required=True)
    p.add_argument("--last", type=int, default=40, help="print the last N such decisions (default 40)")
    add_condition_arguments(p)
    args = p.parse_args(argv)
    if args.last < 1:
        p.error(f"--last {args.last}: expected a positive number of decisions")
    try:
        m = method(args.method)
        name = args.policy or m.policy
        if m.uses_policy and name is None:
            p.error(f"--method {m.name} flies a policy: name one with --policy")
        policy = Policy.load(name) if m.uses_policy else None
        records, row = trace(args.world, m.name, args.seed, policy, conditions_of(args))
    except (ValueError, FileNotFoundError) as exc:
        p.error(str(exc))
    print(f"{'dec':>5} {'command':>15} {'backup':>15} {'likely margin m':>16} {'pairs missing it':>17} "
          f"{'set margin m':>13}")
    for r in records[-args.last:]:
        c, b = r["command"], r["backup"]
        print(f"{r['decision']:5d} ({c[0]:6.2f},{c[1]:6.2f}) ({b[0]:6.2f},{b[1]:6.2f}) {r['likely_margin']:16.3f} "
              f"{r['pairs_missing_likely']:>8d} of {r['pairs']:<5d} {r['set_margin']:13.3f}")
    print(f"{len(records)} decisions with no admissible command; outcome {row['outcome']} at "
          f"{row['mission_time']:.2f} s, min clearance {row['min_clearance']:.3f} m")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
