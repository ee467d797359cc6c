"""Many path queries on one grid: :class:`GridPlanner`, a planner object bound to a grid.

Each planner is a method here, documented here: :meth:`GridPlanner.astar`,
:meth:`~GridPlanner.theta_star`, :meth:`~GridPlanner.lian` and :meth:`~GridPlanner.plan` (the
paper's protocol).  Their functional forms (:func:`grid.planners.astar`,
:func:`grid.planners.theta_star`, :func:`grid.planners.lian`, :func:`grid.protocol.plan_with_protocol`)
are made from the methods by
:func:`one_query`: one query on a planner made for the call, which validates the grid and sets up
the search state every time.  A :class:`GridPlanner` does that once:

* **once per grid** (at construction): the grid is validated and kept read-only (copied only when
  the caller's array is writable, so that later edits of it cannot reach the planner), and the
  search scratch (:class:`grid.search.Scratch`: per-cell stamp, goal stamp, g and parent/slot
  arrays) is allocated, zero pages from the operating system that are touched only where searches
  go;
* **once per obstacle state** (on first need): the 4-connected labels of the free cells, which
  answer ``blocked`` for every later query; :meth:`GridPlanner.without` derives the planner of the
  grid with some cells freed (obstacles removed) and updates the labels from the freed cells
  instead of labelling again;
* **per query**: the goal cells (proportional to the goal area), the search itself (proportional
  to the cells it reaches, through generation stamps: nothing is reset between queries) and the
  validation of the returned path (proportional to the path).

A planner is not re-entrant: use one per thread; planners derived with :meth:`GridPlanner.without`
share their scratch.

Why one module of this size: the grid's four planners are methods of this one class and are
documented here once (their functional forms copy the methods' signatures and docstrings); the
searches themselves are :mod:`grid.runner`'s and the kernels'.

Examples
--------
>>> import numpy as np
>>> wall = np.zeros((9, 9), bool); wall[:, 4] = True
>>> planner = GridPlanner(wall)
>>> planner.plan((0, 0), (8, 8)).status
'blocked'
>>> opened = planner.without(np.where(np.arange(9)[:, None] == 8, False, wall), [8 * 9 + 4])
>>> opened.theta_star((0, 0), (8, 8)).found, opened.plan((0, 0), (8, 8), alpha=10, delta=2).status
(True, 'angle')
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, Any, Concatenate, ParamSpec, TypeVar

import numpy as np

from grid.label import flood_labels_kernel, merge_freed_kernel
from grid.liansearch import DEFAULT_ALPHA, DEFAULT_DELTA, DEFAULT_HWEIGHT, check_lian_params
from grid.los import LOS_MODES, as_cell, as_grid
from grid.result import PathResult
from grid.runner import UNREACHABLE, cell_search, lian_search, load_cell_search, load_lian
from grid.search import (
    Problem,
    Scratch,
    check_los,
    check_step_limit,
    clock,
    failure,
    heading_vector,
    pre_search,
    problem_on,
    read_only,
)

# grid.warmup loads the kernels through these names
_warm_cell_search, _warm_lian = load_cell_search, load_lian

if TYPE_CHECKING:  # only for the annotations: grid.raster imports shapely
    from grid.raster import Grid

ALGORITHMS: tuple[str, ...] = ("astar", "theta", "lian", "auto")
# The ``algorithm`` that runs the paper's protocol rather than one planner: LIAN plans, Theta*
# tells ``blocked`` from ``angle``. A ``path lian`` operator and ``signworld path --algo lian``
# ask for this, since LIAN alone cannot say why it failed.
PROTOCOL = "auto"
_EXACT = LOS_MODES["exact"]


class GridPlanner:
    """A*, Theta*, LIAN and the paper's protocol on one grid, for many queries.

    Parameters
    ----------
    blocked : array_like of bool, shape (H, W)
        True = untraversable, indexed ``[y, x]``; validated once.
    copy : bool
        Copy a writable array (default) so that the planner never sees later edits; False keeps a
        read-only view instead (for a caller that will not modify it while the planner lives).
        A read-only array is never copied.

    Examples
    --------
    >>> import numpy as np
    >>> planner = GridPlanner(np.zeros((20, 20), bool))
    >>> [planner.theta_star((0, 0), (x, 19)).length for x in (0, 19)] == [19.0, 19 * 2 ** 0.5]
    True
    >>> planner.lian((0, 0), (15, 0), alpha=30, start_heading=90).max_turn_deg <= 30
    True
    """

    def __init__(self, blocked: Any, *, copy: bool = True) -> None:
        grid = as_grid(blocked)  # a read-only view of the caller's array when no conversion was needed
        if copy and isinstance(blocked, np.ndarray) and blocked.flags.writeable and np.may_share_memory(grid, blocked):
            grid = read_only(grid.copy())
        self._grid = grid
        self._scratch = Scratch(self._grid.shape)
        self._labels: np.ndarray | None = None  # flat component ids, 0 = blocked or not labelled yet
        self._alias: np.ndarray | None = None  # component id -> merged component id
        self._complete = False  # every free cell labelled
        self._removed: frozenset[int] | None = None  # obstacle ids, for planners of a grid.raster.Grid

    # ---- the grid and its connectivity --------------------------------------------------------

    @property
    def blocked(self) -> np.ndarray:
        """The grid (read-only)."""
        return self._grid

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)``."""
        return self._grid.shape

    def _component(self, flat: int) -> int:
        """The component id of the free cell ``flat``, labelling its component on first need."""
        if self._labels is None or self._alias is None:
            self._labels = np.zeros(self._grid.size, np.int64)
            self._alias = np.zeros(1, np.int64)
            self._complete = False
        if self._labels[flat] == 0:
            count = self._alias.shape[0]
            after = flood_labels_kernel(self._grid, False, self._labels, flat, count, False)
            self._alias = np.concatenate((self._alias, np.arange(count, after, dtype=np.int64)))
        return int(self._alias[self._labels[flat]])

    def label_all(self) -> None:
        """Label every free component now (else each is labelled when a query first starts in it):
        what :meth:`without` needs to update the labels instead of starting again."""
        if self._complete:
            return
        if self._labels is None or self._alias is None:
            self._labels = np.zeros(self._grid.size, np.int64)
            self._alias = np.zeros(1, np.int64)
        count = self._alias.shape[0]
        after = flood_labels_kernel(self._grid, False, self._labels, -1, count, False)
        self._alias = np.concatenate((self._alias, np.arange(count, after, dtype=np.int64)))
        self._complete = True

    def connected(self, start: Any, cells: Any) -> np.ndarray:
        """For each cell ``(x, y)`` of ``cells``, whether it lies in the start's free 4-connected
        region: exactly the cells A* and Theta* can reach (they never cut a corner).

        Labels are computed once per obstacle state; each call costs ``len(cells)``.

        Examples
        --------
        >>> import numpy as np
        >>> wall = np.zeros((3, 3), bool); wall[:, 1] = True
        >>> GridPlanner(wall).connected((0, 0), [(0, 2), (2, 2)]).tolist()
        [True, False]
        """
        sx, sy = as_cell(start, "start")
        h, w = self.shape
        xy = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
        if not (0 <= sx < w and 0 <= sy < h) or self._grid[sy, sx]:
            return np.zeros(len(xy), dtype=bool)
        mine = self._component(sy * w + sx)
        labels, alias = self._labels, self._alias
        assert labels is not None and alias is not None
        inside = (xy[:, 0] >= 0) & (xy[:, 0] < w) & (xy[:, 1] >= 0) & (xy[:, 1] < h)
        out = np.zeros(len(xy), dtype=bool)
        flat = xy[inside, 1] * w + xy[inside, 0]
        out[inside] = alias[labels[flat]] == mine
        return out

    def _reaches(self, problem: Problem) -> bool:
        # Goal cells of components not labelled yet read 0, which is no component: the start's
        # component is fully labelled by then, so they are not in it.
        sx, sy = problem.start
        mine = self._component(sy * self.shape[1] + sx)
        assert self._labels is not None and self._alias is not None
        return bool(np.any(self._alias[self._labels[problem.cells]] == mine))

    def without(self, blocked: Any, freed: Any) -> GridPlanner:
        """The planner of this grid with the cells ``freed`` made free (obstacles removed).

        Parameters
        ----------
        blocked : array_like of bool, shape (H, W)
            The new grid; it must differ from this planner's grid only in ``freed`` (blocked here,
            free there): that is not checked, as it would cost a pass over the grid.
        freed : array_like of int
            Flat indices ``y * W + x`` of the freed cells.

        Returns
        -------
        GridPlanner
            Sharing this planner's scratch.  When this planner has labelled every component
            (:meth:`label_all`), the new one's labels are updated from the freed cells (a copy of
            the label array and work proportional to the freed cells), not computed again;
            otherwise it labels components as its queries need them.
        """
        grid = read_only(as_grid(blocked))
        if grid.shape != self.shape:
            raise ValueError(f"blocked: shape {grid.shape} differs from the planner's grid {self.shape}")
        cells = np.unique(np.asarray(freed, dtype=np.int64).reshape(-1))
        if cells.size and (cells[0] < 0 or cells[-1] >= grid.size):
            raise ValueError(f"freed: cell indices must lie in 0..{grid.size - 1}")
        flat_new = grid.reshape(-1)
        if np.any(flat_new[cells]):
            raise ValueError("freed: some of these cells are blocked in the new grid")
        new = GridPlanner.__new__(GridPlanner)
        new._grid = grid
        new._scratch = self._scratch
        new._labels = None
        new._alias = None
        new._complete = False
        new._removed = None
        if self._complete and self._labels is not None and self._alias is not None:
            cells = cells[self._grid.reshape(-1)[cells]]  # cells free already keep their labels
            labels = self._labels.copy()
            new._alias = merge_freed_kernel(labels, self._alias, cells, self.shape[1], self.shape[0])
            new._labels = labels
            new._complete = True
        return new

    @classmethod
    def for_grid(cls, grid: Grid, base: GridPlanner | None = None) -> GridPlanner:
        """The planner of a :class:`grid.raster.Grid`, derived from ``base`` when it can be.

        ``base`` is a planner returned by this method for a grid of the same workspace with fewer
        obstacles removed (typically the grid with every obstacle standing): the new planner then
        shares its scratch and updates its labels from the cells the extra removals freed.

        Examples
        --------
        >>> import shapely
        >>> from grid.raster import rasterize
        >>> from grid.workspace import Obstacle, Workspace
        >>> ws = Workspace((0, 0, 9, 3), obstacles=(Obstacle(0, shapely.box(4, 0, 5, 3), "ot1", "rock"),))
        >>> base = GridPlanner.for_grid(rasterize(ws))
        >>> base.plan((0, 1), (8, 1)).status
        'blocked'
        >>> GridPlanner.for_grid(rasterize(ws).without([0]), base).plan((0, 1), (8, 1)).status
        'ok'
        """
        removed = frozenset(grid.removed)
        if base is None or base._removed is None or not base._removed <= removed or base.shape != grid.shape:
            planner = cls(grid.blocked)
        elif base._removed == removed:
            return base
        else:
            base.label_all()  # once for the base, then every derived state merges
            ids = sorted(removed - base._removed)
            cells = np.concatenate([grid.obstacle_cells[i] for i in ids])
            cells = cells[~grid.blocked.reshape(-1)[cells]]
            planner = base.without(grid.blocked, cells)
        planner._removed = removed
        return planner

    # ---- queries ------------------------------------------------------------------------------

    def _problem(self, start: Any, goal: Any, goal_radius: Any, goal_offset: Any) -> Problem:
        return problem_on(self._grid, start, goal, goal_radius, goal_offset)

    def unreachable(
        self,
        start: Any,
        goal: Any,
        *,
        goal_radius: float = 0.0,
        goal_offset: tuple[float, float] = (0.0, 0.0),
        algorithm: str = "theta",
    ) -> PathResult | None:
        """The not-found result of any grid search when it is known without searching: a bad start,
        no free goal cell, or a goal area outside the start's free region (the connectivity
        labels); else None.

        Examples
        --------
        >>> import numpy as np
        >>> wall = np.zeros((5, 5), bool); wall[:, 2] = True
        >>> GridPlanner(wall).unreachable((0, 0), (4, 4)).status, GridPlanner(~wall | wall).unreachable((0, 0), (4, 4)).status
        ('blocked', 'invalid_start')
        >>> GridPlanner(np.zeros((5, 5), bool)).unreachable((0, 0), (4, 4)) is None
        True
        """
        problem = self._problem(start, goal, goal_radius, goal_offset)
        early = pre_search(problem, algorithm)
        if early is not None:
            return None if early.found else early
        t0 = clock()
        if self._reaches(problem):
            return None
        return failure("blocked", algorithm, UNREACHABLE, 0, 0, clock() - t0)

    def _cell_search(self, problem: Problem, any_angle: bool, mode: int, limit: int, algorithm: str) -> PathResult:
        return cell_search(self._grid, self._scratch, problem, any_angle, mode, limit, algorithm, self._reaches)

    def astar(
        self,
        start: Any,
        goal: Any,
        *,
        goal_radius: float = 0.0,
        step_limit: int | None = None,
        goal_offset: tuple[float, float] = (0.0, 0.0),
    ) -> PathResult:
        """A*: the shortest 8-connected path; a diagonal step needs both orthogonal neighbours free.

        Parameters
        ----------
        start, goal : (x, y)
            Start cell and goal-area centre.
        goal_radius : float
            Goal-area radius in cells (0: the goal cell itself).
        step_limit : int, optional
            Maximum number of expansions (status ``step_limit`` when reached).
        goal_offset : (float, float)
            The true goal-area centre relative to the goal cell's centre, in cells (see
            :class:`grid.goal.GoalArea`).

        Returns
        -------
        PathResult

        Examples
        --------
        >>> import numpy as np
        >>> r = GridPlanner(np.zeros((3, 4), bool)).astar((0, 0), (3, 2))
        >>> r.path[0], r.path[-1], r.sections, round(r.length, 3)
        ((0, 0), (3, 2), 3, 3.828)
        """
        limit = check_step_limit(step_limit)
        return self._cell_search(self._problem(start, goal, goal_radius, goal_offset), False, _EXACT, limit, "astar")

    def theta_star(
        self,
        start: Any,
        goal: Any,
        *,
        goal_radius: float = 0.0,
        los: str = "exact",
        step_limit: int | None = None,
        goal_offset: tuple[float, float] = (0.0, 0.0),
    ) -> PathResult:
        """Basic Theta* (Nash et al. 2007): an any-angle path, sound and complete with respect to
        the 8-connected no-corner-cutting grid.

        Parameters
        ----------
        start, goal : (x, y)
            Start cell and goal-area centre.
        goal_radius : float
            Goal-area radius in cells (0: the goal cell itself).
        los : {"exact", "bresenham"}
            Line-of-sight test for the shortcuts (and for validating the result).
        step_limit : int, optional
            Maximum number of expansions (status ``step_limit`` when reached).
        goal_offset : (float, float)
            The true goal-area centre relative to the goal cell's centre, in cells (see
            :class:`grid.goal.GoalArea`).

        Returns
        -------
        PathResult

        Examples
        --------
        >>> import numpy as np
        >>> GridPlanner(np.zeros((3, 4), bool)).theta_star((0, 0), (3, 2)).path
        ((0, 0), (3, 2))
        """
        limit = check_step_limit(step_limit)
        mode = check_los(los)
        return self._cell_search(self._problem(start, goal, goal_radius, goal_offset), True, mode, limit, "theta")

    def lian(
        self,
        start: Any,
        goal: Any,
        *,
        alpha: float = DEFAULT_ALPHA,
        delta: int = DEFAULT_DELTA,
        hweight: float = DEFAULT_HWEIGHT,
        goal_radius: float = 0.0,
        los: str = "exact",
        variable_delta: bool = False,
        smoothing: bool = False,
        step_limit: int | None = None,
        clearance: float = 0.0,
        goal_offset: tuple[float, float] = (0.0, 0.0),
        start_heading: float | tuple[float, float] | None = None,
    ) -> PathResult:
        """LIAN (Yakovlev et al. 2015): an angle-constrained path, every turn between consecutive
        sections at most ``alpha`` (the search: :mod:`grid.liansearch`).

        Parameters
        ----------
        start, goal : (x, y)
            Start cell and goal-area centre (a blocked centre is replaced by the consistency check).
        alpha : float
            Maximum turn in degrees, in (0, 180].
        delta : int
            Section length Δ in cells (radius of the successor circle).
        hweight : float
            Heuristic weight (the reference default is 2; 1 gives shorter paths, much more slowly).
        goal_radius : float
            Goal-area radius in cells; reaching any free cell of the area ends the search.
        los : {"exact", "bresenham"}
            Line-of-sight test of the sections, also used to validate the returned path (Bresenham
            is the paper's variant, meant for double-outlined grids).
        variable_delta : bool
            eLIAN: halve Δ where no successor fits, grow it back after a few steps.
        smoothing : bool
            Remove vertices afterwards where line of sight, the turn limit and the section length
            still hold (:func:`grid.smoothing.smooth_kernel`; the path stays as found otherwise).
        step_limit : int, optional
            Maximum number of expansions (status ``step_limit``).
        clearance : float
            Radius (cells) of a disc that must fit along every section.
        goal_offset : (float, float)
            The true goal-area centre relative to the goal cell's centre, in cells.
        start_heading : float or (float, float), optional
            The direction the agent faces at the start, as eLIAN's start direction: degrees from
            the +x axis towards +y (cell coordinates: x = column, y = row), or a non-zero vector
            ``(dx, dy)``.  The first section then turns at most ``alpha`` from it, and that turn
            counts in ``max_turn_deg``.  None (default): the first section may go anywhere.

        Returns
        -------
        PathResult
            ``blocked`` when the search space is exhausted without reaching the goal.

        Examples
        --------
        >>> import numpy as np
        >>> planner = GridPlanner(np.zeros((20, 20), bool))
        >>> r = planner.lian((0, 0), (15, 12), alpha=30)
        >>> r.found, r.path[-1], r.max_turn_deg <= 30
        (True, (15, 12), True)
        >>> planner.lian((0, 0), (15, 0), alpha=30, start_heading=90).max_turn_deg <= 30
        True
        """
        a, dlt, wgt, r = check_lian_params(alpha, delta, hweight, clearance)
        limit = check_step_limit(step_limit)
        mode = check_los(los)
        heading = heading_vector(start_heading)
        problem = self._problem(start, goal, goal_radius, goal_offset)
        return lian_search(
            self._grid,
            self._scratch,
            problem,
            a,
            dlt,
            wgt,
            r,
            mode,
            bool(variable_delta),
            bool(smoothing),
            limit,
            heading,
        )

    def plan(
        self,
        start: Any,
        goal: Any,
        *,
        goal_radius: float = 0.0,
        alpha: float = DEFAULT_ALPHA,
        delta: int = DEFAULT_DELTA,
        hweight: float = DEFAULT_HWEIGHT,
        algorithm: str = PROTOCOL,
        los: str = "exact",
        variable_delta: bool = False,
        smoothing: bool = False,
        step_limit: int | None = None,
        goal_offset: tuple[float, float] = (0.0, 0.0),
        start_heading: float | tuple[float, float] | None = None,
    ) -> PathResult:
        """One path with the paper's protocol (``algorithm="auto"``, :mod:`grid.protocol`) or a
        single planner.

        Parameters
        ----------
        start, goal : (x, y)
            Start cell and goal-area centre.
        goal_radius, alpha, delta, hweight, los, variable_delta, smoothing, step_limit, goal_offset, start_heading
            As in :meth:`lian` (``step_limit`` applies to each search, ``start_heading`` to LIAN
            only, so also to ``auto``; A* and Theta* ignore it).
        algorithm : {"auto", "astar", "theta", "lian"}
            ``auto`` is the protocol; the others run that planner alone.

        Returns
        -------
        PathResult
            For ``auto``: the LIAN result when it succeeds; ``blocked`` (found from the
            connectivity labels of the free cells: Theta* is complete, so this is exactly when it
            fails), ``invalid_start`` or ``no_free_goal_cell`` without searching; otherwise a
            not-found result with status ``angle`` once Theta* confirms a path exists (or
            ``step_limit`` if either search ran out of steps).  After an angle failure,
            ``time_s``, ``expansions`` and ``generated`` add up both searches.

        Examples
        --------
        >>> import numpy as np
        >>> g = np.zeros((9, 9), bool); g[:, 4] = True
        >>> GridPlanner(g).plan((0, 0), (8, 8)).status
        'blocked'
        >>> g[8, 4] = False   # a gap in the wall, too tight to turn through within 10 degrees
        >>> GridPlanner(g).plan((0, 0), (8, 8), alpha=10, delta=2).status
        'angle'
        >>> GridPlanner(np.zeros((9, 9), bool)).plan((0, 4), (8, 4), alpha=30, start_heading=180).status
        'angle'
        """
        if algorithm not in ALGORITHMS:
            raise ValueError(f"algorithm: expected one of {', '.join(ALGORITHMS)}, got {algorithm!r}")
        a, dlt, wgt, _ = check_lian_params(alpha, delta, hweight)
        mode = check_los(los)
        limit = check_step_limit(step_limit)
        heading = heading_vector(start_heading)
        problem = self._problem(start, goal, goal_radius, goal_offset)
        if algorithm == "astar":
            return self._cell_search(problem, False, _EXACT, limit, "astar")
        if algorithm == "theta":
            return self._cell_search(problem, True, mode, limit, "theta")
        lian_args = (self._grid, self._scratch, problem, a, dlt, wgt, 0.0, mode, bool(variable_delta), bool(smoothing))
        if algorithm == "lian":
            return lian_search(*lian_args, limit, heading)
        # Theta* is complete: it fails exactly when the goal area lies outside the start's free
        # region, which the labels tell at once; it runs only to confirm an angle failure.
        early = pre_search(problem, "theta")
        if early is not None and not early.found:
            return early
        if early is None:
            t0 = clock()
            if not self._reaches(problem):
                return failure(
                    "blocked",
                    "theta",
                    "no path even without the angle limit: obstacles block the goal area",
                    0,
                    0,
                    clock() - t0,
                )
        constrained = lian_search(*lian_args, limit, heading)
        if constrained.found or constrained.status == "step_limit":
            return constrained
        any_angle = self._cell_search(problem, True, mode, limit, "theta")
        time_s = any_angle.time_s + constrained.time_s
        expansions = any_angle.expansions + constrained.expansions
        generated = any_angle.generated + constrained.generated
        if not any_angle.found:
            return replace(any_angle, time_s=time_s, expansions=expansions, generated=generated)
        facing = f", start heading ({heading[0]:.3g}, {heading[1]:.3g})" if heading is not None else ""
        return replace(
            constrained,
            status="angle",
            time_s=time_s,
            expansions=expansions,
            generated=generated,
            reason=(
                f"the angle constraint is too strict: Theta* found a path of length "
                f"{any_angle.length:.3f} but LIAN found none with alpha={a:g} deg, "
                f"delta={dlt}{facing}"
            ),
        )


