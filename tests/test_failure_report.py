"""The failure report's reading of an exit: which wall, seen from the start."""


import numpy as np
from helpers import load_script

failure_report = load_script("failure_report")


def test_exit_side_tells_the_start_wall_the_far_wall_and_the_sides():
    start = np.array([40.0, 5.0])  # a dense world's start, 5 m from the south wall
    side = failure_report.exit_side
    assert side(start, np.array([30.0, -0.2]), 100.0, 100.0) == "start"
    assert side(start, np.array([60.0, 100.3]), 100.0, 100.0) == "far"
    assert side(start, np.array([-0.1, 50.0]), 100.0, 100.0) == "side"
    assert side(start, np.array([100.2, 20.0]), 100.0, 100.0) == "side"
    # beyond a corner's wall the wall crossed counts, and a start by the east wall has north and south as sides
    assert side(np.array([95.0, 50.0]), np.array([101.0, 99.5]), 100.0, 100.0) == "start"
    assert side(np.array([95.0, 50.0]), np.array([50.0, -1.0]), 100.0, 100.0) == "side"


def test_an_episode_row_has_the_closest_approach_to_the_target():
    # the shipped policy in DenseStatic-v0, seed 1000: its row's closest approach is the smallest
    # distance to the target over the sensings, no more than the start's and the end's
    failure_report._init("ours-zeroshot", "DenseStatic")
    row = failure_report._episode((1000, 0.0, 0))
    assert 0.0 <= row["closest_target"] <= min(row["start_distance"], row["end_distance"]) + 1e-3
    if row["outcome"] == "success":
        assert row["closest_target"] <= 2.0 + 5.0 * 0.1  # within the radius, at most one physics step's flight late
