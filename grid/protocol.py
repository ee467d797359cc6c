"""The paper's planning protocol (section 6): Theta* first, then LIAN, and what a failure means.

* Theta* (sound and complete on the grid) finds nothing: status ``blocked``; obstacles, not the
  angle limit, are the reason, so asking for another sub-goal is pointless.
* Theta* finds a path but LIAN does not: status ``angle``; the angle constraint is too strict for
  these endpoints and Δ (:func:`smallest_feasible_alpha` says which α would work).
* Both find one: the LIAN path, status ``ok``.

The answers are the paper's; the order of work is cheaper: Theta* fails exactly when the goal area
lies outside the start's free region, which a flood fill decides first, so LIAN runs next and
Theta* only to confirm an ``angle`` failure.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from grid.astar import astar
from grid.lian import check_lian_params, lian
from grid.result import PathResult
from grid.search import check_los, check_step_limit, unreachable
from grid.theta import theta_star

ALGORITHMS: tuple[str, ...] = ("astar", "theta", "lian", "auto")


def plan_with_protocol(blocked: Any, start: Any, goal: Any, *, goal_radius: float = 0.0,
                       alpha: float = 30.0, delta: int = 5, hweight: float = 2.0, algorithm: str = "auto",
                       los: str = "exact", variable_delta: bool = False, smoothing: bool = False,
                       step_limit: int | None = None, goal_offset: tuple[float, float] = (0.0, 0.0)) -> PathResult:
    """Plan one path with the paper's protocol (``algorithm="auto"``) or a single planner.

    Parameters
    ----------
    blocked : array_like of bool, shape (H, W)
        True = untraversable, indexed ``[y, x]``.
    start, goal : (x, y)
        Start cell and goal-area centre.
    goal_radius, alpha, delta, hweight, los, variable_delta, smoothing, step_limit, goal_offset
        As in :func:`grid.lian.lian` (``step_limit`` applies to each search).
    algorithm : {"auto", "astar", "theta", "lian"}
        ``auto`` is the protocol; the others run that planner alone.

    Returns
    -------
    PathResult
        For ``auto``: the LIAN result when it succeeds; ``blocked`` (found by a flood fill:
        Theta* is complete, so this is exactly when it fails), ``invalid_start`` or
        ``no_free_goal_cell`` without searching; otherwise a not-found result with status
        ``angle`` once Theta* confirms a path exists (or ``step_limit`` if either search ran out
        of steps).  After an angle failure, ``time_s``, ``expansions`` and ``generated`` add up
        both searches.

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
    if algorithm not in ALGORITHMS:
        raise ValueError(f"algorithm: expected one of {', '.join(ALGORITHMS)}, got {algorithm!r}")
    check_lian_params(alpha, delta, hweight)
    check_los(los)
    check_step_limit(step_limit)
    if algorithm == "astar":
        return astar(blocked, start, goal, goal_radius=goal_radius, step_limit=step_limit, goal_offset=goal_offset)
    if algorithm == "theta":
        return theta_star(blocked, start, goal, goal_radius=goal_radius, los=los, step_limit=step_limit,
                          goal_offset=goal_offset)
    lian_kwargs: dict[str, Any] = dict(alpha=alpha, delta=delta, hweight=hweight, goal_radius=goal_radius,
                                       los=los, variable_delta=variable_delta, smoothing=smoothing,
                                       step_limit=step_limit, goal_offset=goal_offset)
    if algorithm == "lian":
        return lian(blocked, start, goal, **lian_kwargs)
    # Theta* is complete: it fails exactly when the goal area lies outside the start's free region,
    # which a flood fill tells at once; it runs only to confirm an angle failure (and measure it).
    known = unreachable(blocked, start, goal, goal_radius, goal_offset, "theta")
    if known is not None:
        if known.status == "blocked":
            return replace(known, message="no path even without the angle limit: obstacles block the goal area")
        return known
    constrained = lian(blocked, start, goal, **lian_kwargs)
    if constrained.found or constrained.status == "step_limit":
        return constrained
    any_angle = theta_star(blocked, start, goal, goal_radius=goal_radius, los=los, step_limit=step_limit,
                           goal_offset=goal_offset)
    total = dict(time_s=any_angle.time_s + constrained.time_s,
                 expansions=any_angle.expansions + constrained.expansions,
                 generated=any_angle.generated + constrained.generated)
    if not any_angle.found:
        return replace(any_angle, **total)
    return replace(constrained, status="angle", **total,
                   message=(f"the angle constraint is too strict: Theta* found a path of length "
                            f"{any_angle.length:.3f} but LIAN found none with alpha={float(alpha):g} deg, "
                            f"delta={int(delta)}"))


def smallest_feasible_alpha(blocked: Any, start: Any, goal: Any, *, goal_radius: float = 0.0,
                            delta: int = 5, hweight: float = 2.0, los: str = "exact",
                            variable_delta: bool = False, step_limit: int | None = None,
                            tolerance: float = 1.0) -> float | None:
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

    def feasible(a: float) -> bool:
        return lian(blocked, start, goal, alpha=a, delta=delta, hweight=hweight, goal_radius=goal_radius,
                    los=los, variable_delta=variable_delta, step_limit=step_limit).found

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
