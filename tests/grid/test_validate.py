"""Path validation on the grid and against the true geometry."""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from grid.planners import theta_star
from grid.raster import rasterize
from grid.validate import validate_path
from grid.workspace import Obstacle, Workspace


def square_world(radius: float = 0.0) -> Workspace:
    return Workspace(
        (0, 0, 6, 6), agent_radius=radius, obstacles=(Obstacle(0, shapely.box(2, 2, 4, 4), "ot1", "block"),)
    )


def test_valid_and_invalid_paths() -> None:
    grid = rasterize(square_world())
    assert validate_path(grid, [(0, 0), (5, 0), (5, 5)]) == []
    assert validate_path(grid, [(1, 1)]) == []
    errors = validate_path(grid, [(0, 0), (5, 5)])
    assert errors and "no line of sight" in errors[0]
    assert any("enters block" in e for e in errors)
    assert validate_path(grid, [(0, 0), (2, 2)])[0] == "point 1: cell (2, 2) is blocked by block"
    assert "outside" in validate_path(grid, [(0, 0), (9, 0)])[0]
    assert validate_path(grid, []) == ["the path is empty"]
    assert "not a pair of integers" in validate_path(grid, [(0.5, 1)])[0]


def test_geometry_only_sees_present_obstacles() -> None:
    grid = rasterize(square_world()).without([0])
    assert validate_path(grid, [(0, 0), (5, 5)]) == []


def test_radius_is_checked_against_true_polygons() -> None:
    ws = square_world(radius=0.6)
    grid = rasterize(ws)
    # the row y = 1 passes 0.5 from the block: too close for r = 0.6, and blocked on the grid
    bad = validate_path(grid, [(0, 1), (5, 1)])
    assert any("no line of sight" in e for e in bad)
    assert any("passes 0.5 from block (agent radius 0.6)" in e for e in bad)
    assert validate_path(grid, [(0, 1), (5, 1)], check_grid=False) == [e for e in bad if "line of sight" not in e]
    assert validate_path(grid, [(0, 0), (5, 0)]) == []
    # without inflation the grid promises only the bare polygon
    assert validate_path(rasterize(ws, inflate=False), [(0, 1), (5, 1)]) == []


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.tuples(st.integers(0, 14), st.integers(0, 14), st.integers(1, 5), st.integers(1, 5)), max_size=6),
    st.sampled_from([0.0, 0.3, 0.7]),
    st.tuples(st.integers(0, 15), st.integers(0, 15)),
    st.tuples(st.integers(0, 15), st.integers(0, 15)),
)
def test_theta_paths_validate_against_geometry(boxes: list, radius: float, start: tuple, goal: tuple) -> None:
    obstacles = tuple(
        Obstacle(i, shapely.box(x + 0.3, y + 0.2, min(x + w, 15.7), min(y + h, 15.9)), "ot1")
        for i, (x, y, w, h) in enumerate(boxes)
    )
    grid = rasterize(Workspace((0, 0, 16, 16), agent_radius=radius, obstacles=obstacles))
    if grid.blocked[start[1], start[0]]:
        return
    result = theta_star(grid.blocked, start, goal)
    if result.found:
        # a path valid on the inflated grid keeps the agent radius from the true polygons
        assert validate_path(grid, result.path) == []
        points = np.array([grid.workspace.center_of(c) for c in result.path])
        if len(points) > 1:
            line = shapely.LineString(points)
            for o in obstacles:
                assert line.distance(o.polygon) >= radius - 1e-9
