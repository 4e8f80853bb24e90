"""The worlds: the paper's sparse 1000 x 1000 m training world, its two dense 100 x 100 m test worlds,
our training world ``TrainCorners`` and the experimental ones kept for reproducibility, with the tags
that say which is which (:data:`WORLD_TAGS`). ``uavnav_mj.ENV_IDS`` registers each as a Gymnasium id."""

from __future__ import annotations

from uavnav_mj.core.config import WorldConfig

TRAIN = WorldConfig(
    name="Train",
    width=1000.0,
    height=1000.0,
    n_static=20,
    n_dynamic=5,
    radius_range=(15.0, 40.0),
    obstacle_region=(0.0, 0.0, 1000.0, 1000.0),
    start_region=(10.0, 10.0, 990.0, 990.0),
    target_region=(10.0, 10.0, 990.0, 990.0),
    min_gap=10.0,
    start_clearance=10.0,
    min_start_target_distance=50.0,
    success_radius=10.0,
)

TRAIN_FIXED = WorldConfig(**{**TRAIN.__dict__, "name": "TrainFixed", "fixed_layout_seed": 2024})

TRAIN_CLUSTERED = WorldConfig(**{**TRAIN.__dict__, "name": "TrainClustered", "clusters": 2, "target_in_cluster": 0.5})
"""The training world with, every episode, two 100 x 100 m patches holding a test world's cylinders
(40 static + 10 moving of 1-3 m each; a third sparser than in a test world's smaller field, see
TRAIN_CROSS) among its sparse large cylinders, and the
target inside a patch half the time: dense situations at the training world's scale, without a
dense test world or its seeds."""

TRAIN_EDGES = WorldConfig(**{**TRAIN_CLUSTERED.__dict__, "name": "TrainEdges", "cluster_at_wall": 0.5,
                              "start_in_cluster": 0.5, "start_region": (3.0, 3.0, 997.0, 997.0),
                              "target_region": (3.0, 3.0, 997.0, 997.0), "start_clearance": 5.0})
"""TrainClustered with the dense patches against the walls half the time and the start, as well as
the target, inside a patch half the time; starts and targets may lie 3 m from a wall and 5 m from an
obstacle. A dense test world's situations at the training world's scale: a field that meets the
walls, a start at its edge, a mission through it. Still no dense world or its seeds."""

DENSE_STATIC = WorldConfig(
    name="DenseStatic",
    width=100.0,
    height=100.0,
    n_static=40,
    n_dynamic=10,
    radius_range=(1.0, 3.0),
    obstacle_region=(0.0, 15.0, 100.0, 85.0),
    start_region=(10.0, 3.0, 90.0, 8.0),
    target_region=(10.0, 92.0, 90.0, 97.0),
    min_gap=2.5,
    success_radius=2.0,
    mission_time=300.0,
)

DENSE_DYNAMIC = WorldConfig(
    name="DenseDynamic",
    width=100.0,
    height=100.0,
    n_static=40,
    n_dynamic=10,
    radius_range=(1.0, 3.0),
    obstacle_region=(10.0, 10.0, 90.0, 90.0),
    start_region=(10.0, 2.0, 90.0, 6.0),
    target_region=(10.0, 10.0, 90.0, 90.0),
    min_gap=2.5,
    target_speed=1.0,
    success_radius=2.0,
    mission_time=300.0,
)

TRAIN_WALLS = WorldConfig(**{**TRAIN_EDGES.__dict__, "name": "TrainWalls", "start_at_wall": 0.5,
                              "wall_band": (3.0, 8.0), "target_speed": 1.0})
"""TrainEdges with the start in a strip 3-8 m from a wall half the time (else as TrainEdges), at a
random heading, and a target that moves at 1 m/s: a dense test world's start against its wall and
its moving target, at the training world's scale. Still no dense world or its seeds. (Its runs and
the TrainFields ones recorded ``wall_band=(2, 8)``: within start_region's 3 m margin from the walls
that is this band, drawn by the same draws; ``tests/test_layout.py`` pins them.)"""

TRAIN_FIELDS = WorldConfig(**{**TRAIN_WALLS.__dict__, "name": "TrainFields", "wall_start_by_patch": 1.0})
"""TrainWalls with every start at a wall beside a dense patch against that wall, where the layout has
one (three layouts in four): a start strip along a dense field, as in a dense test world, at the
training world's scale. Still no dense world or its seeds."""

TRAIN_CROSS = WorldConfig(**{**TRAIN_FIELDS.__dict__, "name": "TrainCross", "target_across_patch": 1.0,
                              "cluster_size": 82.0})
"""TrainFields with its patches as dense as the test worlds' fields and a mission across one. The
patches are 82 x 82 m, so their 50 cylinders are as dense as the mean of DenseStatic's (50 in
100 x 70 m) and DenseDynamic's (50 in 80 x 80 m), where TrainClustered's 100 x 100 m patches are a third
sparser; and the target of every start beside a patch lies 3-8 m beyond that patch's far side (about
a third of the episodes): a mission through a whole dense field from a start at its wall, as a dense
test world's, at the training world's scale. The field has no side walls here, its moving cylinders
roam the whole arena, and the other episodes are as TrainFields'. Still no dense world or its seeds."""

