"""How an episode ends: the one list of outcomes, shared by the environment, evaluation and reports.

Pure Python (no MuJoCo, no NumPy), so report scripts and tools can import it cheaply.

``info["outcome"]`` of :class:`uavnav_mj.task.env.UavNavEnv` is :data:`RUNNING` until the episode ends,
then one of :data:`OUTCOMES`:

* ``"success"``: terminated, the UAV came within ``world.success_radius`` of the target
  (|p_A - p_T| <= success_radius, checked every physics step);
* ``"collision"``: terminated, the UAV's collision sphere touched an obstacle, or it crashed
  (|z - altitude| > crash_altitude_error; ``info["crash"]`` tells the two apart);
* ``"out_of_bounds"``: terminated, the UAV left the world's rectangle (checked every physics step);
* ``"timeout"``: truncated, the mission time reached ``world.mission_time`` without any of the above.

Evaluation (``uavnav_mj.eval``) adds :data:`ERROR` for an episode whose worker raised; it is not an
outcome of the environment and is never counted as one.
"""

from __future__ import annotations

from collections.abc import Iterable

OUTCOMES: tuple[str, ...] = ("success", "collision", "out_of_bounds", "timeout")
"""Every way an episode of the environment ends, in report order."""

DESCRIPTIONS: dict[str, str] = {
    "success": "reached the target (within world.success_radius)",
    "collision": "touched an obstacle or crashed (altitude error over crash_altitude_error)",
    "out_of_bounds": "left the world's rectangle",
    "timeout": "mission time reached world.mission_time (truncated)",
}

RUNNING = "running"
"""``info["outcome"]`` before the episode has ended."""

ERROR = "error"
"""An evaluation episode that raised (``uavnav_mj.eval``): not an outcome of the environment."""

__all__ = ["DESCRIPTIONS", "ERROR", "OUTCOMES", "RUNNING", "count"]


def count(outcomes: Iterable[str], *, errors: bool = False) -> dict[str, int]:
    """``{outcome: how many}`` over :data:`OUTCOMES` (every key present, zeros included), plus
    :data:`ERROR` when ``errors``. An unknown outcome raises ``ValueError``: a report that silently
    dropped it would not add up."""
    keys = OUTCOMES + ((ERROR,) if errors else ())
    counts = dict.fromkeys(keys, 0)
    for outcome in outcomes:
        if outcome not in counts:
            raise ValueError(f"unknown outcome {outcome!r}; expected one of {keys}")
        counts[outcome] += 1
    return counts
