"""Basic Theta* (Nash et al. 2007): A* on the 8-connected grid with the line-of-sight parent shortcut."""

from __future__ import annotations

from typing import Any

from grid.result import PathResult
from grid.search import run_cell_search


def theta_star(
    blocked: Any,
    start: Any,
    goal: Any,
    *,
    goal_radius: float = 0.0,
    los: str = "exact",
    step_limit: int | None = None,
    goal_offset: tuple[float, float] = (0.0, 0.0),
) -> PathResult:
    """Any-angle path; sound and complete with respect to the 8-connected no-corner-cutting grid.

    Parameters
    ----------
    blocked : array_like of bool, shape (H, W)
        True = untraversable, indexed ``[y, x]``.
    start, goal : (x, y)
        Start cell and goal-area centre.
    goal_radius : float
        Goal-area radius in cells (0: the goal cell itself).
    los : {"exact", "bresenham"}
        Line-of-sight test for the shortcuts (and for validating the result).
    step_limit : int, optional
        Maximum number of expansions.
    goal_offset : (float, float)
        The true goal-area centre relative to the goal cell's centre, in cells (see
        :class:`grid.goal.GoalArea`).

    Returns
    -------
    PathResult

    Examples
    --------
    >>> import numpy as np
    >>> theta_star(np.zeros((3, 4), bool), (0, 0), (3, 2)).path
    ((0, 0), (3, 2))
    """
    return run_cell_search(blocked, start, goal, goal_radius, True, los, step_limit, "theta", goal_offset)
