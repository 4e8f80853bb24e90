"""The method registry (lists, tables, user methods), the filter presets and one seeded episode."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import uavnav_mj.policies.methods as methods
from uavnav_mj.policies.methods import (
    DEFAULT_METHODS,
    INTERVENTION_POLICY,
    LIDAR_PARAMS,
    METHODS,
    OURS_METHODS,
    OURS_POLICY,
    PAPER_METHODS,
    PAPER_PARAMS,
    SAFETY_METHODS,
    GoalFilter,
    method,
    method_names,
    methods_table,
    register_method,
    unregister_method,
)
from uavnav_mj.safety.cbf import CBFParams, SafetyFilter
from uavnav_mj.safety.tracking import TrackerParams
from uavnav_mj.task.filters import FilterInput

METHODS_PAGE = Path(__file__).resolve().parents[1] / "docs" / "filters.md"


def test_methods_registry():
    assert method("rl-1hz").decision_hz == 1.0 and method("lidar-cbf").decision_hz == 10.0
    assert not method("goal-cbf").uses_policy
    for name in METHODS:
        method(name).make_filter()
    with pytest.raises(ValueError, match="method='nope'"):
        method("nope")


def test_method_lists_derive_from_the_registry():
    assert METHODS == ("rl-1hz", "rl-10hz", "clf-qp", "clf-cbf-qp", "clf-cbf-qp-novmax", "lidar-cbf", "goal-cbf",
                       "oracle-cbf", "lidar-cbf-tracked", "goal-cbf-tracked", "lidar-cbf-v1", "path-cbf",
                       "rl-1hz-lidar-cbf", "rl-2hz", "ensemble-rl-1hz", "ensemble-rl-10hz", "ensemble-lidar-cbf",
                       "ensemble-lidar-cbf-tracked", "intervention-lidar-cbf", "intervention-lidar-cbf-tracked",
                       "intervention-lidar-cbf-tracked-r6", "ensemble-lidar-cbf-tracked-r6")
    assert PAPER_METHODS == METHODS[:5] and DEFAULT_METHODS == (*METHODS[:8], *OURS_METHODS)
    assert OURS_METHODS == METHODS[14:17] and all(method(n).policy == OURS_POLICY for n in METHODS[14:18])
    assert all(method(n).policy == INTERVENTION_POLICY for n in METHODS[18:21])
    assert all(method(n).policy is None for n in METHODS[:14])
    assert SAFETY_METHODS == ("lidar-cbf", "goal-cbf", "oracle-cbf", "lidar-cbf-tracked", "goal-cbf-tracked",
                              "path-cbf", "ensemble-lidar-cbf", "ensemble-lidar-cbf-tracked", "intervention-lidar-cbf",
                              "intervention-lidar-cbf-tracked", "intervention-lidar-cbf-tracked-r6",
                              "ensemble-lidar-cbf-tracked-r6")
    for name in METHODS[14:-2]:  # the method, bound to a policy of ours: same rate, same filter (-r6: its own)
        base = method(name.removeprefix("ensemble-").removeprefix("intervention-"))
        assert (method(name).decision_hz, method(name).factory) == (base.decision_hz, base.factory)
        assert "ours" in method(name).tags
        assert method(name).default == (base.default and name.startswith("ensemble-"))  # round 21's: on request
    assert [n for n in METHODS if method(n).uses_policy] == [n for n in METHODS
                                                             if n not in ("goal-cbf", "goal-cbf-tracked", "path-cbf")]
    with pytest.raises(ValueError, match=r"method='lidar' is not one of \('rl-1hz', 'rl-10hz'"):
        method("lidar")


def test_each_method_builds_the_filter_it_names():
    assert all(method(n).make_filter() is None for n in ("rl-1hz", "rl-2hz", "rl-10hz"))
    assert [method(n).decision_hz for n in ("rl-1hz", "rl-2hz", "rl-10hz")] == [1.0, 2.0, 10.0]
    expect = {  # name: (params, source, fallback, escape, shield)
        "clf-qp": (PAPER_PARAMS, "none", "hover", False, False),
        "clf-cbf-qp": (PAPER_PARAMS, "paper", "hover", False, False),
        "clf-cbf-qp-novmax": (dataclasses.replace(PAPER_PARAMS, speed_polygon=False), "paper", "hover", False, False),
        "lidar-cbf": (LIDAR_PARAMS, "clusters", "shield", True, True),
        "oracle-cbf": (LIDAR_PARAMS, "oracle", "shield", True, True),
        "lidar-cbf-v1": (LIDAR_PARAMS, "clusters", "soften", True, False),
        "rl-1hz-lidar-cbf": (LIDAR_PARAMS, "clusters", "shield", True, True),
    }
    assert {n: method(n).filter_hz for n in METHODS if method(n).filter_hz is not None} == {"rl-1hz-lidar-cbf": 10.0}
    assert method("rl-1hz-lidar-cbf").decision_hz == 1.0
    for name, (params, source, fallback, escape, shield) in expect.items():
        f = method(name).make_filter("proxsuite")
        assert isinstance(f, SafetyFilter) and f.solver == "proxsuite", name
        assert (f.params, f.source, f.fallback, f.escape, f.shield is not None) == (params, source, fallback, escape,
                                                                                   shield), name
    goal = method("goal-cbf").make_filter()
    assert isinstance(goal, GoalFilter) and goal.inner.source == "clusters" and goal.inner.shield is not None
    ours = method("lidar-cbf").make_filter()
    assert (ours.lidar_speed_margin, ours.snap_speed) == (methods.LIDAR_SPEED_MARGIN, methods.SNAP_SPEED)
    assert method("lidar-cbf").make_filter() is not ours  # a fresh filter each time


class _Hold:
    def reset(self) -> None:
        pass

    def __call__(self, inp: FilterInput) -> np.ndarray:
        return np.zeros(2)


def test_register_method_adds_a_user_method_without_editing_the_package():
    m = register_method("hold-test", lambda solver: _Hold(), "holds position", uses_policy=False)
    try:
        assert method("hold-test") is m and method_names()[-1] == "hold-test"
        assert "hold-test" not in METHODS and "hold-test" not in DEFAULT_METHODS  # the built-in lists stay
        assert isinstance(m.make_filter(), _Hold) and m.decision_hz == 10.0
        assert "hold-test" in methods_table("markdown", names=("hold-test",))
        with pytest.raises(ValueError, match="'hold-test' is already registered"):
            register_method("hold-test", lambda solver: _Hold(), "again")
        register_method("hold-test", lambda solver: None, "replaced", replace=True)
        assert method("hold-test").summary == "replaced"
    finally:
        unregister_method("hold-test")
    assert "hold-test" not in method_names()
    with pytest.raises(ValueError, match="built in"):
        unregister_method("lidar-cbf")
    for kwargs, needle in (({"name": "has space"}, "without whitespace"), ({"factory": 3}, "not callable"),
                           ({"summary": "two\nlines"}, "one line"), ({"decision_hz": 0}, "decision_hz=0"),
                           ({"policy": "mptd3-pbrs-fixed", "uses_policy": False}, "policy='mptd3-pbrs-fixed'"),
                           ({"policy": ""}, "policy=''"), ({"filter_hz": 15.0}, "filter_hz=15.0"),
                           ({"filter_hz": 5.0}, "whole multiple of decision_hz=10.0")):
        args = {"name": "x-test", "factory": lambda solver: None, "summary": "s", **kwargs}
        with pytest.raises((ValueError, TypeError), match=needle):
            register_method(args.pop("name"), args.pop("factory"), args.pop("summary"), **args)
    assert "x-test" not in method_names()
    bad = register_method("bad-test", lambda solver: 42, "returns no filter")
    try:
        with pytest.raises(TypeError, match="'bad-test': its factory returned int, expected a VelocityFilter"):
            bad.make_filter()
    finally:
        unregister_method("bad-test")


def test_the_module_docstring_and_readme_tables_are_the_registry():
    from uavnav_mj.core.readme import read_block

    rst = methods_table("rst")
    assert rst in methods.__doc__
    for name in METHODS:
        assert f"``{name}``" in rst and f"| `{name}` | {method(name).decision_hz:g} Hz |" in methods_table("markdown")
    assert read_block(METHODS_PAGE, methods.README_MARKER) == methods_table("markdown"), (
        "docs/filters.md's methods table differs from the registry's: regenerate it with "
        "`.venv/bin/python -c 'from uavnav_mj.policies.methods import write_readme_table; write_readme_table()'`")
    with pytest.raises(ValueError, match="fmt='html'"):
        methods_table("html")


def _stuck_input(t: float) -> FilterInput:
    """Hovering 2 m in front of a cylinder, the target 45 m beyond it."""
    return FilterInput(
        time=t, period=0.1, position=np.array([50.0, 50.0]), velocity=np.zeros(2), yaw=0.0, v_des=np.zeros(2),
        ring_ranges=np.full(24, 50.0), ring_angles=np.radians(15.0 * np.arange(24)), r_cap=50.0, v_max=5.0,
        target=np.array([50.0, 95.0]), target_velocity=np.zeros(2), target_speed_max=1.0, arena=(100.0, 100.0),
        r_uav=0.35, oracle_obstacle_xy=np.array([[50.0, 53.0]]), oracle_obstacle_r=np.array([1.0]),
        oracle_obstacle_vel=np.zeros((1, 2)))


def _escape_times(params: CBFParams) -> list[float]:
    filt = SafetyFilter(params, source="oracle", fallback="hover", escape=True)
    times = []
    for k in range(70):
        before = filt.stats.escapes
        filt(_stuck_input(k / 10))
        if filt.stats.escapes > before:
            times.append(k / 10)
    return times


def test_the_deadlock_escape_thresholds_are_cbf_params():
    p = CBFParams()
    assert (p.escape_speed, p.escape_min_distance, p.escape_after, p.escape_speed_fraction, p.escape_duration) == (
        0.3, 3.0, 2.0, 0.5, 2.0)  # the literals they replaced: the benchmark's rows are unchanged
    assert _escape_times(p) == [2.0, 6.0]  # stuck 2 s, escape 2 s, stuck again from 4.0 s for 2 s
    assert _escape_times(dataclasses.replace(p, escape_after=1.0, escape_duration=0.5)) == [1.0, 2.5, 4.0, 5.5]
    assert _escape_times(dataclasses.replace(p, escape_speed=0.0)) == []  # never slow enough
    assert _escape_times(dataclasses.replace(p, escape_min_distance=50.0)) == []  # the target counts as near
    filt = SafetyFilter(dataclasses.replace(p, escape_speed_fraction=0.2), source="oracle", fallback="hover",
                        escape=True)
    for k in range(21):
        filt(_stuck_input(k / 10))
    assert filt.stats.escapes == 1 and np.isclose(np.linalg.norm(filt.escape_velocity), 0.2 * 5.0)
    with pytest.raises(ValueError, match="escape_duration must be a finite number > 0"):
        CBFParams(escape_duration=0.0)


def test_run_episode_accepts_a_bare_velocity_filter():
    """A filter with only reset() and __call__ (the VelocityFilter protocol) runs in the benchmark."""
    from uavnav_mj.policies.methods import run_episode
    from uavnav_mj.task.env import UavNavEnv
    from uavnav_mj.worlds.catalog import WORLDS

    class Brake:
        def reset(self) -> None:
            pass

        def __call__(self, inp):
            return np.zeros(2)

    world = dataclasses.replace(WORLDS["DenseStatic"], mission_time=3.0)
    env = UavNavEnv(world, decision_hz=10.0, velocity_filter=Brake(), track_clearance=True)
    row = run_episode(env, None, 0)
    assert row["outcome"] in ("timeout", "collision") and "qp_solves" not in row


def test_round_6s_tracker_is_kept_beside_round_8s_for_the_comparison():
    from uavnav_mj.safety.params import TRACKER_PARAMS, TRACKER_PARAMS_R6

    new, old = method("intervention-lidar-cbf-tracked"), method("intervention-lidar-cbf-tracked-r6")
    assert new.policy == old.policy and "experimental" in old.tags and not old.default
    assert new.make_filter().tracker.params == TRACKER_PARAMS and TRACKER_PARAMS.consistency == 0.3
    assert old.make_filter().tracker.params == TRACKER_PARAMS_R6 == TrackerParams()  # round 6: every probe off
    ens = method("ensemble-lidar-cbf-tracked-r6")
    assert ens.policy == OURS_POLICY and ens.make_filter().tracker.params == TRACKER_PARAMS_R6
