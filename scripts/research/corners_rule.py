"""The rule of rounds 12-15 against the shipped ``TrainCorners`` policy, applied to their result files (issue 12).

    .venv/bin/python scripts/research/corners_rule.py [--dir docs/results/ours-ablation] [--seeds 0 1] [--run brake]

Written for round 12 before any of its episodes were run (docs/research/ours.md, "A stopping distance in the
reward"). The control is ``TrainCorners`` seed 0, ``ours-corners`` (the shipped ``ours-zeroshot`` until round
16); every figure is raw at 1 Hz on tuning episodes (``ours_report.sh`` runs 500, seeds
5000-5499; the script counts what the files hold). The configuration is adopted iff

* (a) both seeds are above the control in ``TrainCorners-v0`` (``brake-seedS-corners.json``
  against ``corners-seed0-corners.json``), and at least one with the Wilson 95 % intervals apart;
* (b) neither seed is below the control with the intervals apart in ``TrainConfined-v0`` or
  ``Train-v0``, and each reaches the issue's 97 % floor in ``Train-v0``.

With ``--confirm``, round 16's rule (docs/research/ours.md, "Round 16"), written after round 15's result:
the control and the ego seeds 0, 1 and 2 on 1,000 fresh ``TrainCorners-v0`` episodes, seeds
7000-7999 (``NAME-corners-7000.json``). Adopted iff

* (a) each seed is above the control there, and the seeds pooled are above it with the Wilson
  95 % intervals apart;
* (b) each seed meets (b) above on the 500-episode tuning files.

Round 13 (``--run brake-walls``, the walls in the penalty), round 14 (``--run wide``, 256 x 256
networks) and round 15 (``--run ego``, the egocentric observation) are judged by the same rule
against the same control. Round 17 (``--run precise``, the ego configuration trained in
``TrainCornersPrecise``) is judged by it against ``ours-zeroshot`` (ego seed 2, ``ego-seed2-*.json``),
(a) in ``TrainCornersPrecise-v0`` (``-precise.json``) and (b) in ``TrainCorners-v0`` besides. Round 18
(``--run arrival``, the ego configuration trained in ``TrainArrival``) is judged so too, (a) in
``TrainArrival-v0`` (``-arrival.json``); with ``--select``, its shipping rule: each seed's tuning
successes summed over the four worlds (the most ships; a tie goes to the lower seed).

With ``--ensemble``, round 19's rule: round 16's with one seed, the mean-action ensemble of the ego
seeds 0-2 (``ego-ensemble-*.json``), against ``ours-zeroshot`` (ego seed 2), its fresh episodes
``TrainCorners-v0`` seeds 8000-8999 (``NAME-corners-8000.json``).

With ``--ensemble-new``, round 20's rule: the ensemble of the new ego seeds 3-5
(``ego-ensemble-new-*.json``) against ``ours-zeroshot`` on 3,000 fresh episodes, seeds 9000-9999 of
``TrainCorners-v0``, ``TrainConfined-v0`` and ``TrainArrival-v0`` (``NAME-{corners,confined,arrival}-9000.json``):
(a) pooled above with the Wilson intervals apart, below with the intervals apart in none of the
three; (b) ``Train-v0``'s tuning file at 97 % and not below with the intervals apart.
"""

from __future__ import annotations

from pathlib import Path

from uavnav_mj.core.stats import wilson_apart
from uavnav_mj.eval.reports import successes
from uavnav_mj.studies.rules import RAW_FLOOR, print_two_seed_verdict, rule_arguments

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "docs" / "results" / "ours-ablation"
RULE_SEEDS = (0, 1)
RUNS = ("brake", "brake-walls", "wide", "ego", "precise", "arrival")
"""The runs judged by this rule: rounds 12, 13, 14, 15, 17 and 18."""
WORLDS = {"TrainCorners": "-corners", "TrainConfined": "-confined", "Train": ""}
"""The rule's worlds and their result files' suffixes (``ours_report.sh``'s ``world_suffix``)."""
PRECISE = {"TrainCornersPrecise": "-precise", **WORLDS}
"""Round 17's worlds: its own first, then rounds 12-15's."""
ARRIVAL = {"TrainArrival": "-arrival", **WORLDS}
"""Round 18's worlds: its own first, then rounds 12-15's."""
SPECS = ({run: ("corners-seed0", WORLDS) for run in RUNS}
         | {"precise": ("ego-seed2", PRECISE), "arrival": ("ego-seed2", ARRIVAL)})
