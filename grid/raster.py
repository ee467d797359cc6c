"""Rasterisation of a :class:`~grid.workspace.Workspace` into an occupancy grid with an obstacle-id layer.

A cell is untraversable iff its *open* square shares a point with the *interior* of an obstacle
(buffered by the agent radius when inflating): touching an obstacle along an edge or at a corner
does not block a cell, any positive-area overlap does.  Per obstacle, cells whose centre lies in the
interior are blocked outright (``shapely.contains_xy``); only the remaining cells of its bounding
box are tested exactly as boxes (``intersects`` and not ``touches``, on a prepared geometry), so the
work is vectorised and proportional to the obstacle's bounding box, never a Python loop over cells.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cached_property
from types import MappingProxyType

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from grid.workspace import Cell, Workspace

# GEOS puts buffer vertices on the true circle, so the polygon is inscribed in the exact
# Minkowski sum.  Scaling the radius by 1/cos(pi / (4 * quad_segs)) makes it circumscribed: every
# point closer than r to the obstacle is then inside the inflated polygon (conservative).
_QUAD_SEGS = 8
_BUFFER_SCALE = 1.0 / math.cos(math.pi / (4 * _QUAD_SEGS))


def _readonly(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


def _expand_ranges(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Concatenation of ``arange(lo[i], hi[i])`` for all i, vectorised."""
    lengths = hi - lo
    total = int(lengths.sum())
    if total == 0:
        return np.empty(0, dtype=np.int64)
    starts = np.repeat(lo - np.concatenate(([0], np.cumsum(lengths)[:-1])), lengths)
    return starts + np.arange(total, dtype=np.int64)


