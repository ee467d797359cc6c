"""Diagnostics about geometry and the workspace: bounds, coordinates, polygons, the grid's size,
agents starting inside obstacles, goal places nobody can reach.

Polygons are checked for validity all at once (GEOS is fast, making one shapely object at a time
is not), and starts and goal places only against the obstacles whose boxes are near them.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence

import numpy as np
import shapely

import kb
from kb.hierarchy import number_label
from signlang import ast
from signlang.check_base import _CIRCLE, _POINT, CheckerBase, _finite, _q

# The grid a workspace rasterises to holds several arrays of its cells (blocked, owners, labels,
# search state); past this many cells a plan needs gigabytes, so check refuses the world first.
MAX_GRID_CELLS = 4096 * 4096
_BATCH = 1 << 14  # polygons whose coordinates are read into one array at a time (see _by_size)


class GeometryChecks(CheckerBase):
    """The geometry checks of :class:`signlang.check.Analyzer`."""

    def bounds(self) -> tuple[float, float, float, float] | None:
        if self.workspace is None:
            return None
        for item in self.workspace[1].items:
            if isinstance(item, ast.Bounds):
                (x0, y0), (x1, y1) = item.low, item.high
                if x0 < x1 and y0 < y1:
                    return (float(x0), float(y0), float(x1), float(y1))
        return None

    def _bounds_text(self) -> str:
        x0, y0, x1, y1 = self._box or (0, 0, 0, 0)
        return f"({number_label(x0)}, {number_label(y0)})-({number_label(x1)}, {number_label(y1)})"

    def _outside(self, filename: str, feature: ast.Feature, x0: float, y0: float, x1: float, y1: float) -> None:
        """Report ``feature`` if its box (x0, y0)-(x1, y1) is not inside the bounds (a box too: a
        shape is inside iff its extreme coordinates are). The coordinates as written, not as
        floats: a large integer next to a bound compares exactly."""
        box = self._box
        if box is not None and not (box[0] <= x0 and x1 <= box[2] and box[1] <= y0 and y1 <= box[3]):
            self.error(filename, feature, f"geometry outside the workspace bounds {self._bounds_text()}")

    def _too_large(self, filename: str, feature: ast.Feature) -> None:
        self.error(filename, feature, "a coordinate is too large to be a finite number")

    # The geometry features, checked and made into kb values in one step (check_columns, where
    # a large world has most of them). A coordinate is finite iff its float is (see _finite).
    def checked_point(self, filename: str, feature: ast.PointG) -> kb.Point:
        x, y = feature.x, feature.y
        coordinate = self.coordinate
        made = _POINT(coordinate(x), coordinate(y))
        if not (math.isfinite(made.x) and math.isfinite(made.y)):
            self._too_large(filename, feature)
        else:
            self._outside(filename, feature, x, y, x, y)
        return made

    def checked_circle(self, filename: str, feature: ast.CircleG) -> kb.Circle:
        x, y, r = feature.x, feature.y, feature.radius
        coordinate = self.coordinate
        made = _CIRCLE(coordinate(x), coordinate(y), coordinate(r))
        if not (math.isfinite(made.x) and math.isfinite(made.y) and math.isfinite(made.radius)):
            self._too_large(filename, feature)
        elif r < 0:
            self.error(filename, feature, f"negative radius {number_label(r)}")
        else:
            self._outside(filename, feature, x - r, y - r, x + r, y + r)
        return made

    def checked_polygon(self, filename: str, feature: ast.PolygonG) -> kb.Polygon:
        made = self.polygon(feature)
        vertices = feature.vertices
        if not all(math.isfinite(x) and math.isfinite(y) for x, y in made.vertices):
            self._too_large(filename, feature)
        elif len(vertices) < 3:
            self.error(filename, feature, f"a polygon needs at least 3 vertices, found {len(vertices)}")
        else:
            # Validity is checked for all polygons at once (see check_polygons): GEOS is fast,
            # creating one shapely object at a time is not.
            self._polygons.append((filename, feature))
            xs, ys = [v[0] for v in vertices], [v[1] for v in vertices]
            self._outside(filename, feature, min(xs), min(ys), max(xs), max(ys))
        return made

    def check_geometry(self, filename: str, feature: ast.Feature) -> None:
        """Report what is wrong with a geometry feature (other features: nothing)."""
        if isinstance(feature, ast.PointG):
            self.checked_point(filename, feature)
        elif isinstance(feature, ast.CircleG):
            self.checked_circle(filename, feature)
        elif isinstance(feature, ast.PolygonG):
            self.checked_polygon(filename, feature)

    def check_workspace(self) -> kb.WorkspaceSpec | None:
        if self.workspace is None:
            return None
        filename, node = self.workspace
        seen: dict[str, ast.Node] = {}
        resolution, radius, walls = 1.0, 0.0, []
        bounds_ok = False
        for item in node.items:
            key = item.role if isinstance(item, ast.Role) else type(item).__name__
            if not isinstance(item, ast.Wall):
                if key in seen:
                    first = seen[key]
                    self.error(
                        filename,
                        item,
                        f"{_setting_word(item)} given twice (first at {filename}:{first.line}:{first.column})",
                    )
                    continue
                seen[key] = item
            if isinstance(item, ast.Bounds):
                (x0, y0), (x1, y1) = item.low, item.high
                if not (x0 < x1 and y0 < y1):
                    self.error(filename, item, "bounds: the first corner must be below and left of the second")
                else:
                    bounds_ok = True
            elif isinstance(item, ast.Resolution):
                if not (_finite(item.value) and item.value > 0):
                    self.error(filename, item, f"resolution must be positive, got {number_label(item.value)}")
                resolution = float(item.value)
            elif isinstance(item, ast.AgentRadius):
                if not _finite(item.value):
                    self.error(filename, item, "agent_radius must be a finite number")
                elif item.value < 0:
                    self.error(filename, item, f"negative radius {number_label(item.value)}")
                radius = float(item.value)
            elif isinstance(item, ast.Wall):
                self.check_geometry(filename, item.polygon)
                walls.append(kb.WorkspaceObstacle(self.polygon(item.polygon)))
            elif isinstance(item, ast.Role):
                self.resolve(filename, item.name, None)
        if "Bounds" not in seen:
            self.error(filename, node, "workspace needs bounds: add `bounds (x0, y0) (x1, y1)`")
        if not bounds_ok:
            return None
        if _finite(resolution) and resolution > 0:
            self.check_grid_size(filename, seen.get("Resolution") or seen["Bounds"], resolution)
        return kb.WorkspaceSpec(self.bounds() or (0, 0, 0, 0), resolution, radius, tuple(walls))

    def grid_shape(self) -> tuple[float, float] | None:
        """Columns and rows of the workspace grid (as :class:`grid.Workspace` counts them), as
        floats so that absurd bounds cannot overflow; None without valid bounds or resolution."""
        box, resolution = self._box, self._resolution
        if box is None or not (_finite(resolution) and resolution > 0):
            return None
        x0, y0, x1, y1 = box

        def count(extent: float) -> float:
            cells = extent / resolution  # inf, not an exception, when it overflows
            return float(max(1, math.ceil(cells - 1e-9))) if math.isfinite(cells) else math.inf

        return count(x1 - x0), count(y1 - y0)

    def check_grid_size(self, filename: str, node: ast.Node, resolution: float) -> None:
        self._resolution = resolution
        shape = self.grid_shape()
        if shape is None:
            return
        columns, rows = shape
        cells = columns * rows
        if cells > MAX_GRID_CELLS:
            size = f"{columns:.0f} x {rows:.0f}" if math.isfinite(cells) else "too many"
            self.error(
                filename,
                node,
                f"the workspace grid would have {size} cells, more than the limit of "
                f"{MAX_GRID_CELLS:,} (4096 x 4096): use a coarser resolution or smaller bounds",
            )
            self._resolution = math.nan  # no further checks against a grid that is never built

    def check_goal_places(self, solid: Solid, common: dict[str, kb.Sign]) -> None:
        """A goal place inside a wall or an obstacle (wholly: a circle or polygon that only
        overlaps one is fine) is unreachable; a circle of radius 0 is a trap (a warning).
        ``solid``: the workspace's obstacles and their boxes (:func:`solid_obstacles`)."""
        obstacles, boxes = solid
        for filename, feature in dict.fromkeys(self._goal_names):
            sign = common.get(feature.value)
            geometry = sign.geometry() if sign is not None else None
            if geometry is None:
                continue
            if isinstance(geometry, kb.Circle) and geometry.radius == 0:
                self.warn(
                    filename,
                    feature,
                    f"the goal place {_q(feature.value)} is a circle of radius 0: an agent must stop "
                    f"exactly at its centre; give the goal area a radius",
                )
            if not obstacles:
                continue
            if isinstance(geometry, kb.Point) or (isinstance(geometry, kb.Circle) and geometry.radius == 0):
                shape: shapely.Geometry = shapely.Point(geometry.x, geometry.y)
            elif isinstance(geometry, kb.Circle):
                shape = shapely.Point(geometry.x, geometry.y).buffer(geometry.radius)
            else:
                shape = shapely.Polygon(geometry.vertices)
                if not shape.is_valid:
                    continue  # reported by check_polygons
            # Only the obstacles whose boxes meet the goal's can cover it: no union of them all.
            # Shapes are made for those alone (a world may have a hundred thousand obstacles and
            # a few goal places); invalid ones are reported by check_polygons.
            candidates = _near(boxes, shapely.bounds(shape), 0.0)
            made = _shapes([obstacles[i].polygon.vertices for i in candidates])
            valid = shapely.is_valid(made) if len(made) else np.zeros(0, dtype=bool)
            near = [(obstacles[i], s) for i, s, ok in zip(candidates, made, valid) if ok]
            if near:  # their boxes are close to the goal's: GEOS says which really meet it
                tree = shapely.STRtree([s for _, s in near])
                near = [near[i] for i in sorted(tree.query(shape))]
            union = shapely.union_all([s for _, s in near]) if near else None
            inside = union is not None and bool(union.contains(shape))
            if inside:
                hit = next((o for o, s in near if s.intersects(shape)), None)
                what = f"obstacle {_q(hit.name)}" if hit is not None and hit.name else "a wall"
                self.error(
                    filename, feature, f"the goal place {_q(feature.value)} lies inside {what}: no agent can reach it"
                )

    def check_polygons(self) -> None:
        """Report every self-intersecting (or otherwise invalid) polygon seen by check_geometry
        since the last call."""
        polygons, self._polygons = self._polygons, []
        shapes = _shapes([feature.vertices for _, feature in polygons])
        for index in np.flatnonzero(~shapely.is_valid(shapes)):
            filename, feature = polygons[index]
            self.error(filename, feature, f"invalid polygon: {_reason(shapes[index])}")

    def check_starts(
        self,
        starts: Sequence[tuple[str, ast.At | ast.AgentDecl, str, tuple[float, float]]],
        workspace: kb.WorkspaceSpec,
        solid: Solid,
    ) -> None:
        """An agent must not start inside a wall or an obstacle sign (its radius counts);
        ``solid``: the workspace's obstacles and their boxes (:func:`solid_obstacles`)."""
        radius = workspace.agent_radius
        obstacles, boxes = solid
        if not starts or not obstacles:
            return
        for filename, at, agent, xy in starts:
            x, y = xy
            # Only obstacles whose box, grown by more than the radius, holds the start can hit
            # (the slack covers rounding; NaN bounds stay in): the test below decides.
            slack = 2 * max(radius, 0.0) + 1.0 + 1e-6 * (abs(x) + abs(y))
            near = _near(boxes, (x, y, x, y), slack)
            if not len(near):
                continue
            candidates = _shapes([obstacles[i].polygon.vertices for i in near])
            # Inside, or closer than the agent's radius: its body overlaps the obstacle.
            with np.errstate(invalid="ignore"):  # an invalid polygon (reported) gives NaN
                distance = shapely.distance(candidates, shapely.Point(xy))
            hit = shapely.contains_xy(candidates, x, y) | (distance < radius)
            if hit.any():
                obstacle = obstacles[int(near[np.flatnonzero(hit)[0]])]
                what = f"obstacle {_q(obstacle.name)}" if obstacle.name else "a wall"
                where = f"({number_label(xy[0])}, {number_label(xy[1])})"
                self.error(filename, at, f"agent {_q(agent)} starts inside {what} at {where}")


