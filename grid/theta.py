"""Basic Theta* (Nash et al. 2007): A* on the 8-connected grid with the line-of-sight parent
shortcut, as one function.

:meth:`grid.query.GridPlanner.theta_star` documents it; the kernel is :mod:`grid.cellsearch`'s.

Examples
--------
>>> import numpy as np
>>> theta_star(np.zeros((3, 4), bool), (0, 0), (3, 2)).path
((0, 0), (3, 2))
"""

from __future__ import annotations

from grid.query import GridPlanner, one_query

theta_star = one_query(GridPlanner.theta_star, "theta_star", __name__)

__all__ = ["theta_star"]
