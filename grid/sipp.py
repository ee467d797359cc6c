"""Safe-interval path planning (SIPP) for one disc robot among the timed paths of others.

Prioritised multi-robot planning in the spirit of AA-SIPP (Yakovlev & Andreychuk, "Any-angle
pathfinding for multiple agents based on SIPP algorithm", ICAPS 2017): the robots already planned
are *dynamic obstacles* given as timed straight pieces (:class:`Reservations`); the robot being
planned searches over (point, safe interval) states, where a safe interval is a maximal time span in
which no other robot's disc comes closer than ``clearance`` (two radii) to the point. It may wait at
a point as long as the point's interval lasts, and it moves along straight segments at constant
speed, each checked exactly against the others (the squared distance between two linearly moving
points is a quadratic in time).

Two searches share the machinery:

* :func:`retime`: the robot follows a given geometric path (vertex to vertex) and only chooses when
  to wait at its vertices: the path keeps its shape (and its turn limits);
* :func:`sipp_grid`: a search on the 8-connected grid of free cells, any-angle as AA-SIPP: a successor
  is reached straight from the current state's parent when the segment has line of sight
  (:func:`grid.los.line_of_sight`, its exact kernel) and is safe, else from the current state.

Both end at a point whose last safe interval is unbounded (the robot stays there afterwards) and
return the timed points, a repeated point being a wait. Times are in seconds, points in world units.

Examples
--------
>>> res = Reservations(1.0)
>>> res.set(1, [(0.0, 10.0, (5.0, 0.0), (5.0, 10.0)), (10.0, math.inf, (5.0, 10.0), (5.0, 10.0))])
>>> [(round(t0, 3), round(t1, 3)) for t0, t1 in res.unsafe((5.0, 5.0), owner=0)]
[(4.0, 6.0)]
>>> timed = retime(res, 0, [(0.0, 5.0), (10.0, 5.0)], 0.0, 1.0).points
>>> [(p, round(t, 3)) for p, t in timed]
[((0.0, 5.0), 0.0), ((0.0, 5.0), 1.419), ((10.0, 5.0), 11.419)]
"""

from __future__ import annotations

import heapq
import math
from collections import Counter
from collections.abc import Callable, Hashable, Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from grid._jit import njit
from grid.los import los_kernel

Pose = tuple[float, float]
Piece = tuple[float, float, Pose, Pose]  # t0, t1, from, to (from == to: standing; t1 may be inf)

_TOL = 1e-9
# longest piece kept in one bucket entry; longer ones are split so that buckets stay local
_SPLIT = 4.0


def _split(piece: Piece, length: float) -> list[Piece]:
    t0, t1, a, b = piece
    d = math.dist(a, b)
    if d <= length or not math.isfinite(t1):
        return [piece]
    n = math.ceil(d / length)
    out = []
    for k in range(n):
        f0, f1 = k / n, (k + 1) / n
        out.append(
            (
                t0 + f0 * (t1 - t0),
                t0 + f1 * (t1 - t0),
                (a[0] + f0 * (b[0] - a[0]), a[1] + f0 * (b[1] - a[1])),
                (a[0] + f1 * (b[0] - a[0]), a[1] + f1 * (b[1] - a[1])),
            )
        )
    return out


def _close_window(
    px: float, py: float, vx: float, vy: float, c2: float, lo: float, hi: float
) -> tuple[float, float] | None:
    """Times ``s`` in ``[lo, hi]`` with ``|(px, py) + s (vx, vy)|² < c2``, as an interval (or None)."""
    a = vx * vx + vy * vy
    b = 2.0 * (px * vx + py * vy)
    c = px * px + py * py - c2
    if a <= 1e-15:
        return (lo, hi) if c < -_TOL else None
    disc = b * b - 4.0 * a * c
    if disc <= 0.0:
        return None
    root = math.sqrt(disc)
    s0, s1 = (-b - root) / (2.0 * a), (-b + root) / (2.0 * a)
    s0, s1 = max(s0, lo), min(s1, hi)
    return (s0, s1) if s1 - s0 > _TOL else None


# a reserved piece as kept in the buckets: owner, t0, t1, start x, y, velocity x, y, serial
_Entry = tuple[Hashable, float, float, float, float, float, float, int]
# entries as columns: owner code, t0, t1, start x, y, velocity x, y
_Columns = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


