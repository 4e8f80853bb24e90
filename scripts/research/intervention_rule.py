"""Round 21's rule: the filter in the training loop with a penalty on its intervention (issue 34, item 5).

    .venv/bin/python scripts/research/intervention_rule.py [--dir docs/results/ours-ablation] [--seeds 3]

Written before any of its episodes were run (``docs/research/intervention.md``). One training seed (3)
of the shipped configuration with ``--reward pbrs-intervention --filter lidar-cbf --filter-hz 10``
(6e5 steps), on TrainCorners-v0 tuning seeds 6000-6199 (200, never used before), each way it can fly
(``intervention-seed3-corners-6000.json``: as trained, ``rl-1hz-lidar-cbf``, and at 10 Hz, ``lidar-cbf``)
paired episode by episode with the shipped ensemble flown as the benchmark flies it
(``ensemble-corners-6000.json``: ``lidar-cbf`` at 10 Hz, beside ``goal-cbf`` for the report).

The seed is **worth three seeds** (train seeds 4 and 5, and judge their mean-action ensemble against
the shipped one on fresh tuning seeds) iff

* (a) both paired mission-time ratios have their bootstrap 95 % interval below 1;
* (b) success through the filter, both ways pooled, is not below the control's with the Wilson
  intervals apart;
* (c) raw success at 1 Hz on Train-v0's tuning episodes (``intervention-seed3.json``, 500, seeds
  5000-5499) is at least the issue's floor of 97 %.

Otherwise the penalty is **not adopted** at this weight. One seed never ships: the rounds before
shipped only what held over three seeds, and the shipped policy is an ensemble of three.

**Stage 2** (``--ensemble``; written after seed 3's verdict, before seeds 4 and 5 finished and before
any of its episodes ran): the mean-action ensemble of seeds 3, 4 and 5 at 6e5 steps
(``RUNS/intervention-ensemble/policy``, ``scripts/make_ensemble.py``), on fresh ``TrainCorners-v0``
tuning seeds 6200-6999 (800), both ways (``intervention-ensemble-corners-6200.json``), against the
shipped ensemble through ``lidar-cbf`` at 10 Hz (``ensemble-corners-6200.json``, beside ``goal-cbf``),
with its raw ``Train-v0`` (``intervention-ensemble.json``, 500, seeds 5000-5499). The same three
conditions (a), (b) and (c). If all hold it is **adopted**: shipped as a policy of its own for the
filtered methods, the shipped ensemble and its raw rows staying; whether it flies the headline's
filtered rows is decided by the next acceptance round, run once on the frozen design.

**Stage 3** (``--acceptance``; written after stage 2's verdict, before any of round 6's episodes ran):
acceptance round 6, the block 130000-139999, its first 200 seeds of each dense world under each of
the six conditions (``ROUND=6 METHODS="intervention-lidar-cbf-tracked ensemble-lidar-cbf-tracked
intervention-lidar-cbf ensemble-lidar-cbf" N=200 bash scripts/acceptance_tracked.sh``, one frozen
commit, a clean checkout, run once). The shipped policy of the headline's filtered rows becomes
``mptd3-corners-intervention`` (instead of ``mptd3-corners-ensemble``) iff, through the tracked filter
(``intervention-lidar-cbf-tracked`` paired with ``ensemble-lidar-cbf-tracked`` on the same seeds):

* (a) nominal sensing, in each dense world: the paired mission-time ratio's bootstrap 95 % interval
  lies below 1;
* (b) over the six conditions and both worlds (2,400 episodes each): its collisions are not above the
  control's, nor its successes below, with the Wilson intervals apart;
* (c) all four faults at once, in each dense world: the ratio's interval is not above 1 (its lower
  end at most 1).

Through round 2's filter (``intervention-lidar-cbf`` against ``ensemble-lidar-cbf``) the same figures are
reported, not judged. Whatever the verdict, the round's collisions are each explained, and no
design is tuned on them.
"""

from __future__ import annotations

from pathlib import Path

from uavnav_mj.core import resultfiles
from uavnav_mj.core.stats import wilson_apart
from uavnav_mj.eval.reports import paired_ratios, ratio_text, successes
from uavnav_mj.studies.rules import RAW_FLOOR, rule_arguments

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "docs" / "results" / "ours-ablation"
WORLD = "TrainCorners"
WAYS = ("rl-1hz-lidar-cbf", "lidar-cbf")
CONTROL = "lidar-cbf"
RULE_SEEDS = (3,)


