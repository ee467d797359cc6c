"""Blocking-obstacle identification: hand-checked cases and brute force on random small worlds."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from fresh import fresh_outputs, importing
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy import ndimage

from grid.blocking import blocking_obstacles
from grid.planners import theta_star
from grid.raster import Grid, rasterize
from grid.workspace import Obstacle, Workspace

FOUR = ndimage.generate_binary_structure(2, 1)


def reachable(blocked: np.ndarray, start: tuple[int, int], goal: tuple[int, int], radius: float) -> bool:
    """Brute-force reference: 4-connectivity (= 8-connected without corner cutting)."""
    labels, _ = ndimage.label(~blocked, structure=FOUR)
    mine = labels[start[1], start[0]]
    if mine == 0:
        return False
    ys, xs = np.nonzero(labels == mine)
    return bool(np.any((xs - goal[0]) ** 2 + (ys - goal[1]) ** 2 <= radius * radius + 1e-9))


def wall_with_doors() -> Workspace:
    # a vertical barrier at x in [5, 6]: wall parts and two doors of different types
    obstacles = (
        Obstacle(0, shapely.box(5, 0, 6, 3), None, "wall low"),
        Obstacle(1, shapely.box(5, 3, 6, 5), "ot1", "door near"),
        Obstacle(2, shapely.box(5, 5, 6, 12), None, "wall high"),
        Obstacle(3, shapely.box(5, 12, 6, 14), "ot2", "door far"),
        Obstacle(4, shapely.box(5, 14, 6, 20), None, "wall top"),
    )
    return Workspace((0, 0, 12, 20), obstacles=obstacles)


def test_single_door_is_the_nearest_one() -> None:
    grid = rasterize(wall_with_doors())
    report = blocking_obstacles(grid, (1, 4), (10, 4))
    assert report.reachable_without
    assert [o.name for o in report.obstacles] == ["door near"]
    assert report.obstacles[0].cells == ((5, 3), (5, 4))
    assert report.obstacles[0].centroid == (5.5, 4.0)
    assert report.path_length == pytest.approx(9.0)


def test_destroyable_types_restrict_the_choice() -> None:
    grid = rasterize(wall_with_doors())
    report = blocking_obstacles(grid, (1, 4), (10, 4), destroyable_types={"ot2"})
    assert [o.name for o in report.obstacles] == ["door far"]
    assert report.path_length > 9.0
    report = blocking_obstacles(grid, (1, 4), (10, 4), destroyable_types=set())
    assert not report.reachable_without and report.obstacles == () and report.path_length is None


def test_reachable_already_and_removed_obstacles() -> None:
    grid = rasterize(wall_with_doors()).without([1])
    report = blocking_obstacles(grid, (1, 4), (10, 4))
    assert report.reachable_without and report.obstacles == ()
    assert report.path_length == pytest.approx(9.0)


def test_overlap_needs_every_owner() -> None:
    # the barrier cell column is covered by two overlapping destroyable obstacles
    obstacles = (
        Obstacle(0, shapely.box(2, 0, 3, 5), "ot1", "a"),
        Obstacle(1, shapely.box(2, 0, 3, 3), "ot1", "b"),
    )
    grid = rasterize(Workspace((0, 0, 5, 5), obstacles=obstacles))
    report = blocking_obstacles(grid, (0, 1), (4, 1))
    # going around b through a's upper part needs only a
    assert report.ids == (0,)
    report = blocking_obstacles(grid, (0, 1), (4, 1), destroyable_types={"ot1"})
    assert report.ids == (0,)


def test_wall_overlapping_a_door_is_permanent() -> None:
    obstacles = (
        Obstacle(0, shapely.box(2, 0, 3, 4), "ot1", "door"),
        Obstacle(1, shapely.box(2, 0, 3, 4)),
    )
    grid = rasterize(Workspace((0, 0, 5, 4), obstacles=obstacles))
    report = blocking_obstacles(grid, (0, 0), (4, 0))
    assert not report.reachable_without


def test_split_obstacle_is_paid_once() -> None:
    # obstacle 0 has two separate pieces, both on the only route; obstacle 1 blocks another route
    obstacles = (
        Obstacle(0, shapely.MultiPolygon([shapely.box(2, 0, 3, 3), shapely.box(6, 0, 7, 3)]), "ot1"),
        Obstacle(1, shapely.box(0, 3, 9, 4), None),
    )
    grid = rasterize(Workspace((0, 0, 9, 4), obstacles=obstacles))
    report = blocking_obstacles(grid, (0, 0), (8, 0))
    assert report.ids == (0,)


def test_goal_radius_counts_any_cell_of_the_area() -> None:
    grid = rasterize(wall_with_doors())
    # the area (radius 2.5 around (8, 16)) lies right of the barrier; the far door is the way
    report = blocking_obstacles(grid, (1, 13), (8, 16), goal_radius=2.5)
    assert [o.name for o in report.obstacles] == ["door far"]


def test_bad_start_is_an_error() -> None:
    grid = rasterize(wall_with_doors())
    with pytest.raises(ValueError, match="start"):
        blocking_obstacles(grid, (5, 1), (10, 4))
    with pytest.raises(ValueError, match="start"):
        blocking_obstacles(grid, (50, 1), (10, 4))


@st.composite
def worlds(draw: st.DrawFn) -> tuple[Grid, tuple[int, int], tuple[int, int], float, frozenset[str] | None]:
    n = draw(st.integers(1, 6))
    obstacles = []
    for i in range(n):
        x0 = draw(st.integers(0, 8)) + draw(st.sampled_from([0.0, 0.5]))
        y0 = draw(st.integers(0, 8)) + draw(st.sampled_from([0.0, 0.5]))
        w = draw(st.integers(1, 6))
        h = draw(st.integers(1, 6))
        if draw(st.booleans()):
            w = draw(st.integers(1, 2))  # thin barriers make blocking likelier
            h = draw(st.integers(4, 10))
        polygon = shapely.box(x0, y0, min(x0 + w, 10), min(y0 + h, 10))
        kind = draw(st.sampled_from([None, "ot1", "ot1", "ot2"]))
        obstacles.append(Obstacle(i, polygon, kind))
    radius = draw(st.sampled_from([0.0, 0.0, 0.3]))
    workspace = Workspace((0, 0, 10, 10), agent_radius=radius, obstacles=tuple(obstacles))
    grid = rasterize(workspace, double_outline=draw(st.booleans()) and radius == 0)
    removed = [i for i in range(n) if draw(st.integers(0, 5)) == 0]
    grid = grid.without(removed)
    free = np.argwhere(~grid.blocked)
    if len(free) == 0:
        free = np.array([[0, 0]])
    sy, sx = free[draw(st.integers(0, len(free) - 1))]
    gx, gy = draw(st.integers(0, 9)), draw(st.integers(0, 9))
    goal_radius = draw(st.sampled_from([0.0, 0.0, 1.5]))
    types = draw(st.sampled_from([None, frozenset({"ot1"})]))
    return grid, (int(sx), int(sy)), (gx, gy), goal_radius, types


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(worlds())
def test_minimum_set_against_brute_force(world: tuple) -> None:
    grid, start, goal, radius, types = world
    if grid.blocked[start[1], start[0]]:
        with pytest.raises(ValueError):
            blocking_obstacles(grid, start, goal, goal_radius=radius, destroyable_types=types)
        return
    report = blocking_obstacles(grid, start, goal, goal_radius=radius, destroyable_types=types, max_evaluations=100)
    obstacles = grid.workspace.obstacles
    candidates = [
        i for i in grid.present if obstacles[i].type is not None and (types is None or obstacles[i].type in types)
    ]
    for chosen in report.obstacles:
        assert chosen.id in candidates  # walls and non-destroyable types never appear
    works = {
        subset: reachable(grid.without(subset).blocked, start, goal, radius)
        for size in range(len(candidates) + 1)
        for subset in itertools.combinations(candidates, size)
    }
    possible = [s for s, ok in works.items() if ok]
    assert report.reachable_without == bool(possible)
    if not possible:
        assert report.obstacles == () and report.path_length is None
        return
    best = min(len(s) for s in possible)
    ids = report.ids
    assert len(ids) == best  # no smaller set exists
    assert works[ids]  # removing the set opens the goal
    for size in range(len(ids)):
        for subset in itertools.combinations(ids, size):
            assert not works[subset]  # no proper subset does
    # ties: no other minimum set gives a shorter Theta* path
    lengths = {
        s: theta_star(grid.without(s).blocked, start, goal, goal_radius=radius).length
        for s in possible
        if len(s) == best
    }
    assert report.path_length == pytest.approx(min(lengths.values()) * grid.workspace.resolution)
    assert math.isclose(lengths[ids], min(lengths.values()))


def test_the_blocking_report_is_the_same_in_fresh_processes() -> None:
    code = importing(Path(__file__)) + (
        "print(module.blocking_obstacles(module.rasterize(module.wall_with_doors()), (1, 4), (10, 9)))\n"
    )
    first, second = fresh_outputs(code)
    assert first == second and first.strip()
