"""The tables of ours-zeroshot's design record, docs/research/ours.md (issue 12), from the evaluation JSONs of its runs.

    .venv/bin/python scripts/research/ours_tables.py [--no-readme]

Reads ``docs/results/ours-ablation/NAME.json`` (Train-v0, tuning seeds 5000-5499, from
``scripts/research/ablation.sh``) and ``NAME-clustered.json`` (TrainClustered-v0, the same seeds, from
``scripts/research/ours_report.sh select``), ``NAME-edges.json`` (TrainEdges-v0, ``ours_report.sh edges``), and
``docs/results/ours/train-test-RUN-seedS.json`` (Train-v0 test, seeds 1000-1999,
``RUN=edges|ours ours_report.sh test``). Writes ``docs/research/ours-tables.md`` and the block
between ``<!-- ours-tables -->`` markers in docs/research/ours.md. Over training seeds: the mean and the IQM
with percentile-bootstrap 95 % intervals (``uavnav_mj.core.stats``; with 3 seeds the interval cannot
reach beyond the smallest and largest seed).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from uavnav_mj.core import resultfiles
from uavnav_mj.core.readme import replace_block
from uavnav_mj.core.stats import bootstrap_ci, iqm
from uavnav_mj.policies.methods import OURS_POLICY
from uavnav_mj.policies.policy import POLICY_ALIASES, Policy
from uavnav_mj.train.trainer import LAYOUT_NAMES

ROOT = Path(__file__).resolve().parents[2]
RECORD = ROOT / "docs" / "research"
"""The design record (``ours.md``) and its tables (``ours-tables.md``)."""
ABLATION = ROOT / "docs" / "results" / "ours-ablation"
TEST = ROOT / "docs" / "results" / "ours"
CONFIGS = {  # run name: (what it adds, world, observation, action, flying starts)
    "paper": ("the paper's configuration", "Train", "paper", "paper (acceleration)", "no"),
    "stall": ("+ no absorbing stall", "Train", "paper", "speed", "up to 5 m/s"),
    "metric": ("+ metric observation", "Train", "metric", "speed", "up to 5 m/s"),
    "ours": ("+ dense patches", "TrainClustered", "metric", "speed", "up to 5 m/s"),
    "ours10": ("dense patches + 10 Hz decisions (gamma 0.999, outcome window 1000: the 1 Hz runs' 100 s)",
               "TrainClustered", "metric", "speed", "up to 5 m/s"),
}


TEST_RUNS = {"ego": "TrainCorners",
             "2hz": "TrainCorners", "cautious": "TrainCorners", "motion": "TrainCorners", "confined": "TrainConfined",
             "corners": "TrainCorners", "cross": "TrainCross",
             "fields": "TrainFields", "walls": "TrainWalls", "edges": "TrainEdges", "ours": "TrainClustered"}
"""Configurations with a Train-v0 test (``RUN=NAME ours_report.sh test``): run name, training world."""
LABELS = {run: f"`{world}`" for run, world in TEST_RUNS.items()} | {"motion": "`TrainCorners`, motion observation",
                                                                     "cautious": "`TrainCorners`, cautious reward",
                                                                     "2hz": "`TrainCorners`, 2 Hz decisions",
                                                                     "four": "`TrainFourCorners`",
                                                                     "bearing": "`TrainCorners`, bearing action",
                                                                     "brake": "`TrainCorners`, stopping reward",
                                                                     "brake-walls": "`TrainCorners`, stopping reward "
                                                                                    "with walls",
                                                                     "ego": "`TrainCorners`, ego observation",
                                                                     "precise": "`TrainCornersPrecise`, ego",
                                                                     "arrival": "`TrainArrival`, ego"}
"""How the tables name a configuration: its training world, and what else sets it apart."""
SHIPPED = "ego"
"""The configuration of the shipped ``ours-zeroshot`` (since round 20 the mean action of its seeds 3-5)."""
ENSEMBLES = [("`ours-zeroshot`, the mean of ego seeds 3-5 (round 20, shipped)", "train-test-ours-zeroshot.json",
              ROOT / "docs" / "results" / "benchmark.json", "ours-"),
             ("the mean of ego seeds 0-2 (round 19, not adopted)", "train-test-ego-ensemble.json",
              TEST / "transfer-ensemble.json", ""),
             ("the mean of ego seeds 6-8 (a report after round 20)", "train-test-ego-ensemble-c.json",
              TEST / "transfer-ensemble-c.json", "")]
"""The mean-action ensembles of ego seeds: label, Train-v0 test file (in ``TEST``), the evaluation file with
their dense-world rows, and the prefix of those rows' method names (the benchmark's ``ours-rl-1hz``)."""


def _row(path: Path) -> dict | None:
    if not resultfiles.exists(path):
        return None
    (row,) = resultfiles.read_json(path)["results"]
    return row


def _rate(row: dict | None) -> str:
    if row is None:
        return "-"
    lo, hi = row["success_rate_ci95"]
    return f"{row['success']} / {row['episodes']} ({100 * lo:.1f}-{100 * hi:.1f})"


def _outcomes(row: dict | None) -> str:
    return "-" if row is None else f"{row['collision']} / {row['out_of_bounds']} / {row['timeout']}"


def _time(row: dict | None) -> str:
    t = None if row is None else row["mean_mission_time_success_s"]
    return "-" if t is None else f"{t:.1f}"


def _over_seeds(values: list[float]) -> str:
    if not values:
        return "-"
    mean_lo, mean_hi = bootstrap_ci(values, np.mean)
    iqm_lo, iqm_hi = bootstrap_ci(values)
    return (f"mean {np.mean(values):.1f} % ({mean_lo:.1f}-{mean_hi:.1f}), IQM {iqm(values):.1f} % "
            f"({iqm_lo:.1f}-{iqm_hi:.1f}) over {len(values)} seeds")


def _table_rows(names: list[tuple[str, str, str]]) -> list[str]:
    out = []
    for config, name, label in names:
        what, world, obs, act, fly = CONFIGS[config]
        train, clustered = _row(ABLATION / f"{name}.json"), _row(ABLATION / f"{name}-clustered.json")
        out.append(f"| {what} | `{world}` | {obs} | {act} | {fly} | {label} | {_rate(train)} | "
                   f"{_outcomes(train)} | {_time(train)} | {_rate(clustered)} | {_outcomes(clustered)} |")
    return out


def _pct(row: dict) -> float:
    return 100 * row["success"] / row["episodes"]


def _success_pcts(names: list[str], suffix: str) -> list[float]:
    """Tuning success in % of the runs ``names`` that have ``NAME{suffix}.json``."""
    return [_pct(r) for r in (_row(ABLATION / f"{n}{suffix}.json") for n in names) if r is not None]


def _seed_summary(names: list[str], label: str) -> list[str]:
    return [f"* {label}, {world} tuning success: {_over_seeds(_success_pcts(names, suffix))}."
            for world, suffix in (("Train-v0", ""), ("TrainClustered-v0", "-clustered"))]


SUFFIXES = {"Train-v0": "", **{f"{world}-v0": f"-{name}" for world, name in LAYOUT_NAMES.items()}}
"""A tuning evaluation's file suffix per world, the layout part of a run's name (``ours_report.sh``'s
``world_suffix``)."""


def _world_table(title: str, runs: list[tuple[str, str]], worlds: list[str],
                 groups: list[tuple[str, list[str]]]) -> list[str]:
    """A training-world ablation: each run's success in ``worlds`` (the first with its failures), then the
    mean / IQM over the seeds of each group (label, runs) in each world; [] before the first world's results."""
    cells = {name: [_row(ABLATION / f"{name}{SUFFIXES[w]}.json") for w in worlds] for name, _ in runs}
    if all(cells[name][0] is None for name, _ in runs):
        return []
    out = ["", title, "", f"| run | {worlds[0]} success | {worlds[0]} coll. / o.o.b. / t.o. | "
           + " | ".join(f"{w} success" for w in worlds[1:]) + " |", "|---|" + "---|" * (len(worlds) + 1)]
    for name, label in runs:
        first, *rest = cells[name]
        if first is not None:
            out.append(f"| {label} | {_rate(first)} | {_outcomes(first)} | " + " | ".join(map(_rate, rest)) + " |")
    out.append("")
    for world in worlds:
        for label, names in groups:
            values = _success_pcts(names, SUFFIXES[world])
            if len(values) > 1:
                out.append(f"* {label}, {world} tuning success: {_over_seeds(values)}.")
    return out


