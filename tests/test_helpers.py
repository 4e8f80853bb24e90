"""The pure helper modules: README block replacement (uavnav_mj.core.readme) and the outcome list
(uavnav_mj.core.outcomes)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from uavnav_mj.core.outcomes import DESCRIPTIONS, ERROR, OUTCOMES, RUNNING, count
from uavnav_mj.core.readme import read_block, replace_block

ROOT = Path(__file__).resolve().parents[1]


def test_replace_block_swaps_only_the_text_between_the_markers(tmp_path):
    path = tmp_path / "README.md"
    path.write_text("head\n<!-- t -->\nold\nlines\n<!-- /t -->\ntail\n<!-- u -->\nkeep\n<!-- /u -->\n")
    replace_block(path, "t", "new\n")
    assert path.read_text() == "head\n<!-- t -->\nnew\n<!-- /t -->\ntail\n<!-- u -->\nkeep\n<!-- /u -->\n"
    assert read_block(path, "t") == "new\n" and read_block(path, "u") == "keep\n"
    replace_block(path, "t", "new\n")  # idempotent
    assert read_block(path, "t") == "new\n"
    assert [p.name for p in tmp_path.iterdir()] == ["README.md"]  # no temporary file left


@pytest.mark.parametrize("text, message", [
    ("no block here\n", r"has no <!-- t --> \.\.\. <!-- /t --> block"),
    ("<!-- t -->\na\n<!-- /t -->\n<!-- t -->\nb\n<!-- /t -->\n", "2 <!-- t --> and 2 <!-- /t --> markers"),
    ("<!-- /t -->\n<!-- t -->\n", "comes before"),
])
def test_replace_block_refuses_a_missing_doubled_or_reversed_block(tmp_path, text, message):
    path = tmp_path / "README.md"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        replace_block(path, "t", "x\n")
    assert path.read_text() == text


def test_replace_block_rejects_bad_marker_names(tmp_path):
    (tmp_path / "r.md").write_text("")
    for bad in ("", " t", "a--b", "/t"):
        with pytest.raises(ValueError, match="bad block marker"):
            replace_block(tmp_path / "r.md", bad, "x")


def test_outcomes_are_the_environments():
    assert OUTCOMES == ("success", "collision", "out_of_bounds", "timeout")
    assert set(DESCRIPTIONS) == set(OUTCOMES) and RUNNING not in OUTCOMES and ERROR not in OUTCOMES
    from uavnav_mj.task import env

    assert env.OUTCOMES == OUTCOMES  # one list (until env.py imports it from here)


def test_count_covers_every_outcome_and_rejects_unknown_ones():
    assert count(["success", "timeout", "success"]) == {"success": 2, "collision": 0, "out_of_bounds": 0,
                                                        "timeout": 1}
    assert count([], errors=True) == {**dict.fromkeys(OUTCOMES, 0), "error": 0}
    assert list(count([])) == list(OUTCOMES)  # report order
    with pytest.raises(ValueError, match="unknown outcome 'error'"):
        count(["error"])
    with pytest.raises(ValueError, match="unknown outcome 'running'"):
        count(["running"], errors=True)


def test_the_helpers_import_nothing_heavy():
    """Loaded by path (the package's __init__ imports Gymnasium to register the ids), the two modules
    pull in neither NumPy nor MuJoCo nor torch: report tools can use them anywhere."""
    code = ("import importlib.util, sys\n"
            "for name in ('outcomes', 'readme'):\n"
            "    spec = importlib.util.spec_from_file_location(name, f'uavnav_mj/core/{name}.py')\n"
            "    spec.loader.exec_module(importlib.util.module_from_spec(spec))\n"
            "print([m for m in ('numpy', 'mujoco', 'torch', 'gymnasium') if m in sys.modules])\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
