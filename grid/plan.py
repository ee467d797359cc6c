"""The world-level planning call: world coordinates in, a validated path in world coordinates out.

This is what the engine's path operators use.  It converts points to cells, runs the paper's
protocol (:func:`grid.protocol.plan_with_protocol`) on the grid, validates every returned path
against the grid and the true geometry (a failure there is a bug, so it raises), converts the path
back to world coordinates, and, when the status is ``blocked``, says which obstacles block it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from shapely.geometry.base import BaseGeometry

from grid.label import label_cells
from grid.los import as_nonnegative
from grid.query import PROTOCOL, GridPlanner
from grid.raster import Grid, dilate_cells, footprint
from grid.result import PathResult
from grid.validate import validate_path
from grid.workspace import Cell

if TYPE_CHECKING:  # the blocking analysis is imported when a query is blocked (see plan_path)
    from grid.blocking import BlockingReport

Point = tuple[float, float]


@dataclass(frozen=True)
class WorldPath:
    """A planner result in world units.

    Attributes
    ----------
    result : PathResult
        The grid result (cells, lengths in cells).
    points : tuple of (x, y)
        World coordinates of the path's cell centres.
    length : float
        Path length in world units.
    blocking : BlockingReport or None
        Filled when ``result.status == "blocked"``.

    Examples
    --------
    >>> r = PathResult(True, "ok", ((0, 0), (3, 4)), 5.0, 1, 0.0, 0.0, 2, 9, 0.001, "theta")
    >>> WorldPath(r, ((0.5, 0.5), (3.5, 4.5)), 5.0, None).to_dict()["path"]
    [[0.5, 0.5], [3.5, 4.5]]
    """

    result: PathResult
    points: tuple[Point, ...]
    length: float
    blocking: BlockingReport | None = None

    @property
    def found(self) -> bool:
        """Shortcut for ``result.found``.

        Examples
        --------
        >>> WorldPath(PathResult(False, "blocked", (), 0.0, 0, 0.0, 0.0, 0, 0, 0.0, "theta"), (), 0.0).found
        False
        """
        return self.result.found

    @property
    def status(self) -> str:
        """Shortcut for ``result.status``.

        Examples
        --------
        >>> WorldPath(PathResult(False, "blocked", (), 0.0, 0, 0.0, 0.0, 0, 0, 0.0, "theta"), (), 0.0).status
        'blocked'
        """
        return self.result.status

    def to_dict(self) -> dict[str, Any]:
        """The result's fields with ``path`` as world points, ``cells`` as grid cells, ``length``
        in world units (``length_cells`` in cells) and ``blocking`` when there is a report.

        Examples
        --------
        >>> r = PathResult(True, "ok", ((0, 0),), 0.0, 0, 0.0, 0.0, 1, 1, 0.0, "theta")
        >>> sorted(WorldPath(r, ((0.5, 0.5),), 0.0).to_dict())[:4]
        ['algorithm', 'cells', 'expansions', 'found']
        """
        data = self.result.to_dict()
        data["cells"] = data.pop("path")
        data["path"] = [[float(x), float(y)] for x, y in self.points]
        data["length_cells"] = data["length"]
        data["length"] = float(self.length)
        if self.blocking is not None:
            data["blocking"] = self.blocking.to_dict()
        return data


def _failure(status: str, algorithm: str, reason: str) -> WorldPath:
    result = PathResult(False, status, (), 0.0, 0, 0.0, 0.0, 0, 0, 0.0, algorithm, reason)
    return WorldPath(result, (), 0.0, None)


def _outside(grid: Grid, what: str, x: float, y: float) -> str | None:
    """Why the point cannot be a path's end (not finite, or outside the workspace), else None."""
    workspace = grid.workspace
    if math.isfinite(x) and math.isfinite(y) and workspace.contains_point(x, y):
        return None
    return f"{what} ({x:g}, {y:g}) lies outside the workspace {workspace.bounds!r}"


