"""The benchmark's methods (paper Tables III-IV plus ours) and one seeded episode of any of them.

Every method drives the same environment; the filtered ones query the policy at 10 Hz (physically
the same rates as at 1 Hz, see the env's action semantics) and pass its v_des through a filter.

There is one registry of methods (:func:`register_method`, :func:`method`, :func:`method_names`);
``METHODS``, ``DEFAULT_METHODS``, ``PAPER_METHODS`` and ``SAFETY_METHODS`` are derived from it, and
so are the table below and the one on the docs' Safety filters page (:func:`methods_table`). A method of your own::

    from uavnav_mj.policies.methods import register_method
    register_method("my-filter", factory=lambda solver: MyFilter(), summary="my filter on the policy's v_des")

and then ``uavnav_mj.eval.benchmark(filter="my-filter")``. The filter presets of ours and of the
paper's variants (``PAPER_PARAMS``, ``LIDAR_PARAMS``, ``SHIELD_PARAMS``, ``LIDAR_SPEED_MARGIN``,
``SNAP_SPEED``; the tracked filters' ``TRACKED_PARAMS``, ``TRACKED_SHIELD_PARAMS``, ``TRACKER_PARAMS``) are
in ``uavnav_mj.safety.params``, with the reasons for them.

The built-in methods:

"""

from __future__ import annotations

import dataclasses
import math
import textwrap
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from uavnav_mj.core.config import filter_calls
from uavnav_mj.policies.planner import PathPlanner, PlannerParams
from uavnav_mj.safety.cbf import FilterStats, GoalSeeker, SafetyFilter
from uavnav_mj.safety.params import (
    LIDAR_PARAMS,
    LIDAR_SPEED_MARGIN,
    PAPER_PARAMS,
    SHIELD_PARAMS,
    SNAP_SPEED,
    TRACKED_PARAMS,
    TRACKED_SHIELD_PARAMS,
    TRACKER_PARAMS,
    TRACKER_PARAMS_R6,
)
from uavnav_mj.safety.shield import Shield
from uavnav_mj.task.filters import FilterInput, FilterWrapper, VelocityFilter
from uavnav_mj.worlds.catalog import TAGS  # noqa: F401  (re-exported: the tags of methods and worlds)

# ---------------------------------------------------------------------------------- presets
# PAPER_PARAMS, LIDAR_PARAMS, SHIELD_PARAMS, LIDAR_SPEED_MARGIN, SNAP_SPEED: in uavnav_mj.safety.params, with
# the reasons for them; imported above and re-exported here.


def ours(solver: str = "daqp", **changes: Any) -> dict[str, Any]:
    """The keyword arguments of :class:`SafetyFilter` that make our filter (with ``LIDAR_PARAMS``):
    clustered LiDAR circles, the deadlock escape and the shield; ``changes`` override any of them."""
    return {"source": "clusters", "fallback": "shield", "escape": True, "solver": solver,
            "shield": Shield(SHIELD_PARAMS), "lidar_speed_margin": LIDAR_SPEED_MARGIN, "snap_speed": SNAP_SPEED,
            **changes}


class GoalFilter(FilterWrapper):
    """Replaces the policy's v_des by :class:`GoalSeeker`'s before the inner filter sees it."""

    def __init__(self, inner: SafetyFilter) -> None:
        super().__init__(inner)
        self.seek = GoalSeeker()

    def transform(self, inp: FilterInput) -> FilterInput:
        return dataclasses.replace(inp, v_des=self.seek(inp.position, inp.target, inp.v_max))


class PathFilter(FilterWrapper):
    """Replaces the policy's v_des by :class:`~uavnav_mj.policies.planner.PathPlanner`'s (v_max along the shortest
    path around the static cylinders, from ground truth) before the inner filter sees it."""

    def __init__(self, inner: SafetyFilter, params: PlannerParams | None = None) -> None:
        super().__init__(inner)
        self.plan = PathPlanner(params)

    def reset(self) -> None:
        super().reset()
        self.plan.reset()

    @staticmethod
    def static_cylinders(inp: FilterInput) -> tuple[np.ndarray, np.ndarray]:
        """The centres (n, 2) and radii (n,) of the cylinders that do not move, from ground truth."""
        static = ~np.any(inp.oracle_obstacle_vel != 0.0, axis=1)
        return inp.oracle_obstacle_xy[static], inp.oracle_obstacle_r[static]

    @property
    def episode_counts(self) -> dict[str, int]:
        """The inner filter's counts and the planner's since the episode began: cost fields computed
        (``planner_plans``) and waypoints that fell back to the target with no clear segment to it
        (``planner_fallbacks``: there the reference was only ``goal-cbf``)."""
        return {**(super().episode_counts or {}), "planner_plans": self.plan.plans,
                "planner_fallbacks": self.plan.fallbacks}

    def transform(self, inp: FilterInput) -> FilterInput:
        v_des = self.plan(inp.position, inp.target, inp.v_max, *self.static_cylinders(inp), inp.arena)
        return dataclasses.replace(inp, v_des=v_des)


