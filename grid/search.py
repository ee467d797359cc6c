"""Search core shared by the grid planners: the reusable search state, input checks, goal
preparation, path statistics and the validation every returned path goes through.

Search state is not allocated per query: a :class:`Scratch` holds per-cell arrays for one grid
shape, valid for the current query only where a cell's *stamp* says so (generation stamping), so a
query touches only the cells its search reaches. :class:`grid.query.GridPlanner` keeps one.

The kernels' status codes and binary heap live in :mod:`grid.kernel`, the A*/Theta* kernel in
:mod:`grid.cellsearch`, LIAN's in :mod:`grid.liansearch`.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from grid._jit import njit
from grid.goal import GoalArea, area_cells, consistent_goal
from grid.kernel import FULL_HEAP, FULL_NODES, FULL_POOL
from grid.los import LOS_MODES, as_cell, los_kernel
from grid.result import PathResult

_NO_BOX = np.array([1, 1, 0, 0], dtype=np.int64)
_NO_BOX.setflags(write=False)

# Stamps are int32 and a query uses two values (2 * gen: seen, 2 * gen + 1: closed).
_MAX_GEN = 2**30 - 2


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
    return int(k)


class Scratch:
    """Per-cell search state of one grid shape, allocated once and reused by every query.

    ``stamp[c]`` tells whether the other per-cell entries of cell ``c`` belong to the current query:
    ``2 * gen`` (seen) or ``2 * gen + 1`` (closed) for the query of generation ``gen``; anything
    smaller is stale and reads as unseen, so nothing is reset between queries.  ``goal[c] == gen``
    marks the current query's goal cells.  ``g`` and ``cell`` (the parent) of A*/Theta* are read
    only where the stamp is current.  LIAN's ``slot`` (made on its first query) holds a cell's
    state block numbered from ``slot_base``, the number of blocks all earlier queries used: an
    entry not above the base is stale (see :meth:`lian_base`).  The arrays are zero-filled by the
    operating system on first touch, so memory follows the cells the searches reach.  The heap,
    LIAN's state pool and node arrays are grown by :meth:`grow` when a kernel reports one full
    (the query then runs again) and are kept for the next query.

    One query at a time: a scratch is not re-entrant (use one planner per thread).

    Examples
    --------
    >>> s = Scratch((4, 5))
    >>> s.next_gen(), s.next_gen(), s.stamp.shape
    (1, 2, (20,))
    """

    def __init__(self, shape: tuple[int, int]) -> None:
        n = int(shape[0]) * int(shape[1])
        if n >= 2**31:
            raise ValueError(f"blocked: a {tuple(shape)} grid is too large for 32-bit cell indices")
        self.shape = (int(shape[0]), int(shape[1]))
        self.stamp = np.zeros(n, np.int32)
        self.goal = np.zeros(n, np.int32)
        self.g = np.zeros(n, np.float64)
        self.cell = np.zeros(n, np.int32)
        self._slot: np.ndarray | None = None
        self.slot_base = 0
        self.heap = (np.empty(1024, np.float64), np.empty(1024, np.float64), np.empty(1024, np.int64))
        self.pool = np.empty(1 << 14, np.int32)  # LIAN state blocks
        self.nodes = (
            np.empty(1024, np.int32),
            np.empty(1024, np.int32),
            np.empty(1024, np.int32),
            np.empty(1024, np.int8),
            np.empty(1024, np.int8),
            np.empty(1024, np.float64),
        )
        self.circles: dict[tuple[int, ...], tuple[np.ndarray, ...]] = {}
        # LIAN's successor fans (grid.liansearch.turn_fans) by (Δ levels, cos α)
        self.fans: dict[tuple[tuple[int, ...], float], tuple[np.ndarray, np.ndarray]] = {}
        self.gen = 0

    @property
    def slot(self) -> np.ndarray:
        """LIAN's per-cell state block, int32 (allocated on first use)."""
        if self._slot is None:
            self._slot = np.zeros(self.stamp.shape[0], np.int32)
        return self._slot

    def lian_base(self) -> int:
        """The block base of the next LIAN query: a query numbers at most one block per cell, so
        the base is reset (with the slots) only when that could overflow int32."""
        if self.slot_base + self.stamp.shape[0] >= 2**31 - 1:
            self.slot.fill(0)
            self.slot_base = 0
        return self.slot_base

    def grow(self, full: int) -> None:
        """Make the buffer a kernel reported full (``FULL_HEAP``, ``FULL_NODES`` or ``FULL_POOL``)
        four times larger; its contents are dropped, as the query runs again from the start.
        Pages are touched only as the searches use them.

        Examples
        --------
        >>> s = Scratch((4, 5)); s.grow(FULL_HEAP); len(s.heap[0])
        4096
        """
        if full == FULL_HEAP:
            n = 4 * len(self.heap[0])
            self.heap = (np.empty(n, np.float64), np.empty(n, np.float64), np.empty(n, np.int64))
        elif full == FULL_NODES:
            self.nodes = tuple(np.empty(4 * len(a), a.dtype) for a in self.nodes)  # type: ignore[assignment]
        elif full == FULL_POOL:
            self.pool = np.empty(max(4 * len(self.pool), 1 << 14), np.int32)
        else:
            raise ValueError(f"full: expected a FULL_* status, got {full!r}")

    def begin(self, goal_cells: np.ndarray) -> int:
        """Start a query whose goal cells are ``goal_cells`` (flat indices): a fresh generation
        with them stamped (cost proportional to the goal area).

        Examples
        --------
        >>> s = Scratch((1, 3)); gen = s.begin(np.array([2])); (s.goal == gen).tolist()
        [False, False, True]
        """
        gen = self.next_gen()
        self.goal[goal_cells] = gen
        return gen

    def next_gen(self) -> int:
        """Start a query: a fresh generation (stamps wrap after ~10^9 queries: then reset once)."""
        if self.gen >= _MAX_GEN:
            self.stamp[:] = 0
            self.goal[:] = 0
            self.gen = 0
        self.gen += 1
        return self.gen


