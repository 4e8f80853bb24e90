"""Obstacle layouts: different per seed, fixed in TrainFixed, and a clear error when a world cannot be filled."""

import dataclasses
import hashlib

import numpy as np
import pytest

from uavnav_mj.task.env import UavNavEnv
from uavnav_mj.worlds.catalog import DENSE_STATIC, WORLDS
from uavnav_mj.worlds.layout import MISSIONS, sample_layout, sample_start_target


def draws_digest(names: tuple[str, ...]) -> str:
    """A digest of ten layouts, starts and targets of each world, drawn from one seeded generator per
    world (values rounded to 1e-9, so that an ulp of libm cannot flip it)."""
    h = hashlib.sha256()
    for name in names:
        rng = np.random.default_rng(2026)
        for _ in range(10):
            lay = sample_layout(WORLDS[name], rng)
            st = sample_start_target(WORLDS[name], lay, rng)
            for a in (lay.all_xy, lay.all_r, st.start_xy, np.array([st.start_yaw]), st.target_xy, st.target_vel):
                h.update(np.round(np.asarray(a, dtype=np.float64), 9).tobytes())
    return h.hexdigest()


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


def test_edges_world_puts_patches_against_the_walls_and_starts_in_them():
    w = WORLDS["TrainEdges"]
    rng = np.random.default_rng(7)
    at_wall = start_in = target_in = 0
    n = 40
    for _ in range(n):
        lay = sample_layout(w, rng)
        boxes, xy, r = lay.patches, lay.all_xy, lay.all_r
        assert boxes.shape == (2, 4) and np.allclose(boxes[:, 2:] - boxes[:, :2], w.cluster_size)
        flush = (boxes[:, 0] == 0) | (boxes[:, 1] == 0) | (boxes[:, 2] == w.width) | (boxes[:, 3] == w.height)
        inner = (boxes[:, :2] >= w.min_gap).all(axis=1) & (boxes[:, 2:] <= w.width - w.min_gap).all(axis=1)
        assert np.all(flush ^ inner)  # against a wall, or min_gap from every wall
        at_wall += int(flush.sum())
        # every cylinder inside the arena with its gap, a flush patch's ones included
        assert (xy - r[:, None]).min() >= w.cluster_min_gap - 1e-9
        assert (xy + r[:, None]).max() <= w.width - w.cluster_min_gap + 1e-9
        st = sample_start_target(w, lay, rng)
        for p, region in ((st.start_xy, w.start_region), (st.target_xy, w.target_region)):
            assert region[0] <= p[0] <= region[2] and region[1] <= p[1] <= region[3]
            assert (np.hypot(*(xy - p).T) - r).min() >= w.start_clearance - 1e-9
        start_in += any(x0 <= st.start_xy[0] <= x1 and y0 <= st.start_xy[1] <= y1 for x0, y0, x1, y1 in boxes)
        target_in += any(x0 <= st.target_xy[0] <= x1 and y0 <= st.target_xy[1] <= y1 for x0, y0, x1, y1 in boxes)
    # each about half the time (binomial 95 % ranges)
    assert 28 <= at_wall <= 52 and 12 <= start_in <= 28 and 12 <= target_in <= 28


def test_the_edge_options_off_draw_what_the_clustered_world_draws():
    # the options add draws only when on, so TrainClustered's layouts, and the runs trained on them, stay
    w = WORLDS["TrainClustered"]
    off = dataclasses.replace(w, name="off", cluster_at_wall=0.0, start_in_cluster=0.0)
    on = dataclasses.replace(w, name="on", cluster_at_wall=1.0)
    for seed in range(5):
        a, b, c = (sample_layout(x, np.random.default_rng(seed)) for x in (w, off, on))
        np.testing.assert_array_equal(a.all_xy, b.all_xy)
        assert not np.array_equal(a.patches, c.patches)
    with pytest.raises(ValueError, match="start_in_cluster must be a probability"):
        dataclasses.replace(w, start_in_cluster=1.5)
    with pytest.raises(ValueError, match="cluster_at_wall must be a probability"):
        dataclasses.replace(w, cluster_at_wall=True)
    lay = sample_layout(on, np.random.default_rng(0))
    far = dataclasses.replace(on, start_in_cluster=1.0, start_region=(400.0, 400.0, 401.0, 401.0))
    assert not any(x0 <= 400.5 <= x1 and y0 <= 400.5 <= y1 for x0, y0, x1, y1 in lay.patches)  # at the walls
    with pytest.raises(ValueError, match="lies outside the region"):
        sample_start_target(far, lay, np.random.default_rng(0))


