"""Training: MPTD3 on Stable-Baselines3's TD3 (``trainer``, ``python -m uavnav_mj.train`` or
``uavnav-train``), its success / failure / temporary replay pools (``buffers``), the lean TD3 update
(``td3``) and the pipelined collector (``pipeline``).

``trainer`` imports without the ``train`` extra (its configuration is used by the sweeps);
``td3``, ``buffers`` and ``pipeline``'s learner need torch and Stable-Baselines3."""

from uavnav_mj.train.trainer import TrainConfig, main, train

__all__ = ["TrainConfig", "main", "train"]
