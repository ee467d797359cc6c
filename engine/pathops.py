"""Path operators: the lowest level of a ``move`` meaning, bound to the grid planners.

A move step whose personal meaning bottoms out in a ``path`` operator plans from the agent's
current pose to the target place of the step:

* a place whose image is a point: that point (its cell);
* a circle: the centre with the radius as the goal area;
* a polygon: the free surroundings of the polygon (:func:`grid.plan.plan_to_region`).

The planner and its settings come from the operator (``path lian(alpha=30, delta=4)``); the
defaults are those of :class:`PlannerSettings`. Every query runs on the grid of the *current*
obstacle state (obstacles destroyed so far removed with :meth:`grid.raster.Grid.without`) and is
cached within a run (:class:`PathOperators`), keyed by that state, the start, the target and the
settings.

When the planner says ``angle`` the agent relaxes its limit along its ``angle_ladder``; when it says
``blocked`` the grid's blocking report names the obstacles whose removal makes the target
reachable. :mod:`engine.removal` turns those into sign-level facts (the
path feedback of :mod:`engine.feedback` applies them): the obstacle sign with its place joins
the agent's beliefs, and the "obstacle gone" event (``"obstacle 1", empty``, derived by
:func:`removal_for` from the significance of the action that removes obstacles, never
hard-coded) becomes a condition of the blocked ground move.

Examples
--------
>>> PlannerSettings.from_operator(Operator("path", "lian", (("alpha", 30), ("delta", 4)))).label()
'path lian(alpha=30, delta=4)'
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import shapely

from engine.result import json_number
from grid.label import label_cells
from grid.plan import plan_path, plan_to_region
from grid.protocol import PROTOCOL, find_detour
from grid.query import GridPlanner
from grid.raster import Grid, rasterize
from grid.regions import RemovalRegions
from grid.result import Detour
from grid.workspace import Workspace
from kb import Circle, KnowledgeBase, Operator, Point, Polygon
from kb.hierarchy import number_label, value_text
from kb.pathvocab import DEFAULT_PLANNER, PATH_PLANNERS, PLANNER_ARGUMENTS

GRID_STATES = 64  # obstacle states whose grid is kept (least recently used go)
# bytes of free-region labellings kept: feedback asks about one state per obstacle (what removing
# it alone would open), so a state per obstacle of a few hundred fits on a 256 x 256 grid
LABEL_BYTES = 128 * 2**20


@dataclass(frozen=True)
class PlannerSettings:
    """Which grid planner a path operator runs, and with which limits.

    ``lian`` and ``auto`` both run the paper's protocol (LIAN with ``alpha``/``delta``, Theta*
    classifying a failure as ``blocked`` or ``angle``); ``theta`` and ``astar`` run that planner
    alone (no angle limit). The names, arguments and defaults are :mod:`kb.pathvocab`'s.

    Attributes
    ----------
    algorithm : str
        ``auto``, ``lian``, ``theta`` or ``astar`` (default ``auto``).
    alpha : float
        LIAN's largest turn between consecutive sections, degrees (default 30).
    delta : int
        LIAN's section length in cells (default 5).
    hweight : float
        LIAN's heuristic weight (default 2).
    smoothing : bool
        LIAN's post-smoothing, on by default: the path keeps every limit (turns, section length,
        line of sight) or stays as found (:func:`grid.smoothing.smooth_kernel`).
    given : tuple of str
        Which arguments the operator set explicitly (only those are shown by :meth:`label`).

    Examples
    --------
    >>> PlannerSettings("theta").label()
    'path theta'
    >>> PlannerSettings("lian", smoothing=False, given=("smoothing",)).label()
    'path lian(smoothing=false)'
    """

    algorithm: str = DEFAULT_PLANNER
    alpha: float = float(PLANNER_ARGUMENTS["alpha"].default)
    delta: int = int(PLANNER_ARGUMENTS["delta"].default)
    hweight: float = float(PLANNER_ARGUMENTS["hweight"].default)
    smoothing: bool = bool(PLANNER_ARGUMENTS["smoothing"].default)
    given: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.algorithm not in PATH_PLANNERS:
            raise ValueError(
                f"path operator: unknown planner {self.algorithm!r} (expected one of {', '.join(PATH_PLANNERS)})"
            )

    @classmethod
    def from_operator(cls, operator: Operator) -> PlannerSettings:
        """The settings of a ``path`` operator (unknown arguments are the loader's business).

        Examples
        --------
        >>> PlannerSettings.from_operator(Operator("path", "lian", (("alpha", 45),))).alpha
        45.0
        """
        if operator.kind != "path":
            raise ValueError(f"{operator.kind} {operator.name} is not a path operator")
        values: dict[str, Any] = {}
        given = []
        for key, argument in PLANNER_ARGUMENTS.items():
            value = operator.argument(key)
            if value is not None:
                if argument.switch:
                    values[key] = bool(value)
                else:
                    values[key] = int(value) if argument.integer else float(value)  # type: ignore[arg-type]
                given.append(key)
        return cls(algorithm=operator.name, given=tuple(given), **values)

    def with_alpha(self, alpha: float) -> PlannerSettings:
        given = self.given if "alpha" in self.given else ("alpha", *self.given)
        return replace(self, alpha=float(alpha), given=given)

    @property
    def has_angle_limit(self) -> bool:
        return PATH_PLANNERS[self.algorithm].runs_protocol

    def label(self) -> str:
        """The operator as written in ``.sign`` text, e.g. ``path lian(alpha=30, delta=4)``."""
        shown = [
            f"{key}={value_text(getattr(self, key), number_label)}" for key in PLANNER_ARGUMENTS if key in self.given
        ]
        return f"path {self.algorithm}" + (f"({', '.join(shown)})" if shown else "")

    def options(self) -> dict[str, Any]:
        """Keyword arguments for :func:`grid.plan.plan_path` (``path lian`` runs the protocol)."""
        algorithm = PROTOCOL if PATH_PLANNERS[self.algorithm].runs_protocol else self.algorithm
        return {
            "algorithm": algorithm,
            "alpha": self.alpha,
            "delta": self.delta,
            "hweight": self.hweight,
            "smoothing": self.smoothing,
        }


@dataclass(frozen=True)
class Target:
    """Where a move goes: a point, a circle (centre + radius) or a polygon's surroundings.

    Examples
    --------
    >>> Target.of_geometry("place X1", Circle(52, 20, 3))
    Target(place='place X1', kind='circle', x=52.0, y=20.0, radius=3.0, vertices=())
    """

    place: str
    kind: str
    x: float = 0.0
    y: float = 0.0
    radius: float = 0.0
    vertices: tuple[tuple[float, float], ...] = ()

    @classmethod
    def of_geometry(cls, place: str, geometry: Point | Circle | Polygon) -> Target:
        if isinstance(geometry, Point):
            return cls(place, "point", float(geometry.x), float(geometry.y))
        if isinstance(geometry, Circle):
            return cls(place, "circle", float(geometry.x), float(geometry.y), float(geometry.radius))
        vertices = tuple((float(x), float(y)) for x, y in geometry.vertices)
        centre = shapely.Polygon(vertices).centroid
        return cls(place, "region", float(centre.x), float(centre.y), 0.0, vertices)

    def contains(self, xy: tuple[float, float], tolerance: float) -> bool:
        """Whether a pose reached this target: within ``tolerance`` of the point, the circle or
        the polygon (a region is reached from outside, next to it).

        Examples
        --------
        >>> Target.of_geometry("X1", Circle(0, 0, 3)).contains((2.0, 2.0), 0.5)
        True
        """
        if self.kind == "region":
            return shapely.Polygon(self.vertices).distance(shapely.Point(xy)) <= tolerance
        return math.dist(xy, (self.x, self.y)) <= self.radius + tolerance


def target_of(kb: KnowledgeBase, place: str) -> Target:
    """The target of a move to the place sign ``place``, from the geometry of its image.

    Raises
    ------
    ValueError
        When the sign is unknown or its image has no geometry.

    Examples
    --------
    >>> from kb import Sign, CausalMatrix
    >>> kb = KnowledgeBase("A1", (Sign("X", image=(CausalMatrix(((Point(1, 2),),)),)),), ())
    >>> target_of(kb, "X").kind
    'point'
    """
    if place not in kb:
        raise ValueError(f"{kb.agent} knows no place {place!r}")
    geometry = kb.sign(place).geometry()
    if geometry is None:
        raise ValueError(f"the place {place!r} has no point, circle or polygon in its image")
    return Target.of_geometry(place, geometry)


@dataclass(frozen=True)
class BlockingObstacle:
    """One obstacle that stands in the way, as the grid reported it."""

    id: int
    name: str | None
    type: str | None
    cells: tuple[tuple[int, int], ...]
    points: tuple[tuple[float, float], ...]  # world centres of its cells, for recognition


@dataclass(frozen=True)
class PathOutcome:
    """What one path operator call produced.

    Attributes
    ----------
    status : str
        The planner's status (``ok``, ``blocked``, ``angle``, ``no_free_goal_cell``,
        ``invalid_start``, ``step_limit``), or ``unreachable`` when the target stays out of reach
        even with every destroyable obstacle removed.
    settings : PlannerSettings
        The settings that produced it (after relaxing the angle along the ladder).
    points, cells : tuples
        The path in world coordinates and in cells (start first); empty unless ``ok``.
    length : float
        World units.
    blocking : tuple of BlockingObstacle
        For ``blocked``: the obstacles to remove.
    reason : str
        Why it failed (empty for ``ok``).
    tried_alphas : tuple of float
        Every angle limit tried, in order.
    detour : Detour or None
        For a LIAN path more than 1.5 times as long as Theta*'s between the same cells: the loop
        its turn limit forces (:func:`grid.protocol.find_detour`; lengths in world units).
    """

    status: str
    settings: PlannerSettings
    points: tuple[tuple[float, float], ...] = ()
    cells: tuple[tuple[int, int], ...] = ()
    length: float = 0.0
    max_turn_deg: float = 0.0
    expansions: int = 0
    blocking: tuple[BlockingObstacle, ...] = ()
    reason: str = ""
    tried_alphas: tuple[float, ...] = ()
    detour: Detour | None = None

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def trace_data(self) -> dict[str, Any]:
        """The ``operator`` trace record's data (see :mod:`engine.trace`)."""
        return {
            "operator": self.settings.label(),
            "status": self.status,
            "length": json_number(self.length),
            "max_turn_deg": json_number(self.max_turn_deg),
            "expansions": self.expansions,
            "blocking": [b.name if b.name is not None else f"#{b.id}" for b in self.blocking],
            "cells": [[list(c) for c in b.cells] for b in self.blocking],
            "reason": self.reason,
            "alphas": list(self.tried_alphas),
        }