@dataclass
class Reservations:
    """The timed pieces of the robots already planned, bucketed in space.

    ``clearance`` is the smallest allowed distance between two robots' centres (two radii, plus a
    margin). Each owner's pieces should cover its whole timeline: standing pieces between moves and
    an unbounded standing piece at the end.
    """

    clearance: float
    bucket: float = 4.0
    _pieces: dict[Hashable, list[Piece]] = field(default_factory=dict)
    _buckets: dict[tuple[int, int], list[_Entry]] = field(default_factory=dict)
    _serial: int = 0
    # the entries near a straight motion, as arrays (one search asks about the same motions many
    # times, at other times): dropped whenever a robot's pieces change
    _segments: dict[tuple[Pose, Pose], tuple[list[Hashable], _Columns]] = field(default_factory=dict)
    _codes: dict[Hashable, int] = field(default_factory=dict)

    def _keys(self, piece: Piece) -> list[tuple[int, int]]:
        _, _, a, b = piece
        c, s = self.clearance, self.bucket
        x0, x1 = math.floor((min(a[0], b[0]) - c) / s), math.floor((max(a[0], b[0]) + c) / s)
        y0, y1 = math.floor((min(a[1], b[1]) - c) / s), math.floor((max(a[1], b[1]) + c) / s)
        return [(x, y) for x in range(x0, x1 + 1) for y in range(y0, y1 + 1)]

    def set(self, owner: Hashable, pieces: Iterable[Piece]) -> None:
        """Replace ``owner``'s pieces."""
        old = self._pieces.pop(owner, [])
        if old:
            for key in {k for p in old for k in self._keys(p)}:
                entries = self._buckets.get(key)
                if entries is not None:
                    self._buckets[key] = [e for e in entries if e[0] != owner]
        kept = [q for p in pieces for q in _split(p, _SPLIT)]
        self._pieces[owner] = kept
        for piece in kept:
            t0, t1, a, b = piece
            if math.isfinite(t1) and t1 > t0:
                vx, vy = (b[0] - a[0]) / (t1 - t0), (b[1] - a[1]) / (t1 - t0)
            else:
                vx = vy = 0.0
            self._serial += 1
            entry = (owner, t0, t1, a[0], a[1], vx, vy, self._serial)
            for key in self._keys(piece):
                self._buckets.setdefault(key, []).append(entry)
        self._segments.clear()

    def pieces(self, owner: Hashable) -> list[Piece]:
        return list(self._pieces.get(owner, ()))

    def unsafe(self, point: Pose, owner: Hashable, blame: Counter[Hashable] | None = None) -> list[tuple[float, float]]:
        """Merged time intervals in which another owner's centre is closer than ``clearance`` to ``point``."""
        x, y = point
        c2 = self.clearance * self.clearance
        spans = []
        entries = self._buckets.get((math.floor(x / self.bucket), math.floor(y / self.bucket)), ())
        for who, t0, t1, ax, ay, vx, vy, _ in entries:
            if who == owner:
                continue
            window = _close_window(ax - x, ay - y, vx, vy, c2, 0.0, t1 - t0)
            if window is not None:
                spans.append((t0 + window[0], t0 + window[1]))
                if blame is not None:
                    blame[who] += 1
        spans.sort()
        merged: list[tuple[float, float]] = []
        for lo, hi in spans:
            if merged and lo <= merged[-1][1] + _TOL:
                if hi > merged[-1][1]:
                    merged[-1] = (merged[-1][0], hi)
            else:
                merged.append((lo, hi))
        return merged

    def standing(self, point: Pose, owner: Hashable) -> list[Hashable]:
        """The other owners that end standing closer than ``clearance`` to ``point`` for good."""
        x, y = point
        c2 = self.clearance * self.clearance
        entries = self._buckets.get((math.floor(x / self.bucket), math.floor(y / self.bucket)), ())
        return sorted(
            {
                who
                for who, _, t1, ax, ay, _, _, _ in entries
                if who != owner and not math.isfinite(t1) and (ax - x) ** 2 + (ay - y) ** 2 < c2
            },
            key=str,
        )

    def safe(self, point: Pose, owner: Hashable, blame: Counter[Hashable] | None = None) -> list[tuple[float, float]]:
        """The complement of :meth:`unsafe` on ``[0, inf)``: the point's safe intervals, in order."""
        out, t = [], 0.0
        for lo, hi in self.unsafe(point, owner, blame):
            if hi <= t:
                continue
            if lo > t + _TOL:
                out.append((t, lo))
            t = max(t, hi)
        if math.isfinite(t):
            out.append((t, math.inf))
        return out

    def motion_conflict(self, a: Pose, b: Pose, t0: float, t1: float, owner: Hashable) -> tuple[Hashable, float] | None:
        """The first other owner met moving straight from ``a`` at ``t0`` to ``b`` at ``t1``, with a
        delay worth trying (the robot then reaches the point of the meeting when the piece the
        other was on is over); None when the motion is safe."""
        vx = (b[0] - a[0]) / (t1 - t0) if t1 > t0 else 0.0
        vy = (b[1] - a[1]) / (t1 - t0) if t1 > t0 else 0.0
        owners, arrays = self._segment(a, b)
        if not owners:
            return None
        codes, starts, ends, xs, ys, wxs, wys = arrays
        index, met = _meeting_kernel(
            codes,
            starts,
            ends,
            xs,
            ys,
            wxs,
            wys,
            self._codes.get(owner, -1),
            a[0],
            a[1],
            t0,
            t1,
            vx,
            vy,
            self.clearance * self.clearance,
        )
        if index < 0:
            return None
        return owners[index], float(arrays[2][index] - met)

    def _segment(self, a: Pose, b: Pose) -> tuple[list[Hashable], _Columns]:
        """The entries of the buckets a motion from ``a`` to ``b`` may meet, once each, in bucket
        order: their owners, and as arrays (owner code, t0, t1, x, y, velocity x, y)."""
        found = self._segments.get((a, b))
        if found is None:
            seen: set[int] = set()
            entries = []
            for key in self._keys((0.0, 0.0, a, b)):
                for entry in self._buckets.get(key, ()):
                    if entry[7] not in seen:
                        seen.add(entry[7])
                        entries.append(entry)
            codes = np.fromiter((self._codes.setdefault(e[0], len(self._codes)) for e in entries), np.int64)
            values = np.array([e[1:7] for e in entries], dtype=np.float64).reshape(-1, 6).T.copy()
            columns = (codes, values[0], values[1], values[2], values[3], values[4], values[5])
            found = self._segments[(a, b)] = ([e[0] for e in entries], columns)
        return found


