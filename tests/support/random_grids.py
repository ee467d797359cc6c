"""Random planning tasks for the grid's property tests: a grid and two distinct free cells."""

from __future__ import annotations

import numpy as np


def random_case(
    seed: int, density: float, shape: tuple[int, int] = (12, 12)
) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
    """A grid blocked with probability ``density`` per cell, and a start and a goal cell ``(x, y)``
    drawn from its free cells (two corners are freed when fewer than two are free)."""
    rng = np.random.default_rng(seed)
    grid = rng.random(shape) < density
    free = np.argwhere(~grid)
    if len(free) < 2:
        grid[0, 0] = grid[-1, -1] = False
        free = np.argwhere(~grid)
    i, j = rng.choice(len(free), 2, replace=False)
    return grid, (int(free[i][1]), int(free[i][0])), (int(free[j][1]), int(free[j][0]))