@dataclass(frozen=True, eq=False)
class Grid:
    """The occupancy grid of a workspace, with the obstacle(s) behind every untraversable cell.

    Arrays are indexed ``[y, x]`` and read-only.  Build one with :func:`rasterize` (polygons) or
    :meth:`Grid.from_owner` (a label image, e.g. a MovingAI map).

    Attributes
    ----------
    workspace : Workspace
    blocked : numpy.ndarray
        bool ``[H, W]``, what the planners use (``count > 0``).
    count : numpy.ndarray
        uint16 ``[H, W]``, how many present obstacles (after inflation / outlining) cover a cell.
    owner : numpy.ndarray
        int32 ``[H, W]``, lowest id of a present obstacle covering the cell, ``-1`` if free.
    obstacle_cells : Mapping[int, numpy.ndarray]
        obstacle id -> sorted flat indices (``y * W + x``) of the cells it covers, for every
        obstacle, removed ones included (so that a destroyed obstacle's cells stay known).
    removed : frozenset of int
        Ids removed so far (see :meth:`without`).
    inflate, double_outline : bool
        How the grid was built.

    Examples
    --------
    >>> import shapely
    >>> from grid.workspace import Obstacle
    >>> ws = Workspace((0, 0, 4, 3), obstacles=(Obstacle(0, shapely.box(1, 0, 3, 1), "ot1"),))
    >>> g = rasterize(ws)
    >>> g.blocked.astype(int).tolist()
    [[0, 1, 1, 0], [0, 0, 0, 0], [0, 0, 0, 0]]
    >>> int(g.without([0]).blocked.sum())
    0
    """

    workspace: Workspace
    blocked: np.ndarray
    count: np.ndarray
    owner: np.ndarray
    obstacle_cells: Mapping[int, np.ndarray]
    removed: frozenset[int]
    inflate: bool
    double_outline: bool

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)``.

        Examples
        --------
        >>> rasterize(Workspace((0, 0, 5, 2))).shape
        (2, 5)
        """
        return self.blocked.shape

    @property
    def present(self) -> tuple[int, ...]:
        """Ids of the obstacles not removed, ascending.

        Examples
        --------
        >>> rasterize(Workspace((0, 0, 5, 2))).present
        ()
        """
        return tuple(i for i in sorted(self.obstacle_cells) if i not in self.removed)

    @cached_property
    def _pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """(flat cell, obstacle id) of every present coverage, sorted by cell then id."""
        ids = self.present
        if not ids:
            return np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int32)
        flat = np.concatenate([self.obstacle_cells[i] for i in ids])
        owners = np.repeat(np.asarray(ids, dtype=np.int32), [len(self.obstacle_cells[i]) for i in ids])
        order = np.argsort(flat, kind="stable")  # stable keeps ids ascending within a cell
        return flat[order], owners[order]

    @cached_property
    def geometry_index(self) -> tuple[shapely.STRtree, np.ndarray]:
        """An STRtree over the true polygons of the present obstacles, and their ids (tree order).

        Examples
        --------
        >>> tree, ids = rasterize(Workspace((0, 0, 2, 2))).geometry_index
        >>> ids.tolist()
        []
        """
        ids = np.asarray(self.present, dtype=np.int64)
        polygons = [self.workspace.obstacles[i].polygon for i in ids]
        return shapely.STRtree(polygons), ids

    def covering(self, flat_cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """All (cell index into ``flat_cells``, obstacle id) coverages of the given flat cells.

        Examples
        --------
        >>> import shapely
        >>> from grid.workspace import Obstacle
        >>> ws = Workspace((0, 0, 2, 1), obstacles=(Obstacle(0, shapely.box(0, 0, 1, 1)),))
        >>> [a.tolist() for a in rasterize(ws).covering(np.array([0, 1]))]
        [[0], [0]]
        """
        flat_sorted, ids_sorted = self._pairs
        cells = np.asarray(flat_cells, dtype=np.int64)
        lo = np.searchsorted(flat_sorted, cells, side="left")
        hi = np.searchsorted(flat_sorted, cells, side="right")
        which = np.repeat(np.arange(len(cells)), hi - lo)
        return which, ids_sorted[_expand_ranges(lo, hi)]

    def obstacles_at(self, cell: Cell) -> tuple[int, ...]:
        """Ids of the present obstacles covering ``cell`` (ascending; ``()`` if free).

        Examples
        --------
        >>> import shapely
        >>> from grid.workspace import Obstacle
        >>> obs = (Obstacle(0, shapely.box(0, 0, 2, 1)), Obstacle(1, shapely.box(1, 0, 3, 1), "ot1"))
        >>> rasterize(Workspace((0, 0, 3, 1), obstacles=obs)).obstacles_at((1, 0))
        (0, 1)
        """
        x, y = int(cell[0]), int(cell[1])
        height, width = self.shape
        if not (0 <= x < width and 0 <= y < height):
            raise ValueError(f"cell {cell!r} lies outside the {width}x{height} grid")
        if self.count[y, x] == 0:
            return ()
        _, ids = self.covering(np.array([y * width + x]))
        return tuple(int(i) for i in ids)

    def cells_of(self, obstacle_id: int) -> tuple[Cell, ...]:
        """The cells ``(x, y)`` covered by an obstacle (also after it was removed).

        Examples
        --------
        >>> import shapely
        >>> from grid.workspace import Obstacle
        >>> ws = Workspace((0, 0, 3, 2), obstacles=(Obstacle(0, shapely.box(1, 1, 3, 2)),))
        >>> rasterize(ws).cells_of(0)
        ((1, 1), (2, 1))
        """
        flat = self.obstacle_cells[obstacle_id]
        width = self.shape[1]
        return tuple((int(f % width), int(f // width)) for f in flat)

    def without(self, ids: Iterable[int]) -> Grid:
        """A new grid with the given obstacles removed (destroyed), updated incrementally.

        Only the cells of those obstacles are touched: their counts drop and their owners are
        recomputed from the obstacles still covering them.  Ids already removed are ignored.

        Raises
        ------
        KeyError
            For an unknown obstacle id.

        Examples
        --------
        >>> import shapely
        >>> from grid.workspace import Obstacle
        >>> obs = (Obstacle(0, shapely.box(0, 0, 2, 1)), Obstacle(1, shapely.box(1, 0, 3, 1), "ot1"))
        >>> g = rasterize(Workspace((0, 0, 3, 1), obstacles=obs)).without([0])
        >>> g.owner.tolist(), sorted(g.removed)
        ([[-1, 1, 1]], [0])
        """
        wanted = {int(i) for i in ids}
        for i in sorted(wanted):
            if i not in self.obstacle_cells:
                raise KeyError(f"no obstacle with id {i}")
        new = sorted(wanted - self.removed)
        if not new:
            return self
        freed = np.concatenate([self.obstacle_cells[i] for i in new])
        count = self.count.copy().reshape(-1)
        np.subtract.at(count, freed, 1)
        owner = self.owner.copy().reshape(-1)
        affected = np.unique(freed)
        owner[affected] = -1
        still = affected[count[affected] > 0]
        if len(still):
            which, owners = self.covering(still)
            keep = ~np.isin(owners, np.asarray(new, dtype=np.int32))
            which, owners = which[keep], owners[keep]
            # coverages come sorted by cell then id: the first per cell is its lowest remaining id
            first = np.unique(which, return_index=True)[1]
            owner[still[which[first]]] = owners[first]
        shape = self.shape
        return Grid(
            workspace=self.workspace,
            blocked=_readonly((count > 0).reshape(shape)),
            count=_readonly(count.reshape(shape)),
            owner=_readonly(owner.reshape(shape)),
            obstacle_cells=self.obstacle_cells,
            removed=self.removed | frozenset(new),
            inflate=self.inflate,
            double_outline=self.double_outline,
        )

    @classmethod
    def from_owner(cls, workspace: Workspace, owner: np.ndarray) -> Grid:
        """A grid straight from a label image (``owner[y, x]`` = obstacle id, ``-1`` free), without
        rasterising polygons: how a MovingAI map becomes a grid (each component is one obstacle).

        Raises
        ------
        ValueError
            When the shape does not match the workspace or a label is not an obstacle id.

        Examples
        --------
        >>> import shapely
        >>> from grid.workspace import Obstacle
        >>> ws = Workspace((0, 0, 2, 1), obstacles=(Obstacle(0, shapely.box(1, 0, 2, 1)),))
        >>> Grid.from_owner(ws, np.array([[-1, 0]])).blocked.tolist()
        [[False, True]]
        """
        labels = np.asarray(owner)
        shape = (workspace.height, workspace.width)
        if labels.shape != shape:
            raise ValueError(f"owner: shape {labels.shape} does not match the workspace grid {shape}")
        labels = labels.astype(np.int32)
        count_obstacles = len(workspace.obstacles)
        if labels.size and (labels.min() < -1 or labels.max() >= count_obstacles):
            raise ValueError(f"owner: labels must lie in -1..{count_obstacles - 1}")
        flat = np.flatnonzero(labels.reshape(-1) >= 0)
        ids = labels.reshape(-1)[flat]
        order = np.argsort(ids, kind="stable")
        sizes = np.bincount(ids, minlength=count_obstacles)
        parts = np.split(flat[order], np.cumsum(sizes)[:-1]) if count_obstacles else []
        cells = {i: _readonly(part.astype(np.int64)) for i, part in enumerate(parts)}
        return cls(
            workspace=workspace,
            blocked=_readonly(labels >= 0),
            count=_readonly((labels >= 0).astype(np.uint16)),
            owner=_readonly(labels),
            obstacle_cells=MappingProxyType(cells),
            removed=frozenset(),
            inflate=False,
            double_outline=False,
        )


def polygon_cells(workspace: Workspace, geometry: BaseGeometry) -> np.ndarray:
    """Sorted flat indices of the cells whose open square meets the interior of ``geometry``.

    Examples
    --------
    >>> polygon_cells(Workspace((0, 0, 3, 3)), shapely.box(0.5, 0.5, 1.0, 2.0)).tolist()
    [0, 3]
    """
    if geometry.is_empty:
        return np.empty(0, dtype=np.int64)
    xmin, ymin, _, _ = workspace.bounds
    res = workspace.resolution
    width, height = workspace.width, workspace.height
    gx0, gy0, gx1, gy1 = geometry.bounds
    # Cells whose open interval overlaps the bounds; rounding can only add candidates, which the
    # exact test below rejects.
    i0 = max(0, math.floor((gx0 - xmin) / res))
    i1 = min(width - 1, math.ceil((gx1 - xmin) / res) - 1)
    j0 = max(0, math.floor((gy0 - ymin) / res))
    j1 = min(height - 1, math.ceil((gy1 - ymin) / res) - 1)
    if i0 > i1 or j0 > j1:
        return np.empty(0, dtype=np.int64)
    cols = np.arange(i0, i1 + 1)
    rows = np.arange(j0, j1 + 1)
    grid_x, grid_y = np.meshgrid(cols, rows)
    cx, cy = grid_x.ravel(), grid_y.ravel()
    shapely.prepare(geometry)
    hit = shapely.contains_xy(geometry, xmin + (cx + 0.5) * res, ymin + (cy + 0.5) * res)
    rest = np.flatnonzero(~hit)
    if len(rest):
        x0 = xmin + cx[rest] * res
        y0 = ymin + cy[rest] * res
        boxes = shapely.box(x0, y0, x0 + res, y0 + res)
        meets = shapely.intersects(geometry, boxes)
        rest, x0, y0, boxes = rest[meets], x0[meets], y0[meets], boxes[meets]
        # a corner strictly inside settles it cheaply; only the others need the costlier touches
        corner = np.zeros(len(rest), dtype=bool)
        for dx, dy in ((0, 0), (res, 0), (0, res), (res, res)):
            corner |= shapely.contains_xy(geometry, x0 + dx, y0 + dy)
        unsure = np.flatnonzero(~corner)
        corner[unsure] = ~shapely.touches(geometry, boxes[unsure])
        hit[rest] = corner
    flat = cy[hit].astype(np.int64) * width + cx[hit]
    return np.sort(flat)


def dilate_cells(flat: np.ndarray, width: int, height: int) -> np.ndarray:
    """The cells (flat indices) and their 8 neighbours on a ``width x height`` grid, sorted, unique:
    the paper's double outline.

    Examples
    --------
    >>> dilate_cells(np.array([0]), 3, 2).tolist()
    [0, 1, 3, 4]
    """
    if len(flat) == 0:
        return flat
    y, x = np.divmod(flat, width)
    offsets = np.array([(dx, dy) for dy in (-1, 0, 1) for dx in (-1, 0, 1)])
    nx = (x[:, None] + offsets[:, 0]).ravel()
    ny = (y[:, None] + offsets[:, 1]).ravel()
    inside = (nx >= 0) & (nx < width) & (ny >= 0) & (ny < height)
    return np.unique(ny[inside] * width + nx[inside])


def _assemble(workspace: Workspace, cells: dict[int, np.ndarray], inflate: bool, double_outline: bool) -> Grid:
    height, width = workspace.height, workspace.width
    ids = sorted(cells)
    flat = np.concatenate([cells[i] for i in ids]) if ids else np.empty(0, dtype=np.int64)
    owners = np.repeat(np.asarray(ids, dtype=np.int32), [len(cells[i]) for i in ids])
    count = np.bincount(flat, minlength=height * width).astype(np.uint16)
    owner = np.full(height * width, -1, dtype=np.int32)
    # reversed assignment: for a cell listed several times the last write wins, i.e. the lowest id
    owner[flat[::-1]] = owners[::-1]
    return Grid(
        workspace=workspace,
        blocked=_readonly((count > 0).reshape(height, width)),
        count=_readonly(count.reshape(height, width)),
        owner=_readonly(owner.reshape(height, width)),
        obstacle_cells=MappingProxyType({i: _readonly(cells[i]) for i in ids}),
        removed=frozenset(),
        inflate=inflate,
        double_outline=double_outline,
    )


def rasterize(workspace: Workspace, *, inflate: bool = True, double_outline: bool = False) -> Grid:
    """Rasterise the workspace's obstacles into a :class:`Grid`.

    Parameters
    ----------
    workspace : Workspace
    inflate : bool
        Buffer every obstacle by the agent radius first (cells the agent's centre must avoid).
        The buffer is slightly circumscribed, so inflation never under-approximates.
    double_outline : bool
        The paper's rule: also block the 8 neighbours of every blocked cell; the extra cells are
        attributed to the obstacle(s) that caused them, so removing an obstacle frees them too.

    Returns
    -------
    Grid

    Examples
    --------
    >>> import shapely
    >>> from grid.workspace import Obstacle
    >>> ws = Workspace((0, 0, 5, 5), obstacles=(Obstacle(0, shapely.box(2, 2, 3, 3)),))
    >>> int(rasterize(ws).blocked.sum()), int(rasterize(ws, double_outline=True).blocked.sum())
    (1, 9)
    """
    cells = {
        obstacle.id: footprint(workspace, obstacle.polygon, inflate=inflate, double_outline=double_outline)
        for obstacle in workspace.obstacles
    }
    return _assemble(workspace, cells, inflate, double_outline)


def footprint(
    workspace: Workspace, geometry: BaseGeometry, *, inflate: bool = True, double_outline: bool = False
) -> np.ndarray:
    """Sorted flat indices of the cells a geometry makes untraversable, as :func:`rasterize` does.

    Examples
    --------
    >>> ws = Workspace((0, 0, 5, 5), agent_radius=0.5)
    >>> len(footprint(ws, shapely.box(2, 2, 3, 3))), len(footprint(ws, shapely.box(2, 2, 3, 3), inflate=False))
    (9, 1)
    """
    radius = workspace.agent_radius if inflate else 0.0
    if radius > 0:
        geometry = shapely.buffer(geometry, radius * _BUFFER_SCALE, quad_segs=_QUAD_SEGS)
    flat = polygon_cells(workspace, geometry)
    if double_outline:
        flat = dilate_cells(flat, workspace.width, workspace.height)
    return flat
