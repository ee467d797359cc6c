"""Path validation against the grid it was planned on and against the true obstacle geometry.

Two independent checks, both needed because either alone can be fooled:

* grid: every cell is on the grid and free, and every segment has exact line of sight
  (:func:`grid.los.line_of_sight`: the segment touches no closed square of a blocked cell);
* geometry: every segment between cell centres (world units) stays inside the bounds and keeps a
  distance of at least the agent radius from every present obstacle polygon (with radius 0: it must
  not enter a polygon's interior).  The radius applies when the grid was built with ``inflate``;
  a grid built without inflation only promises the bare polygons.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import cast

import numpy as np
import shapely

from grid.raster import Grid
from grid.search import path_valid_kernel, read_only
from grid.workspace import Cell

_TOLERANCE = 1e-9


def _cells(path_cells: Sequence[Sequence[int]]) -> tuple[list[Cell], list[str]]:
    cells: list[Cell] = []
    errors: list[str] = []
    for index, cell in enumerate(path_cells):
        try:
            x, y = cell
        except (TypeError, ValueError):
            errors.append(f"point {index}: {cell!r} is not a cell (x, y)")
            continue
        if not all(isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_)) for v in (x, y)):
            errors.append(f"point {index}: {cell!r} is not a pair of integers")
            continue
        cells.append((int(x), int(y)))
    return cells, errors


def validate_path(
    grid: Grid,
    path_cells: Sequence[Sequence[int]],
    *,
    check_geometry: bool = True,
    check_grid: bool = True,
) -> list[str]:
    """Every reason why ``path_cells`` is not a collision-free path on ``grid`` (``[]`` if valid).

    Parameters
    ----------
    grid : Grid
        The grid the path was planned on (removed obstacles do not count).
    path_cells : sequence of (x, y)
        Consecutive cells are joined by straight segments between their centres.
    check_geometry : bool
        Also check the true polygons (buffered by the agent radius) and the bounds.
    check_grid : bool
        Check cells and exact line of sight on ``grid.blocked``.

    Returns
    -------
    list of str
        One message per problem, in path order.

    Examples
    --------
    >>> import shapely
    >>> from grid.raster import rasterize
    >>> from grid.workspace import Obstacle, Workspace
    >>> g = rasterize(Workspace((0, 0, 3, 3), obstacles=(Obstacle(0, shapely.box(1, 1, 2, 2)),)))
    >>> validate_path(g, [(0, 0), (0, 2), (2, 2)])
    []
    >>> validate_path(g, [(0, 0), (2, 2)])[0]
    'segment 0 (0, 0) -> (2, 2): no line of sight on the grid'
    """
    cells, errors = _cells(path_cells)
    if errors:
        return errors
    if not cells:
        return ["the path is empty"]
    height, width = grid.shape
    for index, (x, y) in enumerate(cells):
        if not (0 <= x < width and 0 <= y < height):
            errors.append(f"point {index}: cell ({x}, {y}) lies outside the {width}x{height} grid")
        elif check_grid and grid.blocked[y, x]:
            names = ", ".join(grid.workspace.obstacles[i].label for i in grid.obstacles_at((x, y)))
            errors.append(f"point {index}: cell ({x}, {y}) is blocked by {names}")
    if errors:
        return errors
    if check_grid:
        # the planners' own exact test (grid.los.line_of_sight), one compiled call per failing
        # segment rather than one per segment
        blocked = read_only(grid.blocked)
        points = np.array(cells, dtype=np.int64).reshape(-1, 2)
        index = 0
        while index < len(cells) - 1:
            bad = path_valid_kernel(blocked, points[index:], 0, 0.0)
            if bad >= len(cells) - index:
                break
            a, b = cells[index + bad], cells[index + bad + 1]
            errors.append(f"segment {index + bad} {a} -> {b}: no line of sight on the grid")
            index += bad + 1
    if check_geometry:
        errors.extend(_geometry_errors(grid, cells))
    return errors


def _geometry_errors(grid: Grid, cells: list[Cell]) -> list[str]:
    workspace = grid.workspace
    errors: list[str] = []
    points = np.array([workspace.center_of(c) for c in cells], dtype=float)
    xmin, ymin, xmax, ymax = workspace.bounds
    outside = (points[:, 0] < xmin) | (points[:, 0] > xmax) | (points[:, 1] < ymin) | (points[:, 1] > ymax)
    for index in np.flatnonzero(outside):
        errors.append(f"point {index}: {tuple(points[index])} lies outside the workspace bounds")
    tree, ids = grid.geometry_index
    if len(ids) == 0:
        return errors
    pieces: np.ndarray
    if len(points) == 1:
        pieces = cast(np.ndarray, shapely.points(points))  # arrays in, an array out: points is (1, 2)
    else:
        pieces = cast(np.ndarray, shapely.linestrings(np.stack([points[:-1], points[1:]], axis=1)))
        same = np.all(points[:-1] == points[1:], axis=1)
        pieces[same] = shapely.points(points[:-1][same])
    radius = workspace.agent_radius if grid.inflate else 0.0
    if radius > 0:
        which, hits = tree.query(pieces, predicate="dwithin", distance=radius - _TOLERANCE)
    else:
        which, hits = tree.query(pieces, predicate="intersects")
        if len(which):
            polygons = tree.geometries[hits]
            inner = shapely.relate_pattern(pieces[which], polygons, "T********")
            which, hits = which[inner], hits[inner]
    order = np.lexsort((ids[hits], which))
    for segment, hit in zip(which[order], hits[order]):
        obstacle = workspace.obstacles[int(ids[hit])]
        a, b = cells[segment], cells[min(segment + 1, len(cells) - 1)]
        if radius > 0:
            distance = shapely.distance(pieces[segment], obstacle.polygon)
            errors.append(
                f"segment {segment} {a} -> {b}: passes {distance:.6g} from {obstacle.label} (agent radius {radius:g})"
            )
        else:
            errors.append(f"segment {segment} {a} -> {b}: enters {obstacle.label}")
    return errors