TRAIN_CORNERS = WorldConfig(**{**TRAIN_CROSS.__dict__, "name": "TrainCorners", "cluster_in_corner": 1.0})
"""TrainCross with both patches in corners of the arena: a mission across a dense field from its wall
then has a wall along one side of the field too, where TrainCross's fields are open at both sides
(and its policies leave the dense worlds through their side walls). Still no dense world or its seeds."""

TRAIN_CONFINED = WorldConfig(**{**TRAIN_CORNERS.__dict__, "name": "TrainConfined", "cluster_motion_in_patch": True})
"""TrainCorners with each patch's 10 moving cylinders kept in their patch, as a dense test world keeps
its moving cylinders in its field (in TrainCorners they roam the whole arena and leave the field
within tens of seconds). Still no dense world or its seeds."""

TRAIN_FOUR_CORNERS = WorldConfig(**{**TRAIN_CORNERS.__dict__, "name": "TrainFourCorners", "clusters": 4})
"""TrainCorners with a dense field in each of the four corners: twice the dense fields of TrainCorners
(each holding a dense test world's 50 cylinders in 82 x 82 m, 10 of them moving over the whole
arena), so that every wall has a field at each end and every start at a wall lies beside one, and
more of the training's flight is spent among the test worlds' cylinders. Still no dense world or its
seeds."""

TRAIN_CORNERS_PRECISE = WorldConfig(**{**TRAIN_CORNERS.__dict__, "name": "TrainCornersPrecise", "success_radius": 2.0})
"""TrainCorners ending a mission within the dense worlds' 2 m of the target, not the training world's
10 m: a policy that never had to arrive closer than 10 m misses a dense world's target and leaves
through the wall behind it. The layouts, starts and targets are TrainCorners' draw for draw. Still
no dense world or its seeds."""

TRAIN_ARRIVAL = WorldConfig(**{**TRAIN_CORNERS_PRECISE.__dict__, "name": "TrainArrival", "arrive_across_patch": 0.5})
"""TrainCornersPrecise with half its missions across a field flown the other way: from the strip 3-8 m
beyond a corner field's far side, across the field, to a target 3-8 m from the wall behind it, to be
reached within 2 m. A dense test world's mission ends so (its target strip lies 3-8 m from the far
wall); a TrainCorners mission across a field ends in the open beside it. The layouts are
TrainCorners' draw for draw; about a quarter of the missions arrive at a wall behind a field. Still
no dense world or its seeds."""

WORLDS: dict[str, WorldConfig] = {w.name: w for w in (TRAIN, TRAIN_FIXED, DENSE_STATIC, DENSE_DYNAMIC,
                                                         TRAIN_CLUSTERED, TRAIN_EDGES, TRAIN_WALLS, TRAIN_FIELDS,
                                                         TRAIN_CROSS, TRAIN_CORNERS, TRAIN_CONFINED,
                                                         TRAIN_FOUR_CORNERS, TRAIN_CORNERS_PRECISE, TRAIN_ARRIVAL)}


TAGS = ("benchmark", "paper", "ours", "experimental")
"""The tags of worlds and methods (also ``uavnav_mj.TAGS``): ``benchmark`` (the default run's),
``paper`` (the paper's), ``ours`` (this project's filters, policies and training world) and
``experimental`` (kept registered so that every committed result can be reproduced; out of the
default listings)."""
WORLD_TAGS: dict[str, tuple[str, ...]] = {
    "Train": ("benchmark", "paper"), "TrainFixed": ("paper",), "DenseStatic": ("benchmark", "paper"),
    "DenseDynamic": ("benchmark", "paper"), "TrainCorners": ("ours",),
    **{w: ("experimental",) for w in ("TrainClustered", "TrainEdges", "TrainWalls", "TrainFields", "TrainCross",
                                      "TrainConfined", "TrainFourCorners", "TrainCornersPrecise", "TrainArrival")},
}
"""Each world's tags (``uavnav_mj.policies.methods.TAGS``): ``benchmark`` (the default run's),
``paper`` (the paper's training and test worlds), ``ours`` (where the shipped ensemble trained),
``experimental`` (ancestors of ``TrainCorners`` and worlds measured and not adopted, kept registered
so that every committed result can be reproduced)."""


def world_names(tag: str | None = None) -> tuple[str, ...]:
    """The worlds, in :data:`WORLDS` order; with ``tag``, those that carry it."""
    if tag is not None and tag not in TAGS:
        raise ValueError(f"tag {tag!r} is not one of {TAGS}")
    return tuple(w for w in WORLDS if tag is None or tag in WORLD_TAGS[w])


def world_name(text: str) -> str:
    """The world a name or a Gymnasium id means: ``DenseStatic``, ``DenseStatic-v0`` and
    ``uavnav_mj/DenseStatic-v0`` are one world. Raises ``ValueError`` naming the accepted ones."""
    name = str(text).removeprefix("uavnav_mj/").removesuffix("-v0")
    if name not in WORLDS:
        accepted = ", ".join(f"{w} (or uavnav_mj/{w}-v0)" for w in WORLDS)
        raise ValueError(f"world {text!r} is not one of: {accepted}")
    return name