def _start_problem(grid: Grid, start_xy: Point, algorithm: str) -> WorldPath | Cell:
    """The start cell, or an ``invalid_start`` result saying why it is unusable."""
    workspace = grid.workspace
    x, y = float(start_xy[0]), float(start_xy[1])
    why = _outside(grid, "start", x, y)
    if why is not None:
        return _failure("invalid_start", algorithm, why)
    cell = workspace.cell_of(x, y)
    if grid.blocked[cell[1], cell[0]]:
        names = ", ".join(workspace.obstacles[i].label for i in grid.obstacles_at(cell))
        return _failure(
            "invalid_start",
            algorithm,
            f"start ({x:g}, {y:g}) is inside an obstacle (cell {cell} is blocked by {names})",
        )
    return cell


def _finish(grid: Grid, result: PathResult, los: str) -> tuple[tuple[Point, ...], float]:
    if not result.found:
        return (), 0.0
    errors = validate_path(grid, result.path, check_grid=(los == "exact"))
    if errors:
        raise RuntimeError(f"{result.algorithm} returned an invalid path: " + "; ".join(errors[:5]))
    workspace = grid.workspace
    points = tuple(workspace.center_of(c) for c in result.path)
    return points, result.length * workspace.resolution


def plan_path(
    grid: Grid,
    start_xy: Point,
    goal_xy: Point,
    *,
    goal_radius: float = 0.0,
    algorithm: str = PROTOCOL,
    los: str = "exact",
    destroyable_types: Iterable[str] | None = None,
    kept_obstacles: Iterable[int] = (),
    planner: GridPlanner | None = None,
    **planner_options: Any,
) -> WorldPath:
    """Plan from a world point to a goal area (centre, radius in world units) on ``grid``.

    Parameters
    ----------
    grid : Grid
    start_xy, goal_xy : (x, y)
        World coordinates; the cells containing them are used.
    goal_radius : float
        World units: the goal cells are the free cells whose centre lies within this distance of
        ``goal_xy`` itself (0: the cell containing ``goal_xy``).
    algorithm : {"auto", "astar", "theta", "lian"}
        ``auto`` is the paper's protocol (Theta* first, then LIAN).
    los : {"exact", "bresenham"}
        The line-of-sight test, of the planners and of the returned path's validation.
    destroyable_types : iterable of str, optional
        For the blocking report (None: every typed obstacle counts as destroyable).
    kept_obstacles : iterable of int
        Obstacle ids the blocking report must not remove (see :func:`grid.blocking.blocking_obstacles`).
    planner : GridPlanner, optional
        A planner bound to ``grid.blocked`` (:meth:`grid.query.GridPlanner.for_grid`), reused across
        calls on the same obstacle state; None makes one for this call.
    **planner_options
        ``alpha``, ``delta`` (cells), ``hweight``, ``variable_delta``, ``smoothing``,
        ``step_limit``, ``start_heading`` of :meth:`grid.query.GridPlanner.plan`, with its defaults.

    Returns
    -------
    WorldPath
        Status ``invalid_start`` when the start lies outside the workspace or inside an obstacle,
        ``no_free_goal_cell`` when the goal centre lies outside the workspace; a blocking report
        when ``blocked``.

    Raises
    ------
    ValueError
        For a bad parameter (negative radius, alpha out of range, unknown algorithm, ...).
    RuntimeError
        If a planner returned a path that fails validation (a bug, never a user error).

    Examples
    --------
    >>> import shapely
    >>> from grid.raster import rasterize
    >>> from grid.workspace import Obstacle, Workspace
    >>> ws = Workspace((0, 0, 10, 10), obstacles=(Obstacle(0, shapely.box(4, 0, 6, 10), "ot1", "wall"),))
    >>> out = plan_path(rasterize(ws), (1.5, 1.5), (8.5, 8.5))
    >>> out.status, [o.name for o in out.blocking.obstacles]
    ('blocked', ['wall'])
    >>> plan_path(rasterize(ws).without([0]), (1.5, 1.5), (8.5, 8.5), algorithm="theta").points
    ((1.5, 1.5), (8.5, 8.5))
    """
    radius = as_nonnegative(goal_radius, "goal_radius")
    start = _start_problem(grid, start_xy, algorithm)
    if isinstance(start, WorldPath):
        return start
    workspace = grid.workspace
    gx, gy = float(goal_xy[0]), float(goal_xy[1])
    why = _outside(grid, "goal", gx, gy)
    if why is not None:
        return _failure("no_free_goal_cell", algorithm, why)
    goal = workspace.cell_of(gx, gy)
    radius_cells = radius / workspace.resolution
    # The goal area is measured from the true centre, not from its cell's centre: every goal cell's
    # centre (where the agent stops) lies inside the circle given in world units.
    cx, cy = workspace.center_of(goal)
    ox, oy = (min(0.5, max(-0.5, (v - c) / workspace.resolution)) for v, c in ((gx, cx), (gy, cy)))
    offset = (ox, oy)
    if planner is None:
        planner = GridPlanner(grid.blocked)  # read-only: no copy
    result = planner.plan(
        start,
        goal,
        goal_radius=radius_cells,
        algorithm=algorithm,
        los=los,
        goal_offset=offset,
        **planner_options,
    )
    points, length = _finish(grid, result, los)
    blocking = None
    if result.status == "blocked":
        # imported here: a query that finds its path (signworld path, most of a plan's) never
        # needs the blocking analysis
        from grid.blocking import blocking_obstacles

        blocking = blocking_obstacles(
            grid,
            start,
            goal,
            goal_radius=radius_cells,
            destroyable_types=destroyable_types,
            goal_offset=offset,
            kept=kept_obstacles,
        )
    return WorldPath(result, points, length, blocking)