_Options = ParamSpec("_Options")
_Answer = TypeVar("_Answer")


def one_query(
    method: Callable[Concatenate[GridPlanner, _Options], _Answer], name: str, module: str
) -> Callable[Concatenate[Any, _Options], _Answer]:
    """The functional form of a planner method: ``name(blocked, ...)`` is
    ``GridPlanner(blocked, copy=False).method(...)``, one query on a planner made for the call.

    The method's parameters (with ``blocked`` first) and docstring are the function's, so each
    planner's signature, defaults and documentation are written once, on the method.

    Parameters
    ----------
    method : a method of GridPlanner
    name, module : str
        The function's name and the module it is published in (for its ``repr``, pickling and
        the documentation).

    Examples
    --------
    >>> import numpy as np
    >>> theta = one_query(GridPlanner.theta_star, "theta", __name__)
    >>> theta(np.zeros((3, 4), bool), (0, 0), (3, 2)).path
    ((0, 0), (3, 2))
    >>> list(inspect.signature(theta).parameters)[:3], theta.__doc__.splitlines()[0]
    (['blocked', 'start', 'goal'], 'Basic Theta* (Nash et al. 2007): an any-angle path, sound and complete with respect to')
    """

    def query(blocked: Any, /, *args: _Options.args, **kwargs: _Options.kwargs) -> _Answer:
        return method(GridPlanner(blocked, copy=False), *args, **kwargs)

    signature = inspect.signature(method)
    grid_parameter = inspect.Parameter("blocked", inspect.Parameter.POSITIONAL_ONLY, annotation="Any")
    parameters = [grid_parameter, *list(signature.parameters.values())[1:]]
    query.__signature__ = signature.replace(parameters=parameters)  # type: ignore[attr-defined]
    query.__name__ = query.__qualname__ = name
    query.__module__ = module
    summary, _, details = (inspect.getdoc(method) or "").partition("\n\n")
    query.__doc__ = (
        f"{summary}\n\nOne query on a planner made for the call: "
        f"``GridPlanner(blocked, copy=False).{method.__name__}(...)``; ``blocked`` (array_like of bool,\n"
        "shape (H, W), True = untraversable, indexed ``[y, x]``) is validated on every call, which a\n"
        f":class:`grid.query.GridPlanner` does once for many queries.\n\n{details}"
    )
    return query


__all__ = ["ALGORITHMS", "PROTOCOL", "GridPlanner", "one_query"]