def test_walls_world_starts_at_a_wall_at_rest_about_half_the_time_and_moves_the_target():
    from uavnav_mj.task.env import UavNavEnv

    w = WORLDS["TrainWalls"]
    near, far = w.wall_band
    rng = np.random.default_rng(11)
    flagged = 0
    n = 60
    for _ in range(n):
        lay = sample_layout(w, rng)
        st = sample_start_target(w, lay, rng)
        x, y = st.start_xy
        wall = min(x, y, w.width - x, w.height - y)
        if st.at_wall:
            flagged += 1
            assert near - 1e-9 <= wall <= far + 1e-9  # in the strip
        assert st.mission == ("at wall" if st.at_wall else "open")  # TrainWalls crosses no patch
        assert (np.hypot(*(lay.all_xy - st.start_xy).T) - lay.all_r).min() >= w.start_clearance - 1e-9
        assert np.hypot(*st.target_vel) == pytest.approx(w.target_speed)
    assert 18 <= flagged <= 42  # about half (binomial 99.9 % range)
    # a wall start is at rest even with flying starts; the others fly
    env = UavNavEnv("TrainWalls", start_speed_max=5.0)
    speeds = {True: [], False: []}
    for seed in range(5000, 5030):
        env.reset(seed=seed)
        x, y = env.sim.position[:2]
        speeds[min(x, y, w.width - x, w.height - y) <= far].append(float(np.hypot(*env.sim.velocity[:2])))
    assert speeds[True] and max(speeds[True]) == 0.0 and max(speeds[False]) > 0.5
    # off, it draws nothing: the layouts, starts and targets of TrainEdges (which trained the shipped
    # policy before), TrainClustered and DenseDynamic are those of the code before the option (commit
    # 02df055), and TrainWalls' those of the code that trained it (03981a6), before wall_start_by_patch
    assert draws_digest(("TrainEdges", "TrainClustered", "DenseDynamic")) == \
        "7722842d29e6ded397f3f3144ca28486c5b2f4f7c40c1921d2cb94f6861cabdb"
    assert draws_digest(("TrainWalls",)) == "ccf7ce7d2354e643573286dcab4952e86d955e3028a71968551953966f460cd0"
    with pytest.raises(ValueError, match="start_at_wall must be a probability"):
        dataclasses.replace(w, start_at_wall=-0.1)
    with pytest.raises(ValueError, match="wall_band"):
        dataclasses.replace(w, wall_band=(8.0, 2.0))
    with pytest.raises(ValueError, match="wall strip"):
        narrow = dataclasses.replace(w, start_at_wall=1.0, start_region=(400.0, 400.0, 600.0, 600.0))
        sample_start_target(narrow, sample_layout(narrow, np.random.default_rng(0)), np.random.default_rng(0))


def _across(w, patches: np.ndarray, at: np.ndarray, beyond: np.ndarray):
    """For each side of a patch flush with a wall of ``w``, where both points lie along the patch's extent
    on that wall: (``at``'s distance from the wall, ``beyond``'s distance past the patch's far side)."""
    (ax, ay), (bx, by) = at, beyond
    for x0, y0, x1, y1 in patches:
        along_y, along_x = y0 <= ay <= y1 and y0 <= by <= y1, x0 <= ax <= x1 and x0 <= bx <= x1
        for flush, d_at, d_beyond, along in ((x0 <= 0, ax, bx - x1, along_y),
                                             (x1 >= w.width, w.width - ax, x0 - bx, along_y),
                                             (y0 <= 0, ay, by - y1, along_x),
                                             (y1 >= w.height, w.height - ay, y0 - by, along_x)):
            if flush and along:
                yield d_at, d_beyond