SEEDS = range(9)
"""A configuration's training seeds: 0-2, and more where they were trained (`TrainCorners` seed 3, the ego
seeds 3-8 of round 20 and after)."""


def _seeds(run: str) -> list[str]:
    return [f"{run}-seed{s}" for s in SEEDS]


def _edges_table() -> list[str]:
    """The wall-patch ablation (``ours_report.sh edges``): the same configuration trained in TrainEdges-v0
    and in TrainClustered-v0, and ours' shipped seeds, in the three training worlds."""
    runs = [("clustered-proc-seed0", "the control: `TrainClustered`, seed 0 (6e5, process collector)"),
            ("edges-seed0", "`TrainEdges`, seed 0 (6e5, process collector)")]
    runs += [(f"edges-seed{s}", f"`TrainEdges`, seed {s} (6e5, process collector)") for s in (1, 2)]
    runs += [(f"ours-seed{s}-600k", f"`TrainClustered` (shipped before), seed {s} (6e5, inline collector)")
             for s in range(3)]
    runs += [(f"edges-seed{s}-1200k", f"`TrainEdges`, seed {s}, continued to 1.2e6 steps") for s in range(3)]
    title = ("**Patches against the walls** (`TrainEdges-v0`: the dense patches flush against a wall half the "
             "time, the start inside a patch half the time; tuning seeds 5000-5499, 500 episodes a world, raw at 1 Hz; "
             "success with its 95 % Wilson interval; collisions / out of bounds / time-outs)")
    groups = [("`TrainEdges` (6e5 steps)", _seeds("edges")),
              ("`TrainClustered` (shipped before)", [f"ours-seed{s}-600k" for s in range(3)]),
              ("`TrainEdges` at 1.2e6 steps", [f"edges-seed{s}-1200k" for s in range(3)])]
    return _world_table(title, runs, ["TrainEdges-v0", "Train-v0", "TrainClustered-v0"], groups)


