"""The ground-truth path reference (uavnav_mj.policies.planner, the method path-cbf): its geometry against analytic
answers, and its episodes reproduced."""

import math

import numpy as np
import pytest
from helpers import strip_timings

from uavnav_mj.policies.planner import PathPlanner, PlannerParams, segment_clear
from uavnav_mj.safety.cbf import GoalSeeker

ARENA = (100.0, 100.0)


def test_segment_clear_against_the_distance_to_a_disc():
    a = np.array([0.0, 0.0])
    centres, radii = np.array([[5.0, 1.0]]), np.array([1.2])
    ends = np.array([[10.0, 0.0], [10.0, -1.0], [4.0, 4.0], [6.0, 1.5]])
    # the segments' distances to (5, 1): 1.0, 15 / sqrt(101) = 1.49, 4 / sqrt(2) = 2.83, 1.5 / sqrt(38.25) = 0.24
    expected = [False, True, True, False]
    np.testing.assert_array_equal(segment_clear(a, ends, centres, radii), expected)
    # a disc that holds the start shrinks to the circle through it: out of it or along it is clear, further in not
    inside = np.array([5.0, 1.5])
    np.testing.assert_array_equal(segment_clear(inside, np.array([[5.0, 5.0], [9.0, 1.5], [10.0, 0.0], [5.0, -3.0]]),
                                                centres, radii), [True, True, False, False])
    # none at all: every segment is clear
    assert segment_clear(a, ends, np.zeros((0, 2)), np.zeros(0)).all()


def test_with_nothing_in_the_way_it_is_the_goal_seeker():
    plan = PathPlanner()
    for pos, target in [((10.0, 10.0), (90.0, 80.0)), ((50.0, 5.0), (50.0, 95.0))]:
        pos, target = np.array(pos), np.array(target)
        v = plan(pos, target, 5.0, np.array([[80.0, 20.0]]), np.array([2.0]), ARENA)
        np.testing.assert_array_equal(v, GoalSeeker()(pos, target, 5.0))
    assert plan.plans == 0  # a clear segment needs no field


def test_cost_to_go_is_the_distance_within_the_grid_bound():
    plan = PathPlanner(PlannerParams(margin=0.0))
    cost = plan.cost_to_go(np.array([50.0, 50.0]), ARENA, np.zeros((0, 2)), np.zeros(0))
    res = 0.5
    x = (np.arange(200) + 0.5) * res
    d = np.hypot(x[:, None] - 50.25, x[None, :] - 50.25)  # from the target cell's centre
    # an 8-connected grid is exact along its axes and diagonals and at most 1.0824x longer between them
    assert np.all(cost >= d - 1e-9) and np.all(cost <= d * 1.0824 + 1e-9)
    assert cost[100, 180] == pytest.approx(d[100, 180])


def test_a_cylinder_between_start_and_target_is_passed_at_its_tangent():
    # start and target 60 m apart, a cylinder of radius 4 m (5 m with the margin) halfway: the shortest path
    # leaves the start along a tangent of the inflated disc, asin(5 / 30) = 9.6 degrees off the line
    centre, r, margin = np.array([50.0, 50.0]), 4.0, 1.0
    start, target = np.array([20.0, 50.0]), np.array([80.0, 50.0])
    plan = PathPlanner(PlannerParams(margin=margin, lookahead=40.0))
    v = plan(start, target, 5.0, centre[None], np.array([r]), ARENA)
    assert np.hypot(*v) == pytest.approx(5.0)
    off = math.degrees(abs(math.atan2(v[1], v[0])))
    assert off == pytest.approx(math.degrees(math.asin((r + margin) / 30.0)), abs=2.0)
    assert plan.plans == 1
    # the command's segment (to the waypoint) misses the inflated disc
    wp = plan.waypoint(start, target, centre[None], np.array([r]), ARENA)
    assert segment_clear(start, wp[None], centre[None], np.array([r + margin]))[0]
    # a target that moves less than replan_distance reuses the field; more, and it is computed again
    plan(start, target + [0.0, 0.5], 5.0, centre[None], np.array([r]), ARENA)
    assert plan.plans == 1
    plan(start, target + [0.0, 2.0], 5.0, centre[None], np.array([r]), ARENA)
    assert plan.plans == 2


def test_a_wall_of_cylinders_is_gone_round_through_its_gap():
    # a row of cylinders across x = 50 with one gap at y = 80: the path from (30, 40) to (70, 40) heads
    # for the gap (up and right), where the goal seeker heads into the row
    ys = [y for y in np.arange(2.0, 99.0, 4.0) if abs(y - 80.0) > 4.0]
    centres = np.array([[50.0, y] for y in ys])
    radii = np.full(len(ys), 1.9)
    plan = PathPlanner(PlannerParams(margin=0.5, lookahead=60.0))
    v = plan(np.array([30.0, 40.0]), np.array([70.0, 40.0]), 5.0, centres, radii, ARENA)
    assert v[1] > 0 and math.degrees(math.atan2(v[1], v[0])) == pytest.approx(
        math.degrees(math.atan2(40.0, 20.0)), abs=5.0)


