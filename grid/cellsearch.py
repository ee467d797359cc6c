"""The A* and Basic Theta* search kernel: 8-connected moves over cells, with Theta*'s line-of-sight
parent shortcut.  :class:`grid.query.GridPlanner` runs it (:func:`grid.runner.cell_search`); the
LIAN kernel is :func:`grid.liansearch.lian_kernel`.
"""

from __future__ import annotations

import math

import numpy as np

from grid._jit import njit
from grid.kernel import EXHAUSTED, FOUND, FULL_HEAP, STEP_LIMIT, heap_pop, heap_push
from grid.los import los_kernel

_DX = np.array([1, 0, -1, 0, 1, -1, -1, 1], dtype=np.int64)
_DY = np.array([0, 1, 0, -1, 1, 1, -1, -1], dtype=np.int64)


@njit(cache=True)
def _cell_h(x: int, y: int, hx: int, hy: int, hrad: float, octile: bool) -> float:
    ax = abs(x - hx)
    ay = abs(y - hy)
    if octile:
        return max(ax, ay) + (math.sqrt(2.0) - 1.0) * min(ax, ay)
    d = math.sqrt(ax * ax + ay * ay) - hrad
    return d if d > 0.0 else 0.0


@njit(cache=True)
def cell_search_kernel(
    blocked: np.ndarray,
    sx: int,
    sy: int,
    goal: np.ndarray,
    gen: int,
    box: np.ndarray,
    hx: int,
    hy: int,
    hrad: float,
    any_angle: bool,
    los_mode: int,
    step_limit: int,
    stamp: np.ndarray,
    g: np.ndarray,
    parent: np.ndarray,
    hf: np.ndarray,
    hg: np.ndarray,
    hv: np.ndarray,
) -> tuple[int, np.ndarray, int, int]:
    """8-connected A* (``any_angle=False``) or Basic Theta* (``any_angle=True``) over cells.

    The goal cells are those with ``goal[c] == gen``, all inside ``box`` = ``(x0, y0, x1, y1)``
    (tested first, which spares the memory access for most cells); per-cell state lives in the scratch arrays
    ``stamp``, ``g``, ``parent`` (see :class:`Scratch`).  Returns ``(status, cells (k, 2),
    expansions, generated)``; status ``FULL_HEAP`` when the heap ``hf, hg, hv`` is full (then run
    the query again, with a fresh generation, on a larger one).
    """
    h, w = blocked.shape
    seen = 2 * gen
    done = seen + 1
    octile = (not any_angle) and hrad == 0.0
    s = sy * w + sx
    stamp[s] = seen
    g[s] = 0.0
    parent[s] = s
    # no literal arguments to compiled helpers: numba would compile a variant per literal value
    size = np.int64(0)
    expansions = 0
    generated = 1
    none = np.zeros((0, 2), np.int64)
    if hf.shape[0] == 0:
        return FULL_HEAP, none, expansions, generated
    heap_push(hf, hg, hv, size, _cell_h(sx, sy, hx, hy, hrad, octile), g[s], s)
    size += 1
    found = -1
    status = EXHAUSTED
    while size > 0:
        fc, gc, c = heap_pop(hf, hg, hv, size)
        size -= 1
        if stamp[c] == done or gc != g[c]:
            continue
        x = c % w
        y = c // w
        if box[0] <= x <= box[2] and box[1] <= y <= box[3] and goal[c] == gen:
            found = c
            status = FOUND
            break
        if step_limit >= 0 and expansions >= step_limit:
            status = STEP_LIMIT
            break
        stamp[c] = done
        expansions += 1
        p = parent[c]
        px = p % w
        py = p // w
        for k in range(8):
            nx = x + _DX[k]
            ny = y + _DY[k]
            if nx < 0 or ny < 0 or nx >= w or ny >= h or blocked[ny, nx]:
                continue
            if k >= 4 and (blocked[y, nx] or blocked[ny, x]):
                continue  # no corner cutting
            m = ny * w + nx
            if stamp[m] == done:
                continue
            if any_angle and p != c and los_kernel(blocked, px, py, nx, ny, los_mode, 0.0):
                ddx = nx - px
                ddy = ny - py
                cand = g[p] + math.sqrt(ddx * ddx + ddy * ddy)
                par = p
            else:
                cand = g[c] + (1.0 if k < 4 else math.sqrt(2.0))
                par = c
            if stamp[m] != seen or cand < g[m]:
                if size == hf.shape[0]:
                    return FULL_HEAP, none, expansions, generated
                stamp[m] = seen
                g[m] = cand
                parent[m] = par
                heap_push(hf, hg, hv, size, cand + _cell_h(nx, ny, hx, hy, hrad, octile), cand, m)
                size += 1
                generated += 1
    if found < 0:
        return status, none, expansions, generated
    count = 1
    c = found
    while parent[c] != c:
        c = parent[c]
        count += 1
    cells = np.empty((count, 2), np.int64)
    c = found
    for i in range(count - 1, -1, -1):
        cells[i, 0] = c % w
        cells[i, 1] = c // w
        c = parent[c]
    return status, cells, expansions, generated