def _walls_table() -> list[str]:
    """The wall-start ablations (``ours_report.sh walls``, ``fields``): the configuration trained in
    TrainWalls-v0 and in TrainFields-v0 against the TrainEdges seeds, in the five training worlds."""
    runs = [(f"edges-seed{s}", f"`TrainEdges`, seed {s} (6e5)") for s in range(3)]
    runs += [(f"walls-seed{s}", f"`TrainWalls`, seed {s} (6e5, process collector)") for s in range(3)]
    runs += [(f"fields-seed{s}", f"`TrainFields`, seed {s} (6e5, process collector)") for s in range(3)]
    title = ("**Starts at a wall** (`TrainWalls-v0`: TrainEdges with the start 3-8 m from a wall, at rest, half the "
             "time and the target moving at 1 m/s; `TrainFields-v0`: such a start beside a patch against that wall; "
             "tuning seeds 5000-5499, 500 episodes a world, raw at 1 Hz; success with its 95 % Wilson interval; "
             "collisions / out of bounds / time-outs)")
    groups = [("`TrainEdges`", _seeds("edges")), ("`TrainWalls`", _seeds("walls")), ("`TrainFields`", _seeds("fields"))]
    return _world_table(title, runs, ["TrainWalls-v0", "TrainFields-v0", "TrainEdges-v0", "Train-v0",
                                      "TrainClustered-v0"], groups)


def _field_table(run: str | tuple[str, ...], what: str, worlds: list[str], control: str = "fields",
                 rates: str = "raw at 1 Hz") -> list[str]:
    """A field ablation (``ours_report.sh cross|corners|confined|motion|cautious|2hz``): the configuration of run
    name ``run`` (or of each of several, described together by ``what``) against the seeds of the run ``control``, in
    ``worlds`` (the new world first); ``rates`` says at which decision rates the policies were tested."""
    variants = (run,) if isinstance(run, str) else run
    clabel = LABELS[control]
    runs = [(f"{control}-seed{s}", f"{clabel}, seed {s} (6e5)") for s in SEEDS]
    runs += [(f"{v}-seed{s}", f"{LABELS[v]}, seed {s} (6e5, process collector)") for v in variants for s in SEEDS]
    title = (f"{what}; tuning seeds 5000-5499, 500 episodes a world, {rates}; success with its 95 % Wilson "
             "interval; collisions / out of bounds / time-outs)")
    return _world_table(title, runs, worlds, [(clabel, _seeds(control))] + [(LABELS[v], _seeds(v)) for v in variants])


CROSS_WORLDS = ["TrainCross-v0", "TrainFields-v0", "TrainWalls-v0", "TrainEdges-v0", "Train-v0", "TrainClustered-v0"]