# ---------------------------------------------------------------------------------- registry
FilterFactory = Callable[[str], "VelocityFilter | None"]
"""``factory(solver) -> a fresh velocity filter`` (``None``: the policy alone); ``solver`` is the
QP solver's name (``uavnav_mj.safety.cbf.SOLVERS``), which a filter without a QP ignores."""


@dataclass(frozen=True)
class Method:
    """One benchmark method: a name, a decision rate, whether the policy drives it, and its filter."""

    name: str
    decision_hz: float
    uses_policy: bool
    factory: FilterFactory
    summary: str
    """One line: what the filter does (the module's table)."""
    details: str = ""
    """The Safety filters page's description (one line of Markdown; empty: ``summary``)."""
    default: bool = False
    """In the default benchmark run (``DEFAULT_METHODS``)."""
    paper: bool = False
    """One of the paper's variants (``PAPER_METHODS``)."""
    safety: bool = False
    """Claims safety: every collision gets a hindsight search (``SAFETY_METHODS``, ``uavnav_mj.safety.forensics``)."""
    policy: str | None = None
    """The shipped policy that drives this method whatever policy the run was given (``None``: the
    run's policy, ``--policy``); the ensemble's rows are the paper's methods bound to it."""
    filter_hz: float | None = None
    """The filter's own rate when it runs faster than the decisions (``EnvConfig.filter_hz``: a
    policy at 1 Hz above a filter at 10 Hz); ``None``: once a decision."""
    tags: tuple[str, ...] = ()
    """Which of :data:`TAGS` it carries: ``benchmark`` (in the default run), ``paper`` (one of the
    paper's variants), ``ours`` (this project's filters and policies), ``experimental`` (kept
    registered so that committed results can be reproduced; out of the default listings)."""

    def make_filter(self, solver: str = "daqp") -> VelocityFilter | None:
        """A fresh filter of this method (``None`` for the policy alone)."""
        filt = self.factory(solver)
        if filt is not None and not isinstance(filt, VelocityFilter):
            raise TypeError(f"method {self.name!r}: its factory returned {type(filt).__name__}, expected a "
                            "VelocityFilter (reset() and __call__(FilterInput)) or None")
        return filt


_REGISTRY: dict[str, Method] = {}

METHOD_ALIASES = {"ours-rl-1hz": "ensemble-rl-1hz", "ours-rl-10hz": "ensemble-rl-10hz",
                  "ours-lidar-cbf": "ensemble-lidar-cbf"}
"""Names before 1.0 -> names now: committed results and commands that name the old ones still run."""