def region_cells(grid: Grid, polygon: BaseGeometry) -> np.ndarray:
    """Cells ``(x, y)`` from which a place given as a polygon is reached: the free cells among the
    cells the polygon would block on this grid (inflated / outlined like the grid's obstacles) and
    their 8 neighbours, row-major.

    Examples
    --------
    >>> import shapely
    >>> from grid.raster import rasterize
    >>> from grid.workspace import Obstacle, Workspace
    >>> ws = Workspace((0, 0, 3, 1), obstacles=(Obstacle(0, shapely.box(1, 0, 2, 1), "ot1"),))
    >>> region_cells(rasterize(ws), ws.obstacles[0].polygon).tolist()
    [[0, 0], [2, 0]]
    """
    workspace = grid.workspace
    height, width = grid.shape
    flat = footprint(workspace, polygon, inflate=grid.inflate, double_outline=grid.double_outline)
    if len(flat) == 0:
        # a point or a line: the cell holding a point of it
        point = polygon.representative_point()
        if not workspace.contains_point(point.x, point.y):
            return np.empty((0, 2), dtype=np.int64)
        cx, cy = workspace.cell_of(point.x, point.y)
        flat = np.array([cy * width + cx], dtype=np.int64)
    around = dilate_cells(flat, width, height)
    around = around[~grid.blocked.reshape(-1)[around]]
    ys, xs = np.divmod(around, width)
    return np.stack([xs, ys], axis=1).astype(np.int64).reshape(-1, 2)


