"""Training: MPTD3 on Stable-Baselines3's TD3 (``trainer``, ``python -m uavnav_mj.train`` or
``uavnav-train``), its success / failure / temporary replay pools (``buffers``), the lean TD3 update
(``td3``), the pipelined collector (``pipeline``) and a finished run's folder read back (``runs``).

``trainer`` (its configuration is used by the sweeps) and ``runs`` import without the ``train`` extra;
``td3``, ``buffers`` and ``pipeline``'s learner need torch and Stable-Baselines3."""

from uavnav_mj.train.trainer import TrainConfig, main, train

__all__ = ["TrainConfig", "main", "train"]