def register_method(name: str, factory: FilterFactory, summary: str, *, decision_hz: float = 10.0,
                    uses_policy: bool = True, details: str = "", default: bool = False, paper: bool = False,
                    safety: bool = False, policy: str | None = None, filter_hz: float | None = None,
                    tags: tuple[str, ...] = (), replace: bool = False) -> Method:
    """Add a method to the registry (``replace``: overwrite one of that name) and return it.

    ``factory(solver)`` builds a fresh filter (or returns ``None``: the policy alone). To run in
    ``uavnav_mj.eval``'s worker processes (``workers > 1``) the factory must be picklable (a
    module-level function, not a lambda) and the registration must happen on import of a module
    the workers import; with one worker anything goes. ``policy``: a shipped policy's name that
    drives this method whatever the run's policy (``None``: the run's). ``filter_hz``: the filter's
    rate, a whole multiple of ``decision_hz`` (``None``: once a decision). ``tags``: any of
    :data:`TAGS` (``benchmark`` and ``paper`` are added for ``default`` and ``paper``)."""
    if not isinstance(name, str) or not name or name != name.strip() or any(c.isspace() for c in name):
        raise ValueError(f"method name {name!r}: expected a non-empty string without whitespace")
    if name in METHOD_ALIASES:
        raise ValueError(f"method name {name!r} is the old name of {METHOD_ALIASES[name]!r}; choose another")
    if name in _REGISTRY and not replace:
        raise ValueError(f"method {name!r} is already registered (pass replace=True to overwrite it)")
    if not callable(factory):
        raise TypeError(f"method {name!r}: factory={factory!r} is not callable; expected factory(solver) -> filter")
    for field, text in (("summary", summary), ("details", details)):
        if not isinstance(text, str) or "\n" in text or (field == "summary" and not text.strip()):
            raise ValueError(f"method {name!r}: {field}={text!r} must be one line of text"
                             + (" (non-empty)" if field == "summary" else ""))
    if isinstance(decision_hz, bool) or not isinstance(decision_hz, (int, float)) or not (
            math.isfinite(decision_hz) and decision_hz > 0):
        raise ValueError(f"method {name!r}: decision_hz={decision_hz!r} must be a finite number > 0")
    if policy is not None and (not isinstance(policy, str) or not policy or not uses_policy):
        raise ValueError(f"method {name!r}: policy={policy!r} must be a shipped policy's name, for a method "
                         "that uses the policy")
    if filter_hz is not None:
        try:
            filter_calls(filter_hz, decision_hz)
        except ValueError as exc:
            raise ValueError(f"method {name!r}: {exc}") from None
        filter_hz = float(filter_hz)
    if isinstance(tags, str) or not all(tag in TAGS for tag in tags):
        raise ValueError(f"method {name!r}: tags={tags!r} must be a tuple of {TAGS}")
    tags = tuple(tag for tag in TAGS if tag in tags or (tag == "benchmark" and default) or (tag == "paper" and paper))
    if "experimental" in tags and (default or paper):
        raise ValueError(f"method {name!r}: an experimental method is neither in the default run nor the paper's")
    m = Method(name, float(decision_hz), bool(uses_policy), factory, summary, details, bool(default), bool(paper),
               bool(safety), policy, filter_hz, tags)
    _REGISTRY[name] = m
    return m


def unregister_method(name: str) -> None:
    """Remove a method added by :func:`register_method` (the built-in ones stay)."""
    if name in METHODS:
        raise ValueError(f"method {name!r} is built in and cannot be removed")
    if name not in _REGISTRY:
        raise ValueError(f"method {name!r} is not registered (registered: {method_names()})")
    del _REGISTRY[name]


def method_names(tag: str | None = None) -> tuple[str, ...]:
    """Every registered method, built-in ones first, in registration order; with ``tag``, those that
    carry it (:data:`TAGS`)."""
    if tag is not None and tag not in TAGS:
        raise ValueError(f"tag {tag!r} is not one of {TAGS}")
    return tuple(n for n, m in _REGISTRY.items() if tag is None or tag in m.tags)


def method(name: str) -> Method:
    """The registered method ``name`` (or the one an old name in :data:`METHOD_ALIASES` means);
    ``ValueError`` naming it and the choices otherwise."""
    try:
        return _REGISTRY[METHOD_ALIASES.get(name, name)]
    except (KeyError, TypeError):
        raise ValueError(f"method={name!r} is not one of {method_names()}") from None


def _policy_alone(solver: str) -> None:
    return None


def _clf_qp(solver: str) -> SafetyFilter:
    return SafetyFilter(PAPER_PARAMS, source="none", fallback="hover", solver=solver)


def _clf_cbf_qp(solver: str) -> SafetyFilter:
    return SafetyFilter(PAPER_PARAMS, source="paper", fallback="hover", solver=solver)


def _clf_cbf_qp_novmax(solver: str) -> SafetyFilter:
    return SafetyFilter(dataclasses.replace(PAPER_PARAMS, speed_polygon=False), source="paper", fallback="hover",
                        solver=solver)


def _lidar_cbf(solver: str) -> SafetyFilter:
    return SafetyFilter(LIDAR_PARAMS, **ours(solver))


def _goal_cbf(solver: str) -> GoalFilter:
    return GoalFilter(SafetyFilter(LIDAR_PARAMS, **ours(solver)))


