import dataclasses

import pytest

from uavnav_mj.core.config import WorldConfig
from uavnav_mj.worlds.catalog import DENSE_STATIC


@pytest.fixture
def empty_world() -> WorldConfig:
    """A 1 km arena with no obstacles and the UAV in the middle."""
    return dataclasses.replace(
        DENSE_STATIC, name="Empty", n_static=0, n_dynamic=0, width=1000.0, height=1000.0,
        obstacle_region=(0.0, 0.0, 1000.0, 1000.0), start_region=(499.0, 499.0, 501.0, 501.0),
        target_region=(10.0, 10.0, 20.0, 20.0), success_radius=1.0,
    )
