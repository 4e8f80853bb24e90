"""scripts/research/trace_tracks.py: a tracked method's episode traced decision by decision, and a
method without a tracker refused in one line."""

import pytest
from helpers import load_script

trace_tracks = load_script("research/trace_tracks")


def test_a_tracked_episode_is_traced_with_the_nearest_track(capsys):
    assert trace_tracks.main(["--world", "DenseDynamic", "--seed", "5000", "--last", "2"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("DenseDynamic goal-cbf-tracked seed 5000 nominal: ")
    assert len(out) == 3 and all("| track error=" in line and "bound=" in line for line in out[1:])


def test_a_method_without_a_tracker_is_refused(capsys):
    with pytest.raises(SystemExit):
        trace_tracks.main(["--world", "DenseStatic", "--seed", "5000", "--method", "goal-cbf"])
    assert "has no tracker" in capsys.readouterr().err
