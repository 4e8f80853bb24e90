"""scripts/research/tracker_variants.py: its --set parsing refuses what is not a parameter, and a
variant runs and reports one line a world."""

import pytest
from helpers import load_script

from uavnav_mj.policies.methods import method_names

variants = load_script("research/tracker_variants")


def test_values_are_read_as_none_booleans_or_numbers():
    assert variants.parse_value("none") is None and variants.parse_value("True") is True
    assert variants.parse_value("2") == 2.0
    assert variants.parse_value("10,20.5") == (10.0, 20.5)
    with pytest.raises(ValueError):
        variants.parse_value("fast")


@pytest.mark.parametrize("bad", ["foo.x=1", "cbf.nope=1", "cbf.k_cbf", "cbf.k_cbf=fast", "cbf.k_cbf=-1"])
def test_a_bad_set_is_a_one_line_error(bad, capsys):
    with pytest.raises(SystemExit):
        variants.main(["--set", bad, "--episodes", "1"])
    assert "--set" in capsys.readouterr().err


def test_a_variant_runs_on_tuning_seeds_only(capsys):
    with pytest.raises(SystemExit):
        variants.main(["--seed", "1000", "--episodes", "1"])
    assert variants.main(["--set", "tracker.speed_cap=none", "--world", "DenseDynamic", "--episodes", "1"]) == 0
    assert "DenseDynamic  tracker.speed_cap=none nominal: collisions" in capsys.readouterr().out
    assert "tracker-variant" not in method_names()  # the run's variant leaves the registry as it was


def test_the_factories_read_their_changes_from_the_environment(monkeypatch):
    monkeypatch.setenv("UAVNAV_VARIANT", "shield.horizon=1.2; tracker.speed_cap=none")
    inner = variants.lidar_filter()
    assert inner.shield.params.horizon == 1.2 and inner.tracker.params.speed_cap is None
    assert variants.goal_filter().inner.shield.params.horizon == 1.2
    monkeypatch.setenv("UAVNAV_VARIANT", "")
    assert variants.path_filter().inner.shield.params == variants.GROUPS["shield"]  # no change: the shipped one
    assert variants.round4_lidar_filter().shield.params.horizon == 2.0  # round 4's design, for side-by-side runs
    assert variants.round4_goal_filter().inner.shield.params.horizon == 2.0
    monkeypatch.setenv("UAVNAV_VARIANT", "shield.nope=1")
    with pytest.raises(ValueError, match="shield.nope"):
        variants.full_pace_filter()


def test_full_pace_flies_the_policys_heading_at_v_max():
    import numpy as np

    from uavnav_mj.task.filters import FilterInput

    class Echo:
        def reset(self):
            pass

        def __call__(self, inp):
            return np.asarray(inp.v_des, float)

    pace = variants.FullPace(Echo())
    base = dict(time=0.0, period=0.1, position=np.zeros(2), velocity=np.zeros(2), yaw=0.0, ring_ranges=np.ones(4),
                ring_angles=np.zeros(4), r_cap=10.0, v_max=5.0, target=np.ones(2), target_velocity=np.zeros(2),
                target_speed_max=1.0, arena=(10.0, 10.0), r_uav=0.35, oracle_obstacle_xy=np.zeros((0, 2)),
                oracle_obstacle_r=np.zeros(0), oracle_obstacle_vel=np.zeros((0, 2)))
    assert np.allclose(pace(FilterInput(v_des=np.array([0.6, 0.8]), **base)), [3.0, 4.0])
    assert np.allclose(pace(FilterInput(v_des=np.array([0.3, 0.0]), **base)), [0.3, 0.0])  # a hover stays one
