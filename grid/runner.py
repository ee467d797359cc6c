"""One search on a planner's scratch, per kernel family: the kernel loaded outside the timed
region, called on the scratch's buffers (grown and called again while it reports one full), and
its status made a result.

:class:`grid.query.GridPlanner` checks the arguments, answers what needs no search (a bad start,
no free goal cell, an unreachable goal area) and calls :func:`cell_search` (A*, Theta*) or
:func:`lian_search`; :mod:`grid.warmup` loads every kernel at once through :func:`load_cell_search`
and :func:`load_lian`.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from grid._jit import is_loaded
from grid.cellsearch import cell_search_kernel
from grid.kernel import EXHAUSTED, FOUND, FULL_HEAP, STEP_LIMIT
from grid.liansearch import (
    GROW_AFTER,
    circle_table,
    delta_levels,
    heading_filter,
    lian_kernel,
    turn_fans,
)
from grid.result import PathResult
from grid.search import (
    Problem,
    Scratch,
    clock,
    failure,
    finish,
    pre_search,
)
from grid.smoothing import smooth_kernel

# what a search finds when the goal area lies outside the start's free region
UNREACHABLE = "no path: the goal area is not reachable from the start"


def _tiny_grid() -> np.ndarray:
    tiny = np.zeros((1, 2), dtype=np.bool_)
    tiny.setflags(write=False)
    return tiny


# The kernel families known loaded in this process. A loaded kernel stays loaded (grid never
# recompiles one), and asking numba's dispatcher costs 20-40 us (it lists its signatures), as
# much as a short query's whole search: the answer is kept once it is yes.
_LOADED: set[str] = set()


def load_cell_search() -> None:
    """Load (or compile) the A*/Theta* kernel outside the timed region, with the argument types of
    a real query (grids are always read-only, so there is one specialisation)."""
    if "cell" in _LOADED:
        return
    if is_loaded(cell_search_kernel):
        _LOADED.add("cell")
        return
    sc = Scratch((1, 2))
    gen = sc.next_gen()
    sc.goal[1] = gen
    cell_search_kernel(
        _tiny_grid(),
        0,
        0,
        sc.goal,
        gen,
        np.array([1, 0, 1, 0]),
        1,
        0,
        0.0,
        True,
        0,
        -1,
        sc.stamp,
        sc.g,
        sc.cell,
        *sc.heap,
    )
    _LOADED.add("cell")


def load_lian(smoothing: bool) -> None:
    """As :func:`load_cell_search`, for LIAN (and its smoothing)."""
    if "lian" in _LOADED and (not smoothing or "smoothing" in _LOADED):
        return
    if not is_loaded(lian_kernel):
        sc = Scratch((1, 2))
        gen = sc.next_gen()
        sc.goal[1] = gen
        offs, lo, hi, radii, norms = circle_table([1])
        lian_kernel(
            _tiny_grid(),
            0,
            0,
            sc.goal,
            gen,
            np.array([1, 0, 1, 0]),
            1,
            0,
            0.0,
            offs,
            lo,
            hi,
            radii,
            norms,
            *turn_fans(offs, lo, hi, norms, 0.5),
            0.5,
            1.0,
            0,
            0.0,
            GROW_AFTER,
            -1,
            False,
            0.0,
            0.0,
            np.ones(len(offs), np.bool_),
            sc.slot,
            0,
            sc.pool,
            *sc.heap,
            *sc.nodes,
        )
    _LOADED.add("lian")
    if smoothing:
        if not is_loaded(smooth_kernel):
            smooth_kernel(_tiny_grid(), np.zeros((2, 2), np.int64), 0.5, 0, 0.0, False, 0.0, 0.0)
        _LOADED.add("smoothing")


def _result(
    problem: Problem,
    algorithm: str,
    status: int,
    cells: np.ndarray,
    counts: tuple[int, int],
    elapsed: float,
    limit: int,
    exhausted: str,
    mode: int,
    clearance: float = 0.0,
    alpha: float | None = None,
    heading: tuple[float, float] | None = None,
) -> PathResult:
    """The result of a kernel's ``status``: the validated path when ``FOUND``, else a failure
    (``exhausted`` is the reason given when the search space is searched to the end)."""
    expansions, generated = counts
    if status == FOUND:
        return finish(problem, algorithm, cells, expansions, generated, elapsed, mode, clearance, alpha, heading)
    if status == STEP_LIMIT:
        reason = f"step limit of {limit} expansions reached"
        return failure("step_limit", algorithm, reason, expansions, generated, elapsed)
    return failure("blocked", algorithm, exhausted, expansions, generated, elapsed)


def cell_search(
    blocked: np.ndarray,
    scratch: Scratch,
    problem: Problem,
    any_angle: bool,
    mode: int,
    limit: int,
    algorithm: str,
    reaches: Callable[[Problem], bool],
) -> PathResult:
    """A* (``any_angle=False``) or Theta* on a validated problem; ``reaches`` tells whether the
    start's free region holds a goal cell (the planner's connectivity labels), which decides
    ``blocked`` without searching.  ``time_s`` counts that check, the goal stamps and the search."""
    early = pre_search(problem, algorithm)
    if early is not None:
        return early
    load_cell_search()
    t0 = clock()
    if not reaches(problem):
        return failure("blocked", algorithm, UNREACHABLE, 0, 0, clock() - t0)
    sc = scratch
    assert problem.target is not None
    center = problem.goal.center
    while True:
        gen = sc.begin(problem.cells)  # goal stamps: proportional to the goal area
        status, cells, expansions, generated = cell_search_kernel(
            blocked,
            problem.start[0],
            problem.start[1],
            sc.goal,
            gen,
            problem.box,
            center[0],
            center[1],
            float(problem.goal.reach),
            bool(any_angle),
            mode,
            limit,
            sc.stamp,
            sc.g,
            sc.cell,
            *sc.heap,
        )
        if status != FULL_HEAP:
            break
        sc.grow(status)  # and search again (see grid.kernel.FULL_HEAP)
    elapsed = clock() - t0
    return _result(problem, algorithm, status, cells, (expansions, generated), elapsed, limit, UNREACHABLE, mode)


def lian_search(
    blocked: np.ndarray,
    scratch: Scratch,
    problem: Problem,
    alpha: float,
    delta: int,
    hweight: float,
    clearance: float,
    mode: int,
    variable_delta: bool,
    smoothing: bool,
    limit: int,
    heading: tuple[float, float] | None,
) -> PathResult:
    """LIAN on a validated problem (arguments checked by the caller), with the circle and fan
    tables kept in ``scratch``; ``time_s`` is the kernel calls' and smoothing's."""
    early = pre_search(problem, "lian")
    if early is not None:
        return early
    assert problem.target is not None
    load_lian(smoothing)
    levels = tuple(delta_levels(delta, variable_delta))
    sc = scratch
    table = sc.circles.get(levels)
    if table is None:
        table = sc.circles[levels] = circle_table(list(levels))
    cos_alpha = math.cos(math.radians(alpha))
    hdx, hdy = heading if heading is not None else (0.0, 0.0)
    center = problem.goal.center
    offs, lo, hi, radii, norms = table
    fans = sc.fans.get((levels, cos_alpha))
    if fans is None:
        if len(sc.fans) >= 64:  # a planner asked for many turn limits: keep the memory bounded
            sc.fans.clear()
        fans = sc.fans[levels, cos_alpha] = turn_fans(offs, lo, hi, norms, cos_alpha)
    start_ok = heading_filter(offs, norms, cos_alpha, heading)
    # the query's set-up (goal stamps, proportional to the goal area) precedes the timer, as
    # the reference's search timer leaves its set-up out; the call into the kernel is timed
    gen = sc.begin(problem.cells)
    t0 = clock()
    while True:
        base = sc.lian_base()
        status, cells, expansions, generated, blocks = lian_kernel(
            blocked,
            problem.start[0],
            problem.start[1],
            sc.goal,
            gen,
            problem.box,
            center[0],
            center[1],
            float(problem.goal.reach),
            offs,
            lo,
            hi,
            radii,
            norms,
            *fans,
            cos_alpha,
            float(hweight),
            mode,
            float(clearance),
            GROW_AFTER,
            limit,
            heading is not None,
            float(hdx),
            float(hdy),
            start_ok,
            sc.slot,
            base,
            sc.pool,
            *sc.heap,
            *sc.nodes,
        )
        sc.slot_base = base + blocks
        if status <= STEP_LIMIT:
            break
        sc.grow(status)  # and search again (see grid.kernel.FULL_HEAP)
    if status == FOUND and smoothing:
        cells = smooth_kernel(
            blocked, cells, cos_alpha, mode, float(clearance), heading is not None, float(hdx), float(hdy)
        )
    elapsed = clock() - t0
    # the reason is made only when it is needed: a short query takes microseconds
    exhausted = f"no path with turns <= {alpha:g} deg and sections of {delta} cells" if status == EXHAUSTED else ""
    counts = (expansions, generated)
    return _result(problem, "lian", status, cells, counts, elapsed, limit, exhausted, mode, clearance, alpha, heading)


__all__ = ["UNREACHABLE", "cell_search", "lian_search", "load_cell_search", "load_lian"]
