"""World-level planning: conversions, start/goal checks, blocking reports, regions."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import shapely
from fresh import fresh_outputs, importing
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from grid.plan import plan_path, plan_to_region, region_cells
from grid.raster import rasterize
from grid.workspace import Obstacle, Workspace


def corridor_world() -> Workspace:
    # bounds offset from the origin and half-unit cells: conversions must use both
    obstacles = (
        Obstacle(0, shapely.box(-5, 0, -4, 2), None, "wall a"),
        Obstacle(1, shapely.box(-5, 2, -4, 4), "ot1", "obstacle 1"),
        Obstacle(2, shapely.box(-5, 4, -4, 6), None, "wall b"),
    )
    return Workspace((-10.0, 0.0, 0.0, 6.0), resolution=0.5, agent_radius=0.2, obstacles=obstacles)


def test_blocked_then_open_after_destroying() -> None:
    grid = rasterize(corridor_world())
    out = plan_path(grid, (-9.0, 1.0), (-1.0, 1.0), goal_radius=0.5)
    assert out.status == "blocked" and not out.found and out.points == ()
    assert out.blocking is not None and [o.name for o in out.blocking.obstacles] == ["obstacle 1"]
    assert out.blocking.obstacles[0].centroid == (-4.5, 3.0)
    data = json.loads(json.dumps(out.to_dict()))
    assert data["blocking"]["obstacles"][0]["name"] == "obstacle 1"
    opened = plan_path(grid.without([1]), (-9.0, 1.0), (-1.0, 1.0), goal_radius=0.5, alpha=60, delta=2)
    assert opened.found and opened.status == "ok"
    assert opened.points[0] == (-8.75, 1.25)  # centre of the start's cell
    assert np.hypot(*(np.array(opened.points[-1]) - (-1.25, 1.25))) <= 0.5 + 1e-9
    assert opened.length == pytest.approx(opened.result.length * 0.5)
    assert opened.result.max_turn_deg <= 60 + 1e-9
    assert opened.blocking is None and "blocking" not in opened.to_dict()
    assert opened.length >= out.blocking.path_length - 1e-9  # LIAN is no shorter than Theta*


def test_destroyable_types_reach_the_report() -> None:
    grid = rasterize(corridor_world())
    out = plan_path(grid, (-9.0, 1.0), (-1.0, 1.0), destroyable_types={"ot2"})
    assert out.blocking is not None and not out.blocking.reachable_without


@pytest.mark.parametrize(
    ("start", "goal", "status", "fragment"),
    [
        ((-11.0, 1.0), (-1.0, 1.0), "invalid_start", "outside the workspace"),
        ((-4.5, 1.0), (-1.0, 1.0), "invalid_start", "inside an obstacle"),
        ((-9.0, 1.0), (3.0, 1.0), "no_free_goal_cell", "goal (3, 1) lies outside"),
        ((-9.0, 1.0), (-4.6, 1.0), "no_free_goal_cell", ""),
    ],
)
def test_bad_endpoints(start: tuple, goal: tuple, status: str, fragment: str) -> None:
    out = plan_path(rasterize(corridor_world()), start, goal)
    assert out.status == status and not out.found
    assert fragment in out.result.reason


def test_bad_parameters_raise() -> None:
    grid = rasterize(corridor_world())
    with pytest.raises(ValueError, match="goal_radius"):
        plan_path(grid, (-9.0, 1.0), (-1.0, 1.0), goal_radius=-1)
    with pytest.raises(ValueError, match="alpha"):
        plan_path(grid, (-9.0, 1.0), (-1.0, 1.0), alpha=0)
    with pytest.raises(ValueError, match="algorithm"):
        plan_path(grid, (-9.0, 1.0), (-1.0, 1.0), algorithm="dijkstra")


def test_every_algorithm_finds_the_same_path_in_fresh_processes() -> None:
    code = importing(Path(__file__)) + (
        "grid = module.rasterize(module.corridor_world()).without([1])\n"
        "for algorithm in ('astar', 'theta', 'lian', 'auto'):\n"
        "    path = module.plan_path(grid, (-9.0, 1.0), (-1.0, 5.0), algorithm=algorithm, alpha=45)\n"
        "    print(algorithm, path.found, path.points, repr(path.length))\n"
    )
    first, second = fresh_outputs(code)
    assert first == second and first.count(" True ") == 4


def test_region_is_the_free_surroundings() -> None:
    ws = corridor_world()
    grid = rasterize(ws, inflate=False)
    cells = region_cells(grid, ws.obstacles[1].polygon)
    # obstacle 1 covers columns 10-11, rows 4-7; free neighbours are columns 9 and 12, rows 3-8
    assert sorted(map(tuple, cells.tolist())) == [(x, y) for x in (9, 12) for y in range(3, 9)]
    after = region_cells(grid.without([1]), ws.obstacles[1].polygon)
    assert {(10, 4), (11, 7)} <= set(map(tuple, after.tolist()))


def test_plan_to_region_goes_to_the_nearest_side() -> None:
    ws = corridor_world()
    grid = rasterize(ws)
    out = plan_to_region(grid, (-9.0, 3.5), ws.obstacles[1].polygon, algorithm="theta")
    assert out.found
    last = out.result.path[-1]
    assert last[0] < 10  # the start's side of the barrier
    # from the other side of the barrier the agent approaches from the right
    out = plan_to_region(grid, (-1.0, 3.5), ws.obstacles[1].polygon, algorithm="theta")
    assert out.found and out.result.path[-1][0] > 11


def test_plan_to_region_unreachable_reports_blocking() -> None:
    obstacles = (
        Obstacle(0, shapely.box(4, 0, 5, 10), "ot1", "fence"),
        Obstacle(1, shapely.box(7, 4, 8, 5), "ot2", "target"),
    )
    ws = Workspace((0, 0, 10, 10), obstacles=obstacles)
    out = plan_to_region(rasterize(ws), (1.5, 5.5), ws.obstacles[1].polygon)
    assert out.status == "blocked" and out.blocking is not None
    assert [o.name for o in out.blocking.obstacles] == ["fence"]


@settings(max_examples=30, deadline=None)
@given(
    st.lists(st.tuples(st.integers(0, 10), st.integers(0, 10), st.integers(1, 4), st.integers(1, 6)), max_size=5),
    st.tuples(st.integers(0, 11), st.integers(0, 11)),
    st.tuples(st.integers(0, 11), st.integers(0, 11)),
    st.sampled_from(["theta", "auto", "astar"]),
)
def test_found_iff_connected(boxes: list, start: tuple, goal: tuple, algorithm: str) -> None:
    obstacles = tuple(
        Obstacle(i, shapely.box(x, y, min(x + w, 12), min(y + h, 12)), "ot1") for i, (x, y, w, h) in enumerate(boxes)
    )
    ws = Workspace((0, 0, 12, 12), obstacles=obstacles)
    grid = rasterize(ws)
    out = plan_path(grid, ws.center_of(start), ws.center_of(goal), algorithm=algorithm, alpha=180)
    if grid.blocked[start[1], start[0]]:
        assert out.status == "invalid_start"
        return
    labels, _ = ndimage.label(~grid.blocked, structure=ndimage.generate_binary_structure(2, 1))
    connected = not grid.blocked[goal[1], goal[0]] and labels[start[1], start[0]] == labels[goal[1], goal[0]]
    if grid.blocked[goal[1], goal[0]]:
        assert out.status == "no_free_goal_cell"
    elif connected:
        # Theta* and A* are complete; LIAN (auto) may still miss a path on its discrete circle
        assert out.found if algorithm != "auto" else out.status in ("ok", "angle")
    else:
        assert out.status == "blocked" and out.blocking is not None
        assert out.blocking.reachable_without and 1 <= len(out.blocking.obstacles)


@settings(max_examples=25, deadline=None)
@given(
    st.lists(st.tuples(st.floats(1, 13), st.floats(1, 13), st.floats(0.5, 3)), min_size=1, max_size=6),
    st.sampled_from([0.0, 0.25, 0.6]),
    st.sampled_from([0.5, 1.0]),
    st.sampled_from(["lian", "auto", "theta"]),
    st.integers(0, 10_000),
)
def test_returned_paths_keep_clear_of_true_polygons(
    shapes: list, radius: float, res: float, algorithm: str, seed: int
) -> None:
    obstacles = tuple(
        Obstacle(i, shapely.Polygon([(x, y), (x + s, y + 0.3 * s), (x + 0.2 * s, y + s)]), "ot1")
        for i, (x, y, s) in enumerate(shapes)
    )
    ws = Workspace((0, 0, 16, 16), resolution=res, agent_radius=radius, obstacles=obstacles)
    grid = rasterize(ws)
    rng = np.random.default_rng(seed)
    free = np.argwhere(~grid.blocked)
    (sy, sx), (gy, gx) = free[rng.integers(len(free), size=2)]
    out = plan_path(grid, ws.center_of((sx, sy)), ws.center_of((gx, gy)), algorithm=algorithm, alpha=60, delta=3)
    if out.found and len(out.points) > 1:
        line = shapely.LineString(out.points)
        assert all(line.distance(o.polygon) >= radius - 1e-9 for o in obstacles)


def test_package_exports_resolve() -> None:
    import grid

    for name in grid.__all__:
        assert getattr(grid, name) is not None
    assert grid.plan_path is plan_path
    with pytest.raises(AttributeError):
        grid.no_such_name  # noqa: B018 (the attribute access is what is tested)


def test_importing_every_grid_module_leaves_the_package_exports_what_they_were() -> None:
    # grid.lian and grid.astar were modules named like the functions grid exports: once imported,
    # ``from grid import lian`` gave the module
    import importlib
    import pkgutil
    import types

    import grid

    for module in pkgutil.iter_modules(grid.__path__):
        importlib.import_module(f"grid.{module.name}")
    exported_modules = [name for name in grid.__all__ if isinstance(getattr(grid, name), types.ModuleType)]
    assert exported_modules == []
    from grid import astar, lian, theta_star

    assert [f.__name__ for f in (astar, lian, theta_star)] == ["astar", "lian", "theta_star"]


def test_region_of_an_inflated_obstacle_is_the_free_ring_around_its_cells() -> None:
    # agent radius of two cells: the cells next to the polygon itself are blocked by the inflation
    obstacle = Obstacle(0, shapely.box(10, 4, 12, 8), "ot1", "rock")
    ws = Workspace((0, 0, 20, 12), resolution=0.5, agent_radius=1.0, obstacles=(obstacle,))
    grid = rasterize(ws)
    cells = region_cells(grid, obstacle.polygon)
    assert len(cells) > 0
    assert not grid.blocked[cells[:, 1], cells[:, 0]].any()
    own = set(grid.obstacle_cells[0].tolist())
    width = grid.shape[1]
    for x, y in cells.tolist():  # each touches (8-neighbourhood) a cell the obstacle blocks
        assert any((y + dy) * width + (x + dx) in own for dx in (-1, 0, 1) for dy in (-1, 0, 1))
    out = plan_to_region(grid, (1.0, 1.0), obstacle.polygon)
    assert out.found and tuple(out.result.path[-1]) in set(map(tuple, cells.tolist()))


@settings(max_examples=40, deadline=None)
@given(
    st.floats(0.0, 12.0),
    st.floats(0.0, 8.0),
    st.floats(0.0, 3.0),
    st.sampled_from([0.5, 1.0]),
    st.sampled_from(["theta", "astar", "auto"]),
)
def test_circle_goal_is_exact_in_world_units(gx: float, gy: float, radius: float, res: float, algorithm: str) -> None:
    obstacle = Obstacle(0, shapely.box(5, 0, 6, 6), None, "wall")
    ws = Workspace((0.0, 0.0, 12.0, 8.0), resolution=res, obstacles=(obstacle,))
    grid = rasterize(ws)
    height, width = grid.shape
    goal_cell = ws.cell_of(gx, gy)
    # the goal cells: free cells whose centre lies in the true circle (radius 0: the goal's cell)
    expected = {
        (x, y)
        for y in range(height)
        for x in range(width)
        if not grid.blocked[y, x]
        and (
            (x, y) == goal_cell
            if radius == 0
            else np.hypot(*(np.subtract(ws.center_of((x, y)), (gx, gy)))) <= radius + 1e-9
        )
    }
    out = plan_path(grid, (0.25, 7.75), (gx, gy), goal_radius=radius, algorithm=algorithm)
    if not expected:
        assert out.status == "no_free_goal_cell"
        return
    if algorithm == "auto" and out.status == "angle":
        return  # the turn limit, not the goal area, decided (Theta* found a path)
    assert out.found, out.result.reason
    assert tuple(out.result.path[-1]) in expected
    if radius > 0:
        assert np.hypot(out.points[-1][0] - gx, out.points[-1][1] - gy) <= radius + 1e-9
