"""grid.query.GridPlanner: many queries on one grid give the answers of fresh one-shot calls, the
connectivity labels follow obstacle removals, and LIAN's start heading bounds the first turn."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from grid.label import label_cells
from grid.planners import lian
from grid.protocol import plan_with_protocol
from grid.query import GridPlanner
from grid.raster import rasterize
from grid.search import heading_vector
from grid.workspace import Obstacle, Workspace


def random_grid(seed: int, density: float, shape: tuple[int, int] = (14, 14)) -> np.ndarray:
    return np.random.default_rng(seed).random(shape) < density


def free_cells(grid: np.ndarray) -> list[tuple[int, int]]:
    return [(int(x), int(y)) for y, x in np.argwhere(~grid)]


def same(a, b) -> bool:  # type: ignore[no-untyped-def]
    """Equal results apart from the timing."""
    return (a.status, a.path, a.expansions, a.generated, a.reason) == (
        b.status,
        b.path,
        b.expansions,
        b.generated,
        b.reason,
    )


@settings(max_examples=40, deadline=None)
@given(
    st.integers(0, 10_000),
    st.floats(0.0, 0.45),
    st.lists(
        st.tuples(st.integers(0, 10**6), st.integers(0, 10**6), st.sampled_from([0.0, 0.0, 1.5, 3.0])),
        min_size=2,
        max_size=8,
    ),
)
def test_many_queries_on_one_planner_equal_fresh_calls(seed: int, density: float, queries) -> None:  # type: ignore[no-untyped-def]
    grid = random_grid(seed, density)
    cells = free_cells(grid)
    if len(cells) < 2:
        return
    planner = GridPlanner(grid)
    for i, j, radius in queries:
        s, t = cells[i % len(cells)], cells[j % len(cells)]
        # interleaved planners and settings: stale stamps of one query must never leak into the next
        assert same(planner.astar(s, t, goal_radius=radius), GridPlanner(grid).astar(s, t, goal_radius=radius))
        assert same(
            planner.theta_star(s, t, goal_radius=radius), GridPlanner(grid).theta_star(s, t, goal_radius=radius)
        )
        for delta in (1, 3):
            mine = planner.lian(s, t, alpha=45, delta=delta, goal_radius=radius, variable_delta=delta == 3)
            fresh = lian(grid, s, t, alpha=45, delta=delta, goal_radius=radius, variable_delta=delta == 3)
            assert same(mine, fresh)
        assert same(
            planner.plan(s, t, alpha=20, delta=2, goal_radius=radius),
            plan_with_protocol(grid, s, t, alpha=20, delta=2, goal_radius=radius),
        )


def test_writable_input_is_copied_and_read_only_input_is_not() -> None:
    grid = np.zeros((5, 5), bool)
    planner = GridPlanner(grid)
    grid[:, 2] = True  # the caller's later edit does not reach the planner
    assert planner.theta_star((0, 0), (4, 4)).found
    frozen = np.zeros((5, 5), bool)
    frozen.setflags(write=False)
    assert GridPlanner(frozen).blocked is frozen
    assert not planner.blocked.flags.writeable


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.floats(0.2, 0.6), st.floats(0.05, 0.9), st.booleans())
def test_labels_after_removals_equal_labelling_again(
    seed: int, density: float, share: float, label_first: bool
) -> None:
    rng = np.random.default_rng(seed)
    before = rng.random((12, 15)) < density
    freed = np.flatnonzero(before.reshape(-1) & (rng.random(before.size) < share))
    after = before.copy().reshape(-1)
    after[freed] = False
    after = after.reshape(before.shape)
    base = GridPlanner(before)
    if label_first:
        base.label_all()
    derived = base.without(after, freed)
    labels, _ = label_cells(~after)  # an independent labelling of the new grid
    everything = [(x, y) for y in range(before.shape[0]) for x in range(before.shape[1])]
    for start in free_cells(after)[:: max(1, len(free_cells(after)) // 12)]:
        expected = (labels == labels[start[1], start[0]]).reshape(-1)
        assert derived.connected(start, everything).tolist() == expected.tolist()


def test_without_rejects_cells_that_are_not_free() -> None:
    planner = GridPlanner(np.ones((2, 2), bool))
    with pytest.raises(ValueError, match="freed"):
        planner.without(np.ones((2, 2), bool), [0])
    with pytest.raises(ValueError, match="shape"):
        planner.without(np.zeros((3, 2), bool), [0])


def test_for_grid_follows_removals_from_the_base() -> None:
    walls = (Obstacle(0, shapely.box(4, 0, 5, 6), "ot1", "rock"), Obstacle(1, shapely.box(8, 0, 9, 6), "ot1", "rock"))
    grid = rasterize(Workspace((0, 0, 12, 6), obstacles=walls))
    base = GridPlanner.for_grid(grid)
    assert base.plan((1, 3), (10, 3)).status == "blocked"
    one = GridPlanner.for_grid(grid.without([0]), base)
    assert one.plan((1, 3), (6, 3)).found and one.plan((1, 3), (10, 3)).status == "blocked"
    both = GridPlanner.for_grid(grid.without([0, 1]), one)
    assert both.plan((1, 3), (10, 3)).found
    assert GridPlanner.for_grid(grid.without([0]), one) is one


def first_turn(heading: tuple[float, float], path: tuple[tuple[int, int], ...]) -> float:
    """Independent turn from a heading into the first section, by atan2."""
    (x0, y0), (x1, y1) = path[0], path[1]
    diff = math.atan2(y1 - y0, x1 - x0) - math.atan2(heading[1], heading[0])
    return abs(math.degrees(math.atan2(math.sin(diff), math.cos(diff))))


def all_turns(path: tuple[tuple[int, int], ...]) -> list[float]:
    out = []
    for a, b, c in zip(path, path[1:], path[2:]):
        diff = math.atan2(c[1] - b[1], c[0] - b[0]) - math.atan2(b[1] - a[1], b[0] - a[0])
        out.append(abs(math.degrees(math.atan2(math.sin(diff), math.cos(diff)))))
    return out


@settings(max_examples=60, deadline=None)
@given(
    st.integers(0, 10_000),
    st.floats(0.0, 0.3),
    st.floats(-360.0, 360.0),
    st.sampled_from([20.0, 30.0, 45.0, 90.0]),
    st.integers(1, 4),
    st.booleans(),
    st.booleans(),
)
def test_the_first_section_turns_at_most_alpha_from_the_start_heading(
    seed: int, density: float, heading: float, alpha: float, delta: int, smoothing: bool, as_vector: bool
) -> None:
    grid = random_grid(seed, density, (16, 16))
    cells = free_cells(grid)
    if len(cells) < 2:
        return
    rng = np.random.default_rng(seed)
    s, t = (cells[int(i)] for i in rng.choice(len(cells), 2, replace=False))
    given_heading = (math.cos(math.radians(heading)), math.sin(math.radians(heading))) if as_vector else heading
    r = GridPlanner(grid).lian(s, t, alpha=alpha, delta=delta, smoothing=smoothing, start_heading=given_heading)
    if r.found and len(r.path) >= 2:
        vec = heading_vector(heading)
        assert vec is not None
        assert first_turn(vec, r.path) <= alpha + 1e-6
        assert all(turn <= alpha + 1e-6 for turn in all_turns(r.path))
        assert r.max_turn_deg >= first_turn(vec, r.path) - 1e-6


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.floats(0.0, 0.3), st.floats(0.0, 360.0))
def test_a_heading_changes_nothing_when_every_turn_is_allowed(seed: int, density: float, heading: float) -> None:
    grid = random_grid(seed, density)
    cells = free_cells(grid)
    if len(cells) < 2:
        return
    s, t = cells[0], cells[-1]
    free = lian(grid, s, t, alpha=180, delta=2)
    facing = lian(grid, s, t, alpha=180, delta=2, start_heading=heading)
    assert (free.status, free.path, free.expansions) == (facing.status, facing.path, facing.expansions)


def test_start_heading_facing_away_is_an_angle_failure() -> None:
    corridor = np.ones((5, 30), bool)
    corridor[1:4, :] = False
    assert plan_with_protocol(corridor, (2, 2), (27, 2), alpha=30, delta=3).found
    away = plan_with_protocol(corridor, (2, 2), (27, 2), alpha=30, delta=3, start_heading=180)
    assert away.status == "angle" and "start heading" in away.reason
    along = lian(corridor, (2, 2), (27, 2), alpha=30, delta=3, start_heading=(1, 0))
    assert along.found and first_turn((1.0, 0.0), along.path) <= 30


@pytest.mark.parametrize("bad", [True, float("nan"), (0, 0), (1,), "north", (float("inf"), 0)])
def test_bad_start_heading(bad) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ValueError, match="start_heading"):
        lian(np.zeros((4, 4), bool), (0, 0), (3, 3), start_heading=bad)


def test_heading_vector_units() -> None:
    assert heading_vector(0) == (1.0, 0.0)
    assert heading_vector(-90) == (0.0, -1.0)
    assert heading_vector((0, 2)) == (0.0, 1.0)
    assert heading_vector(None) is None


def test_smoothing_a_path_that_passes_a_cell_twice_leaves_no_empty_section() -> None:
    # found by the heading property: this LIAN path loops back through (5, 1), and smoothing once
    # jumped from one visit to the other (a section of length 0, turn NaN)
    grid = random_grid(859, 0.265625, (16, 16))
    cells = free_cells(grid)
    s, t = (cells[int(i)] for i in np.random.default_rng(859).choice(len(cells), 2, replace=False))
    plain = lian(grid, s, t, alpha=45, delta=1, start_heading=0.0)
    assert plain.found and len(set(plain.path)) < len(plain.path)
    smooth = lian(grid, s, t, alpha=45, delta=1, start_heading=0.0, smoothing=True)
    assert smooth.found and all(a != b for a, b in zip(smooth.path, smooth.path[1:]))
    assert smooth.max_turn_deg <= 45 + 1e-9


def test_a_query_that_outgrows_the_buffers_answers_as_with_large_ones() -> None:
    # the kernels stop when the heap, LIAN's node arrays or state pool is full; the planner grows
    # that buffer and searches again: the answers must not depend on where that happened
    grid = random_grid(7, 0.25, (40, 40))
    cells = free_cells(grid)
    start, goal = cells[0], cells[-1]
    roomy = GridPlanner(grid)
    for buffers in ("heap", "nodes", "pool"):
        tight = GridPlanner(grid)
        scratch = tight._scratch
        if buffers == "heap":
            scratch.heap = tuple(np.empty(1, a.dtype) for a in scratch.heap)  # type: ignore[assignment]
        elif buffers == "nodes":
            scratch.nodes = tuple(np.empty(1, a.dtype) for a in scratch.nodes)  # type: ignore[assignment]
        else:
            scratch.pool = np.empty(1, np.int32)
        for name in ("theta_star", "astar", "lian"):
            a, b = getattr(tight, name)(start, goal), getattr(roomy, name)(start, goal)
            assert (a.status, a.path, a.expansions, a.generated) == (b.status, b.path, b.expansions, b.generated)
        assert len(scratch.heap[0]) > 1 and len(scratch.nodes[0]) > 1 and len(scratch.pool) > 1


@pytest.mark.parametrize(
    ("function", "method"),
    [
        ("grid.planners.astar", "astar"),
        ("grid.planners.theta_star", "theta_star"),
        ("grid.planners.lian", "lian"),
        ("grid.protocol.plan_with_protocol", "plan"),
    ],
)
def test_the_functional_planners_take_their_methods_options(function: str, method: str) -> None:
    # the functions are made from GridPlanner's methods: same options and defaults, grid first
    import importlib
    import inspect

    module, _, name = function.rpartition(".")
    planner_function = getattr(importlib.import_module(module), name)
    own = inspect.signature(getattr(GridPlanner, method)).parameters
    made = inspect.signature(planner_function).parameters
    assert list(made) == ["blocked", *list(own)[1:]]
    assert [(p.kind, p.default) for p in list(made.values())[1:]] == [
        (p.kind, p.default) for p in list(own.values())[1:]
    ]
    grid = np.zeros((4, 5), bool)
    assert same(planner_function(grid, (0, 0), (4, 3)), getattr(GridPlanner(grid), method)((0, 0), (4, 3)))
    with pytest.raises(TypeError):
        planner_function(grid, (0, 0), (4, 3), alhpa=30)
