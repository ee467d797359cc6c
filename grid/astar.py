"""A* on the 8-connected grid without corner cutting (octile heuristic), as one function.

:meth:`grid.query.GridPlanner.astar` documents it; the kernel is :mod:`grid.cellsearch`'s.

Examples
--------
>>> import numpy as np
>>> r = astar(np.zeros((3, 4), bool), (0, 0), (3, 2))
>>> r.path[0], r.path[-1], r.sections, round(r.length, 3)
((0, 0), (3, 2), 3, 3.828)
"""

from __future__ import annotations

from grid.query import GridPlanner, one_query

astar = one_query(GridPlanner.astar, "astar", __name__)

__all__ = ["astar"]