@njit(cache=True)
def _meeting_kernel(
    codes: np.ndarray,
    starts: np.ndarray,
    ends: np.ndarray,
    xs: np.ndarray,
    ys: np.ndarray,
    wxs: np.ndarray,
    wys: np.ndarray,
    me: int,
    ax: float,
    ay: float,
    t0: float,
    t1: float,
    vx: float,
    vy: float,
    c2: float,
) -> tuple[int, float]:
    """The entry met first by a motion from ``(ax, ay)`` at ``t0`` with velocity ``(vx, vy)`` until
    ``t1`` (the first such entry on ties) and when, or ``(-1, inf)``: for each entry not owned by
    ``me``, the times its disc centre is closer than ``sqrt(c2)`` while both move (as
    :func:`_close_window`)."""
    first = np.inf
    index = -1
    for i in range(codes.shape[0]):
        p0 = starts[i]
        p1 = ends[i]
        if codes[i] == me or p1 < t0 or p0 > t1:
            continue
        lo = max(t0, p0)
        hi = min(t1, p1)
        # relative position at lo, relative velocity
        dx = ax + vx * (lo - t0) - xs[i] - wxs[i] * (lo - p0)
        dy = ay + vy * (lo - t0) - ys[i] - wys[i] * (lo - p0)
        rx = vx - wxs[i]
        ry = vy - wys[i]
        qa = rx * rx + ry * ry
        qb = 2.0 * (dx * rx + dy * ry)
        qc = dx * dx + dy * dy - c2
        if qa <= 1e-15:
            if not qc < -_TOL:
                continue
            s0 = 0.0
        else:
            disc = qb * qb - 4.0 * qa * qc
            if disc <= 0.0:
                continue
            root = math.sqrt(disc)
            s0 = max((-qb - root) / (2.0 * qa), 0.0)
            s1 = min((-qb + root) / (2.0 * qa), hi - lo)
            if not s1 - s0 > _TOL:
                continue
        if lo + s0 < first:
            first = lo + s0
            index = i
    return index, first


@dataclass(frozen=True)
class TimedPath:
    """The result of a search: timed points (a repeated point is a wait) or the reason it failed.

    ``blocker`` is the other robot that most often made a point unsafe during a failed search.
    """

    points: tuple[tuple[Pose, float], ...]
    reason: str = ""
    blocker: Hashable | None = None
    expansions: int = 0

    @property
    def found(self) -> bool:
        return bool(self.points)


def _interval_at(intervals: Sequence[tuple[float, float]], t: float) -> int | None:
    for k, (lo, hi) in enumerate(intervals):
        if lo - _TOL <= t <= hi + _TOL:
            return k
    return None


