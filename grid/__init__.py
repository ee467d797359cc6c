"""signworld grid: workspace rasterisation and grid path planning (paper, section 6).

The public API is re-exported here lazily (PEP 562), so that ``import grid.workspace`` stays cheap
and the compiled planners (numba) load only when one of them is first used.

Examples
--------
>>> import numpy as np
>>> from grid import theta_star
>>> theta_star(np.zeros((3, 4), bool), (0, 0), (3, 2)).path
((0, 0), (3, 2))
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS: dict[str, str] = {
    # workspace and grid
    "Obstacle": "grid.workspace",
    "Workspace": "grid.workspace",
    "Grid": "grid.raster",
    "rasterize": "grid.raster",
    "footprint": "grid.raster",
    "polygon_cells": "grid.raster",
    # files
    "MapFormatError": "grid.mapio",
    "ScenarioEntry": "grid.mapio",
    "LianTask": "grid.mapio",
    "read_map": "grid.mapio",
    "write_map": "grid.mapio",
    "read_map_workspace": "grid.mapio",
    "read_map_grid": "grid.mapio",
    "grid_from_blocked": "grid.mapio",
    "workspace_from_blocked": "grid.mapio",
    "read_scen": "grid.mapio",
    "write_scen": "grid.mapio",
    "read_lian_xml": "grid.mapio",
    # planners and their results
    "PathResult": "grid.result",
    "STATUSES": "grid.result",
    "GoalArea": "grid.goal",
    "goal_cells": "grid.goal",
    "consistent_goal": "grid.goal",
    "line_of_sight": "grid.los",
    "line_of_sight_bresenham": "grid.los",
    "segment_cells": "grid.los",
    "astar": "grid.planners",
    "theta_star": "grid.planners",
    "lian": "grid.planners",
    "plan_with_protocol": "grid.protocol",
    "GridPlanner": "grid.query",
    "smallest_feasible_alpha": "grid.protocol",
    # validation, blocking obstacles, world-level planning
    "validate_path": "grid.validate",
    "label_cells": "grid.label",
    "edge_components": "grid.label",
    "BlockingObstacle": "grid.blocking",
    "BlockingReport": "grid.blocking",
    "blocking_obstacles": "grid.blocking",
    "WorldPath": "grid.plan",
    "plan_path": "grid.plan",
    "plan_to_region": "grid.plan",
    "region_cells": "grid.plan",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'grid' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # later look-ups skip this hook
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
