"""Line of sight between cell centres on a boolean grid ``blocked[y, x]``.

Cell ``(x, y)`` is the closed square ``[x - 1/2, x + 1/2] x [y - 1/2, y + 1/2]``.

* :func:`line_of_sight` (exact, the default everywhere): the segment between the two centres must
  not meet the *closed* square of any blocked cell.  Touching a corner counts, so a unit diagonal
  step is allowed exactly when both orthogonal neighbours are free (the 8-connected
  no-corner-cutting rule) and a line never squeezes between two diagonally adjacent blocked cells.
  With ``clearance=r > 0`` the open disc of radius ``r`` swept along the segment must not meet a
  blocked square either (cells outside the grid do not count as obstacles).
* :func:`line_of_sight_bresenham`: the paper's variant, only the Bresenham cells of the segment must
  be free.  It is fast but lets lines graze blocked cells; the paper pairs it with double-outlining.

Numba kernels (``*_kernel``) do the work; the public functions validate their input first.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from grid._jit import njit

LOS_MODES: dict[str, int] = {"exact": 0, "bresenham": 1}


@njit(cache=True)
def _floor_div(a: int, b: int) -> int:
    # b > 0; explicit so the rounding never depends on the language's integer division rules.
    q = a // b
    if q * b > a:
        q -= 1
    return q


@njit(cache=True)
def los_exact_kernel(blocked: np.ndarray, x0: int, y0: int, x1: int, y1: int) -> bool:
    """Closed-square supercover test; endpoints must be on the grid (not checked).

    Examples
    --------
    >>> g = np.zeros((2, 2), bool); g[0, 1] = True
    >>> los_exact_kernel(g, 0, 0, 1, 1), los_exact_kernel(g, 0, 1, 1, 1)
    (False, True)
    """
    if x0 > x1:
        x0, y0, x1, y1 = x1, y1, x0, y0
    dx = x1 - x0
    dy = y1 - y0
    sy = 1
    if dy < 0:
        sy = -1
        dy = -dy
    if dx == 0:
        for k in range(dy + 1):
            if blocked[y0 + sy * k, x0]:
                return False
        return True
    den = 2 * dx
    for cx in range(dx + 1):
        # Rows whose closed square meets the part of the segment above x in [cx - 1/2, cx + 1/2],
        # in exact integer arithmetic (segment y at column offset t is dy * t / dx).
        lo = 0 if cx == 0 else -_floor_div(-(dy * (2 * cx - 1) - dx), den)
        hi = dy if cx == dx else _floor_div(dy * (2 * cx + 1) + dx, den)
        if hi > dy:
            hi = dy
        if lo < 0:
            lo = 0
        xx = x0 + cx
        for r in range(lo, hi + 1):
            if blocked[y0 + sy * r, xx]:
                return False
    return True


@njit(cache=True)
def los_bresenham_kernel(blocked: np.ndarray, x0: int, y0: int, x1: int, y1: int) -> bool:
    """All cells of the Bresenham line must be free."""
    dx = abs(x1 - x0)
    dy = -abs(y1 - y0)
    sx = 1 if x0 < x1 else -1
    sy = 1 if y0 < y1 else -1
    err = dx + dy
    x = x0
    y = y0
    while True:
        if blocked[y, x]:
            return False
        if x == x1 and y == y1:
            return True
        e2 = 2 * err
        if e2 >= dy:
            err += dy
            x += sx
        if e2 <= dx:
            err += dx
            y += sy


@njit(cache=True)
def _point_box_dist2(px: float, py: float, bx: float, by: float) -> float:
    ddx = abs(px - bx) - 0.5
    ddy = abs(py - by) - 0.5
    if ddx < 0.0:
        ddx = 0.0
    if ddy < 0.0:
        ddy = 0.0
    return ddx * ddx + ddy * ddy


@njit(cache=True)
def _point_seg_dist2(px: float, py: float, x0: float, y0: float, x1: float, y1: float) -> float:
    vx = x1 - x0
    vy = y1 - y0
    ll = vx * vx + vy * vy
    t = 0.0
    if ll > 0.0:
        t = ((px - x0) * vx + (py - y0) * vy) / ll
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    qx = x0 + t * vx - px
    qy = y0 + t * vy - py
    return qx * qx + qy * qy


@njit(cache=True)
def los_clearance_kernel(blocked: np.ndarray, x0: int, y0: int, x1: int, y1: int, r: float) -> bool:
    """Exact test plus: no blocked square closer than ``r`` to the segment."""
    if not los_exact_kernel(blocked, x0, y0, x1, y1):
        return False
    if r <= 0.0:
        return True
    h, w = blocked.shape
    reach = int(math.ceil(r + 0.5))
    r2 = r * r
    xa = min(x0, x1) - reach
    xb = max(x0, x1) + reach
    ya = min(y0, y1) - reach
    yb = max(y0, y1) + reach
    if xa < 0:
        xa = 0
    if ya < 0:
        ya = 0
    if xb > w - 1:
        xb = w - 1
    if yb > h - 1:
        yb = h - 1
    vx = float(x1 - x0)
    vy = float(y1 - y0)
    for x in range(xa, xb + 1):
        # Only rows near the segment's y-range above this column band can be within r.
        if vx != 0.0:
            ta = (x - 0.5 - r - x0) / vx
            tb = (x + 0.5 + r - x0) / vx
            if ta > tb:
                ta, tb = tb, ta
            if ta < 0.0:
                ta = 0.0
            if tb > 1.0:
                tb = 1.0
            if ta > tb:
                continue
            ylo = y0 + vy * ta
            yhi = y0 + vy * tb
            if ylo > yhi:
                ylo, yhi = yhi, ylo
            ra = max(ya, int(math.floor(ylo - r - 0.5)))
            rb = min(yb, int(math.ceil(yhi + r + 0.5)))
        else:
            ra = ya
            rb = yb
        for y in range(ra, rb + 1):
            if not blocked[y, x]:
                continue
            # Segment and square are disjoint here, so the distance is attained at an endpoint of
            # the segment or at a corner of the square.
            d = min(_point_box_dist2(x0, y0, x, y), _point_box_dist2(x1, y1, x, y))
            for cx in (-0.5, 0.5):
                for cy in (-0.5, 0.5):
                    d = min(d, _point_seg_dist2(x + cx, y + cy, x0, y0, x1, y1))
            if d < r2 - 1e-9:  # tangency (within rounding) is not a collision
                return False
    return True


@njit(cache=True)
def los_kernel(blocked: np.ndarray, x0: int, y0: int, x1: int, y1: int, mode: int, r: float) -> bool:
    """Dispatch used by the planners: mode 0 exact (with clearance ``r``), 1 Bresenham.

    Examples
    --------
    >>> g = np.zeros((2, 2), bool); g[0, 1] = g[1, 0] = True
    >>> los_kernel(g, 0, 0, 1, 1, 0, 0.0), los_kernel(g, 0, 0, 1, 1, 1, 0.0)
    (False, True)
    """
    if mode == 1:
        return los_bresenham_kernel(blocked, x0, y0, x1, y1)
    if r > 0.0:
        return los_clearance_kernel(blocked, x0, y0, x1, y1, r)
    return los_exact_kernel(blocked, x0, y0, x1, y1)


def as_grid(blocked: Any, name: str = "blocked") -> np.ndarray:
    """Validate a grid and return it as a read-only C-contiguous bool array ``[H, W]`` (a view
    when no conversion is needed: the kernels are compiled for read-only grids only, one variant).

    Examples
    --------
    >>> as_grid([[0, 1]]).dtype, as_grid([[0, 1]]).flags.writeable
    (dtype('bool'), False)
    """
    arr = np.asarray(blocked)
    if arr.ndim != 2:
        raise ValueError(f"{name}: expected a 2-D array, got {arr.ndim} dimension(s)")
    if arr.shape[0] == 0 or arr.shape[1] == 0:
        raise ValueError(f"{name}: the grid is empty (shape {arr.shape})")
    if arr.dtype != np.bool_ and not np.issubdtype(arr.dtype, np.integer):
        raise ValueError(f"{name}: expected a bool (or 0/1 integer) array, got dtype {arr.dtype}")
    grid = np.ascontiguousarray(arr, dtype=np.bool_)
    if grid.flags.writeable:
        grid = grid.view()
        grid.setflags(write=False)
    return grid


def as_cell(value: Any, name: str) -> tuple[int, int]:
    """Validate a cell given as a pair of integers ``(x, y)``.

    Examples
    --------
    >>> as_cell((3, 4), "start")
    (3, 4)
    """
    try:
        items = list(value)
    except TypeError:
        raise ValueError(f"{name}: expected a pair of integers (x, y), got {value!r}") from None
    if len(items) != 2 or not all(
        isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_)) for v in items
    ):
        raise ValueError(f"{name}: expected a pair of integers (x, y), got {value!r}")
    return int(items[0]), int(items[1])


def as_nonnegative(value: Any, name: str) -> float:
    """Validate a finite number >= 0 (a radius, a weight, a clearance) and return it as a float.

    Examples
    --------
    >>> as_nonnegative(2, "hweight")
    2.0
    >>> as_nonnegative(float("inf"), "clearance")
    Traceback (most recent call last):
    ...
    ValueError: clearance: expected a finite number >= 0, got inf
    """
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a finite number >= 0, got {value!r}") from None
    if not math.isfinite(number) or number < 0.0:
        raise ValueError(f"{name}: expected a finite number >= 0, got {value!r}")
    return number


def _segment_on(blocked: Any, a: Any, b: Any) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
    """The grid and the two end cells of a line-of-sight query, validated (both on the grid)."""
    grid = as_grid(blocked)
    ends = as_cell(a, "a"), as_cell(b, "b")
    for cell, name in zip(ends, "ab"):
        _on_grid(grid, cell, name)
    return grid, ends[0], ends[1]


def _on_grid(grid: np.ndarray, cell: tuple[int, int], name: str) -> None:
    h, w = grid.shape
    if not (0 <= cell[0] < w and 0 <= cell[1] < h):
        raise ValueError(f"{name}: cell {cell} is outside the {w}x{h} grid")


def line_of_sight(blocked: Any, a: Any, b: Any, clearance: float = 0.0) -> bool:
    """Exact line of sight between the centres of cells ``a`` and ``b``.

    Parameters
    ----------
    blocked : array_like of bool, shape (H, W)
        True marks an untraversable cell; indexed ``blocked[y, x]``.
    a, b : (x, y)
        Cells on the grid.
    clearance : float, optional
        Radius (cells) of a disc swept along the segment that must stay clear of blocked squares.

    Returns
    -------
    bool
        True when the segment (and disc) meets no blocked cell.

    Examples
    --------
    >>> import numpy as np
    >>> g = np.zeros((3, 3), bool); g[0, 1] = True
    >>> line_of_sight(g, (0, 0), (1, 1))   # the diagonal step would cut the corner of (1, 0)
    False
    >>> line_of_sight(g, (0, 1), (2, 1))
    True
    """
    grid, ca, cb = _segment_on(blocked, a, b)
    r = as_nonnegative(clearance, "clearance")
    return bool(los_kernel(grid, ca[0], ca[1], cb[0], cb[1], 0, r))


def line_of_sight_bresenham(blocked: Any, a: Any, b: Any) -> bool:
    """The paper's line of sight: every cell of the Bresenham line from ``a`` to ``b`` is free.

    Examples
    --------
    >>> import numpy as np
    >>> g = np.zeros((2, 2), bool); g[0, 1] = g[1, 0] = True
    >>> line_of_sight_bresenham(g, (0, 0), (1, 1))   # squeezes between the two blocked cells
    True
    """
    grid, ca, cb = _segment_on(blocked, a, b)
    return bool(los_bresenham_kernel(grid, ca[0], ca[1], cb[0], cb[1]))


def segment_cells(a: Any, b: Any) -> np.ndarray:
    """Cells whose closed square the segment between the centres of ``a`` and ``b`` touches.

    Returns
    -------
    numpy.ndarray of int64, shape (k, 2)
        ``(x, y)`` rows sorted by ``(x, y)``; exactly the cells :func:`line_of_sight` checks.

    Examples
    --------
    >>> segment_cells((0, 0), (1, 1)).tolist()
    [[0, 0], [0, 1], [1, 0], [1, 1]]
    """
    ca = as_cell(a, "a")
    cb = as_cell(b, "b")
    (x0, y0), (x1, y1) = sorted((ca, cb))
    dx, dy = x1 - x0, y1 - y0
    sy = -1 if dy < 0 else 1
    dy = abs(dy)
    cells: list[tuple[int, int]] = []
    if dx == 0:
        cells = [(x0, y0 + sy * k) for k in range(dy + 1)]
    else:
        den = 2 * dx
        for cx in range(dx + 1):
            lo = 0 if cx == 0 else max(0, -((-(dy * (2 * cx - 1) - dx)) // den))
            hi = dy if cx == dx else min(dy, (dy * (2 * cx + 1) + dx) // den)
            cells.extend((x0 + cx, y0 + sy * r) for r in range(lo, hi + 1))
    return np.array(sorted(cells), dtype=np.int64).reshape(-1, 2)