def test_fields_world_starts_at_a_wall_beside_a_patch_against_it():
    w = WORLDS["TrainFields"]
    (near, far), width, height = w.wall_band, w.width, w.height

    def in_band(d: float) -> bool:
        return near - 1e-9 <= d <= far + 1e-9

    def beside_a_flush_patch(x: float, y: float, patches: np.ndarray) -> bool:
        return any((x0 <= 0 and in_band(x) and y0 <= y <= y1)
                   or (x1 >= width and in_band(width - x) and y0 <= y <= y1)
                   or (y0 <= 0 and in_band(y) and x0 <= x <= x1)
                   or (y1 >= height and in_band(height - y) and x0 <= x <= x1) for x0, y0, x1, y1 in patches)

    rng = np.random.default_rng(3)
    beside = 0
    for _ in range(60):
        lay = sample_layout(w, rng)
        st = sample_start_target(w, lay, rng)
        p = lay.patches
        flush = (p[:, 0] <= 0) | (p[:, 1] <= 0) | (p[:, 2] >= width) | (p[:, 3] >= height)
        if st.at_wall and flush.any():  # every wall start of a layout with a patch against a wall lies beside one
            assert beside_a_flush_patch(*st.start_xy, p)
            beside += 1
    assert beside >= 12  # 60 x 1/2 x 3/4 expected
    with pytest.raises(ValueError, match="wall_start_by_patch must be a probability"):
        dataclasses.replace(w, wall_start_by_patch=2.0)
    with pytest.raises(ValueError, match="wall_start_by_patch=1.0 needs start_at_wall"):
        dataclasses.replace(w, start_at_wall=0.0)  # inert otherwise: say so
    with pytest.raises(ValueError, match="wall_band"):
        dataclasses.replace(w, wall_band=(0.0, 8.0))  # a start on the wall


def test_cross_world_sends_starts_beside_a_patch_across_it():
    w = WORLDS["TrainCross"]
    near, far = w.wall_band
    rng = np.random.default_rng(4)
    crossing = 0
    for _ in range(80):
        lay = sample_layout(w, rng)
        st = sample_start_target(w, lay, rng)
        for d_start, d_target in _across(w, lay.patches, st.start_xy, st.target_xy):
            if st.at_wall and near - 1e-9 <= d_start <= far + 1e-9:
                assert near - 1e-9 <= d_target <= far + 1e-9  # a start beside a patch: its target across it
                assert st.mission == "crossing"
                crossing += 1
        assert (np.hypot(*(lay.all_xy - st.target_xy).T) - lay.all_r).min() >= w.start_clearance - 1e-9
    assert 15 <= crossing <= 45  # ~80 x 1/2 x 3/4 = 30 expected
    # off, it draws nothing: TrainFields' draws are those of the code that trained it (before this option)
    assert draws_digest(("TrainFields",)) == "2a4abc96403338b23e7b42e824907db5362acd0dad885016c932066ad682481f"
    with pytest.raises(ValueError, match="target_across_patch must be a probability"):
        dataclasses.replace(w, target_across_patch=1.5)
    with pytest.raises(ValueError, match="target_across_patch=1.0 needs wall_start_by_patch"):
        dataclasses.replace(w, wall_start_by_patch=0.0)
    with pytest.raises(ValueError, match="across the patch lies outside"):
        boxed = dataclasses.replace(w, start_at_wall=1.0, target_region=(400.0, 400.0, 600.0, 600.0))
        for seed in range(20):  # a layout with a patch against a wall
            lay = sample_layout(boxed, np.random.default_rng(seed))
            sample_start_target(boxed, lay, np.random.default_rng(seed))


def test_clustered_world_runs_and_keeps_one_model():
    from uavnav_mj.task.env import UavNavEnv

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


def test_corners_world_puts_every_patch_in_a_corner():
    w = WORLDS["TrainCorners"]
    rng = np.random.default_rng(6)
    for _ in range(30):
        lay = sample_layout(w, rng)
        for x0, y0, x1, y1 in lay.patches:  # flush with a west or east wall and a south or north wall
            assert (x0 <= 0 or x1 >= w.width) and (y0 <= 0 or y1 >= w.height)
            assert x1 - x0 == pytest.approx(w.cluster_size)
        st = sample_start_target(w, lay, rng)
        assert (np.hypot(*(lay.all_xy - st.start_xy).T) - lay.all_r).min() >= w.start_clearance - 1e-9
    # off, it draws nothing: TrainCross's draws are those of the code that trained it (3a4cad6)
    assert draws_digest(("TrainCross",)) == "991364ec53572b04e460780bff68641354ed1d17f76fcd729b89b6587859dcb4"
    with pytest.raises(ValueError, match="cluster_in_corner must be a probability"):
        dataclasses.replace(w, cluster_in_corner=-1.0)


