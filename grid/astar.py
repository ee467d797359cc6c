"""A* on the 8-connected grid without corner cutting (octile heuristic)."""

from __future__ import annotations

from typing import Any

from grid.result import PathResult
from grid.search import run_cell_search


def astar(
    blocked: Any,
    start: Any,
    goal: Any,
    *,
    goal_radius: float = 0.0,
    step_limit: int | None = None,
    goal_offset: tuple[float, float] = (0.0, 0.0),
) -> PathResult:
    """Shortest 8-connected path; a diagonal step needs both orthogonal neighbours free.

    Parameters
    ----------
    blocked : array_like of bool, shape (H, W)
        True = untraversable, indexed ``[y, x]``.
    start, goal : (x, y)
        Start cell and goal-area centre.
    goal_radius : float
        Goal-area radius in cells (0: the goal cell itself).
    step_limit : int, optional
        Maximum number of expansions (status ``step_limit`` when reached).
    goal_offset : (float, float)
        The true goal-area centre relative to the goal cell's centre, in cells.

    Returns
    -------
    PathResult

    Examples
    --------
    >>> import numpy as np
    >>> r = astar(np.zeros((3, 4), bool), (0, 0), (3, 2))
    >>> r.path[0], r.path[-1], r.sections, round(r.length, 3)
    ((0, 0), (3, 2), 3, 3.828)
    """
    return run_cell_search(blocked, start, goal, goal_radius, False, "exact", step_limit, "astar", goal_offset)
