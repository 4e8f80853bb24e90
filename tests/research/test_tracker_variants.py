"""scripts/research/tracker_variants.py: its --set parsing refuses what is not a parameter, and a
variant runs and reports one line a world."""

import pytest
from helpers import load_script

from uavnav_mj.policies.methods import method_names

variants = load_script("research/tracker_variants")


def test_values_are_read_as_none_booleans_or_numbers():
    assert variants.parse_value("none") is None and variants.parse_value("True") is True
    assert variants.parse_value("2") == 2.0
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