def test_four_corners_world_fills_every_corner_with_a_dense_field():
    w = WORLDS["TrainFourCorners"]
    n_patch = w.cluster_static + w.cluster_dynamic
    rng = np.random.default_rng(7)
    for _ in range(10):
        lay = sample_layout(w, rng)
        corners = {(x0 <= 0, y0 <= 0) for x0, y0, x1, y1 in lay.patches
                   if (x0 <= 0 or x1 >= w.width) and (y0 <= 0 or y1 >= w.height)}
        assert len(lay.patches) == 4 and len(corners) == 4
        xy, r = lay.all_xy, lay.all_r
        for x0, y0, x1, y1 in lay.patches:  # each holds a dense test world's cylinders, inside the field
            inside = (xy[:, 0] - r >= x0) & (xy[:, 0] + r <= x1) & (xy[:, 1] - r >= y0) & (xy[:, 1] + r <= y1)
            assert inside.sum() >= n_patch
        assert len(r) == 4 * n_patch + w.n_static + w.n_dynamic
        gap = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) - r[:, None] - r[None]
        np.fill_diagonal(gap, np.inf)
        assert gap.min() >= min(w.min_gap, w.cluster_min_gap) - 1e-9
        st = sample_start_target(w, lay, rng)
        assert (np.hypot(*(xy - st.start_xy).T) - r).min() >= w.start_clearance - 1e-9
    # the draws of the code that trained round 10's runs (TrainCorners' own draws unchanged by it)
    assert draws_digest(("TrainFourCorners",)) == "d61f6097c28b063e5e4500d7cd25e445b7d9c644d9654e117fb8c720726ad793"
    env = UavNavEnv("TrainFourCorners")
    env.reset(seed=5000)
    assert len(env.sim.obstacles()[1]) == 4 * n_patch + w.n_static + w.n_dynamic


def test_arrival_world_flies_half_the_crossings_to_a_target_at_the_wall_behind_the_field():
    w, precise = WORLDS["TrainArrival"], WORLDS["TrainCornersPrecise"]
    near, far = w.wall_band
    arriving = 0
    for seed in range(120):  # an episode's draws come from its own seeded generator, as in the env
        rng = np.random.default_rng(seed)
        lay = sample_layout(w, rng)
        assert np.array_equal(lay.all_xy, sample_layout(precise, np.random.default_rng(seed)).all_xy)
        st = sample_start_target(w, lay, rng)
        found = False
        for d_target, d_start in _across(w, lay.patches, st.target_xy, st.start_xy):
            if near - 1e-9 <= d_target <= far + 1e-9 and near - 1e-9 <= d_start <= far + 1e-9:
                assert not st.at_wall  # the start lies in the open beyond the field: any initial speed
                arriving, found = arriving + 1, True
        assert (st.mission == "arrival") == found and st.mission in MISSIONS
        assert st.mission != "crossing" or st.at_wall
        for p in (st.start_xy, st.target_xy):
            assert (np.hypot(*(lay.all_xy - p).T) - lay.all_r).min() >= w.start_clearance - 1e-9
    assert 15 <= arriving <= 45  # ~120 x 1/2 (a start at a wall, always beside a corner patch) x 1/2 = 30
    assert w.success_radius == precise.success_radius == 2.0
    # off, it draws nothing: TrainCorners' and TrainCornersPrecise's draws are those of the code that
    # trained rounds 15-17 (2f52e12)
    assert draws_digest(("TrainCorners", "TrainCornersPrecise")) == \
        "a885ff00f5617b4532e3d8f6a33e6d6769c459b2f5a0de3efbfeabe50a004578"
    with pytest.raises(ValueError, match="arrive_across_patch must be a probability"):
        dataclasses.replace(w, arrive_across_patch=1.5)
    with pytest.raises(ValueError, match="arrive_across_patch=0.5 needs target_across_patch"):
        dataclasses.replace(w, target_across_patch=0.0)


def test_the_env_names_each_episode_s_mission():
    env = UavNavEnv("TrainArrival")
    assert env.mission is None  # before the first reset
    seen = set()
    for seed in range(5000, 5012):
        env.reset(seed=seed)
        seen.add(env.mission)
    assert seen <= set(MISSIONS) and {"crossing", "arrival"} <= seen
    dense = UavNavEnv("DenseStatic")
    dense.reset(seed=1000)
    assert dense.mission == "open"  # a dense world draws its start and target in their strips
