"""A filter variant for ours-zeroshot (issue 12): the policy picks the direction, the speed is v_max.

``ours-lidar-cbf`` passes the policy's v_des through ``lidar-cbf``; here its direction is kept and
its length set to v_max, so any time the policy loses by choosing a slow speed is won back and only
its choice of path is left to compare with ``goal-cbf`` (straight at the target at v_max through the
same filter). Measured on the training world's tuning seeds only (the transfer stays zero-shot)::

    PYTHONPATH=scripts/research python -m uavnav_mj.eval --world TrainClustered --method goal-cbf \\
        --method lidar-cbf --filter full_speed:full_speed --filter-name full-speed \\
        --policy ours-zeroshot --episodes 100 --seed 5000 --json docs/results/ours-ablation/full-speed.json
"""

from __future__ import annotations

import dataclasses

import numpy as np

from uavnav_mj.policies.methods import method
from uavnav_mj.task.filters import FilterInput, FilterWrapper


class FullSpeed(FilterWrapper):
    """Scales the policy's v_des to v_max (a zero v_des stays zero) before the inner filter sees it."""

    def transform(self, inp: FilterInput) -> FilterInput:
        n = float(np.linalg.norm(inp.v_des))
        return inp if n < 1e-9 else dataclasses.replace(inp, v_des=inp.v_des * (inp.v_max / n))


def full_speed() -> FullSpeed:
    """``lidar-cbf`` (a fresh one) behind :class:`FullSpeed`."""
    return FullSpeed(method("lidar-cbf").make_filter())
