"""Obstacle layouts: different per seed, fixed in TrainFixed, and a clear error when a world cannot be filled."""

import dataclasses

import numpy as np
import pytest

from uavnav_mj.config import DENSE_STATIC, WORLDS
from uavnav_mj.env import UavNavEnv
from uavnav_mj.layout import sample_layout, sample_start_target


def test_different_seeds_different_layouts():
    env = UavNavEnv("DenseStatic")
    env.reset(seed=1)
    lay1 = env.layout
    env.reset(seed=2)
    assert not np.allclose(lay1.static_xy, env.layout.static_xy)
    # TrainFixed keeps one layout whatever the seed; the start still changes
    fixed = UavNavEnv("TrainFixed")
    o1, _ = fixed.reset(seed=1)
    l1 = fixed.layout
    o2, _ = fixed.reset(seed=2)
    assert np.array_equal(l1.static_xy, fixed.layout.static_xy) and not np.array_equal(o1[:2], o2[:2])


def test_overcrowded_world_fails_clearly():
    crowded = dataclasses.replace(DENSE_STATIC, n_static=400)
    with pytest.raises(ValueError, match="more than fit"):
        sample_layout(crowded, np.random.default_rng(0))
    # below the density bound but still impossible for sequential placement: bounded attempts
    tight = dataclasses.replace(DENSE_STATIC, n_static=65, n_dynamic=0, radius_range=(2.9, 3.0), min_gap=2.5)
    with pytest.raises(ValueError, match="could not place obstacle"):
        sample_layout(tight, np.random.default_rng(0))


@pytest.mark.parametrize("world", ["DenseStatic", "DenseDynamic", "Train"])
def test_layouts_keep_min_gap_and_starts_keep_clearance(world):
    w = WORLDS[world]
    rng = np.random.default_rng(0)
    for _ in range(20):
        lay = sample_layout(w, rng)
        xy, r = lay.all_xy, lay.all_r
        gap = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) - r[:, None] - r[None]
        np.fill_diagonal(gap, np.inf)
        assert gap.min() >= w.min_gap - 1e-9
        st = sample_start_target(w, lay, rng)
        for p in (st.start_xy, st.target_xy):
            assert (np.hypot(*(xy - p).T) - r).min() >= w.start_clearance - 1e-9
        assert np.hypot(*(st.start_xy - st.target_xy)) >= w.min_start_target_distance - 1e-9
