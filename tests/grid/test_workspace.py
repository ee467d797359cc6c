"""Workspace construction, validation and coordinate conversions."""

from __future__ import annotations

import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from grid.workspace import Obstacle, Workspace


def test_size_and_conversions() -> None:
    ws = Workspace((-2.0, 1.0, 3.0, 4.0), resolution=0.5)
    assert (ws.width, ws.height) == (10, 6)
    assert ws.cell_of(-2.0, 1.0) == (0, 0)
    assert ws.cell_of(3.0, 4.0) == (9, 5)  # the far edge belongs to the last cell
    assert ws.cell_of(0.24, 2.26) == (4, 2)
    assert ws.center_of((0, 0)) == (-1.75, 1.25)
    assert ws.cell_box((1, 1)).bounds == (-1.5, 1.5, -1.0, 2.0)


def test_partial_last_cell() -> None:
    ws = Workspace((0, 0, 10.25, 3), resolution=1.0)
    assert ws.width == 11
    assert ws.cell_of(10.25, 0) == (10, 0)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        (dict(bounds=(0, 0, 0, 1)), "bounds"),
        (dict(bounds=(0, 0, float("nan"), 1)), "bounds"),
        (dict(bounds=(0, 0, 1)), "bounds"),
        (dict(bounds=(0, 0, 1, 1), resolution=0), "resolution"),
        (dict(bounds=(0, 0, 1, 1), agent_radius=-0.1), "agent_radius"),
        (dict(bounds=(0, 0, 4, 4), obstacles=(Obstacle(1, shapely.box(0, 0, 1, 1)),)), "obstacles"),
        (dict(bounds=(0, 0, 4, 4), obstacles=(Obstacle(0, shapely.box(3, 3, 5, 5)),)), "obstacles"),
        (
            dict(bounds=(0, 0, 4, 4), obstacles=(Obstacle(0, shapely.Polygon([(0, 0), (2, 2), (2, 0), (0, 2)])),)),
            "obstacles",
        ),
        (dict(bounds=(0, 0, 4, 4), obstacles=(Obstacle(0, shapely.Point(1, 1)),)), "obstacles"),
    ],
)
def test_validation_names_the_field(kwargs: dict, field: str) -> None:
    with pytest.raises(ValueError, match=f"^{field}:"):
        Workspace(**kwargs)


def test_outside_point_is_an_error() -> None:
    with pytest.raises(ValueError, match="outside"):
        Workspace((0, 0, 1, 1)).cell_of(1.5, 0.5)


def test_obstacle_lookup() -> None:
    ws = Workspace(
        (0, 0, 4, 4),
        obstacles=(Obstacle(0, shapely.box(0, 0, 1, 1), "ot1", "rock"), Obstacle(1, shapely.box(2, 2, 3, 3))),
    )
    assert ws.obstacle_by_name("rock").id == 0
    assert ws.obstacles[1].is_wall and ws.obstacles[1].label == "obstacle #1"
    with pytest.raises(KeyError):
        ws.obstacle_by_name("tree")


@settings(max_examples=60, deadline=None)
@given(
    st.floats(-50, 50),
    st.floats(-50, 50),
    st.floats(0.5, 40),
    st.floats(0.5, 40),
    st.sampled_from([0.25, 0.5, 1.0, 2.0]),
    st.floats(0, 1),
    st.floats(0, 1),
)
def test_point_lies_in_its_cell(x0: float, y0: float, w: float, h: float, res: float, u: float, v: float) -> None:
    ws = Workspace((x0, y0, x0 + w, y0 + h), resolution=res)
    x, y = x0 + u * w, y0 + v * h
    cell = ws.cell_of(x, y)
    assert 0 <= cell[0] < ws.width and 0 <= cell[1] < ws.height
    assert ws.cell_box(cell).buffer(1e-9).covers(shapely.Point(x, y))
    cx, cy = ws.center_of(cell)
    assert not ws.contains_point(cx, cy) or ws.cell_of(cx, cy) == cell
