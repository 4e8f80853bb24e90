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


def test_clustered_world_has_dense_patches_among_the_sparse_cylinders():
    w = WORLDS["TrainClustered"]
    rng = np.random.default_rng(5)
    in_patch = 0
    for _ in range(10):
        lay = sample_layout(w, rng)
        assert (len(lay.static_r), len(lay.dynamic_r)) == (w.static_count, w.dynamic_count) == (100, 25)
        boxes = lay.patches
        assert boxes.shape == (2, 4) and np.allclose(boxes[:, 2:] - boxes[:, :2], w.cluster_size)
        a, b = boxes
        assert a[2] + w.min_gap <= b[0] or b[2] + w.min_gap <= a[0] or a[3] + w.min_gap <= b[1] \
            or b[3] + w.min_gap <= a[1]  # apart
        xy, r = lay.all_xy, lay.all_r
        inside = [(xy[:, 0] - r >= x0) & (xy[:, 0] + r <= x1) & (xy[:, 1] - r >= y0) & (xy[:, 1] + r <= y1)
                  for x0, y0, x1, y1 in boxes]
        small = r <= w.cluster_radius_range[1]
        per_patch = [int((m & small).sum()) for m in inside]
        assert per_patch == [w.cluster_static + w.cluster_dynamic] * 2  # as dense as a test world
        # the sparse ones keep out of the patches and keep their own gap
        big = ~small
        assert big.sum() == w.n_static + w.n_dynamic and not any((m & big).any() for m in inside)
        gap = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) - r[:, None] - r[None]
        np.fill_diagonal(gap, np.inf)
        assert gap.min() >= w.cluster_min_gap - 1e-9 and gap[big].min() >= w.min_gap - 1e-9
        st = sample_start_target(w, lay, rng)
        x, y = st.target_xy
        in_patch += any(x0 <= x <= x1 and y0 <= y <= y1 for x0, y0, x1, y1 in boxes)
        assert (np.hypot(*(xy - st.target_xy).T) - r).min() >= w.start_clearance - 1e-9
    assert 2 <= in_patch <= 9  # the target in a patch about half the time
    again = sample_layout(w, np.random.default_rng(5))
    first = sample_layout(w, np.random.default_rng(5))
    np.testing.assert_array_equal(again.all_xy, first.all_xy)


def test_clustered_world_runs_and_keeps_one_model():
    from uavnav_mj.env import UavNavEnv

    env = UavNavEnv("TrainClustered")
    model = env.unwrapped.sim.model
    for seed in (5000, 5001):
        obs, _ = env.reset(seed=seed)
        assert env.observation_space.contains(obs)
        for _ in range(3):
            obs, *_ = env.step(np.zeros(2))
    assert env.unwrapped.sim.model is model
    xy, r, _ = env.sim.obstacles()
    assert len(r) == 125