# The obstacles of a workspace that have an area (3 vertices or more) and their boxes, one row each.
Solid = tuple[list[kb.WorkspaceObstacle], np.ndarray]


def solid_obstacles(workspace: kb.WorkspaceSpec) -> Solid:
    """The obstacles (walls too) of ``workspace`` with 3 vertices or more, and their boxes
    (:func:`_boxes`): made once for the checks of the starts and of the goal places."""
    obstacles = [o for o in workspace.obstacles if len(o.polygon.vertices) >= 3]
    return obstacles, _boxes([o.polygon.vertices for o in obstacles])


def _boxes(vertex_lists: Sequence[Sequence[tuple[float, float]]]) -> np.ndarray:
    """The bounding boxes ``(low x, low y, high x, high y)`` of many vertex lists, one row each
    (NaN where a coordinate is), computed without making their shapes."""
    boxes = np.empty((len(vertex_lists), 4))
    for _, indices, coordinates in _by_size(vertex_lists):
        boxes[indices, :2] = coordinates.min(axis=1)
        boxes[indices, 2:] = coordinates.max(axis=1)
    return boxes


def _near(boxes: np.ndarray, box: Sequence[float] | np.ndarray, slack: float) -> np.ndarray:
    """The indices, in order, of the ``boxes`` that meet ``box`` grown by ``slack`` (those
    with NaN bounds are kept: a finer test decides)."""
    low_x, low_y, high_x, high_y = boxes.T
    with np.errstate(invalid="ignore"):
        return np.flatnonzero(
            ~(
                (box[2] + slack < low_x)
                | (box[0] - slack > high_x)
                | (box[3] + slack < low_y)
                | (box[1] - slack > high_y)
            )
        )


