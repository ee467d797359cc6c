"""The paper's planning protocol (section 6): Theta* first, then LIAN, and what a failure means.

* Theta* (sound and complete on the grid) finds nothing: status ``blocked``; obstacles, not the
  angle limit, are the reason, so asking for another sub-goal is pointless.
* Theta* finds a path but LIAN does not: status ``angle``; the angle constraint is too strict for
  these endpoints and Δ (:func:`smallest_feasible_alpha` says which α would work).
* Both find one: the LIAN path, status ``ok``.

The answers are the paper's; the order of work is cheaper: Theta* fails exactly when the goal area
lies outside the start's free region, which the connectivity labels of the free cells decide first
(computed once per grid by :class:`grid.query.GridPlanner`), so LIAN runs next and Theta* only to
confirm an ``angle`` failure.

A LIAN path found can still be a long loop the turn limit forces (a robot that may not turn
sharply goes round to face the other way): :func:`find_detour` says when it is, by the criterion
of :data:`DETOUR_RATIO`.
"""

from __future__ import annotations

import math
from typing import Any

from grid.lian import DEFAULT_ALPHA, DEFAULT_DELTA, DEFAULT_HWEIGHT, check_lian_params
from grid.query import ALGORITHMS, GridPlanner
from grid.result import Detour, PathResult

# The ``algorithm`` that runs the paper's protocol rather than one planner: LIAN plans, Theta*
# tells ``blocked`` from ``angle``. A ``path lian`` operator and ``signworld path --algo lian``
# ask for this, since LIAN alone cannot say why it failed.
PROTOCOL = "auto"


