"""Fuzzy goal areas (centre + radius) and the paper's consistency check."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from grid.los import as_cell, as_grid, as_nonnegative


@dataclass(frozen=True)
class GoalArea:
    """The cells whose centre lies within ``radius`` of a point; 0 means the ``center`` cell only.

    The point is the centre of cell ``center`` (x, y) moved by ``offset`` (in cells, each
    component within [-0.5, 0.5]): a goal given in world units keeps its true centre.

    Examples
    --------
    >>> GoalArea((4, 2), 1.5).radius
    1.5
    >>> round(GoalArea((4, 2), 1.0, (0.3, -0.4)).reach, 3)   # every goal cell is this close to (4, 2)
    1.5
    """

    center: tuple[int, int]
    radius: float = 0.0
    offset: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", as_cell(self.center, "goal"))
        object.__setattr__(self, "radius", as_nonnegative(self.radius, "goal_radius"))
        try:
            ox, oy = (float(v) for v in self.offset)
        except (TypeError, ValueError):
            raise ValueError(f"goal_offset: expected a pair of numbers, got {self.offset!r}") from None
        if not all(math.isfinite(v) and abs(v) <= 0.5 + 1e-9 for v in (ox, oy)):
            raise ValueError(f"goal_offset: expected components within [-0.5, 0.5], got {self.offset!r}")
        object.__setattr__(self, "offset", (ox, oy))

    @property
    def reach(self) -> float:
        """Bound on the distance from the ``center`` cell to any goal cell (for heuristics)."""
        return self.radius + math.hypot(*self.offset) if self.radius > 0.0 else 0.0


def area_cells(shape: tuple[int, int], goal: GoalArea) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All on-grid cells of the area, free or not, as ``(xs, ys, squared distance to the true
    centre)`` in row-major order.

    Examples
    --------
    >>> xs, ys, _ = area_cells((3, 3), GoalArea((0, 0), 1.0, (0.5, 0.0)))
    >>> list(zip(xs.tolist(), ys.tolist()))
    [(0, 0), (1, 0)]
    """
    h, w = shape
    cx, cy = goal.center
    ox, oy = goal.offset if goal.radius > 0.0 else (0.0, 0.0)
    reach = int(math.floor(goal.radius + max(abs(ox), abs(oy))))
    xs = np.arange(max(0, cx - reach), min(w - 1, cx + reach) + 1)
    ys = np.arange(max(0, cy - reach), min(h - 1, cy + reach) + 1)
    if xs.size == 0 or ys.size == 0:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, np.zeros(0)
    gy, gx = np.meshgrid(ys, xs, indexing="ij")
    d2 = (gx - (cx + ox)) ** 2 + (gy - (cy + oy)) ** 2
    # The tolerance keeps cells lying on the circle itself.
    inside = d2 <= goal.radius * goal.radius + 1e-9
    return gx[inside].astype(np.int64), gy[inside].astype(np.int64), d2[inside].astype(np.float64)


def goal_cells(blocked: Any, goal: GoalArea) -> np.ndarray:
    """Free cells whose centre lies within ``goal.radius`` of ``goal.center``.

    Parameters
    ----------
    blocked : array_like of bool, shape (H, W)
        True = untraversable, indexed ``[y, x]``.
    goal : GoalArea
        The centre may lie outside the grid; only on-grid cells are returned.

    Returns
    -------
    numpy.ndarray of int64, shape (k, 2)
        ``(x, y)`` rows in row-major order (by y, then x).

    Examples
    --------
    >>> import numpy as np
    >>> g = np.zeros((3, 3), bool); g[1, 1] = True
    >>> goal_cells(g, GoalArea((1, 1), 1.0)).tolist()
    [[1, 0], [0, 1], [2, 1], [1, 2]]
    """
    grid = as_grid(blocked)
    xs, ys, _ = area_cells(grid.shape, goal)
    free = ~grid[ys, xs]
    return np.stack([xs[free], ys[free]], axis=1).reshape(-1, 2)


def consistent_goal(blocked: Any, goal: GoalArea) -> GoalArea | None:
    """The paper's goal-area consistency check.

    A free centre cell of the area is kept.  Otherwise the nearest free cell of the area becomes the
    centre, looking ring by ring (Chebyshev distance 0, 1, 2, ...) and breaking ties inside a ring
    by Euclidean distance (to the true centre), then by ``(y, x)``.  Radius and offset are
    unchanged.  ``None`` when no free cell lies in the area.

    Examples
    --------
    >>> import numpy as np
    >>> g = np.zeros((3, 3), bool); g[1, 1] = True
    >>> consistent_goal(g, GoalArea((1, 1), 1.0))
    GoalArea(center=(1, 0), radius=1.0, offset=(0.0, 0.0))
    >>> consistent_goal(g, GoalArea((1, 1))) is None
    True
    """
    grid = as_grid(blocked)
    h, w = grid.shape
    cx, cy = goal.center
    xs, ys, d2 = area_cells(grid.shape, goal)
    if 0 <= cx < w and 0 <= cy < h and not grid[cy, cx] and bool(np.any((xs == cx) & (ys == cy))):
        return goal
    free = ~grid[ys, xs]
    if not free.any():
        return None
    xs, ys, d2 = xs[free], ys[free], d2[free]
    ring = np.maximum(np.abs(xs - cx), np.abs(ys - cy))
    best = np.lexsort((xs, ys, d2, ring))[0]
    return GoalArea((int(xs[best]), int(ys[best])), goal.radius, goal.offset)
