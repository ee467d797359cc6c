"""LIAN's search (Yakovlev et al. 2015): angle-constrained any-angle search on a grid.

The compiled kernel, its successor tables and LIAN's parameters (defaults and checks); the query
is :meth:`grid.query.GridPlanner.lian` (:func:`grid.planners.lian` for one query), as the A*/Theta*
kernel of :mod:`grid.cellsearch` serves :func:`grid.planners.astar` and :func:`grid.planners.theta_star`.

A search state is a cell together with the direction it was entered from (a node of the circle of
radius Δ around its parent).  Successors of a state lie on the midpoint (Bresenham) circle of radius
Δ around its cell; one is kept only when the turn from the incoming segment is at most α and the
segment has line of sight.  As in the reference implementation, a (cell, incoming direction) state
is expanded once (the closed list is keyed on cell and parent), f = g + hweight * h.  The goal is
attached directly from any state within Δ of it whose turn into it is within α: the nearest cell
of the goal area that is (the centre is its only cell when the goal radius is 0).

Options: eLIAN's variable Δ (halve Δ when no successor of a state fits the turn limit and line
of sight, grow it back after ``GROW_AFTER`` steps), post-smoothing (drop vertices when line of
sight, both adjacent turns and the section length allow: :func:`grid.smoothing.smooth_kernel`), a step limit, a
clearance radius (swept disc line of sight) and eLIAN's start heading (the first section turns at
most α from it).

The grid's planner functions default to the search alone (``smoothing=False``), the reference's
default, so their figures compare with it; the toolkit's path operators and ``signworld path``
smooth by default (:data:`kb.pathvocab.PLANNER_ARGUMENTS`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from grid._jit import njit
from grid.kernel import (
    EXHAUSTED,
    FOUND,
    FULL_HEAP,
    FULL_NODES,
    FULL_POOL,
    STEP_LIMIT,
    heap_pop,
    heap_push,
)
from grid.los import as_nonnegative, los_kernel

GROW_AFTER = 2  # variable Δ: successful steps at a reduced Δ before it grows back (eLIAN's k)


def midpoint_circle(radius: int) -> np.ndarray:
    """Cells of the midpoint (Bresenham) circle of ``radius`` around the origin, by angle.

    Radius 1 gives the 8 neighbours (the midpoint rule alone would drop the diagonals).

    Returns
    -------
    numpy.ndarray of int64, shape (k, 2)
        ``(dx, dy)`` offsets sorted counter-clockwise from the +x axis.

    Examples
    --------
    >>> midpoint_circle(1).tolist()
    [[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1]]
    """
    if radius < 1:
        raise ValueError(f"delta: expected an integer >= 1, got {radius!r}")
    pts: set[tuple[int, int]] = {(1, 1), (-1, 1), (1, -1), (-1, -1)} if radius == 1 else set()
    x, y, err = radius, 0, 1 - radius
    while x >= y:
        for a, b in ((x, y), (y, x)):
            pts.update({(a, b), (-a, b), (a, -b), (-a, -b)})
        y += 1
        if err < 0:
            err += 2 * y + 1
        else:
            x -= 1
            err += 2 * (y - x) + 1
    ordered = sorted(pts, key=lambda p: (math.atan2(p[1], p[0]) % (2 * math.pi), p))
    return np.array(ordered, dtype=np.int64)


def delta_levels(delta: int, variable: bool) -> list[int]:
    """The Δ values searched: ``[delta]``, or ``delta, delta // 2, ..., 1`` with variable Δ.

    Examples
    --------
    >>> delta_levels(5, True)
    [5, 2, 1]
    """
    levels = [delta]
    while variable and levels[-1] > 1:
        levels.append(max(1, levels[-1] // 2))
    return levels


@njit(cache=True)
def _h(x: int, y: int, hx: int, hy: int, hrad: float, w: float) -> float:
    d = math.sqrt((x - hx) * (x - hx) + (y - hy) * (y - hy)) - hrad
    return w * d if d > 0.0 else 0.0


@njit(cache=True)
def lian_kernel(
    blocked: np.ndarray,
    sx: int,
    sy: int,
    goal: np.ndarray,
    gen: int,
    box: np.ndarray,
    hx: int,
    hy: int,
    hrad: float,
    offs: np.ndarray,
    lvl_lo: np.ndarray,
    lvl_hi: np.ndarray,
    lvl_r: np.ndarray,
    norms: np.ndarray,
    fan: np.ndarray,
    fan_lo: np.ndarray,
    cos_alpha: float,
    hweight: float,
    los_mode: int,
    clearance: float,
    grow_after: int,
    step_limit: int,
    has_heading: bool,
    hdx: float,
    hdy: float,
    start_ok: np.ndarray,
    slot: np.ndarray,
    base: int,
    pool: np.ndarray,
    hf: np.ndarray,
    hg: np.ndarray,
    hv: np.ndarray,
    ncell: np.ndarray,
    npar: np.ndarray,
    ndirv: np.ndarray,
    nlvl: np.ndarray,
    ncnt: np.ndarray,
    ng: np.ndarray,
) -> tuple[int, np.ndarray, int, int, int]:
    """The LIAN search; returns ``(status, cells (k, 2), expansions, generated, blocks)``.

    The successors of a state entered along offset ``d`` and expanded at level ``lvl`` are
    ``fan[fan_lo[d * L + lvl]:fan_lo[d * L + lvl + 1]]`` (``L`` levels): :func:`turn_fans`.

    Status ``FULL_HEAP``, ``FULL_NODES`` or ``FULL_POOL`` says which of the buffers (heap ``hf, hg,
    hv``; node arrays ``ncell`` to ``ng``; state ``pool``) is full: the caller grows it and runs
    the query again (with ``base`` past the ``blocks`` this run numbered).

    Goal cells are those with ``goal[c] == gen``, all inside ``box`` = ``(x0, y0, x1, y1)``, which
    is tested first (no memory access for most states).  State table: ``slot[cell] - base`` is
    1 + the index of the cell's block of ``ndir`` entries in ``pool`` when the cell was reached in
    this query; block numbers keep growing from query to query (``base`` is the total of the
    earlier ones, see :class:`grid.search.Scratch`), so a stale entry reads ``<= 0``, unseen, and
    one int32 read answers both questions.  A pool entry is 0 (unseen), ``node + 1`` (open) or
    ``-(node + 1)`` (closed).  Blocks are taken (and cleared) when a cell is first reached, so the
    work follows the search, not the map.  With ``has_heading`` the start is entered along
    ``(hdx, hdy)`` (a unit vector): its sections, like every other, turn at most α from it;
    ``start_ok[j]`` says whether offset ``j`` does (:func:`heading_filter`).
    """
    h, w = blocked.shape
    ndir = offs.shape[0]
    blocks = 0
    nlev = lvl_lo.shape[0]
    expansions = 0
    generated = 1
    none = np.zeros((0, 2), np.int64)
    if hf.shape[0] == 0:
        return FULL_HEAP, none, expansions, generated, blocks
    if ncell.shape[0] == 0:
        return FULL_NODES, none, expansions, generated, blocks
    # Node data in compact parallel arrays (22 bytes a node): cell, parent, incoming direction,
    # Δ level and steps taken at that level, plus g.
    ncell[0] = sy * w + sx
    npar[0] = -1
    ndirv[0] = -1
    nlvl[0] = 0
    ncnt[0] = 0
    ng[0] = 0.0
    nodes = np.int64(1)
    # no literal arguments to compiled helpers: numba would compile a variant per literal value
    size = np.int64(0)
    heap_push(hf, hg, hv, size, _h(sx, sy, hx, hy, hrad, hweight), ng[0], size)
    size += 1
    found = -1
    status = EXHAUSTED
    while size > 0:
        fc, gc, n = heap_pop(hf, hg, hv, size)
        size -= 1
        if gc != ng[n]:
            continue  # superseded by a cheaper way into the same state
        d = ndirv[n]
        c = ncell[n]
        if d >= 0:
            key = (slot[c] - base - 1) * ndir + d
            if pool[key] != n + 1:
                continue
            pool[key] = -(n + 1)
        x = c % w
        y = c // w
        if box[0] <= x <= box[2] and box[1] <= y <= box[3] and goal[c] == gen:
            found = n
            status = FOUND
            break
        if d < 0 and n != 0:
            continue  # a goal attachment can only end the search
        if step_limit >= 0 and expansions >= step_limit:
            status = STEP_LIMIT
            break
        expansions += 1
        g = ng[n]
        lvl = nlvl[n]
        # integer incoming direction for the hot test; the start's heading (floats) is tested
        # through the precomputed ``start_ok`` instead
        if d >= 0:
            ix = offs[d, 0]
            iy = offs[d, 1]
            inorm = norms[d]
        else:
            ix = 0
            iy = 0
            inorm = 0.0
        heading_here = d < 0 and has_heading
        while True:
            feasible = False
            # the successors within the turn limit of the incoming direction (its fan), in the
            # circle's order; every offset of the level for the start
            if d >= 0:
                k0 = fan_lo[d * nlev + lvl]
                k1 = fan_lo[d * nlev + lvl + 1]
            else:
                k0 = lvl_lo[lvl]
                k1 = lvl_hi[lvl]
            for k in range(k0, k1):
                j = fan[k] if d >= 0 else k
                ox = offs[j, 0]
                oy = offs[j, 1]
                nx = x + ox
                ny = y + oy
                if nx < 0 or ny < 0 or nx >= w or ny >= h or blocked[ny, nx]:
                    continue
                if heading_here and not start_ok[j]:
                    continue
                nc = ny * w + nx
                b = slot[nc] - base
                if b < 0:
                    b = 0
                t = pool[(b - 1) * ndir + j] if b > 0 else 0
                if t < 0:
                    feasible = True  # reached from this very cell before, so the segment is clear
                    continue
                cand = g + norms[j]
                if t > 0 and ng[t - 1] <= cand:
                    feasible = True
                    continue
                if not los_kernel(blocked, x, y, nx, ny, los_mode, clearance):
                    continue
                feasible = True
                if size == hf.shape[0]:
                    return FULL_HEAP, none, expansions, generated, blocks
                if t > 0:
                    m = t - 1
                else:
                    if nodes == ncell.shape[0]:
                        return FULL_NODES, none, expansions, generated, blocks
                    if b == 0:
                        if (blocks + 1) * ndir > pool.shape[0]:
                            return FULL_POOL, none, expansions, generated, blocks
                        for q in range(blocks * ndir, (blocks + 1) * ndir):
                            pool[q] = 0
                        blocks += 1
                        b = blocks
                        slot[nc] = base + b
                    m = nodes
                    nodes += 1
                    ncell[m] = nc
                    ndirv[m] = j
                    pool[(b - 1) * ndir + j] = m + 1
                # An open state has no children yet, so re-parenting it in place is safe.
                npar[m] = n
                ng[m] = cand
                sl = lvl
                sc = 0
                if lvl > 0:
                    sc = (ncnt[n] if lvl == nlvl[n] else 0) + 1
                    if sc >= grow_after:
                        sl = lvl - 1
                        sc = 0
                nlvl[m] = sl
                ncnt[m] = sc
                heap_push(hf, hg, hv, size, cand + _h(nx, ny, hx, hy, hrad, hweight), cand, m)
                size += 1
                generated += 1
            if feasible or lvl == nlev - 1:
                break
            lvl += 1
        # Attach a goal cell directly when it is within the current Δ (also covers a start near
        # the goal): the nearest one whose turn and line of sight allow it.  For a goal area, any
        # of its cells, not only the centre: a section of exactly Δ rarely ends in a small area,
        # and the centre may lie beyond the turn limit where a nearer cell of the area does not.
        reach = lvl_r[lvl] + 1e-9
        if box[0] - reach <= x <= box[2] + reach and box[1] - reach <= y <= box[3] + reach:
            best = -1
            best_d = math.inf
            span = int(reach)
            for gy in range(max(box[1], y - span), min(box[3], y + span) + 1):
                for gx in range(max(box[0], x - span), min(box[2], x + span) + 1):
                    if goal[gy * w + gx] != gen:
                        continue
                    gdx = gx - x
                    gdy = gy - y
                    gd = math.sqrt(gdx * gdx + gdy * gdy)
                    if gd == 0.0 or gd > reach or gd >= best_d:
                        continue
                    if d >= 0:
                        ok = (ix * gdx + iy * gdy) >= cos_alpha * inorm * gd - 1e-9
                    elif heading_here:
                        ok = (hdx * gdx + hdy * gdy) >= cos_alpha * gd - 1e-9
                    else:
                        ok = True
                    if ok and los_kernel(blocked, x, y, gx, gy, los_mode, clearance):
                        best = gy * w + gx
                        best_d = gd
            if best >= 0:
                if nodes == ncell.shape[0]:
                    return FULL_NODES, none, expansions, generated, blocks
                if size == hf.shape[0]:
                    return FULL_HEAP, none, expansions, generated, blocks
                m = nodes
                nodes += 1
                ncell[m] = best
                npar[m] = n
                ndirv[m] = -1
                nlvl[m] = lvl
                ncnt[m] = 0
                ng[m] = g + best_d
                heap_push(hf, hg, hv, size, g + best_d, g + best_d, m)
                size += 1
                generated += 1
    if found < 0:
        cells = none
    else:
        count = 0
        m = found
        while m >= 0:
            count += 1
            m = npar[m]
        cells = np.empty((count, 2), np.int64)
        m = found
        for i in range(count - 1, -1, -1):
            cells[i, 0] = ncell[m] % w
            cells[i, 1] = ncell[m] // w
            m = npar[m]
    return status, cells, expansions, generated, blocks


def heading_filter(
    offs: np.ndarray, norms: np.ndarray, cos_alpha: float, heading: tuple[float, float] | None
) -> np.ndarray:
    """For each successor offset, whether a first section along it turns at most α from the start
    heading (all True without one), with the kernel's tolerance.

    Examples
    --------
    >>> offs, _, _, _, norms = circle_table([1])
    >>> heading_filter(offs, norms, 0.7, (1.0, 0.0)).astype(int).tolist()
    [1, 1, 0, 0, 0, 0, 0, 1]
    """
    if heading is None:
        return np.ones(len(offs), dtype=np.bool_)
    return (heading[0] * offs[:, 0] + heading[1] * offs[:, 1]) >= cos_alpha * norms - 1e-9


def turn_fans(
    offs: np.ndarray, lo: np.ndarray, hi: np.ndarray, norms: np.ndarray, cos_alpha: float
) -> tuple[np.ndarray, np.ndarray]:
    """For every incoming offset ``d`` and level, the offsets of the level whose turn from ``d`` is
    at most α, in the circle's order, as ``(fan, fan_lo)`` (see :func:`lian_kernel`): the search
    then never looks at a successor the turn limit excludes.  The test is the kernel's, with the
    same floating-point operations in the same order, so it decides exactly as the kernel would.

    Examples
    --------
    >>> offs, lo, hi, _, norms = circle_table([1])
    >>> fan, fan_lo = turn_fans(offs, lo, hi, norms, math.cos(math.radians(45)))
    >>> offs[fan[fan_lo[0]:fan_lo[1]]].tolist()   # entered along +x: straight on or 45 degrees
    [[1, 0], [1, 1], [1, -1]]
    """
    ndir, nlev = len(offs), len(lo)
    dots = offs @ offs.T  # integer dot products of every pair of offsets
    ok = dots >= cos_alpha * norms[:, None] * norms[None, :] - 1e-9
    fan: list[int] = []
    fan_lo = [0]
    for d in range(ndir):
        for level in range(nlev):
            fan.extend(j for j in range(int(lo[level]), int(hi[level])) if ok[d, j])
            fan_lo.append(len(fan))
    return np.array(fan, dtype=np.int64), np.array(fan_lo, dtype=np.int64)


def circle_table(levels: list[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The successor offsets of every Δ level, concatenated, with each level's ``[lo, hi)`` range,
    its radius and every offset's length: ``(offs, lo, hi, radii, norms)``.

    Examples
    --------
    >>> offs, lo, hi, radii, norms = circle_table([2, 1])
    >>> lo.tolist(), hi.tolist(), radii.tolist()
    ([0, 12], [12, 20], [2.0, 1.0])
    """
    circles = [midpoint_circle(v) for v in levels]
    offs = np.ascontiguousarray(np.concatenate(circles), dtype=np.int64)
    bounds = np.cumsum([0] + [len(c) for c in circles]).astype(np.int64)
    norms = np.sqrt((offs.astype(np.float64) ** 2).sum(axis=1))
    return offs, bounds[:-1].copy(), bounds[1:].copy(), np.array(levels, dtype=np.float64), norms


