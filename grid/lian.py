"""LIAN (Yakovlev et al. 2015): angle-constrained any-angle paths, as one function, with its
parameters' defaults.

:meth:`grid.query.GridPlanner.lian` documents it; the search, its tables and the parameter
checks are :mod:`grid.liansearch`'s.

Examples
--------
>>> import numpy as np
>>> r = lian(np.zeros((20, 20), bool), (0, 0), (15, 12), alpha=30)
>>> r.found, r.path[-1], r.max_turn_deg <= 30
(True, (15, 12), True)
>>> lian(np.zeros((20, 20), bool), (0, 0), (15, 0), alpha=DEFAULT_ALPHA, start_heading=90).max_turn_deg <= 30
True
"""

from __future__ import annotations

from grid.liansearch import DEFAULT_ALPHA, DEFAULT_DELTA, DEFAULT_HWEIGHT
from grid.query import GridPlanner, one_query

lian = one_query(GridPlanner.lian, "lian", __name__)

# the defaults of lian()'s alpha, delta and hweight, published with it
__all__ = ["DEFAULT_ALPHA", "DEFAULT_DELTA", "DEFAULT_HWEIGHT", "lian"]