@dataclass(frozen=True)
class Problem:
    """A validated query: grid, endpoints, goal area (after the consistency check) and the flat
    indices (``y * W + x``) of the free goal cells, row-major (empty when there is none)."""

    grid: np.ndarray
    start: tuple[int, int]
    goal: GoalArea
    target: GoalArea | None
    cells: np.ndarray
    box: np.ndarray  # (x0, y0, x1, y1) of the goal cells, int64; x0 > x1 when there is none

    def in_goal(self, cell: tuple[int, int]) -> bool:
        """Whether ``cell`` is one of the free goal cells (cost proportional to the goal area).

        The box is asked first: a cell outside it (a start, mostly) needs no array operation."""
        x0, y0, x1, y1 = (int(v) for v in self.box)
        if not (x0 <= cell[0] <= x1 and y0 <= cell[1] <= y1):
            return False
        return bool(np.any(self.cells == cell[1] * self.grid.shape[1] + cell[0]))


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


def read_only(grid: np.ndarray) -> np.ndarray:
    """A read-only view of a validated grid (no copy): the kernels are compiled for read-only grids
    only, so that one specialisation serves every caller.

    Examples
    --------
    >>> read_only(np.zeros((2, 2), bool)).flags.writeable
    False
    """
    if not grid.flags.writeable:
        return grid
    view = grid.view()
    view.setflags(write=False)
    return view