def plan_to_region(
    grid: Grid,
    start_xy: Point,
    polygon: BaseGeometry,
    *,
    max_candidates: int = 8,
    planner: GridPlanner | None = None,
    **options: Any,
) -> WorldPath:
    """Plan to a place given as a polygon (e.g. where an obstacle stands, to destroy it).

    The goal is any cell of :func:`region_cells` (the polygon's free surroundings, or its own cells
    once they are free).  Choice, deterministic: the candidates connected to the start (the same
    4-connected free component, i.e. reachable) are tried in order of Euclidean distance from the
    start cell (ties by row, then column), up to ``max_candidates`` planner runs, and the first path
    found is returned; if none is found the first attempt's result is returned (e.g. ``angle``).  If
    no candidate is connected (the start is shut in), the candidates are those that removing
    destroyable obstacles *other than the ones standing on the polygon* would connect: the place is
    approached from where one can stand next to it, never through it (the obstacle a move goes to
    destroy is not in its blocking set).  They are planned to in the same order, with those
    obstacles kept, until one has a blocking report that opens it (else the first report is
    returned; when no candidate can be connected at all, the report is ``unreachable``).

    Parameters
    ----------
    grid : Grid
    start_xy : (x, y)
        World coordinates.
    polygon : shapely geometry
        The place (world units).
    max_candidates : int
        Bound on the planner runs.
    planner : GridPlanner, optional
        As for :func:`plan_path`; also answers which candidates are connected to the start.
    **options
        As for :func:`plan_path` (``goal_radius`` is not accepted: the region is the goal).

    Returns
    -------
    WorldPath

    Examples
    --------
    >>> import shapely
    >>> from grid.raster import rasterize
    >>> from grid.workspace import Obstacle, Workspace
    >>> ws = Workspace((0, 0, 10, 3), obstacles=(Obstacle(0, shapely.box(6, 0, 7, 3), "ot1", "rock"),))
    >>> plan_to_region(rasterize(ws), (0.5, 1.5), ws.obstacles[0].polygon).result.path[-1]
    (5, 1)
    """
    if "goal_radius" in options:
        raise ValueError("goal_radius: not accepted by plan_to_region (the region is the goal)")
    if max_candidates < 1:
        raise ValueError(f"max_candidates: expected an integer >= 1, got {max_candidates!r}")
    algorithm = str(options.get("algorithm", PROTOCOL))
    start = _start_problem(grid, start_xy, algorithm)
    if isinstance(start, WorldPath):
        return start
    workspace = grid.workspace
    cells = region_cells(grid, polygon)
    if len(cells) == 0:
        point = polygon.representative_point()
        return _failure(
            "no_free_goal_cell",
            algorithm,
            f"no free cell lies in or next to the region around ({point.x:g}, {point.y:g})",
        )
    if planner is None:
        planner = GridPlanner(grid.blocked)  # read-only: no copy
    connected = planner.connected(start, cells)
    kept: tuple[int, ...] = ()
    if connected.any():
        pool = cells[connected]
    else:
        kept = _standing_on(grid, polygon)
        pool = _reachable_once_opened(grid, start, cells, options.get("destroyable_types"), kept)
        if len(pool) == 0:
            pool = cells  # nothing opens the way: the first report says it is unreachable
    distance = np.hypot(pool[:, 0] - start[0], pool[:, 1] - start[1])
    order = np.lexsort((pool[:, 0], pool[:, 1], distance))
    first: WorldPath | None = None
    for index in order[:max_candidates]:
        cell = (int(pool[index, 0]), int(pool[index, 1]))
        attempt = plan_path(grid, start_xy, workspace.center_of(cell), kept_obstacles=kept, planner=planner, **options)
        if first is None:
            first = attempt
        if attempt.found:
            return attempt
        if not connected.any() and attempt.blocking is not None and attempt.blocking.obstacles:
            return attempt
    assert first is not None
    return first


def _standing_on(grid: Grid, polygon: BaseGeometry) -> tuple[int, ...]:
    """Ids of the present obstacles that cover cells of the polygon's own footprint."""
    flat = footprint(grid.workspace, polygon, inflate=grid.inflate, double_outline=grid.double_outline)
    if len(flat) == 0:
        return ()
    _, ids = grid.covering(np.asarray(flat, dtype=np.int64))
    return tuple(sorted({int(i) for i in ids}))


def _reachable_once_opened(
    grid: Grid, start: Cell, cells: np.ndarray, destroyable_types: Any, kept: tuple[int, ...]
) -> np.ndarray:
    """The ``cells`` connected to ``start`` once every destroyable obstacle but ``kept`` is gone."""
    from grid.blocking import destroyable_mask

    mask = destroyable_mask(grid, destroyable_types, kept)
    opened = grid.without(i for i in grid.present if mask[i])
    labels, _ = label_cells(~opened.blocked)
    reached: np.ndarray = cells[labels[cells[:, 1], cells[:, 0]] == labels[start[1], start[0]]]
    return reached