def path_cbf_filter(solver: str = "daqp", params: PlannerParams | None = None) -> PathFilter:
    """A fresh filter of the method ``path-cbf``; ``params``: the planner's (``None``: its defaults)."""
    return PathFilter(SafetyFilter(LIDAR_PARAMS, **ours(solver)), params)


def _oracle_cbf(solver: str) -> SafetyFilter:
    return SafetyFilter(LIDAR_PARAMS, **ours(solver, source="oracle"))


def _lidar_cbf_tracked(solver: str, tracker=TRACKER_PARAMS) -> SafetyFilter:
    return SafetyFilter(TRACKED_PARAMS, **ours(solver, tracker=tracker, shield=Shield(TRACKED_SHIELD_PARAMS)))


def _lidar_cbf_tracked_r6(solver: str) -> SafetyFilter:  # round 6's tracker, for acceptance round 7's comparison
    return _lidar_cbf_tracked(solver, TRACKER_PARAMS_R6)


def _goal_cbf_tracked(solver: str) -> GoalFilter:
    return GoalFilter(_lidar_cbf_tracked(solver))


def _lidar_cbf_v1(solver: str) -> SafetyFilter:  # the design before the shield, for the comparison of mission times
    return SafetyFilter(LIDAR_PARAMS, source="clusters", fallback="soften", escape=True, solver=solver)


register_method(
    "rl-1hz", _policy_alone, "none (the policy alone, as trained)", decision_hz=1.0, default=True, paper=True,
    details="the policy alone, queried at 1 Hz, as trained")
register_method(
    "rl-10hz", _policy_alone, "none", default=True, paper=True,
    details="the policy alone, queried at 10 Hz (the same physical rates, see the env's action semantics)")
register_method(
    "clf-qp", _clf_qp, "CLF + boundary CBFs + speed polygon, no obstacle CBF", default=True, paper=True)
register_method(
    "clf-cbf-qp", _clf_cbf_qp, "the paper's filter as written (one circle; hover fallback)", default=True,
    paper=True,
    details="**the paper's filter exactly as written**: one circle around every ring return closer than 6 m "
            "(centre = mean, R = max distance + 0.5 m), c_dot and R_dot by finite differences zeroed when the set of "
            "active rays changes and clipped to 2 m/s; an infeasible QP falls back to hover (v* = 0)")
register_method(
    "clf-cbf-qp-novmax", _clf_cbf_qp_novmax, "the same without the speed polygon", default=True, paper=True)
register_method(
    "lidar-cbf", _lidar_cbf,
    "ours: fitted circle per cluster, velocities, deadlock escape (``LIDAR_PARAMS``); every command through the "
    "model-predictive shield (``uavnav_mj.safety.shield``), which also answers infeasible QPs",
    default=True, safety=True, tags=("ours",),
    details="**ours**: the QP of `lidar-cbf-v1` below on tracked LiDAR circles, and every command it gives (or its "
            "fallback gives) checked by the **model-predictive shield** (below) on the identified vehicle model; an "
            "infeasible QP is answered by the shield, from the command being flown; commands under 0.3 m/s fly as "
            "hover")
register_method(
    "goal-cbf", _goal_cbf, "no learning: v_des straight at the target at v_max, through ``lidar-cbf``",
    uses_policy=False, default=True, safety=True, tags=("ours",),
    details="no learning: v_des straight at the target at v_max, through `lidar-cbf`")
register_method(
    "oracle-cbf", _oracle_cbf, "``lidar-cbf``'s QP and shield on ground-truth circles and speeds", default=True,
    safety=True, tags=("ours",),
    details="`lidar-cbf` (QP and shield) on ground-truth circles and speeds: the upper bound for any LiDAR filter")
register_method(
    "lidar-cbf-tracked", _lidar_cbf_tracked,
    "``lidar-cbf`` on tracked circles: a Kalman track per obstacle, the shield's sets from its confidence bounds",
    safety=True, tags=("ours",),
    details="`lidar-cbf` with the obstacle tracker of `uavnav_mj.safety.tracking` (issue 34): circles fitted at a "
            "noise-aware tolerance, each with its least-squares covariance, tracked by a constant-velocity Kalman "
            "filter that re-learns the velocity after a reflection; the shield's sets grow at each track's speed "
            "plus two sigmas (widened by sqrt(NIS / 2) where the running mean of its innovations' NIS exceeds the "
            "model's 2), never below the speed it showed in the last 3 s (a new track at 3 m/s), unclipped; a "
            "point or chord of a fitted track is flown around as the track's cylinder; a late scan is placed by its "
            "stamp; tracks unseen for up to 0.5 s coast; the QP's obstacle gain k_cbf = 2 (`TRACKED_PARAMS`); the "
            "shield looks 1.5 s ahead, not 2 (`TRACKED_SHIELD_PARAMS`)")