def _cross_table() -> list[str]:
    return _field_table("cross", "**Patches as dense as the test worlds', missions across them** "
                        "(`TrainCross-v0`: TrainFields with 82 x 82 m patches and the target of each start beside a "
                        "patch drawn 3-8 m beyond the patch's far side", CROSS_WORLDS)


def _corners_table() -> list[str]:
    return _field_table("corners", "**Dense fields in corners** (`TrainCorners-v0`: TrainCross with "
                        "both patches in corners of the arena, so that a field crossed from its wall has a wall along "
                        "one side", ["TrainCorners-v0", *CROSS_WORLDS])


def _confined_table() -> list[str]:
    return _field_table("confined", "**Dense fields that keep their moving cylinders** "
                        "(`TrainConfined-v0`: TrainCorners with each patch's 10 moving cylinders reflecting off the "
                        "patch's edges, as a dense world's off its field's", ["TrainConfined-v0", "TrainCorners-v0",
                                                                            *CROSS_WORLDS], control="corners")


def _four_table() -> list[str]:
    return _field_table("four", "**Four dense fields** (round 10; `TrainFourCorners-v0`: TrainCorners with a dense "
                        "field in each of the four corners", ["TrainFourCorners-v0", "TrainCorners-v0",
                                                             "TrainConfined-v0", *CROSS_WORLDS], control="corners")


def _bearing_table() -> list[str]:
    return _field_table("bearing", "**The bearing action** (round 11; TrainCorners' configuration with `--action "
                        "bearing`: the heading relative to the target's bearing, theta_A = bearing + lambda_th pi",
                        ["TrainCorners-v0", "Train-v0"], control="corners")


def _brake_table() -> list[str]:
    return _field_table(("brake", "brake-walls"), "**A stopping distance in the reward** (rounds 12 and 13; "
                        "TrainCorners' configuration with `--reward pbrs-brake`: the paper's reward minus k_B = 1 "
                        "times how far the nearest fan return lies inside one decision's flight plus braking at "
                        "a_max, or with `--reward pbrs-brake-walls`: the walls counted as returns too",
                        ["TrainCorners-v0", "TrainConfined-v0", "Train-v0"], control="corners")


def _ego_table() -> list[str]:
    out = _field_table("ego", "**An egocentric observation** (rounds 15 and 16; TrainCorners' configuration with "
                       "`--observation ego`: the metric observation in the body frame, no heading; seed 2 trained "
                       "for round 16 and shipped until round 20 (now `ours-ego`)",
                       ["TrainCorners-v0", "TrainConfined-v0", *CROSS_WORLDS], control="corners")
    fresh = [(label, _row(ABLATION / f"{name}-corners-7000.json")) for name, label in
             [("corners-seed0", "`TrainCorners`, seed 0 (the control)")]
             + [(f"ego-seed{s}", f"{LABELS['ego']}, seed {s}") for s in SEEDS]]
    fresh = [(label, row) for label, row in fresh if row is not None]
    if fresh:
        out += ["", "**Round 16's fresh episodes** (`TrainCorners-v0` seeds 7000-7999, never run before round 16; "
                "1,000 episodes, raw at 1 Hz; `bash scripts/research/ours_report.sh ego-confirm`)", "",
                "| run | success | coll. / o.o.b. / t.o. |", "|---|---|---|"]
        out += [f"| {label} | {_rate(row)} | {_outcomes(row)} |" for label, row in fresh]
    return out


def _precise_table() -> list[str]:
    return _field_table("precise", "**The dense worlds' target radius in training** (round 17; the ego configuration "
                        "trained in `TrainCornersPrecise`: TrainCorners ending a mission within 2 m of the target, "
                        "not 10 m; the control is the ego seeds, seed 2 shipped",
                        ["TrainCornersPrecise-v0", "TrainCorners-v0", "TrainConfined-v0", "Train-v0"], control="ego")


def _arrival_table() -> list[str]:
    return _field_table("arrival", "**Arrival at a wall behind a field** (round 18; the ego configuration trained in "
                        "`TrainArrival`: TrainCornersPrecise with half the crossings of a corner field flown from "
                        "beyond it to a target 3-8 m from the wall behind it; the control is the ego seeds, seed 2 "
                        "shipped", ["TrainArrival-v0", "TrainCorners-v0", "TrainConfined-v0", "Train-v0"],
                        control="ego")