"""Each run's control (its result files' name) and worlds, the first the one (a) judges in."""


def cells(load, run: str, worlds: dict[str, str] = WORLDS) -> dict[str, tuple[int, int]]:
    """(successes, episodes) raw at 1 Hz of the result files ``RUN{suffix}.json`` in each world of ``worlds``."""
    return {w: successes(load(f"{run}{suffix}.json"), "rl-1hz", w) for w, suffix in worlds.items()}


def verdict(raw: dict[int, dict[str, tuple[int, int]]], control: dict[str, tuple[int, int]],
            worlds: dict[str, str] = WORLDS) -> dict:
    """The rule's verdict. ``raw[seed][world]`` and ``control[world]``: (successes, episodes) raw at
    1 Hz in each world of ``worlds``; (a) judges the first, (b) the others and the floor in Train."""
    first, *others = worlds
    per_seed = {}
    for world in worlds:
        if control[world][1] == 0:
            raise ValueError(f"the control has no {world}-v0 episode")
    for seed, cells in sorted(raw.items()):
        for world in worlds:
            if cells[world][1] == 0:
                raise ValueError(f"seed {seed}: no {world}-v0 episode")
        (k, n), (kc, nc) = cells[first], control[first]
        kt, nt = cells["Train"]
        per_seed[seed] = {"above": k / n > kc / nc, "apart_above": wilson_apart(k, n, kc, nc) > 0,
                          "worse": [w for w in others if wilson_apart(*cells[w], *control[w]) < 0],
                          "floor": kt / nt >= RAW_FLOOR}
    a = all(s["above"] for s in per_seed.values()) and any(s["apart_above"] for s in per_seed.values())
    b = all(not s["worse"] and s["floor"] for s in per_seed.values())
    return {"per_seed": per_seed, "a": a, "b": b, "adopted": a and b}


CONFIRM_SEEDS = (0, 1, 2)
CONFIRM_SUFFIX = "-corners-7000"
"""Round 16's fresh episodes: ``TrainCorners-v0`` seeds 7000-7999."""
ENSEMBLE_SUFFIX = "-corners-8000"
"""Round 19's fresh episodes: ``TrainCorners-v0`` seeds 8000-8999."""
NEW_FRESH = {"TrainCorners": "-corners-9000", "TrainConfined": "-confined-9000", "TrainArrival": "-arrival-9000"}
"""Round 20's fresh episodes: seeds 9000-9999 of three training worlds."""


def pooled_verdict(fresh: dict[str, tuple[int, int]], control_fresh: dict[str, tuple[int, int]],
                   train: tuple[int, int], control_train: tuple[int, int]) -> dict:
    """Round 20's verdict: ``fresh[world]`` and ``control_fresh[world]`` (successes, episodes) on the fresh
    episodes, ``train`` and ``control_train`` on ``Train-v0``'s tuning episodes."""
    for name, cells_ in (("the candidate", fresh), ("the control", control_fresh)):
        if set(cells_) != set(NEW_FRESH) or any(n == 0 for _, n in cells_.values()):
            raise ValueError(f"{name} lacks fresh episodes in one of {sorted(NEW_FRESH)}")
    if train[1] == 0 or control_train[1] == 0:
        raise ValueError("a policy has no Train-v0 episode")
    pooled = tuple(sum(c[i] for c in fresh.values()) for i in (0, 1))
    control_pooled = tuple(sum(c[i] for c in control_fresh.values()) for i in (0, 1))
    pooled_apart = wilson_apart(*pooled, *control_pooled) > 0
    worse = [w for w in NEW_FRESH if wilson_apart(*fresh[w], *control_fresh[w]) < 0]
    a = pooled_apart and not worse
    b = train[0] / train[1] >= RAW_FLOOR and wilson_apart(*train, *control_train) >= 0
    return {"pooled": pooled, "control_pooled": control_pooled, "pooled_apart": pooled_apart, "worse": worse,
            "a": a, "b": b, "adopted": a and b}