register_method(
    "goal-cbf-tracked", _goal_cbf_tracked, "no learning: v_des straight at the target at v_max, through "
    "``lidar-cbf-tracked``", uses_policy=False, safety=True, tags=("ours",),
    details="no learning: v_des straight at the target at v_max, through `lidar-cbf-tracked`")
register_method(
    "lidar-cbf-v1", _lidar_cbf_v1, "``lidar-cbf`` before the shield: the QP with the softened fallback",
    tags=("experimental",),
    details="the design before the shield, kept for comparisons (not in the default run): the returns split into "
            "clusters of adjacent, close points; a circle fitted to each (Kasa least squares, exact on noise-free"
            " hits; split where the fit is poor; the chord's circle for two points, a point for one); cluster "
            "velocities from the matched centres of the previous step; d_safe = 0.8 m; k_cbf = 0.4 /s (k tau < "
            "1/4 for the quadrotor's velocity lag); a soft CLF (lambda = 10, k_clf = 2.5); an infeasible QP "
            "re-solved with one slack on all obstacle rows at a penalty of 1e6 (the least violation); a deadlock "
            "escape (slow for 2 s: 2 s of tangential velocity around the nearest circle, toward the target's "
            "side)")

register_method(
    "path-cbf", path_cbf_filter, "a reference, no learning: v_des at v_max along the ground-truth shortest path around "
    "the static cylinders, through ``lidar-cbf``", uses_policy=False, safety=True,
    tags=("experimental",),
    details="a reference, not a method a UAV could fly (not in the default run): v_des at v_max along the shortest "
            "path around the static cylinders, known from ground truth (`uavnav_mj.policies.planner`), "
            "through `lidar-cbf`; "
            "its time against `goal-cbf`'s is what a better path is worth to the filter")
register_method(
    "rl-1hz-lidar-cbf", _lidar_cbf, "the policy at 1 Hz above ``lidar-cbf`` at 10 Hz", decision_hz=1.0,
    filter_hz=10.0,
    tags=("experimental",),
    details="the policy queried at 1 Hz, as trained, its v_des held for the second and filtered by `lidar-cbf` at "
            "10 Hz (not in the default run: the deployment of a policy trained with the filter in the loop; the "
            "hindsight search of `uavnav_mj.safety.forensics` replays one command a decision, so it is not run here)")
register_method(
    "rl-2hz", _policy_alone, "none", decision_hz=2.0,
    tags=("experimental",),
    details="the policy alone, queried at 2 Hz (not in the default run: the rate of a 2 Hz training ablation, "
            "tested at its own rate)")

# The ensemble (issue 12, shipped as ours-zeroshot before 1.0): the policy of our own design, raw at 1 and
# 10 Hz and through lidar-cbf, on the same seeds as the paper's policy in the default run.
OURS_POLICY = "mptd3-corners-ensemble"
"""The shipped policy of our own design (``assets/policies/mptd3-corners-ensemble``, ``ours-zeroshot``
before 1.0): the mean action of three MPTD3 runs trained in 1000 x 1000 m worlds only
(``TrainCorners``), so its dense-world rows are zero-shot."""
for _base in ("rl-1hz", "rl-10hz", "lidar-cbf", "lidar-cbf-tracked"):
    _m = _REGISTRY[_base]
    register_method(
        f"ensemble-{_base}", _m.factory, f"``{_base}`` driven by ``{OURS_POLICY}`` (whatever ``--policy`` says)",
        decision_hz=_m.decision_hz, default=_m.default, safety=_m.safety, policy=OURS_POLICY,
        tags=("ours", *(t for t in _m.tags if t not in ("benchmark", "paper", "ours"))),
        details=f"`{_base}` driven by our own policy `{OURS_POLICY}` (the mean action of three runs: ego "
                "observation, speed action, flying starts; 6e5 steps in `TrainCorners`, no dense world), whatever "
                "`--policy` says")

