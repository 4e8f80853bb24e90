"""Data files of uavnav_mj (MJCF models, shipped policies); installed as ``uavnav_mj.assets``."""