def verdict(episodes: list[dict], control: list[dict], raw_train: tuple[int, int]) -> dict:
    """The rule's verdict for one seed: its episodes both ways, the control's, its raw Train-v0 (k, n).
    ``ratios[way]`` is None where no episode was reached by both (that way is then not below 1)."""
    ratios = {way: paired_ratios(episodes, way, CONTROL, control).get(WORLD) for way in WAYS}
    k = sum(successes(episodes, way, WORLD)[0] for way in WAYS)
    n = sum(successes(episodes, way, WORLD)[1] for way in WAYS)
    k_c, n_c = successes(control, CONTROL, WORLD)
    if n == 0 or n_c == 0:
        raise ValueError(f"no {WORLD} episode through the filter ({n} of the seed's, {n_c} of the control's)")
    if raw_train[1] == 0:
        raise ValueError(f"no raw Train-v0 episode to test the {RAW_FLOOR:.0%} floor on")
    a = all(r is not None and r["ci95"][1] < 1.0 for r in ratios.values())
    b = wilson_apart(k, n, k_c, n_c) >= 0
    c = raw_train[0] / raw_train[1] >= RAW_FLOOR
    return {"ratios": ratios, "a": a, "b": b, "c": c, "success": (k, n), "control_success": (k_c, n_c),
            "worth_three_seeds": a and b and c}


ACCEPTANCE = ROOT / "docs" / "results" / "acceptance-6"
NEW, OLD = "intervention-lidar-cbf-tracked", "ensemble-lidar-cbf-tracked"
DENSE = ("DenseStatic", "DenseDynamic")
CONDITIONS = ("nominal", "range-noise-0.05", "dropout-0.1", "latency-1", "cylinders-3mps", "all-four")


def acceptance_verdict(by_condition: dict[str, list[dict]], new: str = NEW, old: str = OLD) -> dict:
    """Stage 3's verdict from round 6's episode rows by condition (each holds ``new`` and ``old`` on the
    same seeds of both dense worlds)."""
    missing = [c for c in CONDITIONS if c not in by_condition]
    if missing:
        raise ValueError(f"round 6 has no rows for {', '.join(missing)}")
    nominal = paired_ratios(by_condition["nominal"], new, old)
    four = paired_ratios(by_condition["all-four"], new, old)
    a = all(nominal.get(w) is not None and nominal[w]["ci95"][1] < 1.0 for w in DENSE)
    c = all(four.get(w) is not None and four[w]["ci95"][0] <= 1.0 for w in DENSE)
    counts = {}
    for m in (new, old):
        rows = [e for c_ in CONDITIONS for e in by_condition[c_] if e["method"] == m and e["world"] in DENSE]
        if not rows:
            raise ValueError(f"round 6 has no rows of {m}")
        counts[m] = {"collisions": sum(e["outcome"] == "collision" for e in rows),
                     "successes": sum(e["outcome"] == "success" for e in rows), "episodes": len(rows),
                     "unsafe": sum(e.get("shield_unsafe") or 0 for e in rows),
                     "unsafe_episodes": sum((e.get("shield_unsafe") or 0) > 0 for e in rows),
                     "decisions": sum(e.get("decisions") or 0 for e in rows)}
    cn, co = counts[new], counts[old]
    b = (wilson_apart(cn["collisions"], cn["episodes"], co["collisions"], co["episodes"]) <= 0
         and wilson_apart(cn["successes"], cn["episodes"], co["successes"], co["episodes"]) >= 0)
    return {"nominal": nominal, "all_four": four, "counts": counts, "a": a, "b": b, "c": c,
            "adopted": a and b and c}