def problem_on(grid: np.ndarray, start: Any, goal: Any, goal_radius: Any, goal_offset: Any = (0.0, 0.0)) -> Problem:
    """The query on a grid validated already (:func:`grid.los.as_grid`): the start, the goal area
    and its consistency check, the free goal cells and their bounding box (cost proportional to
    the goal area).  ``target`` is None when no free goal cell exists; ``cells`` is empty then.

    Examples
    --------
    >>> from grid.los import as_grid
    >>> p = problem_on(as_grid(np.zeros((2, 3), bool)), (0, 0), (2, 1), 0)
    >>> p.target.center, p.cells.tolist()
    ((2, 1), [5])
    """
    s = as_cell(start, "start")
    area = GoalArea(as_cell(goal, "goal"), goal_radius, goal_offset)
    if area.radius == 0.0:
        # the area is the centre cell alone (what consistent_goal and area_cells say, without
        # building the area's box)
        h, w = grid.shape
        cx, cy = area.center
        if 0 <= cx < w and 0 <= cy < h and not grid[cy, cx]:
            return Problem(
                grid, s, area, area, np.array([cy * w + cx], dtype=np.int64), np.array([cx, cy, cx, cy], dtype=np.int64)
            )
        return Problem(grid, s, area, None, np.zeros(0, np.int64), _NO_BOX)
    target = consistent_goal(grid, area)
    if target is None:
        return Problem(grid, s, area, None, np.zeros(0, np.int64), _NO_BOX)
    xs, ys, _ = area_cells(grid.shape, area)
    free = ~grid[ys, xs]
    xs, ys = xs[free], ys[free]
    box = np.array([xs.min(), ys.min(), xs.max(), ys.max()], dtype=np.int64)
    return Problem(grid, s, area, target, ys * grid.shape[1] + xs, box)


def heading_vector(start_heading: Any) -> tuple[float, float] | None:
    """A start heading as a unit vector ``(dx, dy)`` in cell coordinates (x = column, y = row).

    ``start_heading`` is None (no heading), an angle in degrees measured from the +x axis towards
    +y, or a non-zero vector ``(dx, dy)``.

    Examples
    --------
    >>> heading_vector(90.0)
    (0.0, 1.0)
    >>> heading_vector((3, -4))
    (0.6, -0.8)
    """
    if start_heading is None:
        return None
    if isinstance(start_heading, (bool, np.bool_)):
        raise ValueError(f"start_heading: expected degrees or a vector (dx, dy), got {start_heading!r}")
    if isinstance(start_heading, (int, float, np.integer, np.floating)):
        angle = float(start_heading)
        if not math.isfinite(angle):
            raise ValueError(f"start_heading: expected a finite number of degrees, got {start_heading!r}")
        rad = math.radians(angle)
        dx, dy = math.cos(rad), math.sin(rad)
        # exact axes for the right angles, so that 90 degrees is (0, 1) and not (6e-17, 1)
        return (round(dx, 15) + 0.0, round(dy, 15) + 0.0)
    try:
        dx, dy = (float(v) for v in start_heading)
    except (TypeError, ValueError):
        raise ValueError(f"start_heading: expected degrees or a vector (dx, dy), got {start_heading!r}") from None
    norm = math.hypot(dx, dy)
    if not (math.isfinite(norm) and norm > 0.0):
        raise ValueError(f"start_heading: expected a finite non-zero vector (dx, dy), got {start_heading!r}")
    return (dx / norm, dy / norm)


def heading_turn(heading: tuple[float, float] | None, path: tuple[tuple[int, int], ...]) -> float | None:
    """The turn (degrees) from ``heading`` into the first section of ``path``; None without one.

    Examples
    --------
    >>> round(heading_turn((1.0, 0.0), ((0, 0), (0, 3))), 6)
    90.0
    """
    if heading is None or len(path) < 2:
        return None
    vx, vy = path[1][0] - path[0][0], path[1][1] - path[0][1]
    cos = (heading[0] * vx + heading[1] * vy) / math.hypot(vx, vy)
    return math.degrees(math.acos(min(1.0, max(-1.0, cos))))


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
    turns: np.ndarray = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    return turns


def path_measures(path: tuple[tuple[int, int], ...]) -> tuple[float, np.ndarray]:
    """:func:`path_length` and :func:`turn_angles` of a path, its sections measured once.

    What :func:`finish` reports (a short query's path has a few sections: each numpy call on them
    costs microseconds).  A section's norm is computed row by row, so it is the same number
    whether it is taken from all the sections or from those before or after a vertex: the
    figures equal the two functions' own, to the bit.

    Examples
    --------
    >>> length, turns = path_measures(((0, 0), (3, 4), (3, 8)))
    >>> length, [round(t, 6) for t in turns.tolist()]
    (9.0, [36.869898])
    """
    if len(path) < 2:
        return 0.0, np.zeros(0)
    v = np.diff(np.asarray(path, dtype=np.float64), axis=0)
    norms = np.linalg.norm(v, axis=1)
    length = float(norms.sum())
    if len(path) < 3:
        return length, np.zeros(0)
    cos = np.einsum("ij,ij->i", v[:-1], v[1:]) / (norms[:-1] * norms[1:])
    turns: np.ndarray = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    return length, turns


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


