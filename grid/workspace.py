"""The workspace U of the paper: a rectangle of world coordinates with typed polygonal obstacles.

World units throughout.  The grid laid over it has square cells of side ``resolution``; cell
``(x, y)`` is column ``x`` and row ``y``, row 0 covering ``[ymin, ymin + res)`` (y grows with the
row index; for a MovingAI map this is simply the file's line number).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely

Cell = tuple[int, int]


@dataclass(frozen=True)
class Obstacle:
    """One obstacle of the workspace.

    Attributes
    ----------
    id : int
        Index of the obstacle in :attr:`Workspace.obstacles` (0..M-1).
    polygon : shapely.Polygon or shapely.MultiPolygon
        Its true geometry in world units (a map component touching itself at a corner is a
        MultiPolygon).
    type : str or None
        Obstacle type (``ot1``, ...); ``None`` is a wall, which nobody can destroy.
    name : str or None
        Human name, e.g. the obstacle sign's name ``"obstacle 1"``.

    Examples
    --------
    >>> Obstacle(0, shapely.box(1, 1, 2, 3), "ot1", "obstacle 1").polygon.area
    2.0
    """

    id: int
    polygon: shapely.Polygon | shapely.MultiPolygon
    type: str | None = None
    name: str | None = None

    @property
    def is_wall(self) -> bool:
        """True for an indestructible obstacle (no type).

        Examples
        --------
        >>> Obstacle(0, shapely.box(0, 0, 1, 1)).is_wall
        True
        """
        return self.type is None

    @property
    def label(self) -> str:
        """The name when there is one, else ``obstacle #id``.

        Examples
        --------
        >>> Obstacle(3, shapely.box(0, 0, 1, 1)).label
        'obstacle #3'
        """
        return self.name if self.name is not None else f"obstacle #{self.id}"


@dataclass(frozen=True)
class Workspace:
    """The rectangle ``[xmin, xmax] x [ymin, ymax]``, the grid resolution, the agents' radius and the
    obstacles.

    Raises
    ------
    ValueError
        From construction, naming the offending field: empty or non-finite ``bounds``,
        ``resolution <= 0``, ``agent_radius < 0``, obstacle ids not ``0..M-1``, an invalid or empty
        polygon, or one not inside the bounds.

    Examples
    --------
    >>> ws = Workspace((0.0, 0.0, 10.0, 5.0), resolution=0.5)
    >>> ws.width, ws.height
    (20, 10)
    >>> ws.cell_of(3.2, 1.0)
    (6, 2)
    >>> ws.center_of((6, 2))
    (3.25, 1.25)
    """

    bounds: tuple[float, float, float, float]
    resolution: float = 1.0
    agent_radius: float = 0.0
    obstacles: tuple[Obstacle, ...] = ()

    def __post_init__(self) -> None:
        if len(self.bounds) != 4:
            raise ValueError(f"bounds: expected (xmin, ymin, xmax, ymax), got {self.bounds!r}")
        xmin, ymin, xmax, ymax = (float(v) for v in self.bounds)
        if not all(math.isfinite(v) for v in (xmin, ymin, xmax, ymax)):
            raise ValueError(f"bounds: must be finite, got {self.bounds!r}")
        if not (xmax > xmin and ymax > ymin):
            raise ValueError(f"bounds: the rectangle {self.bounds!r} is empty (need xmax > xmin, ymax > ymin)")
        object.__setattr__(self, "bounds", (xmin, ymin, xmax, ymax))
        if not (math.isfinite(self.resolution) and self.resolution > 0):
            raise ValueError(f"resolution: must be > 0, got {self.resolution!r}")
        if not (math.isfinite(self.agent_radius) and self.agent_radius >= 0):
            raise ValueError(f"agent_radius: must be >= 0, got {self.agent_radius!r}")
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        for index, obstacle in enumerate(self.obstacles):
            if obstacle.id != index:
                raise ValueError(f"obstacles: obstacle at index {index} has id {obstacle.id} (ids must be 0..M-1)")
        if not self.obstacles:
            return
        polygons = np.array([o.polygon for o in self.obstacles], dtype=object)
        kinds = shapely.get_type_id(polygons)
        # 3 = Polygon, 6 = MultiPolygon
        for bad in np.flatnonzero((kinds != 3) & (kinds != 6)):
            raise ValueError(f"obstacles: {self.obstacles[bad].label} is not a polygon")
        for bad in np.flatnonzero(shapely.is_empty(polygons) | ~shapely.is_valid(polygons)):
            reason = shapely.is_valid_reason(polygons[bad])
            raise ValueError(f"obstacles: the polygon of {self.obstacles[bad].label} is invalid or empty ({reason})")
        frame = shapely.box(xmin, ymin, xmax, ymax)
        for bad in np.flatnonzero(~shapely.covers(frame, polygons)):
            raise ValueError(f"obstacles: {self.obstacles[bad].label} is not inside the bounds {self.bounds!r}")

    @property
    def width(self) -> int:
        """Number of cell columns (the last column may stick out of ``xmax``).

        Examples
        --------
        >>> Workspace((0, 0, 10.5, 2)).width
        11
        """
        xmin, _, xmax, _ = self.bounds
        return self._cells_across(xmin, xmax)

    @property
    def height(self) -> int:
        """Number of cell rows.

        Examples
        --------
        >>> Workspace((0, 0, 2, 7)).height
        7
        """
        _, ymin, _, ymax = self.bounds
        return self._cells_across(ymin, ymax)

    def _cells_across(self, low: float, high: float) -> int:
        # an extent of a whole number of cells, up to rounding, makes that many cells, not one more
        return max(1, math.ceil((high - low) / self.resolution - 1e-9))

    def contains_point(self, x: float, y: float) -> bool:
        """True when the point lies in the closed rectangle of the bounds.

        Examples
        --------
        >>> Workspace((0, 0, 2, 2)).contains_point(2.0, 0.5)
        True
        """
        xmin, ymin, xmax, ymax = self.bounds
        return xmin <= x <= xmax and ymin <= y <= ymax

    def cell_of(self, x: float, y: float) -> Cell:
        """The cell containing the world point (a point on ``xmax``/``ymax`` goes to the last cell).

        Raises
        ------
        ValueError
            When the point lies outside the bounds.

        Examples
        --------
        >>> Workspace((0, 0, 4, 4)).cell_of(4.0, 0.0)
        (3, 0)
        """
        if not self.contains_point(x, y):
            raise ValueError(f"point ({x:g}, {y:g}) lies outside the workspace bounds {self.bounds!r}")
        xmin, ymin, _, _ = self.bounds
        cx = min(int(math.floor((x - xmin) / self.resolution)), self.width - 1)
        cy = min(int(math.floor((y - ymin) / self.resolution)), self.height - 1)
        return cx, cy

    def center_of(self, cell: Cell) -> tuple[float, float]:
        """World coordinates of the centre of ``cell``.

        Examples
        --------
        >>> Workspace((-1, -1, 1, 1), resolution=0.5).center_of((0, 0))
        (-0.75, -0.75)
        """
        xmin, ymin, _, _ = self.bounds
        res = self.resolution
        return xmin + (cell[0] + 0.5) * res, ymin + (cell[1] + 0.5) * res

    def cell_box(self, cell: Cell) -> shapely.Polygon:
        """The closed square of ``cell`` as a polygon.

        Examples
        --------
        >>> Workspace((0, 0, 4, 4), resolution=2.0).cell_box((1, 0)).bounds
        (2.0, 0.0, 4.0, 2.0)
        """
        xmin, ymin, _, _ = self.bounds
        res = self.resolution
        x0, y0 = xmin + cell[0] * res, ymin + cell[1] * res
        return shapely.box(x0, y0, x0 + res, y0 + res)

    def obstacle_by_name(self, name: str) -> Obstacle:
        """The obstacle called ``name``.

        Raises
        ------
        KeyError
            When no obstacle has that name.

        Examples
        --------
        >>> ws = Workspace((0, 0, 4, 4), obstacles=(Obstacle(0, shapely.box(1, 1, 2, 2), "ot1", "rock"),))
        >>> ws.obstacle_by_name("rock").id
        0
        """
        for obstacle in self.obstacles:
            if obstacle.name == name:
                return obstacle
        raise KeyError(f"no obstacle named {name!r}")