def plan_with_protocol(
    blocked: Any,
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
    """Plan one path with the paper's protocol (``algorithm="auto"``) or a single planner.

    One query on a planner made for the call; :meth:`grid.query.GridPlanner.plan` answers many
    queries on one grid without setting it up again.

    Parameters
    ----------
    blocked : array_like of bool, shape (H, W)
        True = untraversable, indexed ``[y, x]``.
    start, goal : (x, y)
        Start cell and goal-area centre.
    goal_radius, alpha, delta, hweight, los, variable_delta, smoothing, step_limit, goal_offset, start_heading
        As in :func:`grid.lian.lian` (``step_limit`` applies to each search, ``start_heading`` to
        LIAN only).
    algorithm : {"auto", "astar", "theta", "lian"}
        ``auto`` is the protocol; the others run that planner alone.

    Returns
    -------
    PathResult
        For ``auto``: the LIAN result when it succeeds; ``blocked`` (found from the connectivity
        labels of the free cells: Theta* is complete, so this is exactly when it fails),
        ``invalid_start`` or ``no_free_goal_cell`` without searching; otherwise a not-found result
        with status ``angle`` once Theta* confirms a path exists (or ``step_limit`` if either
        search ran out of steps).  After an angle failure, ``time_s``, ``expansions`` and
        ``generated`` add up both searches.

    Examples
    --------
    >>> import numpy as np
    >>> g = np.zeros((9, 9), bool); g[:, 4] = True
    >>> plan_with_protocol(g, (0, 0), (8, 8)).status
    'blocked'
    >>> g[8, 4] = False   # a gap in the wall, too tight to turn through within 10 degrees
    >>> plan_with_protocol(g, (0, 0), (8, 8), alpha=10, delta=2).status
    'angle'
    >>> plan_with_protocol(np.zeros((9, 9), bool), (0, 4), (8, 4), alpha=30, start_heading=180).status
    'angle'
    """
    return GridPlanner(blocked, copy=False).plan(
        start,
        goal,
        goal_radius=goal_radius,
        alpha=alpha,
        delta=delta,
        hweight=hweight,
        algorithm=algorithm,
        los=los,
        variable_delta=variable_delta,
        smoothing=smoothing,
        step_limit=step_limit,
        goal_offset=goal_offset,
        start_heading=start_heading,
    )


def smallest_feasible_alpha(
    blocked: Any,
    start: Any,
    goal: Any,
    *,
    goal_radius: float = 0.0,
    delta: int = DEFAULT_DELTA,
    hweight: float = DEFAULT_HWEIGHT,
    los: str = "exact",
    variable_delta: bool = False,
    step_limit: int | None = None,
    tolerance: float = 1.0,
) -> float | None:
    """Smallest turn limit (degrees, within ``tolerance``) for which LIAN finds a path, by bisection.

    LIAN's pruning makes feasibility only nearly monotone in α, so the answer is the bisection's
    feasible bound: LIAN does find a path with the returned α.  ``None`` when even 180 deg fails.

    Examples
    --------
    >>> import numpy as np
    >>> a = smallest_feasible_alpha(np.zeros((12, 12), bool), (0, 0), (11, 0), delta=3)
    >>> a is not None and a <= 1.0
    True
    """
    check_lian_params(90.0, delta, hweight)
    if not (tolerance > 0.0):
        raise ValueError(f"tolerance: expected a number > 0, got {tolerance!r}")

    planner = GridPlanner(blocked, copy=False)

    def feasible(a: float) -> bool:
        return planner.lian(
            start,
            goal,
            alpha=a,
            delta=delta,
            hweight=hweight,
            goal_radius=goal_radius,
            los=los,
            variable_delta=variable_delta,
            step_limit=step_limit,
        ).found

    if not feasible(180.0):
        return None
    lo, hi = 0.0, 180.0
    while hi - lo > tolerance:
        mid = (lo + hi) / 2.0
        if feasible(mid):
            hi = mid
        else:
            lo = mid
    return hi


# A LIAN path is a detour when it is more than this many times as long as Theta*'s between the same
# cells on the same grid: obstacles cannot explain the difference (Theta* goes round them too), so
# the turn limit does. Smaller differences are Δ's and the turn limit's usual cost (median 1.03-1.09
# on the benchmark maps, REFERENCE.md).
DETOUR_RATIO = 1.5


def find_detour(
    planner: GridPlanner, result: PathResult, alpha: float, *, unit: float = 1.0, ratio: float = DETOUR_RATIO
) -> Detour | None:
    """The detour a LIAN path makes because of its turn limit, or None when it makes none.

    A detour: ``result.length > ratio * theta``, ``theta`` the length of Theta*'s path between the
    path's first and last cell on the planner's grid.  Theta* never beats the straight line, so it
    runs only when the path is also more than ``ratio`` times as long as the straight distance
    between those cells (a rare case: the test costs nothing on the others).

    Parameters
    ----------
    planner : GridPlanner
        On the grid ``result`` was planned on.
    result : PathResult
        A found path; anything else (a failure, another planner's path) has no detour.
    alpha : float
        The turn limit ``result`` was planned with, degrees (for the report).
    unit : float
        World units per cell: the lengths of the returned detour are in that unit.
    ratio : float
        The criterion, :data:`DETOUR_RATIO` by default.

    Examples
    --------
    >>> import numpy as np
    >>> planner = GridPlanner(np.zeros((60, 60), bool))
    >>> behind = planner.lian((30, 30), (22, 30), alpha=30, delta=5, start_heading=0.0)
    >>> find_detour(planner, behind, 30).text()   # it faces +x: a loop to turn round
    'detour: turn limit 30°, 74.7 vs 8.0 straight'
    >>> find_detour(planner, planner.lian((30, 30), (44, 30), alpha=30), 30) is None
    True
    """
    if not result.found or result.algorithm != "lian" or len(result.path) < 2:
        return None
    first, last = result.path[0], result.path[-1]
    if result.length <= ratio * math.dist(first, last):
        return None
    any_angle = planner.theta_star(first, last)
    if not any_angle.found or result.length <= ratio * any_angle.length:
        return None
    return Detour(float(alpha), result.length * unit, any_angle.length * unit, any_angle.sections == 1)


__all__ = [
    "ALGORITHMS",
    "DETOUR_RATIO",
    "PROTOCOL",
    "Detour",
    "find_detour",
    "plan_with_protocol",
    "smallest_feasible_alpha",
]
