"""The grid planners as functions, one query each: A*, Theta* and LIAN, with LIAN's defaults.

Each function is ``GridPlanner(blocked, copy=False).method(...)``, made from the method by
:func:`grid.query.one_query`; :class:`grid.query.GridPlanner` documents them (their options,
defaults and answers are written once, on the methods) and is the API for many queries on one
grid. The kernels are :mod:`grid.cellsearch` (A*, Theta*) and :mod:`grid.liansearch` (LIAN).
One module for the three, named apart from them: a submodule named like a function the package
exports would replace that function in ``grid`` once imported (``from grid import lian`` would
give the module).

* :func:`astar`: A* on the 8-connected grid without corner cutting (octile heuristic).
* :func:`theta_star`: basic Theta* (Nash et al. 2007), A* with the line-of-sight parent shortcut.
* :func:`lian`: LIAN (Yakovlev et al. 2015), angle-constrained any-angle paths.

Examples
--------
>>> import numpy as np
>>> r = astar(np.zeros((3, 4), bool), (0, 0), (3, 2))
>>> r.path[0], r.path[-1], r.sections, round(r.length, 3)
((0, 0), (3, 2), 3, 3.828)
>>> theta_star(np.zeros((3, 4), bool), (0, 0), (3, 2)).path
((0, 0), (3, 2))
>>> r = lian(np.zeros((20, 20), bool), (0, 0), (15, 12), alpha=30)
>>> r.found, r.path[-1], r.max_turn_deg <= 30
(True, (15, 12), True)
>>> lian(np.zeros((20, 20), bool), (0, 0), (15, 0), alpha=DEFAULT_ALPHA, start_heading=90).max_turn_deg <= 30
True
"""

from __future__ import annotations

from grid.liansearch import DEFAULT_ALPHA, DEFAULT_DELTA, DEFAULT_HWEIGHT
from grid.query import GridPlanner, one_query

astar = one_query(GridPlanner.astar, "astar", __name__)
theta_star = one_query(GridPlanner.theta_star, "theta_star", __name__)
lian = one_query(GridPlanner.lian, "lian", __name__)

# the defaults of lian()'s alpha, delta and hweight, published with it
__all__ = ["DEFAULT_ALPHA", "DEFAULT_DELTA", "DEFAULT_HWEIGHT", "astar", "lian", "theta_star"]
