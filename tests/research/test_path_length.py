"""scripts/research/path_length.py: the route that path-cbf's planner lays around the static cylinders, against
the analytic geodesic."""

import math

import numpy as np
import pytest
from helpers import load_script

from uavnav_mj.policies.planner import PathPlanner, PlannerParams

path_length = load_script("research/path_length")
ARENA = (100.0, 100.0)


def test_the_route_round_one_cylinder_is_the_tangent_arc_tangent_geodesic():
    plan = PathPlanner(PlannerParams(margin=1.0, lookahead=40.0))
    start, target, centre, r = np.array([20.0, 50.0]), np.array([80.0, 50.0]), np.array([[50.0, 50.0]]), 4.0
    big, dist = r + 1.0, 30.0
    geodesic = 2 * math.sqrt(dist**2 - big**2) + big * (math.pi - 2 * math.acos(big / dist))  # 60.84 m
    got = path_length.route(plan, start, target, centre, np.array([r]), ARENA)
    assert geodesic - 0.5 - 1e-6 <= got <= geodesic * 1.01  # within the 0.5 m reach and 1 % of it
    # nothing in the way: the straight line
    assert path_length.route(plan, start, target, np.zeros((0, 2)), np.zeros(0), ARENA) == pytest.approx(59.5, abs=1.0)