# Round 21's policy (issue 34, item 5): the shipped configuration trained through lidar-cbf at 10 Hz with a
# penalty on the filter's intervention, adopted on tuning seeds; not a default row until an acceptance round says so.
INTERVENTION_POLICY = "mptd3-corners-intervention"
"""Round 21's policy (``assets/policies/mptd3-corners-intervention``): the mean action of three MPTD3 runs of
:data:`OURS_POLICY`'s configuration trained with ``lidar-cbf`` in the loop at 10 Hz and the reward
``pbrs-intervention`` (the paper's, less 0.5 x the filter's mean intervention over v_max), in ``TrainCorners``
only, so its dense-world rows are zero-shot too."""
for _base in ("lidar-cbf", "lidar-cbf-tracked"):
    _m = _REGISTRY[_base]
    register_method(
        f"intervention-{_base}", _m.factory,
        f"``{_base}`` driven by ``{INTERVENTION_POLICY}`` (whatever ``--policy`` says)",
        decision_hz=_m.decision_hz, safety=_m.safety, policy=INTERVENTION_POLICY, tags=("ours",),
        details=f"`{_base}` driven by `{INTERVENTION_POLICY}` (round 21: `{OURS_POLICY}`'s configuration trained "
                "through `lidar-cbf` at 10 Hz, its intervention paid in the reward; three runs, no dense world), "
                "whatever `--policy` says (not in the default run)")

for _name, _policy in (("intervention-lidar-cbf-tracked", INTERVENTION_POLICY),
                       ("ensemble-lidar-cbf-tracked", OURS_POLICY)):
    register_method(
        f"{_name}-r6", _lidar_cbf_tracked_r6, f"``{_name}`` with round 6's tracker (``TRACKER_PARAMS_R6``)",
        safety=True, policy=_policy, tags=("experimental",),
        details=f"`{_name}` as acceptance round 6 ran it, its tracker's speed bound not widened by the innovations "
                "(`TRACKER_PARAMS_R6`): kept for acceptance round 7's paired comparison (not in the default run)")

METHODS: tuple[str, ...] = method_names()
"""The built-in methods, in table order (:func:`method_names` adds any registered later)."""
PAPER_METHODS: tuple[str, ...] = tuple(n for n in METHODS if _REGISTRY[n].paper)
DEFAULT_METHODS: tuple[str, ...] = tuple(n for n in METHODS if _REGISTRY[n].default)
"""The benchmark's default rows (``lidar-cbf-v1`` is run on request, for comparisons), the ensemble's included."""
OURS_METHODS: tuple[str, ...] = tuple(n for n in METHODS if _REGISTRY[n].policy == OURS_POLICY and _REGISTRY[n].default)
"""The default rows of the ensemble: the policy-driven methods bound to :data:`OURS_POLICY`."""
SAFETY_METHODS: tuple[str, ...] = tuple(n for n in METHODS if _REGISTRY[n].safety)
"""The methods that claim safety: each of their collisions gets a hindsight search (``uavnav_mj.safety.forensics``)."""


# ---------------------------------------------------------------------------------- tables
def methods_table(fmt: str = "rst", names: tuple[str, ...] | None = None) -> str:
    """The table of ``names`` (default: the built-in ``METHODS``): ``"rst"`` (this module's
    docstring: name, decision rate, the one-line summary) or ``"markdown"`` (the docs page's: name,
    decision rate, whether the policy drives it, the description). Ends with a newline."""
    ms = [method(n) for n in (METHODS if names is None else names)]
    if fmt == "markdown":
        lines = ["| method | decisions | policy | what it is |", "|---|---|---|---|"]
        for m in ms:
            driver = f"`{m.policy}`" if m.policy else "yes" if m.uses_policy else "no"
            lines.append(f"| `{m.name}` | {m.decision_hz:g} Hz | {driver} | {m.details or _markdown(m.summary)} |")
        return "\n".join(lines) + "\n"
    if fmt != "rst":
        raise ValueError(f"fmt={fmt!r} is not one of ('rst', 'markdown')")
    w_name = max(len("method"), *(len(m.name) + 4 for m in ms))
    w_rate, w_text = len("decisions"), 60
    rule = f"{'=' * w_name}  {'=' * w_rate}  {'=' * w_text}"
    lines = [rule, f"{'method':<{w_name}}  {'decisions':<{w_rate}}  velocity filter", rule]
    for m in ms:
        text = textwrap.wrap(m.summary, w_text, break_long_words=False, break_on_hyphens=False)
        lines.append(f"{'``' + m.name + '``':<{w_name}}  {f'{m.decision_hz:g} Hz':<{w_rate}}  {text[0]}".rstrip())
        lines += [f"{'':<{w_name}}  {'':<{w_rate}}  {t}" for t in text[1:]]
    lines.append(rule)
    return "\n".join(lines) + "\n"


