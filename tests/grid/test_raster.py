"""Rasterisation: the open-square rule against a per-cell reference, the id layer, removal."""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from grid.raster import Grid, rasterize
from grid.workspace import Obstacle, Workspace


def reference(workspace: Workspace, geometry: shapely.Geometry) -> np.ndarray:
    """Per-cell check (slow, obviously right): the open square meets the interior."""
    out = np.zeros((workspace.height, workspace.width), dtype=bool)
    for y in range(workspace.height):
        for x in range(workspace.width):
            out[y, x] = shapely.relate_pattern(workspace.cell_box((x, y)), geometry, "T********")
    return out


def test_touching_does_not_block() -> None:
    ws = Workspace((0, 0, 4, 4), obstacles=(Obstacle(0, shapely.box(1, 1, 3, 2)),))
    grid = rasterize(ws)
    expected = np.zeros((4, 4), dtype=bool)
    expected[1, 1:3] = True
    assert (grid.blocked == expected).all()
    assert grid.owner[1, 1] == 0 and grid.owner[0, 0] == -1
    # a sliver inside one cell blocks it; a diamond touching a corner blocks only its own cells
    ws = Workspace((0, 0, 4, 4), obstacles=(Obstacle(0, shapely.box(2.1, 2.1, 2.2, 2.2)),))
    assert rasterize(ws).blocked.sum() == 1 and rasterize(ws).blocked[2, 2]


def test_inflation_and_double_outline() -> None:
    ws = Workspace((0, 0, 7, 7), agent_radius=0.6, obstacles=(Obstacle(0, shapely.box(3, 3, 4, 4), "ot1"),))
    inflated = rasterize(ws)
    bare = rasterize(ws, inflate=False)
    assert bare.blocked.sum() == 1
    # r = 0.6 reaches the 4 edge neighbours and the diagonal ones (corner distance 0 < 0.6)
    assert inflated.blocked.sum() == 9 and inflated.blocked[2:5, 2:5].all()
    outlined = rasterize(ws, inflate=False, double_outline=True)
    assert outlined.blocked.sum() == 9 and (outlined.owner[2:5, 2:5] == 0).all()
    assert outlined.without([0]).blocked.sum() == 0


def test_overlap_counts_and_owner() -> None:
    obs = (
        Obstacle(0, shapely.box(0, 0, 3, 1), "ot1"),
        Obstacle(1, shapely.box(2, 0, 5, 1)),
        Obstacle(2, shapely.box(2, 0, 4, 1), "ot2"),
    )
    grid = rasterize(Workspace((0, 0, 5, 1), obstacles=obs))
    assert grid.count.tolist() == [[1, 1, 3, 2, 1]]
    assert grid.owner.tolist() == [[0, 0, 0, 1, 1]]
    assert grid.obstacles_at((2, 0)) == (0, 1, 2)
    after = grid.without([0, 1])
    assert after.count.tolist() == [[0, 0, 1, 1, 0]]
    assert after.owner.tolist() == [[-1, -1, 2, 2, -1]]
    assert after.removed == frozenset({0, 1})
    assert after.without([0]) is after
    assert not after.blocked.flags.writeable and not after.owner.flags.writeable


@st.composite
def polygons(draw: st.DrawFn) -> shapely.Geometry:
    kind = draw(st.sampled_from(["box", "triangle", "disc", "star"]))
    cx, cy = draw(st.floats(4.5, 9.5)), draw(st.floats(4.5, 9.5))
    size = draw(st.floats(0.2, 4))
    if kind == "box":
        w, h = draw(st.integers(1, 8)) / 2, draw(st.integers(1, 8)) / 2
        return shapely.box(round(cx), round(cy), round(cx) + w, round(cy) + h)
    if kind == "triangle":
        pts = [(cx + draw(st.floats(-size, size)), cy + draw(st.floats(-size, size))) for _ in range(3)]
        poly = shapely.Polygon(pts)
        return poly if poly.is_valid and poly.area > 1e-3 else shapely.box(cx, cy, cx + 1, cy + 1)
    if kind == "disc":
        return shapely.Point(cx, cy).buffer(size)
    angles = np.linspace(0, 2 * np.pi, 11)[:-1]
    radii = np.where(np.arange(10) % 2 == 0, size, size / 3)
    return shapely.Polygon(np.stack([cx + radii * np.cos(angles), cy + radii * np.sin(angles)], axis=1))


@settings(max_examples=80, deadline=None)
@given(polygons(), st.sampled_from([0.5, 1.0]), st.sampled_from([0.0, 0.35]))
def test_matches_per_cell_reference(polygon: shapely.Geometry, res: float, radius: float) -> None:
    ws = Workspace((0, 0, 14, 14), resolution=res, agent_radius=radius, obstacles=(Obstacle(0, polygon, "ot1"),))
    grid = rasterize(ws)
    geometry = polygon if radius == 0 else polygon.buffer(radius, quad_segs=64)
    expected = reference(ws, geometry)
    if radius == 0:
        assert (grid.blocked == expected).all()
    else:
        # the grid's buffer is circumscribed: a superset of the (nearly exact) disc buffer, and no
        # cell farther than a hair from it
        assert (grid.blocked >= expected).all()
        extra = np.argwhere(grid.blocked & ~expected)
        for y, x in extra:
            assert ws.cell_box((x, y)).distance(polygon) < radius * 1.01 + 1e-9


@settings(max_examples=40, deadline=None)
@given(st.lists(polygons(), min_size=1, max_size=6), st.data(), st.booleans())
def test_removal_equals_rasterising_the_rest(shapes: list, data: st.DataObject, outline: bool) -> None:
    obstacles = tuple(Obstacle(i, p, "ot1") for i, p in enumerate(shapes))
    ws = Workspace((0, 0, 14, 14), obstacles=obstacles)
    grid = rasterize(ws, double_outline=outline)
    gone = data.draw(st.sets(st.integers(0, len(shapes) - 1)))
    after = grid.without(gone)
    # reference: only the remaining obstacles, same ids kept by making removed ones tiny elsewhere
    keep = [o for o in obstacles if o.id not in gone]
    expected_count = np.zeros(grid.shape, dtype=np.int64)
    expected_owner = np.full(grid.shape, -1)
    for o in reversed(keep):
        alone = rasterize(Workspace((0, 0, 14, 14), obstacles=(Obstacle(0, o.polygon),)), double_outline=outline)
        expected_count += alone.blocked
        expected_owner[alone.blocked] = o.id
    assert (after.count == expected_count).all()
    assert (after.owner == expected_owner).all()
    assert (after.blocked == (expected_count > 0)).all()
    for o in keep:
        ys, xs = np.divmod(after.obstacle_cells[o.id], after.shape[1])
        assert all(o.id in after.obstacles_at((int(x), int(y))) for x, y in zip(xs, ys))


def test_from_owner() -> None:
    ws = Workspace(
        (0, 0, 3, 2), obstacles=(Obstacle(0, shapely.box(0, 0, 1, 1)), Obstacle(1, shapely.box(2, 1, 3, 2), "map"))
    )
    grid = Grid.from_owner(ws, np.array([[0, -1, -1], [-1, -1, 1]]))
    assert grid.cells_of(1) == ((2, 1),)
    assert grid.without([1]).blocked.sum() == 1


def test_from_owner_without_obstacles() -> None:
    grid = Grid.from_owner(Workspace((0, 0, 2, 2)), np.full((2, 2), -1))
    assert grid.present == () and not grid.blocked.any()
    assert len(grid.geometry_index[1]) == 0