def _by_size(
    vertex_lists: Sequence[Sequence[tuple[float, float]]],
) -> Iterable[tuple[int, np.ndarray, np.ndarray]]:
    """``(size, indices, coordinates)`` per number of vertices, in batches of at most about
    :data:`_BATCH`: the vertex lists of that size (their indices) as one array of shape
    ``(len(indices), size, 2)``."""
    # the indices of each size as arrays: a large world has a hundred thousand polygons, most
    # of one size, and a list of them would hold as many int objects
    sizes = np.fromiter(map(len, vertex_lists), np.int64, count=len(vertex_lists))
    chain = itertools.chain.from_iterable
    for size in np.unique(sizes).tolist():
        of_size = np.flatnonzero(sizes == size)
        for indices in np.array_split(of_size, 1 + len(of_size) // _BATCH):
            # Flat, then shaped: numpy reads a flat iterator of numbers faster than nested tuples.
            # A batch at a time: the coordinates of all of a large world's polygons at once are
            # several times the size of their boxes.
            flat = chain(chain(vertex_lists[int(i)] for i in indices))
            coordinates = np.fromiter(flat, float, count=len(indices) * size * 2)
            yield size, indices, coordinates.reshape(len(indices), size, 2)


def _shapes(vertex_lists: Sequence[Sequence[tuple[float, float]]]) -> np.ndarray:
    """Shapely polygons for many vertex lists (of 3 or more vertices), created in bulk."""
    shapes = np.empty(len(vertex_lists), dtype=object)
    for _, indices, coordinates in _by_size(vertex_lists):
        shapes[indices] = shapely.polygons(coordinates)
    return shapes


def _reason(shape: shapely.Geometry) -> str:
    """GEOS's ``Self-intersection[8.5 5]`` as ``self-intersection at (8.5, 5)``."""
    reason = shapely.is_valid_reason(shape)
    text, _, where = reason.partition("[")
    coordinates = where.rstrip("]").split()
    if len(coordinates) == 2:
        x, y = (number_label(float(c)) for c in coordinates)
        return f"{text.lower()} at ({x}, {y})"
    return reason.lower()


def _setting_word(item: ast.Node) -> str:
    return {ast.Bounds: "bounds", ast.Resolution: "resolution", ast.AgentRadius: "agent_radius"}.get(
        type(item), getattr(item, "role", "setting")
    )