def _departure(
    res: Reservations,
    owner: Hashable,
    a: Pose,
    b: Pose,
    ready: float,
    leave_by: float,
    interval: tuple[float, float],
    duration: float,
    blame: Counter[Hashable],
    tries: int = 32,
) -> float | None:
    """The earliest departure from ``a`` (no earlier than ``ready``, no later than ``leave_by``)
    that arrives at ``b`` within ``interval`` and meets nobody on the way."""
    lo, hi = interval
    depart = max(ready, lo - duration)
    failed: float | None = None
    for _ in range(tries):
        if depart > leave_by + _TOL or depart + duration > hi - _TOL:
            return None
        hit = res.motion_conflict(a, b, depart, depart + duration, owner)
        if hit is None:
            break
        blame[hit[0]] += 1
        # be where they would have met only once the piece the other robot was on is over
        if not math.isfinite(hit[1]):
            return None
        failed, depart = depart, depart + max(hit[1], 1e-3)
    else:
        return None
    if failed is not None:
        # that jump may overshoot: bisect between the last conflicting and the safe departure
        bad, good = failed, depart
        for _ in range(8):
            middle = 0.5 * (bad + good)
            if res.motion_conflict(a, b, middle, middle + duration, owner) is None:
                good = middle
            else:
                bad = middle
        depart = good
    return depart


def _search(
    res: Reservations,
    owner: Hashable,
    start: Hashable,
    start_time: float,
    goal: Hashable,
    point: Callable[[Hashable], Pose],
    successors: Callable[[Hashable], Iterable[Hashable]],
    speed: float,
    max_expansions: int,
    visible: Callable[[Hashable, Hashable], bool] | None,
    bound: float = math.inf,
) -> TimedPath:
    blame: Counter[Hashable] = Counter()
    intervals: dict[Hashable, list[tuple[float, float]]] = {}

    def safe(node: Hashable) -> list[tuple[float, float]]:
        found = intervals.get(node)
        if found is None:
            found = intervals[node] = res.safe(point(node), owner, blame)
        return found

    def blocker() -> Hashable | None:
        return min(blame, key=lambda w: (-blame[w], str(w))) if blame else None

    first = _interval_at(safe(start), start_time)
    if first is None:
        return TimedPath((), f"its start {point(start)} is not safe at {start_time:.3f} s", blocker())
    goal_xy = point(goal)

    def h(node: Hashable) -> float:
        return math.dist(point(node), goal_xy) / speed

    # state: (node, interval index); parent: state -> (parent state, departure time from it)
    best: dict[tuple[Hashable, int], float] = {(start, first): start_time}
    parent: dict[tuple[Hashable, int], tuple[tuple[Hashable, int], float] | None] = {(start, first): None}
    heap: list[tuple[float, float, int, tuple[Hashable, int]]] = [
        (start_time + h(start), start_time, 0, (start, first))
    ]
    counter = 1
    expansions = 0
    while heap:
        _, g, _, state = heapq.heappop(heap)
        if g > best.get(state, math.inf) + _TOL:
            continue
        node, k = state
        if node == goal and not math.isfinite(safe(node)[k][1]):
            return TimedPath(_unwind(state, best, parent, point), expansions=expansions)
        expansions += 1
        if expansions > max_expansions:
            return TimedPath((), f"no safe path within {max_expansions} expansions", blocker(), expansions)
        leave_by = safe(node)[k][1]
        back = parent[state]
        for nxt in successors(node):
            here, there = point(node), point(nxt)
            duration = math.dist(here, there) / speed
            for j, window in enumerate(safe(nxt)):
                if window[1] <= g + duration:
                    continue
                if window[0] - duration > leave_by:
                    break
                arrival = None
                via = state
                # any-angle: straight from the parent when it sees the successor and it is safe
                if back is not None and visible is not None and back[0][0] != nxt and visible(back[0][0], nxt):
                    pstate, pdepart = back
                    pnode = pstate[0]
                    pdur = math.dist(point(pnode), there) / speed
                    pleave = safe(pnode)[pstate[1]][1]
                    depart = _departure(res, owner, point(pnode), there, pdepart, pleave, window, pdur, blame)
                    if depart is not None:
                        arrival, via, leave = depart + pdur, pstate, depart
                if arrival is None:
                    depart = _departure(res, owner, here, there, g, leave_by, window, duration, blame)
                    if depart is None:
                        continue
                    arrival, via, leave = depart + duration, state, depart
                key = (nxt, j)
                if arrival + h(nxt) >= bound:
                    continue
                if arrival < best.get(key, math.inf) - _TOL:
                    best[key] = arrival
                    parent[key] = (via, leave)
                    heapq.heappush(heap, (arrival + h(nxt), arrival, counter, key))
                    counter += 1
    if math.isfinite(bound):
        return TimedPath((), f"no safe path arriving before {bound:.3f} s", blocker(), expansions)
    return TimedPath((), "no safe path: the others' paths and standing places close every way", blocker(), expansions)