class PathOperators:
    """The path operators of one run: grids per obstacle state and a cache of queries.

    Parameters
    ----------
    workspace : Workspace
        The grid workspace of the world (:func:`engine.worldgrid.workspace_of`).
    inflate, double_outline : bool
        How the grid is rasterised (inflation by the agent radius by default).

    Examples
    --------
    >>> import shapely
    >>> from grid.workspace import Obstacle
    >>> ops = PathOperators(Workspace((0, 0, 10, 10)))
    >>> out = ops.plan((1.5, 1.5), Target("p", "point", 8.5, 8.5), PlannerSettings("theta"))
    >>> out.status, ops.calls
    ('ok', 1)
    >>> _ = ops.plan((1.5, 1.5), Target("p", "point", 8.5, 8.5), PlannerSettings("theta"))
    >>> ops.calls, ops.cache_hits
    (1, 1)
    """

    def __init__(self, workspace: Workspace, *, inflate: bool = True, double_outline: bool = False) -> None:
        self.workspace = workspace
        self.inflate = inflate
        self.double_outline = double_outline
        self._base: Grid | None = None
        self._grids: OrderedDict[frozenset[int], Grid] = OrderedDict()
        self._planners: OrderedDict[frozenset[int], GridPlanner] = OrderedDict()
        self._cache: dict[tuple[Any, ...], PathOutcome] = {}
        self._labels: OrderedDict[frozenset[int], Any] = OrderedDict()
        self._regions: RemovalRegions | None = None  # free regions of every obstacle state
        self._pockets: tuple[Any, dict[int, int]] | None = None
        self._touched: dict[tuple[frozenset[int], Target], frozenset[int]] = {}
        self.calls = 0
        self.cache_hits = 0

    def grid(self, removed: Iterable[int] = ()) -> Grid:
        """The grid with the obstacles ``removed`` gone (built once per obstacle state)."""
        key = frozenset(removed)
        grid = self._grids.get(key)
        if grid is None:
            if self._base is None:
                self._base = rasterize(self.workspace, inflate=self.inflate, double_outline=self.double_outline)
            grid = self._base.without(key) if key else self._base
            self._grids[key] = grid
            if len(self._grids) > GRID_STATES:
                # least recently used first: a run visits many obstacle states, and a grid is cheap
                # to derive again from the base (only the removed obstacles' cells change)
                self._grids.pop(next(iter(self._grids)))
        else:
            self._grids.move_to_end(key)
        return grid

    def planner(self, removed: Iterable[int] = ()) -> GridPlanner:
        """The grid planner of an obstacle state: search state and connectivity kept across the
        queries of the state, derived from the planner with every obstacle standing."""
        key = frozenset(removed)
        planner = self._planners.get(key)
        if planner is None:
            planner = GridPlanner.for_grid(self.grid(key), self.planner() if key else None)
            self._planners[key] = planner
            if len(self._planners) > GRID_STATES:
                self._planners.pop(next(k for k in self._planners if k))  # the base stays
        else:
            self._planners.move_to_end(key)
        return planner

    def labels(self, removed: Iterable[int] = ()) -> Any:
        """The free 4-connected regions of the grid with ``removed`` gone (cached per state)."""
        key = frozenset(removed)
        labels = self._labels.get(key)
        if labels is None:
            if self._regions is None:
                self._regions = RemovalRegions(self.grid())
            labels = self._regions.labels(key)
            self._labels[key] = labels
            while len(self._labels) > 1 and len(self._labels) * labels.nbytes > LABEL_BYTES:
                self._labels.pop(next(iter(self._labels)))
        else:
            self._labels.move_to_end(key)
        return labels

    def component(
        self, start: tuple[float, float], destroyable: frozenset[str] | None, removed: Iterable[int] | None = None
    ) -> Any:
        """The free region around ``start`` as ``(labels, label)`` (None when the start is not free):
        on the grid with ``removed`` gone, or, when ``removed`` is None, with every obstacle of a
        ``destroyable`` type (all typed ones for None) gone."""
        if removed is None:
            removed = [
                o.id
                for o in self.workspace.obstacles
                if o.type is not None and (destroyable is None or o.type in destroyable)
            ]
        labels = self.labels(removed)
        x, y = self.workspace.cell_of(*start)
        label = int(labels[y, x])
        return None if label == 0 else (labels, label)

    def _near(self, target: Target) -> tuple[slice, slice]:
        """The cells near ``target``: the bounding box of its geometry grown by the agent radius and
        two cells, as ``(rows, columns)`` slices."""
        reach = self.workspace.agent_radius + 2 * self.workspace.resolution
        if target.kind == "region":
            xs, ys = [x for x, _ in target.vertices], [y for _, y in target.vertices]
            xmin, ymin, xmax, ymax = min(xs) - reach, min(ys) - reach, max(xs) + reach, max(ys) + reach
        else:
            grow = target.radius + reach
            xmin, ymin, xmax, ymax = target.x - grow, target.y - grow, target.x + grow, target.y + grow
        bx0, by0, bx1, by1 = self.workspace.bounds
        x0, y0 = self.workspace.cell_of(max(xmin, bx0), max(ymin, by0))
        x1, y1 = self.workspace.cell_of(min(xmax, bx1), min(ymax, by1))
        return slice(y0, y1 + 1), slice(x0, x1 + 1)

    def touches_component(self, component: Any, target: Target) -> bool:
        """Whether some cell near ``target`` (the bounding box of its geometry grown by the agent
        radius and two cells) lies in ``component``: an over-approximation of "it can be reached"."""
        labels, label = component
        return bool((labels[self._near(target)] == label).any())

    def touched_labels(self, labels: Any, target: Target) -> frozenset[int]:
        """The free regions (labels of :meth:`labels`) that some cell near ``target`` lies in.

        Examples
        --------
        >>> ops = PathOperators(Workspace((0, 0, 10, 10)))
        >>> sorted(ops.touched_labels(ops.labels(), Target("p", "point", 5.5, 5.5)))
        [1]
        """
        found = set(int(v) for v in np.unique(labels[self._near(target)]))
        found.discard(0)
        return frozenset(found)

    def touched(self, target: Target, removed: Iterable[int] = ()) -> frozenset[int]:
        """:meth:`touched_labels` of the free regions with ``removed`` gone (cached per state)."""
        key = (frozenset(removed), target)
        found = self._touched.get(key)
        if found is None:
            found = self._touched[key] = self.touched_labels(self.labels(key[0]), target)
        return found

    def pockets(self) -> tuple[Any, dict[int, int]]:
        """Free regions with a single way out, on the grid with every obstacle standing.

        Returns the 8-connected labels of the free cells and, for each region whose blocked
        neighbours are walls and the cells of one typed obstacle only, that obstacle's id. Leaving
        such a region, or entering it from outside, needs that obstacle gone: a path steps onto a
        blocked neighbour of the region, and only its removal frees one (8-connectivity is an
        over-approximation of every planner's moves, so this holds whatever the planner).

        Examples
        --------
        >>> ops = PathOperators(Workspace((0, 0, 10, 10)))
        >>> ops.pockets()[1]
        {}
        """
        if self._pockets is None:
            grid = self.grid()
            labels, _ = label_cells(~grid.blocked, diagonal=True)
            height, width = labels.shape
            padded = np.pad(labels, 1)
            typed = {o.id for o in self.workspace.obstacles if o.type is not None}
            exits: dict[int, set[int]] = {}
            for obstacle, flat in sorted(grid.obstacle_cells.items()):
                if obstacle not in typed:
                    continue  # a wall never opens
                ys, xs = np.divmod(np.asarray(flat), width)
                near = {int(v) for dy in (0, 1, 2) for dx in (0, 1, 2) for v in np.unique(padded[ys + dy, xs + dx])}
                near.discard(0)
                for label in near:
                    exits.setdefault(label, set()).add(obstacle)
            single = {label: next(iter(ids)) for label, ids in exits.items() if len(ids) == 1}
            self._pockets = (labels, single)
        return self._pockets

    def ids_of(self, names: Iterable[str]) -> frozenset[int]:
        """Obstacle ids of the named workspace obstacles (names that are not obstacles are ignored)."""
        wanted = set(names)
        return frozenset(o.id for o in self.workspace.obstacles if o.name in wanted)

    def plan(
        self,
        start: tuple[float, float],
        target: Target,
        settings: PlannerSettings,
        *,
        removed: Iterable[int] = (),
        ladder: Sequence[float] = (),
        destroyable_types: frozenset[str] | None = None,
        start_heading: float | None = None,
    ) -> PathOutcome:
        """Plan from ``start`` to ``target``; on ``angle`` relax along ``ladder``.

        Only ladder angles larger than the operator's own are tried, in increasing order.
        ``destroyable_types`` restricts the blocking report to obstacles of those types; when the
        target stays out of reach without them the status is ``unreachable``. ``start_heading``
        (degrees) is where the agent faces: the first section of an angle-limited path turns at
        most alpha from it (None: the agent may start in any direction).
        """
        removed_key = frozenset(removed)
        heading = None if start_heading is None or not settings.has_angle_limit else round(float(start_heading), 6)
        key = (
            removed_key,
            round(start[0], 9),
            round(start[1], 9),
            target,
            settings,
            tuple(ladder),
            destroyable_types,
            heading,
        )
        cached = self._cache.get(key)
        if cached is not None:
            self.cache_hits += 1
            return cached
        outcome = self._run(start, target, settings, removed_key, destroyable_types, heading)
        tried = [float(settings.alpha)] if settings.has_angle_limit else []
        if outcome.status == "angle":
            for alpha in sorted(a for a in set(ladder) if a > settings.alpha):
                tried.append(float(alpha))
                outcome = self._run(start, target, settings.with_alpha(alpha), removed_key, destroyable_types, heading)
                if outcome.status != "angle":
                    break
        outcome = replace(outcome, tried_alphas=tuple(tried))
        self._cache[key] = outcome
        return outcome

    def _run(
        self,
        start: tuple[float, float],
        target: Target,
        settings: PlannerSettings,
        removed: frozenset[int],
        destroyable_types: frozenset[str] | None,
        start_heading: float | None = None,
    ) -> PathOutcome:
        self.calls += 1
        grid = self.grid(removed)
        options = settings.options()
        options["destroyable_types"] = destroyable_types
        if start_heading is not None:
            options["start_heading"] = start_heading
        options["planner"] = self.planner(removed)
        if target.kind == "region":
            polygon = shapely.Polygon(target.vertices)
            world_path = plan_to_region(grid, start, polygon, **options)
            if world_path.result.status == "no_free_goal_cell" and self.workspace.agent_radius > 0:
                # With inflation the ring next to an obstacle's own cells is blocked too: the place
                # is reached from just outside the polygon grown by the agent's radius.
                grown = polygon.buffer(self.workspace.agent_radius, join_style="mitre")
                world_path = plan_to_region(grid, start, grown, **options)
        else:
            # the goal cells are the free cells whose centre lies in the true circle (plan_path
            # measures from the circle's own centre), where the simulator counts the place reached
            world_path = plan_path(grid, start, (target.x, target.y), goal_radius=target.radius, **options)
        result = world_path.result
        if result.found:
            return PathOutcome(
                status="ok",
                settings=settings,
                points=tuple((float(x), float(y)) for x, y in world_path.points),
                cells=tuple((int(x), int(y)) for x, y in result.path),
                length=float(world_path.length),
                max_turn_deg=float(result.max_turn_deg),
                expansions=int(result.expansions),
                reason=result.reason,
                detour=find_detour(options["planner"], result, settings.alpha, unit=self.workspace.resolution),
            )
        blocking: tuple[BlockingObstacle, ...] = ()
        status = result.status
        reason = result.reason
        report = world_path.blocking
        if status == "blocked" and report is not None:
            if not report.reachable_without:
                status = "unreachable"
                reason = report.summary
            else:
                blocking = tuple(
                    BlockingObstacle(
                        id=int(b.id),
                        name=b.name,
                        type=b.type,
                        cells=tuple((int(x), int(y)) for x, y in b.cells),
                        points=tuple(self.workspace.center_of((int(x), int(y))) for x, y in b.cells),
                    )
                    for b in report.obstacles
                )
        return PathOutcome(
            status=status, settings=settings, expansions=int(result.expansions), blocking=blocking, reason=reason
        )


__all__ = [
    "BlockingObstacle",
    "PathOperators",
    "PathOutcome",
    "PlannerSettings",
    "Target",
    "target_of",
]
