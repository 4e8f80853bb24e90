"""Names of every MJCF element the package looks up, in one place.

The quadrotor model (``assets/quadrotor.xml``) is attached to the scene with ``dm_control.mjcf``,
which scopes its names with the ``quadrotor/`` prefix.
"""

from __future__ import annotations

QUAD_MODEL = "quadrotor"
QUAD_PREFIX = QUAD_MODEL + "/"

QUAD_BODY = QUAD_PREFIX + "quadrotor"
QUAD_FREEJOINT = QUAD_PREFIX + "root"
QUAD_COLLISION_GEOM = QUAD_PREFIX + "collision"
ROTOR_ACTUATORS = tuple(QUAD_PREFIX + f"rotor_{r}" for r in ("fl", "bl", "br", "fr"))
ROTOR_SITES = tuple(QUAD_PREFIX + f"thrust_{r}" for r in ("fl", "bl", "br", "fr"))

# Unscoped names, as written into the quadrotor body before it is attached.
FAN_SITE = "lidar_fan_{:02d}"
RING_SITE = "lidar_ring_{:02d}"
FAN_SENSOR = "fan_{:02d}"
RING_SENSOR = "ring_{:02d}"

STATIC_OBSTACLE_GEOM = "static_{:03d}"
DYNAMIC_OBSTACLE_BODY = "dynamic_{:03d}"
DYNAMIC_OBSTACLE_GEOM = "dynamic_{:03d}_geom"
DYNAMIC_JOINT_X = "dynamic_{:03d}_x"
DYNAMIC_JOINT_Y = "dynamic_{:03d}_y"
DYNAMIC_ACTUATOR_X = "dynamic_{:03d}_vx"
DYNAMIC_ACTUATOR_Y = "dynamic_{:03d}_vy"

TARGET_BODY = "target"
TARGET_SITE = "target_marker"