def acceptance_main(p, directory: Path) -> None:
    by_condition = {}
    for cond in CONDITIONS:
        path = directory / f"{cond}.json"
        if resultfiles.exists(path):
            by_condition[cond] = resultfiles.read_json(path)["episodes"]
    try:
        v = acceptance_verdict(by_condition)
        r2 = {c: paired_ratios(by_condition[c], "intervention-lidar-cbf", "ensemble-lidar-cbf")
              for c in ("nominal", "all-four")}
    except ValueError as exc:
        p.error(f"{directory}: {exc} (run: ROUND=6 ... bash scripts/acceptance_tracked.sh, as the docstring says)")
    for name, ratios in (("nominal", v["nominal"]), ("all four faults", v["all_four"])):
        print(f"{name}, {NEW} over {OLD}: " + ", ".join(ratio_text(w, ratios.get(w)) for w in DENSE))
    print("over the six conditions: " + "; ".join(
        f"{m} {c['collisions']} collisions, {c['successes']} successes of {c['episodes']}"
        for m, c in v["counts"].items()))
    print("reported, decisions with no admissible command: " + "; ".join(
        f"{m} {c['unsafe']} of {c['decisions']} ({100 * c['unsafe'] / max(c['decisions'], 1):.2f} %), in "
        f"{c['unsafe_episodes']} episodes" for m, c in v["counts"].items()))
    for cond, ratios in r2.items():
        print(f"reported, round 2's filter, {cond}: intervention-lidar-cbf over ensemble-lidar-cbf: "
              + ", ".join(ratio_text(w, ratios.get(w)) for w in DENSE))
    print(f"(a) {v['a']}, (b) {v['b']}, (c) {v['c']}")
    print("verdict: " + ("the headline's filtered rows fly mptd3-corners-intervention" if v["adopted"]
                         else "the headline's filtered rows keep mptd3-corners-ensemble"))


def main() -> None:
    p, args, load = rule_arguments(__doc__, RULE_SEEDS, lambda a: "intervention-ensemble" if a.ensemble
                                   else "intervention", RESULTS,
                                   {"--ensemble": {"action": "store_true",
                                                   "help": "stage 2: the ensemble of seeds 3-5 on seeds 6200-6999"},
                                    "--acceptance": {"type": Path, "nargs": "?", "const": ACCEPTANCE, "default": None,
                                                     "metavar": "DIR",
                                                     "help": "stage 3: acceptance round 6 (default dir "
                                                             "docs/results/acceptance-6)"}})
    if args.acceptance is not None:
        acceptance_main(p, args.acceptance)
        return
    if args.ensemble:
        control = load("ensemble-corners-6200.json")
        raw = load("intervention-ensemble.json")
        try:
            v = verdict(load("intervention-ensemble-corners-6200.json"), control, successes(raw, "rl-1hz", "Train"))
        except ValueError as exc:
            p.error(f"the ensemble: {exc}")
        print("the ensemble of seeds 3-5 against the shipped one: "
              + ", ".join(ratio_text(way, x) for way, x in v["ratios"].items())
              + f"; (a) {v['a']}, (b) {v['b']} ({v['success']} against {v['control_success']}), (c) {v['c']}")
        print("verdict: " + ("adopted (ship it as a policy of its own for the filtered methods)"
                             if v["worth_three_seeds"] else "not adopted"))
        return
    control = load("ensemble-corners-6000.json")
    kg, ng = successes(control, "goal-cbf", WORLD)
    print(f"control (the shipped ensemble through {CONTROL}): {successes(control, CONTROL, WORLD)}; "
          f"goal-cbf {kg}/{ng}")
    for seed in args.seeds:
        raw = load(f"intervention-seed{seed}.json")
        try:
            v = verdict(load(f"intervention-seed{seed}-corners-6000.json"), control, successes(raw, "rl-1hz", "Train"))
        except ValueError as exc:
            p.error(f"seed {seed}: {exc}")
        k, n = v["success"]
        kc, nc = v["control_success"]
        print(f"seed {seed}: against the control's {CONTROL}: "
              + ", ".join(ratio_text(way, x) for way, x in v["ratios"].items())
              + f"; (a) both below 1: {v['a']}")
        print(f"  (b) {v['b']}: success through the filter {k}/{n} against the control's {kc}/{nc}; "
              f"(c) {v['c']}: raw Train-v0 {successes(raw, 'rl-1hz', 'Train')}")
        if tuple(args.seeds) != RULE_SEEDS:
            print(f"  (a report: the rule was written for seed {RULE_SEEDS[0]})")
        else:
            print("verdict: " + ("worth three seeds (train seeds 4 and 5, then judge the ensemble)"
                                 if v["worth_three_seeds"] else "not adopted"))


if __name__ == "__main__":
    main()