def failure(
    status: str, algorithm: str, reason: str, expansions: int = 0, generated: int = 0, time_s: float = 0.0
) -> PathResult:
    """A not-found result that says why (``reason``).

    Examples
    --------
    >>> failure("blocked", "theta", "no path").found
    False
    """
    return PathResult(False, status, (), 0.0, 0, 0.0, 0.0, expansions, generated, time_s, algorithm, reason)


def pre_search(problem: Problem, algorithm: str) -> PathResult | None:
    """Result for the cases decided without searching (bad start, no goal cell, start in the goal)."""
    grid = problem.grid
    h, w = grid.shape
    x, y = problem.start
    if not (0 <= x < w and 0 <= y < h):
        return failure("invalid_start", algorithm, f"start {problem.start} is outside the {w}x{h} grid")
    if grid[y, x]:
        return failure("invalid_start", algorithm, f"start {problem.start} is on a blocked cell")
    if problem.target is None:
        return failure(
            "no_free_goal_cell",
            algorithm,
            f"no free cell within radius {problem.goal.radius:g} of goal {problem.goal.center}",
        )
    if problem.in_goal(problem.start):
        return finish(problem, algorithm, np.array([[x, y]], dtype=np.int64), 0, 0, 0.0, 0, 0.0, None)
    return None


def finish(
    problem: Problem,
    algorithm: str,
    cells: np.ndarray,
    expansions: int,
    generated: int,
    time_s: float,
    los_mode: int,
    clearance: float,
    alpha: float | None,
    heading: tuple[float, float] | None = None,
) -> PathResult:
    """Validate a found path and wrap it into a result.

    A path that fails validation (a segment without line of sight, a turn over ``alpha`` — from
    ``heading`` into the first section too, when given —, wrong endpoints) is never returned: the
    result is then ``found=False`` with the validation's finding as its ``reason``.  With a heading, the turn from it
    counts in ``max_turn_deg`` and ``total_turn_deg``.  The cost is proportional to the path.
    """
    path = tuple((int(c[0]), int(c[1])) for c in cells)
    bad = path_valid_kernel(problem.grid, np.ascontiguousarray(cells, dtype=np.int64), los_mode, clearance)
    problem_msg = ""
    if bad < len(path):
        problem_msg = "a path cell is blocked or off the grid" if bad < 0 else f"segment {bad} has no line of sight"
    elif path[0] != problem.start:
        problem_msg = "the path does not start at the start cell"
    elif not problem.in_goal(path[-1]):
        problem_msg = "the path does not end in the goal area"
    elif any(p == q for p, q in itertools.pairwise(path)):
        problem_msg = "the path repeats a vertex (an empty section)"
    length, turns = path_measures(path)
    first = heading_turn(heading, path)
    if first is not None:
        turns = np.concatenate(([first], turns))
    if not problem_msg and alpha is not None and turns.size and turns.max() > alpha + 1e-7:
        problem_msg = f"a turn of {turns.max():.3f} deg exceeds alpha"
    if problem_msg:
        return failure(
            "blocked",
            algorithm,
            f"internal error, path rejected by validation: {problem_msg}",
            expansions,
            generated,
            time_s,
        )
    return PathResult(
        found=True,
        status="ok",
        path=path,
        length=length,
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


__all__ = [
    "Problem",
    "Scratch",
    "check_los",
    "check_step_limit",
    "clock",
    "failure",
    "finish",
    "heading_turn",
    "heading_vector",
    "path_length",
    "path_measures",
    "path_valid_kernel",
    "pre_search",
    "problem_on",
    "read_only",
    "turn_angles",
]
