"""Blocking-obstacle identification: which obstacles must go for the goal to become reachable.

The paper leaves this open; here it is solved exactly.

Model
-----
Movement is 8-connected without corner cutting (Theta*'s reachability).  A diagonal step needs
both orthogonal cells free, so reachability equals 4-connectivity of the traversable cells.  A
blocked cell is *permanent* if a wall (or an obstacle of a non-destroyable type) covers it;
otherwise it becomes traversable exactly when *all* obstacles covering it are removed.

The grid is reduced to **pieces**: 4-connected components of non-permanent cells with identical
owner sets (free cells form the free pieces).  A set R of obstacles opens the goal iff the start's
piece connects, through pieces whose owner set is a subset of R, to a piece holding a goal cell.
The cost of a piece path is the size of the *union* of its owner sets (an obstacle split into
several pieces, or overlapping ones, is paid once), so this is a minimum-label path problem, which
is NP-hard in general and is solved here by an exact bounded search:

* upper bound: Dijkstra over pieces with entering cost ``|owners(piece)|``; the union of the
  owner sets along that path is a feasible set;
* lower bound: the same search on a relaxation where every obstacle is one node (its pieces merged)
  and a piece with several owners links all of them; an obstacle node costs 1.  Any real path maps
  to a walk there that visits only obstacles of its union, so the distance never overestimates.
  ``dt(q)``, the relaxed distance from piece ``q`` to the goal, bounds every path through ``q``;
* for k = lower bound, ..., upper bound: depth-first search over sets R (|R| <= k).  From the region
  reachable with R, every frontier piece q with ``|R | owners(q)| <= k`` and ``dt(q) <= k`` yields
  the child ``R | owners(q)``.  Every solution path leaves the region through some frontier piece
  whose owners it needs, so the first k with a solution is the minimum and the search enumerates
  *every* minimum set (each visited once).  In the common case (owner sets singletons or disjoint,
  each obstacle one piece) both bounds coincide and a single level is searched.

Complexity: building pieces is O(H W) numpy work; each search state costs O(size of the newly
reached region and frontier); the number of states is at most sum over j <= k of C(F, j) for F
candidate options (exponential in the answer k only, which is small in practice), and the pruning by
``dt`` cuts it to the obstacles that lie on some path of cost <= k.

Ties among minimum sets are broken by the Theta* path length once the set is removed, then by the
sorted ids.  The minimum sets are enumerated up to ``max_sets`` (default 64); they are evaluated in
order of a lower bound on the path length (the shortest straight-line tour from the start through
the nearest cells of the set's obstacles, in any order, to the goal: every path after removal must
touch each of them, since otherwise a smaller set would do), stopping as soon as that bound exceeds
the best length found, and after at most ``max_evaluations`` (default 16) Theta* runs.

Why one module of this size: the pieces, both bounds, the set search and the length bound are one
exact algorithm over one decomposition (:class:`_Pieces`), each step correct only with the others'
invariants (above); :func:`blocking_obstacles` is its only entry point.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from grid._jit import njit
from grid.goal import GoalArea, area_cells
from grid.label import edge_components
from grid.los import as_nonnegative
from grid.planners import theta_star
from grid.raster import Grid
from grid.workspace import Cell

_INF = math.inf


@dataclass(frozen=True)
class BlockingObstacle:
    """One obstacle of a blocking set.

    Attributes
    ----------
    id : int
    name, type : str or None
    cells : tuple of (x, y)
        The grid cells it covers.
    centroid : (x, y)
        Centroid of its polygon, world units.

    Examples
    --------
    >>> BlockingObstacle(0, "obstacle 1", "ot1", ((2, 3),), (2.5, 3.5)).to_dict()["cells"]
    [[2, 3]]
    """

    id: int
    name: str | None
    type: str | None
    cells: tuple[Cell, ...]
    centroid: tuple[float, float]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary.

        Examples
        --------
        >>> BlockingObstacle(1, None, "ot1", (), (0.0, 0.0)).to_dict()["id"]
        1
        """
        return {
            "id": self.id,
            "name": self.name,
            "type": self.type,
            "cells": [[int(x), int(y)] for x, y in self.cells],
            "centroid": [float(self.centroid[0]), float(self.centroid[1])],
        }


