"""The paper's planning protocol (section 6): Theta* first, then LIAN, and what a failure means.

* Theta* (sound and complete on the grid) finds nothing: status ``blocked``; obstacles, not the
  angle limit, are the reason, so asking for another sub-goal is pointless.
* Theta* finds a path but LIAN does not: status ``angle``; the angle constraint is too strict for
  these endpoints and Δ (:func:`smallest_feasible_alpha` says which α would work).
* Both find one: the LIAN path, status ``ok``.

The answers are the paper's; the order of work is cheaper: Theta* fails exactly when the goal area
lies outside the start's free region, which the connectivity labels of the free cells decide first
(computed once per grid by :class:`grid.query.GridPlanner`), so LIAN runs next and Theta* only to
confirm an ``angle`` failure.  :meth:`grid.query.GridPlanner.plan` runs it (``algorithm`` is
:data:`PROTOCOL` by default) and documents it; :func:`plan_with_protocol` is that method as one
query.

A LIAN path found can still be a long loop the turn limit forces (a robot that may not turn
sharply goes round to face the other way): :func:`find_detour` says when it is, by the criterion
of :data:`DETOUR_RATIO`.

Examples
--------
>>> import numpy as np
>>> g = np.zeros((9, 9), bool); g[:, 4] = True
>>> plan_with_protocol(g, (0, 0), (8, 8)).status
'blocked'
>>> g[8, 4] = False   # a gap in the wall, too tight to turn through within 10 degrees
>>> plan_with_protocol(g, (0, 0), (8, 8), alpha=10, delta=2).status
'angle'
"""

from __future__ import annotations

import math
from typing import Any

from grid.liansearch import DEFAULT_DELTA, DEFAULT_HWEIGHT, check_lian_params
from grid.query import ALGORITHMS, PROTOCOL, GridPlanner, one_query
from grid.result import Detour, PathResult

plan_with_protocol = one_query(GridPlanner.plan, "plan_with_protocol", __name__)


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


# ALGORITHMS, PROTOCOL and Detour are defined with the planner (grid.query) and the result
# (grid.result); they are the protocol's vocabulary, so its callers find them here too
__all__ = [
    "ALGORITHMS",
    "DETOUR_RATIO",
    "PROTOCOL",
    "Detour",
    "find_detour",
    "plan_with_protocol",
    "smallest_feasible_alpha",
]
