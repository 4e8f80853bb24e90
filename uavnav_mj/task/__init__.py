"""The navigation task as a Gymnasium environment: the observation, the rewards, the velocity-filter
hook (``filters``, the protocol every safety filter implements) and :class:`uavnav_mj.task.env.UavNavEnv`."""