TRANSFER_CELLS = [("DenseStatic", "rl-1hz"), ("DenseStatic", "rl-10hz"), ("DenseDynamic", "rl-1hz"),
                  ("DenseDynamic", "rl-10hz")]
RATES = {"rl-1hz": "1 Hz", "rl-10hz": "10 Hz"}


def _changes_table() -> list[str]:
    return _field_table(("motion", "cautious", "2hz"), "**One change to the shipped configuration** (TrainCorners' "
                        "configuration with `--observation metric-motion`, the metric observation plus the ring scan "
                        "of 1 s ago read along the current fan rays and the displacement since, or with `--reward "
                        "pbrs-cautious`, the paper's reward with a failure costing 300 instead of 100, or with "
                        "decisions at 2 Hz, `--decision-hz 2 --gamma 0.995 --temp-size 200 --reward pbrs-2hz`: the "
                        "1 Hz runs' 100 s horizon and outcome window, and their reward per second of flight",
                        ["TrainConfined-v0", "TrainCorners-v0", *CROSS_WORLDS], control="corners",
                        rates="raw at the rate each was trained at (1 Hz; the 2 Hz run at 2 Hz, `rl-2hz`)")


def _transfer_cells(cells: list[dict]) -> str:
    """A transfer-table row's cells: successes, then collisions / out of bounds / time-outs."""
    return " | ".join(f"{r['success']} ({_outcomes(r)})" for r in cells)


def _test_cells(r: dict) -> str:
    """A Train-v0 test row's cells after its labels."""
    return f"{_rate(r)} | {_outcomes(r)} | {r['mean_mission_time_s']:.1f} | {_time(r)}"


def _transfer_table() -> list[str]:
    """Every seed of a configuration raw in the dense worlds (``ours_report.sh transfer``): a report made after
    the shipped policy was chosen on the training worlds, never a choice."""
    rows = {(run, s): resultfiles.read_json(p)["results"] for run in LABELS for s in SEEDS
            if resultfiles.exists(p := TEST / f"transfer-{run}-seed{s}.json")}
    if not rows:
        return []
    heads = " | ".join(f"{w}-v0 {RATES[m]}" for w, m in TRANSFER_CELLS)
    out = ["", "**Zero-shot over the training seeds** (a report after the choice, which was made on the training "
           "worlds: every seed of a configuration raw in the dense worlds on the default benchmark's seeds, 100 "
           "episodes a cell, `bash scripts/research/ours_report.sh transfer`; successes, then collisions / out of "
           "bounds / time-outs; paper: 44 / 73 / 65 / 79)", "", f"| training world | seed | {heads} |",
           "|---|---|" + "---|" * len(TRANSFER_CELLS)]

    def cell(results: list[dict], world: str, method: str) -> dict:
        (r,) = [r for r in results if r["world"] == world and r["method"] == method]
        return r

    for (run, s), results in rows.items():
        cells = [cell(results, w, m) for w, m in TRANSFER_CELLS]
        out.append(f"| {LABELS[run]} | {s} | {_transfer_cells(cells)} |")
    ensembles = []  # each ensemble's cells
    for label, _, path, prefix in ENSEMBLES:
        if resultfiles.exists(path):
            doc = resultfiles.read_json(path)
            results = doc["results"]
            if prefix:  # the benchmark's ours-* rows: they must be the shipped ensemble's
                bound_policies = doc["meta"]["plan"].get("bound_policies", {})
                names = [OURS_POLICY, *(old for old, new in POLICY_ALIASES.items() if new == OURS_POLICY)]
                bound = next((bound_policies[n] for n in names if n in bound_policies), None)  # a run before 1.0:
                shipped = Policy.load(OURS_POLICY).digest()  # the policy under its old name
                if bound != shipped:
                    raise ValueError(f"{path}: its {prefix}* rows flew {OURS_POLICY} {bound}, not the shipped one "
                                     f"({shipped}): rerun the benchmark's default run")
            cells = [cell(results, w, prefix + m) for w, m in TRANSFER_CELLS]
            ensembles.append(cells)
            out.append(f"| {LABELS[SHIPPED]}, {label} | - | {_transfer_cells(cells)} |")
    out.append("")
    for run in LABELS:
        seeds = [results for (x, _), results in rows.items() if x == run]
        if len(seeds) > 1:
            parts = [f"{w}-v0 {RATES[m]} {_over_seeds([_pct(cell(r, w, m)) for r in seeds])}"
                     for w, m in TRANSFER_CELLS]
            out.append(f"* {LABELS[run]}: " + "; ".join(parts) + ".")
    if len(ensembles) > 1:
        parts = [f"{w}-v0 {RATES[m]} {_over_seeds([_pct(cells[i]) for cells in ensembles])}"
                 for i, (w, m) in enumerate(TRANSFER_CELLS)]
        out.append(f"* {LABELS[SHIPPED]}, the mean action of three seeds, over the ensembles (each one 'seed'): "
                   + "; ".join(parts) + ".")
    return out