def confirm_verdict(fresh: dict[int, tuple[int, int]], control_fresh: tuple[int, int],
                    raw: dict[int, dict[str, tuple[int, int]]], control: dict[str, tuple[int, int]]) -> dict:
    """Round 16's verdict. ``fresh[seed]``, ``control_fresh``: (successes, episodes) on the fresh
    episodes; ``raw`` and ``control``: as for :func:`verdict` (its (b) is round 16's)."""
    kc, nc = control_fresh
    if nc == 0 or any(n == 0 for _, n in fresh.values()):
        raise ValueError("a policy has no fresh TrainCorners-v0 episode")
    above = {s: k / n > kc / nc for s, (k, n) in fresh.items()}
    pooled = (sum(k for k, _ in fresh.values()), sum(n for _, n in fresh.values()))
    pooled_apart = wilson_apart(*pooled, kc, nc) > 0
    a = all(above.values()) and pooled_apart
    b = verdict(raw, control)["b"]
    return {"above": above, "pooled": pooled, "pooled_apart": pooled_apart, "a": a, "b": b, "adopted": a and b}


def select(raw: dict[int, dict[str, tuple[int, int]]]) -> int:
    """Round 18's shipping rule: the seed with the most tuning successes summed over its worlds (a tie
    goes to the lower seed)."""
    if not raw:
        raise ValueError("no seed to choose from")
    return max(sorted(raw), key=lambda s: sum(k for k, _ in raw[s].values()))


def main() -> None:
    def case(a) -> str:  # the ours_report.sh case that makes the files
        if a.confirm or a.ensemble or a.ensemble_new:
            return "ego-confirm" if a.confirm else "ensemble" if a.ensemble else "ensemble-new"
        return f"{a.run}-select" if a.select else a.run

    p, args, load = rule_arguments(__doc__, RULE_SEEDS, case, RESULTS,
                                   {"--run": {"choices": RUNS, "default": RUNS[0]},
                                    "--confirm": {"action": "store_true",
                                                  "help": "round 16's rule (the ego seeds 0-2)"},
                                    "--select": {"action": "store_true",
                                                 "help": "round 18's shipping rule among --seeds"},
                                    "--ensemble": {"action": "store_true",
                                                   "help": "round 19's rule (the ego seeds' mean)"},
                                    "--ensemble-new": {"action": "store_true",
                                                       "help": "round 20's rule (new seeds' mean)"}})
    chosen = [flag for flag, on in (("--confirm", args.confirm), ("--select", args.select),
                                     ("--ensemble", args.ensemble), ("--ensemble-new", args.ensemble_new)) if on]
    if len(chosen) > 1:
        p.error(f"give one of --confirm, --select, --ensemble and --ensemble-new, got {' and '.join(chosen)}")
    if (args.ensemble or args.ensemble_new) and (args.seeds != list(RULE_SEEDS) or args.run != RUNS[0]):
        p.error(f"{chosen[0]} judges one ensemble: it takes no --seeds or --run")
    if args.ensemble_new:
        ensemble_new(p, load)
        return
    if args.confirm:
        confirm(p, args, load)
        return
    if args.ensemble:
        ensemble(p, load)
        return

    if args.select and args.run != "arrival":
        p.error(f"--select is round 18's shipping rule (--run arrival), got --run {args.run}")
    control_name, worlds = SPECS[args.run]
    raw = {s: cells(load, f"{args.run}-seed{s}", worlds) for s in args.seeds}
    if args.select:
        for seed, r in raw.items():
            print(f"{args.run} seed {seed}: {sum(k for k, _ in r.values())} of {sum(n for _, n in r.values())} "
                  f"over {', '.join(f'{w}-v0' for w in worlds)}")
        print(f"ship: {args.run} seed {select(raw)}")
        return
    control = cells(load, control_name, worlds)
    try:
        v = verdict(raw, control, worlds)
    except ValueError as exc:
        p.error(str(exc))
    first = next(iter(worlds))
    print(f"control ({control_name}): " + ", ".join(f"{w}-v0 {k}/{n}" for w, (k, n) in control.items()))
    for seed, r in v["per_seed"].items():
        print(f"seed {seed}: " + ", ".join(f"{w}-v0 {k}/{n}" for w, (k, n) in raw[seed].items())
              + f"; above in {first}-v0 {r['above']} (intervals apart {r['apart_above']}); "
              + f"worse with intervals apart in {r['worse'] or 'none'}; {RAW_FLOOR:.0%} floor {r['floor']}")
    print(f"(a) {v['a']}; (b) {v['b']}")
    print_two_seed_verdict(args.seeds, RULE_SEEDS, v["adopted"])


