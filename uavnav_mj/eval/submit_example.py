"""The filter factory of the worked submission (docs/submit.md, ``tests/test_submission.py``):
``--filter uavnav_mj.eval.submit_example:lidar_cbf`` puts the project's ``lidar-cbf`` under any policy.
A factory of your own lives in your own module: ``--filter mypkg.filters:make_filter``."""

from __future__ import annotations

from uavnav_mj.policies.methods import method


def lidar_cbf():
    """A fresh ``lidar-cbf`` filter (what ``factory() -> VelocityFilter`` must return)."""
    return method("lidar-cbf").make_filter()


__all__ = ["lidar_cbf"]
