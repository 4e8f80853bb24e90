"""The shared low layer: names, paths, parameters (``config``), geometry, outcomes, statistics and
provenance. Pure Python and NumPy: nothing here imports MuJoCo, torch or Stable-Baselines3, and
nothing here imports another subpackage of ``uavnav_mj``."""