def _unwind(
    state: tuple[Hashable, int],
    best: dict[tuple[Hashable, int], float],
    parent: dict[tuple[Hashable, int], tuple[tuple[Hashable, int], float] | None],
    point: Callable[[Hashable], Pose],
) -> tuple[tuple[Pose, float], ...]:
    """The timed points from the start to ``state``: each state's arrival (``best``, set together
    with its parent link), and its departure when the robot stood there first."""
    out: list[tuple[Pose, float]] = [(point(state[0]), best[state])]
    link = parent[state]
    while link is not None:
        previous, departure = link
        p = point(previous[0])
        out.append((p, departure))
        if departure - best[previous] > _TOL:
            out.append((p, best[previous]))
        link = parent[previous]
    out.reverse()
    return tuple(out)


def retime(
    res: Reservations,
    owner: Hashable,
    path: Sequence[Pose],
    start_time: float,
    speed: float,
    max_expansions: int = 20000,
    sides: Sequence[Sequence[Pose]] | None = None,
    bound: float = math.inf,
) -> TimedPath:
    """Times for following ``path`` (vertex to vertex) that meet no reserved robot, waiting at
    vertices where needed, arriving as early as possible at a last vertex that stays safe.

    ``sides[i]``, when given, are points next to vertex ``i`` the robot may step aside to (and
    come back from) to let another robot pass; the caller guarantees the straight moves between
    them and the vertex are free of obstacles. With ``bound``, only timings arriving before it
    are searched. A vertex visited twice counts as two states (the
    path may cross itself).
    """
    if not path:
        return TimedPath((), "an empty path")
    last = len(path) - 1

    def point(node: tuple[int, int]) -> Pose:
        return path[node[0]] if node[1] < 0 else sides[node[0]][node[1]]  # type: ignore[index]

    def successors(node: tuple[int, int]) -> Iterable[tuple[int, int]]:
        i, k = node
        if k >= 0:
            return ((i, -1),)
        ahead = [(i + 1, -1)] if i < last else []
        if sides is not None:
            ahead.extend((i, j) for j in range(len(sides[i])))
        return ahead

    return _search(
        res,
        owner,
        (0, -1),
        start_time,
        (last, -1),
        point,  # type: ignore[arg-type]
        successors,  # type: ignore[arg-type]
        speed,
        max_expansions,
        None,
        bound,
    )


_NEIGHBOURS = ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1))


def sipp_grid(
    res: Reservations,
    owner: Hashable,
    blocked: np.ndarray,
    center: Callable[[tuple[int, int]], Pose],
    start: tuple[int, int],
    goal: tuple[int, int],
    start_time: float,
    speed: float,
    max_expansions: int = 20000,
    bound: float = math.inf,
) -> TimedPath:
    """Any-angle SIPP on the free cells of ``blocked`` (``[y, x]``) from cell ``start`` to ``goal``.

    ``center`` maps a cell to its world centre. With ``bound``, only paths arriving before it are
    searched (states whose arrival plus the straight-line estimate reach it are pruned). Moves join cell centres; every move, including the
    any-angle shortcuts from a state's parent, has exact line of sight on ``blocked``.
    """
    height, width = blocked.shape
    grid = np.ascontiguousarray(blocked, dtype=np.bool_)

    def successors(cell: tuple[int, int]) -> Iterable[tuple[int, int]]:
        x, y = cell
        for dx, dy in _NEIGHBOURS:
            nx_, ny_ = x + dx, y + dy
            if (
                0 <= nx_ < width
                and 0 <= ny_ < height
                and not grid[ny_, nx_]
                and (dx == 0 or dy == 0 or los_kernel(grid, x, y, nx_, ny_, 0, 0.0))
            ):
                yield (nx_, ny_)

    def visible(a: tuple[int, int], b: tuple[int, int]) -> bool:
        return bool(los_kernel(grid, a[0], a[1], b[0], b[1], 0, 0.0))

    for name, cell in (("start", start), ("goal", goal)):
        if not (0 <= cell[0] < width and 0 <= cell[1] < height) or grid[cell[1], cell[0]]:
            return TimedPath((), f"its {name} cell {cell} is not free")
    return _search(
        res,
        owner,
        start,
        start_time,
        goal,
        center,  # type: ignore[arg-type]
        successors,  # type: ignore[arg-type]
        speed,
        max_expansions,
        visible,  # type: ignore[arg-type]
        bound,
    )


__all__ = ["Piece", "Reservations", "TimedPath", "retime", "sipp_grid"]