def tables() -> str:
    out = ["**Ablation** (each change added to the previous row; 3e5 MPTD3 steps a run, one training seed per "
           "configuration and three for the dense patches, which then went on to 6e5 steps; tuning seeds "
           "5000-5499 of the training worlds, 500 episodes each, the raw policy at 1 Hz; success with its 95 % "
           "Wilson interval; collisions / out of bounds / time-outs; time: mean over successes)", "",
           "| configuration | training world | observation | action | flying starts | run (steps) | Train-v0 success "
           "| Train-v0 coll. / o.o.b. / t.o. | Train-v0 time s | TrainClustered-v0 success "
           "| TrainClustered-v0 coll. / o.o.b. / t.o. |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    ablation = [("paper", "paper-seed0", "seed 0 (3e5)"), ("stall", "stall-seed0", "seed 0 (3e5)"),
                ("metric", "metric-seed0", "seed 0 (3e5)")]
    ablation += [("ours", f"ours-seed{s}", f"seed {s} (3e5)") for s in range(3)]
    ablation += [("ours10", "ours10-seed0", "seed 0 (3e5 decisions at 10 Hz; tested at 10 Hz)")]
    ablation += [("ours", f"ours-seed{s}-600k", f"seed {s} (6e5)") for s in range(3)]
    out += _table_rows(ablation) + [""]
    out += _seed_summary([f"ours-seed{s}" for s in range(3)], "`TrainClustered` at 3e5 steps")
    out += _edges_table()
    out += _walls_table()
    out += _cross_table()
    out += _corners_table()
    out += _confined_table()
    out += _changes_table()
    out += _four_table()
    out += _bearing_table()
    out += _brake_table()
    out += _ego_table()
    out += _precise_table()
    out += _arrival_table()
    worlds = {run: label + (" (the shipped configuration)" if run == SHIPPED else "") for run, label in LABELS.items()}
    tests = [(run, s, _row(TEST / f"train-test-{run}-seed{s}.json")) for run in TEST_RUNS for s in SEEDS]
    tests = [t for t in tests if t[2] is not None]
    if tests:
        out += ["", "**Train-v0 test of ours** (6e5 steps; the paper's Table I/II test: 1000 episodes, seeds "
                "1000-1999, raw at 1 Hz; target: at least 98.5 % for the shipped policy, no seed below 97 %)", "",
                "| training world | training seed | success | coll. / o.o.b. / t.o. | mean time s "
                "| time, successes s |",
                "|---|---|---|---|---|---|"]
        for run, s, r in tests:
            out.append(f"| {worlds[run]} | {s} | {_test_cells(r)} |")
        ensembles = [(label, r) for label, test, _, _ in ENSEMBLES if (r := _row(TEST / test)) is not None]
        for label, r in ensembles:
            out.append(f"| {LABELS[SHIPPED]}, {label} | - | {_test_cells(r)} |")
        out.append("")
        for run in TEST_RUNS:
            values = [_pct(r) for x, _, r in tests if x == run]
            if values:
                out.append(f"* {worlds[run]}, over the seeds: {_over_seeds(values)}.")
        if len(ensembles) > 1:
            out.append(f"* {LABELS[SHIPPED]}, the mean action of three seeds, over the ensembles: "
                       f"{_over_seeds([_pct(r) for _, r in ensembles])}.")
    out += _transfer_table()
    return "\n".join(out) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--no-readme", action="store_true", help="print and write docs/research/ours-tables.md only")
    args = p.parse_args()
    md = tables()
    (RECORD / "ours-tables.md").write_text(md)
    print(md)
    if not args.no_readme:
        replace_block(RECORD / "ours.md", "ours-tables", md)


if __name__ == "__main__":
    main()