def test_bad_parameters_are_refused_by_name():
    with pytest.raises(ValueError, match="margin=-1"):
        PlannerParams(margin=-1)
    with pytest.raises(ValueError, match="resolution=0"):
        PlannerParams(resolution=0)
    with pytest.raises(ValueError, match="max_cells=2"):
        PlannerParams(max_cells=2)


def test_path_cbf_episodes_reproduce_bit_for_bit():
    from uavnav_mj.eval import make_env
    from uavnav_mj.policies.methods import method, run_episode
    from uavnav_mj.policies.policy import Policy

    policy = Policy.load("ours-zeroshot")
    rows = strip_timings([run_episode(make_env("DenseStatic", method("path-cbf"), policy), policy, 5003)
                          for _ in range(2)])
    assert rows[0]["outcome"] == "success"
    assert rows[0] == rows[1]


def test_a_path_cbf_row_counts_the_planners_plans_and_fallbacks():
    """The row carries the planner's counts (``PathFilter.episode_counts``), equal to the planner's
    own after the episode, beside the inner filter's QP counters; a method without such counts
    adds no such key."""
    from uavnav_mj.eval import make_env
    from uavnav_mj.policies.methods import method, run_episode

    env = make_env("DenseStatic", method("path-cbf"))
    row = run_episode(env, None, 5003)  # as eval flies a method that uses no policy
    plan = env.unwrapped.velocity_filter.plan
    assert row["planner_plans"] == plan.plans >= 1
    assert row["planner_fallbacks"] == plan.fallbacks
    assert row["qp_solves"] >= row["decisions"]
    goal = run_episode(make_env("DenseStatic", method("goal-cbf")), None, 5003)
    assert not any(k.startswith("planner_") for k in goal)


def test_path_length_flies_the_benchmarks_episodes(tmp_path):
    """``path_length.py --flown`` flies path-cbf as ``eval`` does (no policy: zero actions), so its
    rows are the benchmark's. Flown with a policy instead, the episode differs: where v* is zero the
    environment keeps the action's heading, and the heading turns the LiDAR fan."""
    import json

    from uavnav_mj.eval import main as eval_main
    from uavnav_mj.eval import make_env
    from uavnav_mj.policies.methods import method, run_episode
    from uavnav_mj.policies.policy import Policy

    out = tmp_path / "one.json"
    eval_main(["--world", "DenseDynamic", "--method", "path-cbf", "--episodes", "1", "--seed", "1019",
               "--no-progress", "--json", str(out)])
    (stored,) = json.loads(out.read_text())["episodes"]
    flown = run_episode(make_env("DenseDynamic", method("path-cbf")), None, 1019)
    assert (flown["decisions"], flown["mission_time"], flown["planner_fallbacks"]) == (
        stored["decisions"], stored["mission_time"], stored["planner_fallbacks"])
    policy = Policy.load("ours-zeroshot")
    driven = run_episode(make_env("DenseDynamic", method("path-cbf"), policy), policy, 1019)
    assert driven["decisions"] != flown["decisions"]


def test_the_field_does_not_leak_through_a_thin_wall():
    # a wall of cylinders across x = 50 with no gap, inflated so that neighbours overlap by only 0.1 m
    # (seams 1-2 cells thick): no cost may pass from the target's side to the other
    ys = np.arange(1.0, 100.0, 3.8)
    centres = np.array([[50.0, y] for y in ys])
    plan = PathPlanner(PlannerParams(margin=0.05, resolution=0.5))
    cost = plan.cost_to_go(np.array([70.0, 50.0]), ARENA, centres, np.full(len(ys), 1.9))
    assert np.isfinite(cost[150, 100]) and np.all(np.isinf(cost[:90]))


def test_from_inside_a_margin_it_never_heads_through_the_cylinder():
    # the UAV 4 m from a cylinder of radius 1 (inside its 3 m margin), the target straight beyond it
    plan = PathPlanner(PlannerParams(margin=3.0))
    pos, centre, target = np.array([46.0, 50.0]), np.array([[50.0, 50.0]]), np.array([60.0, 50.0])
    wp = plan.waypoint(pos, target, centre, np.array([1.0]), ARENA)
    assert segment_clear(pos, wp[None], centre, np.array([1.0]))[0]  # the segment misses the cylinder itself
    assert abs(wp[1] - 50.0) > 1.0 and plan.fallbacks == 0


def test_a_target_inside_a_margin_or_near_a_wall_is_reached_by_the_field():
    plan = PathPlanner(PlannerParams(margin=3.0))
    centre, r = np.array([[50.0, 50.0]]), np.array([1.0])
    for target in (np.array([52.5, 50.0]), np.array([99.0, 50.0])):  # 1.5 m from the cylinder; 1 m from a wall
        cost = plan.cost_to_go(target, ARENA, centre, r)
        assert np.isfinite(cost[20, 100]) and np.isfinite(cost).sum() > 30_000
        pos = np.array([10.0, 50.0])
        wp = plan.waypoint(pos, target, centre, r, ARENA)
        assert plan.fallbacks == 0 and segment_clear(pos, wp[None], centre, r)[0]