# LIAN's parameters when a caller names none: the turn limit (degrees), the section length
# (cells), the heuristic's weight. kb.pathvocab states the same defaults for path operators
# (kb cannot import grid); a test keeps the two equal.
DEFAULT_ALPHA = 30.0
DEFAULT_DELTA = 5
DEFAULT_HWEIGHT = 2.0


def check_lian_params(alpha: Any, delta: Any, hweight: Any, clearance: Any = 0.0) -> tuple[float, int, float, float]:
    """Validate LIAN parameters; returns them normalised.

    Examples
    --------
    >>> check_lian_params(30, 5, 2)
    (30.0, 5, 2.0, 0.0)
    """
    try:
        a = float(alpha)
    except (TypeError, ValueError):
        raise ValueError(f"alpha: expected a number of degrees in (0, 180], got {alpha!r}") from None
    if not (0.0 < a <= 180.0):
        raise ValueError(f"alpha: expected a number of degrees in (0, 180], got {alpha!r}")
    if isinstance(delta, (bool, np.bool_)) or not isinstance(delta, (int, np.integer)) or delta < 1:
        raise ValueError(f"delta: expected an integer >= 1, got {delta!r}")
    return a, int(delta), as_nonnegative(hweight, "hweight"), as_nonnegative(clearance, "clearance")


__all__ = [
    "DEFAULT_ALPHA",
    "DEFAULT_DELTA",
    "DEFAULT_HWEIGHT",
    "GROW_AFTER",
    "check_lian_params",
    "circle_table",
    "delta_levels",
    "heading_filter",
    "lian_kernel",
    "midpoint_circle",
    "turn_fans",
]
