"""Post-smoothing of an angle-limited path: drop vertices while every limit still holds.

LIAN's paths keep a section length of about Δ and turn at every vertex; many of those vertices
can go. A vertex is dropped when the section that replaces it has line of sight, both turns
next to it stay within α (the first one from the start heading too), and the section is no
shorter than the shortest one LIAN made (the goal attachment aside). The smoothed path is then
checked once more as a whole (:func:`grid.search.path_valid_kernel`, turns, section lengths);
if it fails, the caller gets the path it gave.

Examples
--------
>>> import numpy as np
>>> free = np.zeros((3, 10), np.bool_)
>>> free.setflags(write=False)  # the kernels are compiled for read-only grids
>>> path = np.array([[0, 0], [3, 0], [6, 0], [9, 0]], dtype=np.int64)
>>> smooth_kernel(free, path, 0.5, 0, 0.0, False, 0.0, 0.0).tolist()
[[0, 0], [9, 0]]
"""

from __future__ import annotations

import math

import numpy as np

from grid._jit import njit
from grid.los import los_kernel
from grid.search import path_valid_kernel


@njit(cache=True)
def _turn_ok(ax: float, ay: float, bx: float, by: float, cx: float, cy: float, cos_alpha: float) -> bool:
    # the turn at b between the directions b - a and c - b; with a = b - heading, from a heading
    ux = bx - ax
    uy = by - ay
    vx = cx - bx
    vy = cy - by
    nu = math.sqrt(ux * ux + uy * uy)
    nv = math.sqrt(vx * vx + vy * vy)
    return ux * vx + uy * vy >= cos_alpha * nu * nv - 1e-9


@njit(cache=True)
def _heading_ok(fp: np.ndarray, j: int, hdx: float, hdy: float, cos_alpha: float) -> bool:
    # the first section, from vertex 0 to vertex j, turns at most α from the start heading
    return _turn_ok(fp[0, 0] - hdx, fp[0, 1] - hdy, fp[0, 0], fp[0, 1], fp[j, 0], fp[j, 1], cos_alpha)


@njit(cache=True)
def _section(path: np.ndarray, a: int, b: int) -> float:
    dx = float(path[b, 0] - path[a, 0])
    dy = float(path[b, 1] - path[a, 1])
    return math.sqrt(dx * dx + dy * dy)


@njit(cache=True)
def _keeps_limits(
    blocked: np.ndarray,
    path: np.ndarray,
    shortest: float,
    cos_alpha: float,
    los_mode: int,
    clearance: float,
    has_heading: bool,
    hdx: float,
    hdy: float,
) -> bool:
    """Whether ``path`` keeps LIAN's limits: free cells and line of sight (the validator's own
    :func:`grid.search.path_valid_kernel`), every turn within α (from the start heading too), no
    empty section, and every section but the last (the goal attachment) at least ``shortest``."""
    k = path.shape[0]
    if path_valid_kernel(blocked, path, los_mode, clearance) != k:
        return False
    fp = path.astype(np.float64)
    for t in range(k - 1):
        length = _section(path, t, t + 1)
        if length == 0.0 or (t < k - 2 and length < shortest - 1e-9):
            return False
        if t == 0 and has_heading and not _heading_ok(fp, t + 1, hdx, hdy, cos_alpha):  # not a literal 1
            return False
        if t >= 1 and not _turn_ok(
            fp[t - 1, 0], fp[t - 1, 1], fp[t, 0], fp[t, 1], fp[t + 1, 0], fp[t + 1, 1], cos_alpha
        ):
            return False
    return True


@njit(cache=True)
def smooth_kernel(
    blocked: np.ndarray,
    path: np.ndarray,
    cos_alpha: float,
    los_mode: int,
    clearance: float,
    has_heading: bool,
    hdx: float,
    hdy: float,
) -> np.ndarray:
    """Greedy post-smoothing that keeps every limit LIAN's path keeps, else the path unchanged.

    From each kept vertex jump to the farthest later vertex that has line of sight, keeps the turn
    at both ends within α (from the start heading too, when given) and is no closer than the
    shortest section of ``path`` (its goal attachment aside: that one may be shorter, so may a
    section ending at the goal); the original next step always qualifies.  The smoothed path is
    then checked against all of these with :func:`grid.search.path_valid_kernel` (the grid test of
    :func:`grid.validate.validate_path`) and the turn and section tests, and ``path`` itself is
    returned when it fails: smoothing never costs a limit.
    """
    k = path.shape[0]
    if k <= 2:
        return path.copy()
    shortest = math.inf  # Δ as the search met it: the circle's shortest offset, or a smaller level's
    for t in range(k - 2):
        shortest = min(shortest, _section(path, t, t + 1))
    fp = path.astype(np.float64)  # one variant of _turn_ok, the heading's floats included
    keep = np.empty(k, np.int64)
    keep[0] = 0
    nk = 1
    i = keep[0]  # an int64, not a literal 0: one variant of _section
    while i < k - 1:
        nxt = i + 1
        for j in range(k - 1, i + 1, -1):
            if path[j, 0] == path[i, 0] and path[j, 1] == path[i, 1]:
                continue  # a LIAN path may pass a cell twice (other headings): no empty sections
            if j < k - 1 and _section(path, i, j) < shortest - 1e-9:
                continue  # a section Δ would not allow (a loop that comes back near itself)
            if nk >= 2:
                p = keep[nk - 2]
                if not _turn_ok(fp[p, 0], fp[p, 1], fp[i, 0], fp[i, 1], fp[j, 0], fp[j, 1], cos_alpha):
                    continue
            elif has_heading and not _heading_ok(fp, j, hdx, hdy, cos_alpha):
                continue
            if j < k - 1 and not _turn_ok(
                fp[i, 0], fp[i, 1], fp[j, 0], fp[j, 1], fp[j + 1, 0], fp[j + 1, 1], cos_alpha
            ):
                continue
            if los_kernel(blocked, path[i, 0], path[i, 1], path[j, 0], path[j, 1], los_mode, clearance):
                nxt = j
                break
        keep[nk] = nxt
        nk += 1
        i = nxt
    out = np.empty((nk, 2), np.int64)
    for t in range(nk):
        out[t, 0] = path[keep[t], 0]
        out[t, 1] = path[keep[t], 1]
    if not _keeps_limits(blocked, out, shortest, cos_alpha, los_mode, clearance, has_heading, hdx, hdy):
        return path.copy()
    return out


__all__ = ["smooth_kernel"]