def confirm(p, args, load) -> None:
    seeds = args.seeds if args.seeds != list(RULE_SEEDS) else list(CONFIRM_SEEDS)
    fresh_worlds = {"TrainCorners": CONFIRM_SUFFIX}
    control, control_fresh = cells(load, "corners-seed0"), cells(load, "corners-seed0", fresh_worlds)["TrainCorners"]
    raw = {s: cells(load, f"ego-seed{s}") for s in seeds}
    fresh = {s: cells(load, f"ego-seed{s}", fresh_worlds)["TrainCorners"] for s in seeds}
    try:
        v = confirm_verdict(fresh, control_fresh, raw, control)
    except ValueError as exc:
        p.error(str(exc))
    print(f"control (TrainCorners seed 0), TrainCorners-v0 seeds 7000-7999: {control_fresh[0]}/{control_fresh[1]}")
    for s in seeds:
        k, n = fresh[s]
        print(f"ego seed {s}: {k}/{n}, above the control {v['above'][s]}; tuning files: "
              + ", ".join(f"{w}-v0 {kk}/{nn}" for w, (kk, nn) in raw[s].items()))
    print(f"pooled: {v['pooled'][0]}/{v['pooled'][1]}, above the control with the intervals apart {v['pooled_apart']}")
    print(f"(a) {v['a']}; (b) {v['b']}")
    if tuple(sorted(seeds)) != CONFIRM_SEEDS:
        print(f"partial report over seeds {sorted(seeds)}: the rule's verdict needs seeds 0, 1 and 2")
    else:
        print("verdict: " + ("adopted (ship the best of the three by the issue's rule)" if v["adopted"]
                             else "not adopted"))


def _print_ensemble_verdict(v: dict) -> None:
    """The last lines of an ensemble rule's report (rounds 19 and 20): its two conditions and the verdict."""
    print(f"(a) {v['a']}; (b) {v['b']}")
    print("verdict: " + ("adopted (ship it as ours-zeroshot)" if v["adopted"] else "not adopted"))


def ensemble(p, load) -> None:
    fresh_worlds = {"TrainCorners": ENSEMBLE_SUFFIX}
    control, control_fresh = cells(load, "ego-seed2"), cells(load, "ego-seed2", fresh_worlds)["TrainCorners"]
    raw, fresh = cells(load, "ego-ensemble"), cells(load, "ego-ensemble", fresh_worlds)["TrainCorners"]
    try:
        v = confirm_verdict({0: fresh}, control_fresh, {0: raw}, control)
    except ValueError as exc:
        p.error(str(exc))
    print(f"control (ego seed 2), TrainCorners-v0 seeds 8000-8999: {control_fresh[0]}/{control_fresh[1]}; tuning "
          "files: " + ", ".join(f"{w}-v0 {k}/{n}" for w, (k, n) in control.items()))
    print(f"ensemble of the ego seeds 0-2: {fresh[0]}/{fresh[1]}, above with the intervals apart {v['pooled_apart']}; "
          "tuning files: " + ", ".join(f"{w}-v0 {k}/{n}" for w, (k, n) in raw.items()))
    _print_ensemble_verdict(v)


def ensemble_new(p, load) -> None:
    train_world = {"Train": ""}
    fresh, control_fresh = cells(load, "ego-ensemble-new", NEW_FRESH), cells(load, "ego-seed2", NEW_FRESH)
    train, control_train = cells(load, "ego-ensemble-new", train_world)["Train"], cells(load, "ego-seed2",
                                                                                       train_world)["Train"]
    try:
        v = pooled_verdict(fresh, control_fresh, train, control_train)
    except ValueError as exc:
        p.error(str(exc))
    for name, c in (("control (ego seed 2)", control_fresh), ("ensemble of the ego seeds 3-5", fresh)):
        print(f"{name}, seeds 9000-9999: " + ", ".join(f"{w}-v0 {k}/{n}" for w, (k, n) in c.items()))
    (k, n), (kc, nc) = v["pooled"], v["control_pooled"]
    print(f"pooled: {k}/{n} against {kc}/{nc}, above with the intervals apart {v['pooled_apart']}; "
          f"below with the intervals apart in {v['worse'] or 'none'}")
    print(f"Train-v0 tuning: {train[0]}/{train[1]} against {control_train[0]}/{control_train[1]}")
    _print_ensemble_verdict(v)


if __name__ == "__main__":
    main()