def _markdown(rst: str) -> str:
    return rst.replace("``", "`")


README_MARKER = "methods"
"""The block of ``docs/filters.md`` that holds :func:`methods_table` in Markdown (``uavnav_mj.core.readme``)."""


def write_readme_table(path: str = "docs/filters.md") -> None:
    """Rewrite the methods block of ``docs/filters.md`` from the registry (``tests/test_methods.py`` checks it)."""
    from uavnav_mj.core.readme import replace_block

    replace_block(path, README_MARKER, methods_table("markdown"))


__doc__ = (__doc__ or "") + methods_table("rst")


# ---------------------------------------------------------------------------------- episodes
def run_episode(env, policy, seed: int, frame_hook=None, explain: bool = False) -> dict[str, Any]:
    """One seeded episode of ``env`` (a ``UavNavEnv`` built for a method) driven by ``policy``
    (``None``: zero actions, for methods whose filter ignores v_des). ``frame_hook(env, info)``
    is called after reset and after every decision (video). A collision row gets a
    ``collision_report`` (what was hit, the filter's last 2 s) and, with ``explain``, the hindsight
    search for an escape on the real physics. Returns the result row.

    Of ``env.velocity_filter`` (whatever object it is) only ``stats`` and ``episode_counts`` are
    read, and both are optional: see ``uavnav_mj.task.filters`` for what a filter must and may provide."""
    obs, info = env.reset(seed=seed)
    start_distance = float(np.linalg.norm(info["position"][:2] - info["target"]))
    if frame_hook is not None:
        frame_hook(env, info)
    done = False
    zero = np.zeros(2)
    v_stars, headings = [], []
    while not done:
        action = policy(obs) if policy is not None else zero
        obs, _, terminated, truncated, info = env.step(action)
        v_stars.append(info["v_star"])
        headings.append(env.heading_command)
        done = terminated or truncated
        if frame_hook is not None:
            frame_hook(env, info)
    row: dict[str, Any] = {
        "seed": seed, "outcome": info["outcome"], "crash": bool(info["crash"]),
        "mission_time": float(info["mission_time"]), "decisions": int(info["decisions"]),
        "start_distance": start_distance,
        "min_clearance": float(info.get("min_clearance", math.nan)),
    }
    filt = env.velocity_filter
    st = getattr(filt, "stats", None)  # any VelocityFilter may run; ours keep FilterStats
    if info["outcome"] == "collision":
        from uavnav_mj.safety import forensics

        events = getattr(st, "events", None)
        report = forensics.collision_record(env, events if isinstance(events, list) else [])
        report["hindsight"] = (forensics.hindsight(env.config.world, seed, np.array(v_stars), len(v_stars),
                                                   env.config.decision_hz, heading_log=np.array(headings))
                               if explain else None)
        row["collision_report"] = report
    counts = getattr(filt, "episode_counts", None)
    if isinstance(counts, dict):
        row.update({str(k): int(v) for k, v in counts.items()})
    if isinstance(st, FilterStats):
        times = np.asarray(st.solve_times)
        row.update({
            "qp_solves": st.solves, "qp_infeasible": st.infeasible, "fallback_hover": st.fallback_hover,
            "fallback_soften": st.fallback_soften, "fallback_shield": st.fallback_shield,
            "constraints_formed": st.constraints_formed,
            "formed_inside": st.formed_inside, "steps_inside": st.steps_inside, "escapes": st.escapes,
            "shield_overrides": st.shield_overrides, "shield_unsafe": st.shield_unsafe,
            "intervention_mean": float(np.mean(st.interventions)) if st.interventions else 0.0,
            "qp_times_us": (times * 1e6).round(2).tolist(),
            "filter_times_us": (np.asarray(st.call_times) * 1e6).round(1).tolist(),
        })
    return row
