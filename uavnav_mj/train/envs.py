"""The training environment, shared by the trainer and the pipelined collector (:mod:`uavnav_mj.train.pipeline`)."""

from __future__ import annotations

from typing import Any


def training_env(env_id: str, kwargs: dict[str, Any], filter_method: str | None = None):
    """``gym.make(env_id, **kwargs)``, with a fresh velocity filter of the benchmark method
    ``filter_method`` in the loop when one is named (``TrainConfig.filter``)."""
    import gymnasium as gym

    import uavnav_mj  # noqa: F401  (registers the ids)

    if filter_method is not None:
        from uavnav_mj.policies.methods import method

        kwargs = {**kwargs, "velocity_filter": method(filter_method).make_filter()}
    return gym.make(env_id, **kwargs)
