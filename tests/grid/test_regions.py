"""grid.regions gives, for every removal set, exactly the labels of a flood fill of the grid with
those obstacles removed (the flood fill is the oracle)."""

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from grid.label import label_cells
from grid.raster import rasterize
from grid.regions import RemovalRegions
from grid.workspace import Obstacle, Workspace

boxes = st.tuples(st.integers(0, 11), st.integers(0, 9), st.integers(1, 6), st.integers(1, 6))


def _workspace(rects: list[tuple[int, int, int, int]], radius: float) -> Workspace:
    obstacles = tuple(
        Obstacle(i, shapely.box(x, y, min(x + w, 12), min(y + h, 10)), f"ot{i % 3}")
        for i, (x, y, w, h) in enumerate(rects)
    )
    return Workspace((0, 0, 12, 10), obstacles=obstacles, agent_radius=radius)


@settings(max_examples=60, deadline=None)
@given(st.lists(boxes, min_size=1, max_size=7), st.sampled_from([0.0, 0.4, 1.0]), st.data())
def test_labels_equal_a_flood_fill_of_the_grid_without_the_removed(rects, radius, data) -> None:
    grid = rasterize(_workspace(rects, radius))
    regions = RemovalRegions(grid)
    for _ in range(4):
        removed = data.draw(st.frozensets(st.integers(0, len(rects) - 1)))
        expected, _ = label_cells(~grid.without(removed).blocked)
        np.testing.assert_array_equal(regions.labels(removed), expected)


def test_overlapping_obstacles_free_their_shared_cells_only_when_both_are_removed() -> None:
    # two overlapping bars across the workspace: the overlap stays blocked until both go
    grid = rasterize(_workspace([(2, 0, 2, 10), (3, 0, 2, 10)], 0.0))
    regions = RemovalRegions(grid)
    assert regions.labels({0}).max() == 2
    assert regions.labels({1}).max() == 2
    assert regions.labels({0, 1}).max() == 1


def test_a_grid_with_removed_obstacles_starts_from_them() -> None:
    grid = rasterize(_workspace([(2, 0, 1, 10), (6, 0, 1, 10)], 0.0)).without([0])
    regions = RemovalRegions(grid)
    np.testing.assert_array_equal(regions.labels(()), label_cells(~grid.blocked)[0])
    np.testing.assert_array_equal(regions.labels({1}), label_cells(~grid.without([1]).blocked)[0])
