"""Whether the compiled paths may run: numba importable and ``UAVNAV_MJ_COMPILED`` not ``0``.

The compiled substep loop (:mod:`uavnav_mj.sim.fastloop`) and the shield's compiled margins
(:mod:`uavnav_mj.safety.shieldloop`) each keep a pure reference implementation; ``AVAILABLE`` says
which one runs, and ``REASON`` why the reference does.
"""

from __future__ import annotations

import os


def _probe() -> tuple[bool, str]:
    if os.environ.get("UAVNAV_MJ_COMPILED", "1") == "0":
        return False, "disabled by UAVNAV_MJ_COMPILED=0"
    try:
        import numba  # noqa: F401
    except ImportError as exc:
        return False, str(exc)
    return True, ""


AVAILABLE, REASON = _probe()

__all__ = ["AVAILABLE", "REASON"]
