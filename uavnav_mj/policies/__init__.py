"""Policies and methods: the NumPy policy and its loaders (``policy``), the method registry that pairs a
policy with a safety filter (``methods``) and the ground-truth path reference (``planner``)."""
