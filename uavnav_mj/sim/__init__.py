"""The physics: the MJCF scene (``scene``), the quadrotor's attitude controller (``controller``), the
MuJoCo simulator with its LiDAR rangefinders (``simulator``, substeps compiled in ``fastloop``) and
offscreen rendering (``render``)."""
