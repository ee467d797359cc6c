"""Search core shared by the grid planners: numba binary heap, input checks, goal preparation,
path statistics and the validation every returned path goes through.

The heap holds ``(f, g, item)`` entries ordered by f ascending, then g descending (deeper first),
then item ascending, which makes every search deterministic.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from grid._jit import njit
from grid.goal import GoalArea, consistent_goal, goal_cells
from grid.los import LOS_MODES, as_cell, as_grid, los_kernel
from grid.result import PathResult

# Kernel status codes.
FOUND = 0
EXHAUSTED = 1
STEP_LIMIT = 2


@njit(cache=True)
def _before(f1: float, g1: float, v1: int, f2: float, g2: float, v2: int) -> bool:
    if f1 != f2:
        return f1 < f2
    if g1 != g2:
        return g1 > g2
    return v1 < v2


@njit(cache=True)
def heap_push(hf: np.ndarray, hg: np.ndarray, hv: np.ndarray, n: int, f: float, g: float, v: int):
    """Insert an entry into a heap of size ``n``; returns the (possibly grown) arrays.

    Examples
    --------
    >>> hf, hg, hv = np.empty(1), np.empty(1), np.empty(1, np.int64)
    >>> hf, hg, hv = heap_push(hf, hg, hv, 0, 5.0, 1.0, 7)
    >>> hf, hg, hv = heap_push(hf, hg, hv, 1, 3.0, 0.0, 8)   # grows to 2 entries
    >>> heap_pop(hf, hg, hv, 2)
    (3.0, 0.0, 8)
    """
    if n == hf.shape[0]:
        nf = np.empty(2 * n, np.float64)
        ng = np.empty(2 * n, np.float64)
        nv = np.empty(2 * n, np.int64)
        nf[:n] = hf
        ng[:n] = hg
        nv[:n] = hv
        hf, hg, hv = nf, ng, nv
    i = n
    while i > 0:
        p = (i - 1) >> 1
        if _before(f, g, v, hf[p], hg[p], hv[p]):
            hf[i] = hf[p]
            hg[i] = hg[p]
            hv[i] = hv[p]
            i = p
        else:
            break
    hf[i] = f
    hg[i] = g
    hv[i] = v
    return hf, hg, hv


@njit(cache=True)
def heap_pop(hf: np.ndarray, hg: np.ndarray, hv: np.ndarray, n: int):
    """Remove the first entry of a heap of size ``n`` (> 0); returns ``(f, g, item)``.

    The caller decrements its size; see :func:`heap_push` for an example.
    """
    f0 = hf[0]
    g0 = hg[0]
    v0 = hv[0]
    n -= 1
    f = hf[n]
    g = hg[n]
    v = hv[n]
    i = 0
    while True:
        c = 2 * i + 1
        if c >= n:
            break
        if c + 1 < n and _before(hf[c + 1], hg[c + 1], hv[c + 1], hf[c], hg[c], hv[c]):
            c += 1
        if _before(hf[c], hg[c], hv[c], f, g, v):
            hf[i] = hf[c]
            hg[i] = hg[c]
            hv[i] = hv[c]
            i = c
        else:
            break
    if n > 0:
        hf[i] = f
        hg[i] = g
        hv[i] = v
    return f0, g0, v0


@njit(cache=True)
def path_valid_kernel(blocked: np.ndarray, path: np.ndarray, mode: int, r: float) -> int:
    """``len(path)`` if the path is valid, -1 if a vertex is off the grid or blocked, else the index
    of the first segment without line of sight."""
    h, w = blocked.shape
    k = path.shape[0]
    for i in range(k):
        x = path[i, 0]
        y = path[i, 1]
        if x < 0 or y < 0 or x >= w or y >= h or blocked[y, x]:
            return -1
    for i in range(k - 1):
        if not los_kernel(blocked, path[i, 0], path[i, 1], path[i + 1, 0], path[i + 1, 1], mode, r):
            return i
    return k


@dataclass(frozen=True)
class Problem:
    """A validated query: grid, endpoints, goal area (after the consistency check) and goal mask."""

    grid: np.ndarray
    start: tuple[int, int]
    goal: GoalArea
    target: GoalArea | None
    mask: np.ndarray | None


def check_step_limit(step_limit: Any) -> int:
    """``-1`` for no limit, else the positive number of allowed expansions."""
    if step_limit is None:
        return -1
    if isinstance(step_limit, (bool, np.bool_)) or not isinstance(step_limit, (int, np.integer)) or step_limit < 1:
        raise ValueError(f"step_limit: expected None or an integer >= 1, got {step_limit!r}")
    return int(step_limit)


def check_los(los: Any) -> int:
    """Kernel code of a line-of-sight mode name."""
    if los not in LOS_MODES:
        raise ValueError(f"los: expected one of {', '.join(LOS_MODES)}, got {los!r}")
    return LOS_MODES[los]


def make_problem(blocked: Any, start: Any, goal: Any, goal_radius: Any,
                 goal_offset: Any = (0.0, 0.0)) -> Problem:
    """Validate the common arguments and run the goal-area consistency check.

    ``target`` is None when no free goal cell exists; ``mask`` is None as well then.

    Examples
    --------
    >>> import numpy as np
    >>> p = make_problem(np.zeros((2, 3), bool), (0, 0), (2, 1), 0)
    >>> p.target.center, int(p.mask.sum())
    ((2, 1), 1)
    """
    grid = as_grid(blocked)
    s = as_cell(start, "start")
    area = GoalArea(as_cell(goal, "goal"), goal_radius, goal_offset)
    target = consistent_goal(grid, area)
    mask = None
    if target is not None:
        cells = goal_cells(grid, area)
        mask = np.zeros(grid.shape, dtype=np.bool_)
        mask[cells[:, 1], cells[:, 0]] = True
    return Problem(grid, s, area, target, mask)


def turn_angles(path: tuple[tuple[int, int], ...]) -> np.ndarray:
    """Heading changes (degrees) at the interior vertices of a path.

    Examples
    --------
    >>> turn_angles(((0, 0), (2, 0), (2, 2))).tolist()
    [90.0]
    """
    if len(path) < 3:
        return np.zeros(0)
    p = np.asarray(path, dtype=np.float64)
    v = np.diff(p, axis=0)
    a, b = v[:-1], v[1:]
    cos = np.einsum("ij,ij->i", a, b) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def path_length(path: tuple[tuple[int, int], ...]) -> float:
    """Euclidean length of a path of cell centres.

    Examples
    --------
    >>> path_length(((0, 0), (3, 4)))
    5.0
    """
    if len(path) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(np.asarray(path, dtype=np.float64), axis=0), axis=1).sum())


def failure(status: str, algorithm: str, message: str, expansions: int = 0, generated: int = 0,
            time_s: float = 0.0) -> PathResult:
    """A not-found result.

    Examples
    --------
    >>> failure("blocked", "theta", "no path").found
    False
    """
    return PathResult(False, status, (), 0.0, 0, 0.0, 0.0, expansions, generated, time_s, algorithm, message)


def pre_search(problem: Problem, algorithm: str) -> PathResult | None:
    """Result for the cases decided without searching (bad start, no goal cell, start in the goal)."""
    grid = problem.grid
    h, w = grid.shape
    x, y = problem.start
    if not (0 <= x < w and 0 <= y < h):
        return failure("invalid_start", algorithm, f"start {problem.start} is outside the {w}x{h} grid")
    if grid[y, x]:
        return failure("invalid_start", algorithm, f"start {problem.start} is on a blocked cell")
    if problem.target is None or problem.mask is None:
        return failure("no_free_goal_cell", algorithm,
                       f"no free cell within radius {problem.goal.radius:g} of goal {problem.goal.center}")
    if problem.mask[y, x]:
        return finish(problem, algorithm, np.array([[x, y]], dtype=np.int64), 0, 0, 0.0, 0, 0.0, None)
    return None


def finish(problem: Problem, algorithm: str, cells: np.ndarray, expansions: int, generated: int,
           time_s: float, los_mode: int, clearance: float, alpha: float | None) -> PathResult:
    """Validate a found path and wrap it into a result.

    A path that fails validation (a segment without line of sight, a turn over ``alpha``, wrong
    endpoints) is never returned: the result is then ``found=False`` with the reason in ``message``.
    """
    path = tuple((int(c[0]), int(c[1])) for c in cells)
    bad = path_valid_kernel(problem.grid, np.ascontiguousarray(cells, dtype=np.int64), los_mode, clearance)
    problem_msg = ""
    if bad < len(path):
        problem_msg = "a path cell is blocked or off the grid" if bad < 0 else f"segment {bad} has no line of sight"
    elif path[0] != problem.start:
        problem_msg = "the path does not start at the start cell"
    elif problem.mask is None or not problem.mask[path[-1][1], path[-1][0]]:
        problem_msg = "the path does not end in the goal area"
    turns = turn_angles(path)
    if not problem_msg and alpha is not None and turns.size and turns.max() > alpha + 1e-7:
        problem_msg = f"a turn of {turns.max():.3f} deg exceeds alpha"
    if problem_msg:
        return failure("blocked", algorithm, f"internal error, path rejected by validation: {problem_msg}",
                       expansions, generated, time_s)
    return PathResult(
        found=True,
        status="ok",
        path=path,
        length=path_length(path),
        sections=len(path) - 1,
        max_turn_deg=float(turns.max()) if turns.size else 0.0,
        total_turn_deg=float(turns.sum()),
        expansions=int(expansions),
        generated=int(generated),
        time_s=float(time_s),
        algorithm=algorithm,
    )


def clock() -> float:
    """Monotonic high-resolution clock used for ``time_s``."""
    return time.perf_counter()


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
def cell_search_kernel(blocked: np.ndarray, sx: int, sy: int, mask: np.ndarray, hx: int, hy: int,
                       hrad: float, any_angle: bool, los_mode: int, step_limit: int, dx: np.ndarray,
                       dy: np.ndarray):
    """8-connected A* (``any_angle=False``) or Basic Theta* (``any_angle=True``) over cells.

    Returns ``(status, cells (k, 2), expansions, generated)``.
    """
    h, w = blocked.shape
    n = h * w
    octile = (not any_angle) and hrad == 0.0
    g = np.full(n, np.inf)
    parent = np.full(n, -1, np.int64)
    closed = np.zeros(n, np.bool_)
    hf = np.empty(1024, np.float64)
    hg = np.empty(1024, np.float64)
    hv = np.empty(1024, np.int64)
    s = sy * w + sx
    g[s] = 0.0
    parent[s] = s
    hf, hg, hv = heap_push(hf, hg, hv, 0, _cell_h(sx, sy, hx, hy, hrad, octile), 0.0, s)
    size = 1
    expansions = 0
    generated = 1
    found = -1
    status = EXHAUSTED
    while size > 0:
        fc, gc, c = heap_pop(hf, hg, hv, size)
        size -= 1
        if closed[c] or gc != g[c]:
            continue
        x = c % w
        y = c // w
        if mask[y, x]:
            found = c
            status = FOUND
            break
        if step_limit >= 0 and expansions >= step_limit:
            status = STEP_LIMIT
            break
        closed[c] = True
        expansions += 1
        p = parent[c]
        px = p % w
        py = p // w
        for k in range(8):
            nx = x + dx[k]
            ny = y + dy[k]
            if nx < 0 or ny < 0 or nx >= w or ny >= h or blocked[ny, nx]:
                continue
            if k >= 4 and (blocked[y, nx] or blocked[ny, x]):
                continue  # no corner cutting
            m = ny * w + nx
            if closed[m]:
                continue
            if any_angle and p != c and los_kernel(blocked, px, py, nx, ny, los_mode, 0.0):
                ddx = nx - px
                ddy = ny - py
                cand = g[p] + math.sqrt(ddx * ddx + ddy * ddy)
                par = p
            else:
                cand = g[c] + (1.0 if k < 4 else math.sqrt(2.0))
                par = c
            if cand < g[m]:
                g[m] = cand
                parent[m] = par
                hf, hg, hv = heap_push(hf, hg, hv, size, cand + _cell_h(nx, ny, hx, hy, hrad, octile), cand, m)
                size += 1
                generated += 1
    if found < 0:
        return status, np.zeros((0, 2), np.int64), expansions, generated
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


@njit(cache=True)
def reaches_kernel(blocked: np.ndarray, sx: int, sy: int, mask: np.ndarray) -> bool:
    """Whether a cell of ``mask`` is 4-connected to the start through free cells.

    The searches move to the 8 neighbours without cutting corners, and a diagonal step is allowed
    only when both cells beside it are free: their reachable cells are exactly the start's
    4-connected region. A flood fill answers "blocked" far cheaper than exhausting a search.
    """
    h, w = blocked.shape
    seen = np.zeros(h * w, np.bool_)
    stack = np.empty(h * w, np.int64)
    top = 0
    stack[top] = sy * w + sx
    top += 1
    seen[sy * w + sx] = True
    while top > 0:
        top -= 1
        c = stack[top]
        x = c % w
        y = c // w
        if mask[y, x]:
            return True
        for k in range(4):
            nx = x + (1 if k == 0 else -1 if k == 1 else 0)
            ny = y + (1 if k == 2 else -1 if k == 3 else 0)
            if nx < 0 or ny < 0 or nx >= w or ny >= h or blocked[ny, nx]:
                continue
            m = ny * w + nx
            if not seen[m]:
                seen[m] = True
                stack[top] = m
                top += 1
    return False


def unreachable(blocked: Any, start: Any, goal: Any, goal_radius: Any = 0.0, goal_offset: Any = (0.0, 0.0),
                algorithm: str = "theta") -> PathResult | None:
    """The not-found result of any grid search when it is known without searching: a bad start, no
    free goal cell, or a goal area outside the start's free region (a flood fill); else None.

    Examples
    --------
    >>> import numpy as np
    >>> wall = np.zeros((5, 5), bool); wall[:, 2] = True
    >>> unreachable(wall, (0, 0), (4, 4)).status, unreachable(~wall | wall, (0, 0), (4, 4)).status
    ('blocked', 'invalid_start')
    >>> unreachable(np.zeros((5, 5), bool), (0, 0), (4, 4)) is None
    True
    """
    problem = make_problem(blocked, start, goal, goal_radius, goal_offset)
    early = pre_search(problem, algorithm)
    if early is not None:
        return None if early.found else early
    return _flood_blocked(problem, algorithm)


def _flood_blocked(problem: Problem, algorithm: str) -> PathResult | None:
    """The ``blocked`` result when the flood fill reaches no goal cell, else None."""
    assert problem.mask is not None
    t0 = clock()
    if reaches_kernel(problem.grid, problem.start[0], problem.start[1], problem.mask):
        return None
    return failure("blocked", algorithm, "no path: the goal area is not reachable from the start", 0, 0,
                   clock() - t0)


def run_cell_search(blocked: Any, start: Any, goal: Any, goal_radius: Any, any_angle: bool, los: str,
                    step_limit: Any, algorithm: str, goal_offset: Any = (0.0, 0.0)) -> PathResult:
    """Shared driver of :func:`grid.astar.astar` and :func:`grid.theta.theta_star`."""
    limit = check_step_limit(step_limit)
    mode = check_los(los)
    problem = make_problem(blocked, start, goal, goal_radius, goal_offset)
    early = pre_search(problem, algorithm)
    if early is not None:
        return early
    assert problem.mask is not None
    if not cell_search_kernel.signatures:
        # Load (or compile) the kernel outside the timed region, with the argument types used below
        # (a read-only grid is another signature: warming up a writable one would load two).
        tiny = np.zeros((1, 2), dtype=np.bool_)
        free = ~tiny
        tiny.setflags(write=problem.grid.flags.writeable)
        cell_search_kernel(tiny, 0, 0, free, 1, 0, 0.0, any_angle, 0, -1, _DX, _DY)
        reaches_kernel(tiny, 0, 0, free)
    t0 = clock()  # the flood fill counts in the search's time
    blocked_result = _flood_blocked(problem, algorithm)
    if blocked_result is not None:
        return blocked_result
    status, cells, expansions, generated = cell_search_kernel(
        problem.grid, problem.start[0], problem.start[1], problem.mask, problem.goal.center[0],
        problem.goal.center[1], float(problem.goal.reach), bool(any_angle), mode if any_angle else 0, limit, _DX, _DY)
    elapsed = clock() - t0
    if status == FOUND:
        return finish(problem, algorithm, cells, expansions, generated, elapsed, mode if any_angle else 0, 0.0, None)
    if status == STEP_LIMIT:
        return failure("step_limit", algorithm, f"step limit of {limit} expansions reached", expansions,
                       generated, elapsed)
    return failure("blocked", algorithm, "no path: the goal area is not reachable from the start",
                   expansions, generated, elapsed)
