"""The shared low layer: names, paths, parameters (``config``), geometry, outcomes, statistics,
provenance and result files stored plain or compressed (``resultfiles``). Pure Python and NumPy:
nothing here imports MuJoCo, torch or Stable-Baselines3, and nothing here imports another
subpackage of ``uavnav_mj``."""