@dataclass(frozen=True)
class BlockingReport:
    """What blocks the way from a start to a goal area.

    Attributes
    ----------
    reachable_without : bool
        False when the goal stays unreachable even if every destroyable obstacle were removed.
    obstacles : tuple of BlockingObstacle
        A minimum set (by count; ties by path length, then ids) whose removal opens the goal;
        ``()`` when it is reachable already or impossible.
    path_length : float or None
        Theta* path length (world units) once ``obstacles`` are removed; None when impossible.
    summary : str
        What the report found, in one sentence.

    Examples
    --------
    >>> BlockingReport(False, (), None, "unreachable").to_dict()["obstacles"]
    []
    """

    reachable_without: bool
    obstacles: tuple[BlockingObstacle, ...]
    path_length: float | None
    summary: str

    @property
    def ids(self) -> tuple[int, ...]:
        """Ids of the blocking obstacles.

        Examples
        --------
        >>> BlockingReport(True, (), 3.0, "free").ids
        ()
        """
        return tuple(o.id for o in self.obstacles)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary.

        Examples
        --------
        >>> BlockingReport(True, (), 3.0, "free").to_dict()["path_length"]
        3.0
        """
        return {
            "reachable_without": self.reachable_without,
            "obstacles": [o.to_dict() for o in self.obstacles],
            "path_length": self.path_length,
            "summary": self.summary,
        }


@dataclass(frozen=True)
class _Pieces:
    """The piece graph of one query."""

    piece_of: np.ndarray  # flat cell -> piece id, -1 for permanent cells
    owners: tuple[frozenset[int], ...]  # piece -> obstacle ids that must go
    neighbours: tuple[tuple[int, ...], ...]
    start: int
    targets: frozenset[int]


def destroyable_mask(grid: Grid, destroyable_types: Iterable[str] | None, kept: Iterable[int] = ()) -> np.ndarray:
    """Per obstacle id: whether it counts as destroyable (typed, of an allowed type, not kept).

    Examples
    --------
    >>> import shapely
    >>> from grid.raster import rasterize
    >>> from grid.workspace import Obstacle, Workspace
    >>> obs = (Obstacle(0, shapely.box(0, 0, 1, 1), "ot1"), Obstacle(1, shapely.box(1, 0, 2, 1), "ot1"))
    >>> destroyable_mask(rasterize(Workspace((0, 0, 3, 1), obstacles=obs)), None, kept=[1]).tolist()
    [True, False]
    """
    kinds = None if destroyable_types is None else frozenset(destroyable_types)
    mask = np.array(
        [o.type is not None and (kinds is None or o.type in kinds) for o in grid.workspace.obstacles],
        dtype=bool,
    )
    mask[[int(i) for i in kept]] = False
    return mask


def _goal_target_cells(shape: tuple[int, int], area: GoalArea) -> np.ndarray:
    """Flat indices of the on-grid cells of the goal area (free or not), row-major."""
    xs, ys, _ = area_cells(shape, area)
    flat: np.ndarray = (ys * shape[1] + xs).astype(np.int64)
    return flat


def _build_pieces(grid: Grid, start: Cell, area: GoalArea, destroyable: np.ndarray) -> _Pieces:
    height, width = grid.shape
    size = height * width
    count = grid.count.reshape(-1)
    # key: 0 free, 1 + id for a single owner, 1 + M + s for the s-th distinct owner set, -1 permanent
    key = np.zeros(size, dtype=np.int64)
    blocked = np.flatnonzero(count > 0)
    which, ids = grid.covering(blocked)
    permanent = np.zeros(len(blocked), dtype=bool)
    permanent[which[~destroyable[ids]]] = True
    single = (count[blocked] == 1) & ~permanent
    key[blocked[single]] = 1 + grid.owner.reshape(-1)[blocked[single]]
    multi_sets: list[frozenset[int]] = []
    multi = np.flatnonzero((count[blocked] > 1) & ~permanent)
    if len(multi):
        # owner sets of overlap cells, as padded rows, deduplicated in one vectorised pass
        rows_of = np.full(len(blocked), -1, dtype=np.int64)
        rows_of[multi] = np.arange(len(multi))
        sel = rows_of[which] >= 0
        w_rows, w_ids = rows_of[which[sel]], ids[sel]
        depth = int(count[blocked[multi]].max())
        column = np.arange(len(w_rows)) - np.searchsorted(w_rows, w_rows, side="left")
        table = np.full((len(multi), depth), -1, dtype=np.int64)
        table[w_rows, column] = w_ids
        unique_sets, inverse = np.unique(table, axis=0, return_inverse=True)
        multi_sets = [frozenset(int(v) for v in row if v >= 0) for row in unique_sets]
        key[blocked[multi]] = 1 + len(destroyable) + inverse.reshape(-1)
    key[blocked[permanent]] = -1

    grid_key = key.reshape(height, width)
    index = np.arange(size, dtype=np.int64).reshape(height, width)
    # 4-neighbour cell pairs (right and down): equal keys join a piece, different keys link pieces
    same_rows, same_cols, diff_a, diff_b = [], [], [], []
    for first, second in ((np.s_[:, :-1], np.s_[:, 1:]), (np.s_[:-1, :], np.s_[1:, :])):
        ka, kb = grid_key[first], grid_key[second]
        ia, ib = index[first], index[second]
        both = (ka >= 0) & (kb >= 0)
        same = both & (ka == kb)
        diff = both & (ka != kb)
        same_rows.append(ia[same])
        same_cols.append(ib[same])
        diff_a.append(ia[diff])
        diff_b.append(ib[diff])
    rows = np.concatenate(same_rows)
    cols = np.concatenate(same_cols)
    n_components, component = edge_components(size, rows, cols)
    usable = key >= 0
    # compact numbering of the components of usable cells, in order of component id (no sort)
    used = np.zeros(n_components, dtype=bool)
    used[component[usable]] = True
    renumber = np.cumsum(used) - 1
    compact = renumber[component[usable]]
    piece_of = np.full(size, -1, dtype=np.int64)
    piece_of[usable] = compact
    n_pieces = int(used.sum())
    piece_key = np.zeros(n_pieces, dtype=np.int64)
    piece_key[compact] = key[usable]
    m = len(destroyable)
    owners = tuple(
        frozenset() if k == 0 else frozenset((int(k) - 1,)) if k <= m else multi_sets[int(k) - 1 - m] for k in piece_key
    )
    pa = piece_of[np.concatenate(diff_a)]
    pb = piece_of[np.concatenate(diff_b)]
    edges = np.unique(np.concatenate([pa * n_pieces + pb, pb * n_pieces + pa]))
    src, dst = np.divmod(edges, n_pieces)
    bounds = np.searchsorted(src, np.arange(n_pieces + 1))
    dst_list = dst.tolist()
    neighbours = tuple(tuple(dst_list[bounds[p] : bounds[p + 1]]) for p in range(n_pieces))
    targets = piece_of[_goal_target_cells(grid.shape, area)]
    return _Pieces(
        piece_of=piece_of,
        owners=owners,
        neighbours=neighbours,
        start=int(piece_of[start[1] * width + start[0]]),
        targets=frozenset(int(t) for t in targets if t >= 0),
    )


def _reachable_all(pieces: _Pieces) -> bool:
    """Does the start connect to a goal piece when every destroyable obstacle is gone?"""
    seen = {pieces.start}
    queue = [pieces.start]
    while queue:
        p = queue.pop()
        if p in pieces.targets:
            return True
        for q in pieces.neighbours[p]:
            if q not in seen:
                seen.add(q)
                queue.append(q)
    return False


def _upper_bound(pieces: _Pieces) -> frozenset[int]:
    """Owner union along a Dijkstra path with entering cost |owners| (a feasible set)."""
    owners, neighbours = pieces.owners, pieces.neighbours
    dist = {pieces.start: 0}
    parent: dict[int, int] = {}
    heap = [(0, pieces.start)]
    end = -1
    while heap:
        d, p = heapq.heappop(heap)
        if d > dist[p]:
            continue
        if p in pieces.targets:
            end = p
            break
        for q in neighbours[p]:
            nd = d + len(owners[q])
            if nd < dist.get(q, _INF):
                dist[q] = nd
                parent[q] = p
                heapq.heappush(heap, (nd, q))
    union: set[int] = set()
    while end != pieces.start:
        union |= owners[end]
        end = parent[end]
    return frozenset(union)


def _relaxed_goal_distance(pieces: _Pieces, n_obstacles: int) -> list[float]:
    """``dt(piece)``: relaxed lower bound on the union size of any path through the piece to a goal."""
    owners, neighbours = pieces.owners, pieces.neighbours
    n = len(owners)

    def nodes(p: int) -> tuple[int, ...]:
        return (p,) if not owners[p] else tuple(n + a for a in sorted(owners[p]))

    links: list[set[int]] = [set() for _ in range(n + n_obstacles)]
    for p in range(n):
        np_ = nodes(p)
        if len(np_) > 1:
            for u in np_:
                links[u].update(np_)
        for q in neighbours[p]:
            if q > p:
                nq = nodes(q)
                for u in np_:
                    links[u].update(nq)
                for v in nq:
                    links[v].update(np_)
    cost = [0] * n + [1] * n_obstacles
    dist = [_INF] * (n + n_obstacles)
    queue: deque[int] = deque()
    for t in sorted(pieces.targets):
        for h in nodes(t):
            if cost[h] < dist[h]:
                dist[h] = cost[h]
                queue.append(h)
    # 0-1 BFS; a node may be popped more than once, stale pops are skipped by the distance test
    while queue:
        u = queue.popleft()
        du = dist[u]
        for v in links[u]:
            nd = du + cost[v]
            if nd < dist[v]:
                dist[v] = nd
                if cost[v] == 0:
                    queue.appendleft(v)
                else:
                    queue.append(v)
    return [min(dist[h] for h in nodes(p)) for p in range(n)]


def _minimum_sets(pieces: _Pieces, lower: int, upper: int, dt: list[float], max_sets: int) -> list[frozenset[int]]:
    """Every minimum set (up to ``max_sets``) by iterative deepening from ``lower`` to ``upper``."""
    owners, neighbours, targets = pieces.owners, pieces.neighbours, pieces.targets

    def extend(region: set[int], frontier: set[int], removed: frozenset[int]) -> tuple[set[int], set[int], bool]:
        region = set(region)
        frontier = set(frontier)
        stack = [q for q in frontier if owners[q] <= removed]
        hit = False
        for q in stack:
            frontier.discard(q)
            region.add(q)
        while stack:
            p = stack.pop()
            if p in targets:
                hit = True
            for q in neighbours[p]:
                if q in region:
                    continue
                if owners[q] <= removed:
                    region.add(q)
                    frontier.discard(q)
                    stack.append(q)
                else:
                    frontier.add(q)
        return region, frontier, hit

    start_region, start_frontier, start_hit = extend(set(), {pieces.start}, frozenset())
    if start_hit:
        return [frozenset()]
    for k in range(max(lower, 1), upper + 1):
        found: list[frozenset[int]] = []
        seen: set[frozenset[int]] = set()

        def search(region: set[int], frontier: set[int], removed: frozenset[int]) -> None:
            options: dict[frozenset[int], float] = {}
            for q in frontier:
                if dt[q] > k:
                    continue
                need = removed | owners[q]
                if len(need) <= k and dt[q] < options.get(need, _INF):
                    options[need] = dt[q]
            for need in sorted(options, key=lambda s: (len(s), sorted(s))):
                if len(found) >= max_sets:
                    return
                if need in seen:
                    continue
                seen.add(need)
                new_region, new_frontier, hit = extend(region, frontier, need)
                if hit:
                    found.append(need)
                elif len(need) < k:
                    search(new_region, new_frontier, need)  # noqa: F821 (itself; deleted after the search)

        search(start_region, start_frontier, frozenset())
        del search  # a recursive closure is a reference cycle: break it, leave nothing to the collector
        if found:
            # no level below k had a solution, so every set found here is a minimum one
            return sorted(found, key=lambda s: sorted(s))
    return []


def _outline(flat: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """``(x, y)`` of the cells of ``flat`` with a 4-neighbour outside it (or off the grid).

    The nearest pair of two disjoint cell sets lies on their outlines: from an inner cell, the
    neighbour one step towards the other set is closer.
    """
    height, width = shape
    member = np.zeros((height + 2, width + 2), dtype=bool)
    ys, xs = np.divmod(np.asarray(flat, dtype=np.int64), width)
    member[ys + 1, xs + 1] = True
    inner = member[ys, xs + 1] & member[ys + 2, xs + 1] & member[ys + 1, xs] & member[ys + 1, xs + 2]
    return np.ascontiguousarray(np.stack([xs[~inner], ys[~inner]], axis=1), dtype=np.int64)


@njit(cache=True)
def _min_distance(a: np.ndarray, b: np.ndarray) -> float:
    # Exhaustive over two outlines (small next to the cells); exact integer squares, one sqrt.
    best = -1
    for i in range(a.shape[0]):
        for j in range(b.shape[0]):
            dx = a[i, 0] - b[j, 0]
            dy = a[i, 1] - b[j, 1]
            d = dx * dx + dy * dy
            if best < 0 or d < best:
                best = d
    return math.sqrt(best) if best >= 0 else math.inf


def _length_lower_bound(grid: Grid, removed: frozenset[int], start: Cell, goal: Cell, radius: float) -> float:
    """Lower bound on the path length once ``removed`` is gone.

    A path opened by a *minimum* set touches a cell of each of its obstacles (else a smaller set
    would do), so it visits them in some order: the bound is the shortest tour start -> obstacle
    -> ... -> goal area over the orders (nearest cell centres), less the slack of
    touching a cell's square rather than its centre.
    """
    width = grid.shape[1]
    ids = sorted(removed)
    half_diagonal = math.sqrt(0.5)
    centres = {}
    for i in ids:
        ys, xs = np.divmod(grid.obstacle_cells[i], width)
        centres[i] = np.stack([xs, ys], axis=1).astype(float)
    to_start = {i: float(np.hypot(*(c - start).T).min()) for i, c in centres.items()}
    to_goal = {i: float(np.hypot(*(c - goal).T).min()) for i, c in centres.items()}
    if len(ids) > 4:
        # too many orders: each obstacle alone still bounds the tour
        return max(to_start[i] + to_goal[i] for i in ids) - 2 * half_diagonal - radius
    outlines = {i: _outline(grid.obstacle_cells[i], grid.shape) for i in ids}
    between = {
        (a, b): 0.0
        if np.intersect1d(grid.obstacle_cells[a], grid.obstacle_cells[b]).size
        else _min_distance(outlines[a], outlines[b])
        for a in ids
        for b in ids
        if a < b
    }
    best = _INF
    for order in itertools.permutations(ids):
        tour = to_start[order[0]] + to_goal[order[-1]]
        tour += sum(between[min(a, b), max(a, b)] for a, b in zip(order, order[1:]))
        best = min(best, tour)
    return best - 2 * half_diagonal * len(ids) - radius


def _obstacle(grid: Grid, i: int) -> BlockingObstacle:
    obstacle = grid.workspace.obstacles[i]
    centroid = obstacle.polygon.centroid
    return BlockingObstacle(i, obstacle.name, obstacle.type, grid.cells_of(i), (float(centroid.x), float(centroid.y)))


def blocking_obstacles(
    grid: Grid,
    start: Cell,
    goal: Cell,
    *,
    goal_radius: float = 0.0,
    destroyable_types: Iterable[str] | None = None,
    max_sets: int = 64,
    max_evaluations: int = 16,
    goal_offset: tuple[float, float] = (0.0, 0.0),
    kept: Iterable[int] = (),
) -> BlockingReport:
    """A minimum set of destroyable obstacles whose removal connects ``start`` to the goal area.

    Parameters
    ----------
    grid : Grid
        The current grid (obstacles removed already stay removed).
    start : (x, y)
        Start cell; must be free.
    goal : (x, y)
        Goal-area centre cell.
    goal_radius : float
        In cells; the goal is any cell whose centre is within this distance of ``goal``.
    destroyable_types : iterable of str, optional
        Types that count as destroyable; None means every typed obstacle.  Walls (type None)
        never are.
    max_sets, max_evaluations : int
        Bounds of the tie-breaking among minimum sets (see the module docstring).
    goal_offset : (float, float)
        The true goal-area centre relative to the centre of ``goal``, in cells (see
        :class:`grid.goal.GoalArea`).
    kept : iterable of int
        Ids of obstacles that must stay whatever their type (counted as walls): the obstacle a
        move goes to destroy is approached, never passed through.

    Returns
    -------
    BlockingReport

    Raises
    ------
    ValueError
        When ``start`` is off the grid or blocked, or the goal area holds no cell of the grid.

    Examples
    --------
    >>> import shapely
    >>> from grid.raster import rasterize
    >>> from grid.workspace import Obstacle, Workspace
    >>> obs = (Obstacle(0, shapely.box(2, 0, 3, 2), "ot1", "door"), Obstacle(1, shapely.box(2, 2, 3, 5)))
    >>> report = blocking_obstacles(rasterize(Workspace((0, 0, 5, 5), obstacles=obs)), (0, 0), (4, 0))
    >>> [o.name for o in report.obstacles], report.reachable_without
    (['door'], True)
    """
    height, width = grid.shape
    sx, sy = int(start[0]), int(start[1])
    gx, gy = int(goal[0]), int(goal[1])
    radius = as_nonnegative(goal_radius, "goal_radius")
    if not (0 <= sx < width and 0 <= sy < height):
        raise ValueError(f"start: cell ({sx}, {sy}) lies outside the {width}x{height} grid")
    if grid.blocked[sy, sx]:
        raise ValueError(f"start: cell ({sx}, {sy}) is blocked")
    area = GoalArea((gx, gy), radius, goal_offset)
    if len(_goal_target_cells(grid.shape, area)) == 0:
        raise ValueError(f"goal: the area around ({gx}, {gy}) holds no cell of the grid")
    destroyable = destroyable_mask(grid, destroyable_types, kept)
    pieces = _build_pieces(grid, (sx, sy), area, destroyable)
    res = grid.workspace.resolution
    if not _reachable_all(pieces):
        return BlockingReport(
            False,
            (),
            None,
            "the goal area is unreachable even if every destroyable obstacle were removed",
        )
    upper_set = _upper_bound(pieces)
    dt = _relaxed_goal_distance(pieces, len(destroyable))
    lower = int(dt[pieces.start])
    candidates = _minimum_sets(pieces, lower, len(upper_set), dt, max(1, max_sets))
    best: tuple[float, tuple[int, ...]] | None = None
    if candidates == [frozenset()]:
        result = theta_star(grid.blocked, (sx, sy), (gx, gy), goal_radius=radius, goal_offset=area.offset)
        return BlockingReport(True, (), result.length * res, "the goal area is reachable without removing any obstacle")
    bounds = sorted((_length_lower_bound(grid, s, (sx, sy), (gx, gy), area.reach), sorted(s)) for s in candidates)
    for evaluated, (bound, ids) in enumerate(bounds):
        if evaluated >= max(1, max_evaluations) or (best is not None and bound > best[0] + 1e-9):
            break
        result = theta_star(grid.without(ids).blocked, (sx, sy), (gx, gy), goal_radius=radius, goal_offset=area.offset)
        if not result.found:
            raise RuntimeError(f"blocking: removing {ids} should open the goal but Theta* found no path")
        key = (result.length, tuple(ids))
        if best is None or key < best:
            best = key
    assert best is not None
    length, best_ids = best
    chosen = tuple(_obstacle(grid, i) for i in best_ids)
    names = ", ".join((o.name or f"obstacle #{o.id}") + (f" ({o.type})" if o.type else "") for o in chosen)
    plural = "obstacle" if len(chosen) == 1 else "obstacles"
    summary = f"the goal area becomes reachable once {len(chosen)} {plural} {'is' if len(chosen) == 1 else 'are'} removed: {names}"
    return BlockingReport(True, chosen, length * res, summary)
