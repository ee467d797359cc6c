"""Safe-interval planning: exact safe intervals, retiming, grid search; checked by sampling."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import grid.sipp as sipp
from grid.sipp import Reservations, retime, sipp_grid

Timed = tuple[tuple[tuple[float, float], float], ...]


def _at(timed: Timed, t: float) -> tuple[float, float]:
    """Where a robot following ``timed`` is at ``t`` (standing before and after)."""
    if t <= timed[0][1]:
        return timed[0][0]
    for (p, t0), (q, t1) in zip(timed, timed[1:]):
        if t0 <= t <= t1:
            f = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
            return (p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1]))
    return timed[-1][0]


def _closest(a: Timed, b: Timed, step: float = 0.01) -> float:
    """The smallest sampled distance between two timed paths (an independent check)."""
    end = max(a[-1][1], b[-1][1]) + 1.0
    return min(math.dist(_at(a, k * step), _at(b, k * step)) for k in range(int(end / step) + 1))


def _pieces(timed: Timed) -> list:
    out = [(t0, t1, p, q) for (p, t0), (q, t1) in zip(timed, timed[1:])]
    return out + [(timed[-1][1], math.inf, timed[-1][0], timed[-1][0])]


def _centre(cell: tuple[int, int]) -> tuple[float, float]:
    return (cell[0] + 0.5, cell[1] + 0.5)


def test_a_standing_robot_makes_its_place_unsafe_from_when_it_stands() -> None:
    res = Reservations(1.0)
    res.set("B", [(0.0, 3.0, (0.0, 0.0), (3.0, 0.0)), (3.0, math.inf, (3.0, 0.0), (3.0, 0.0))])
    assert res.unsafe((3.0, 0.0), "A") == [(2.0, math.inf)]
    assert res.safe((3.0, 0.0), "A") == [(0.0, 2.0)]
    assert res.safe((3.0, 0.0), "B") == [(0.0, math.inf)]  # its own pieces do not count
    assert res.safe((10.0, 10.0), "A") == [(0.0, math.inf)]


def test_retiming_waits_at_the_start_until_the_crossing_robot_is_by() -> None:
    res = Reservations(0.8)
    crossing = (((5.0, 0.0), 0.0), ((5.0, 10.0), 10.0))
    res.set("B", _pieces(crossing))
    timed = retime(res, "A", [(0.0, 5.0), (10.0, 5.0)], 0.0, 1.0).points
    assert timed[0] == ((0.0, 5.0), 0.0) and timed[1][0] == (0.0, 5.0) and timed[1][1] > 0.0
    assert _closest(timed, crossing) >= 0.8 - 1e-3
    # without a waiting time it would have met B at (5, 5)
    assert _closest((((0.0, 5.0), 0.0), ((10.0, 5.0), 10.0)), crossing) < 0.8


def test_retiming_fails_when_a_robot_stands_on_the_path_forever() -> None:
    res = Reservations(0.8)
    res.set("B", [(0.0, math.inf, (5.0, 5.0), (5.0, 5.0))])
    found = retime(res, "A", [(0.0, 5.0), (10.0, 5.0)], 0.0, 1.0)
    assert not found.found and found.blocker == "B"


def _corridor() -> np.ndarray:
    """A 1-cell corridor (row 4) from x = 0 to 19 with a one-cell niche above x = 12."""
    blocked = np.ones((9, 20), dtype=bool)
    blocked[4, :] = False
    blocked[5, 12] = False
    return blocked


def test_the_grid_search_steps_into_the_niche_to_let_the_other_pass() -> None:
    blocked = _corridor()
    res = Reservations(0.801)
    first = sipp_grid(res, "A", blocked, _centre, (0, 4), (19, 4), 0.0, 1.0)
    assert first.found and first.points[-1] == ((19.5, 4.5), 19.0)
    res.set("A", _pieces(first.points))
    second = sipp_grid(res, "B", blocked, _centre, (15, 4), (0, 4), 0.0, 1.0)
    assert second.found
    assert ((12.5, 5.5)) in {p for p, _ in second.points}
    assert _closest(first.points, second.points) >= 0.8 - 1e-3
    # every move has line of sight on the grid: neighbouring cells or free straight lines
    for _, (q, _) in zip(second.points, second.points[1:]):
        assert not blocked[int(q[1]), int(q[0])]


def test_the_grid_search_names_the_robot_that_closes_the_way() -> None:
    blocked = _corridor()
    blocked[5, 12] = True  # no niche: a robot standing in the corridor closes it
    res = Reservations(0.801)
    res.set("B", [(0.0, math.inf, (8.5, 4.5), (8.5, 4.5))])
    found = sipp_grid(res, "A", blocked, _centre, (0, 4), (19, 4), 0.0, 1.0)
    assert not found.found and found.blocker == "B"


def test_a_bound_prunes_paths_that_arrive_too_late() -> None:
    res = Reservations(0.801)
    found = sipp_grid(res, "A", _corridor(), _centre, (0, 4), (19, 4), 0.0, 1.0, bound=10.0)
    assert not found.found and "before 10.000 s" in found.reason


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(
        st.tuples(st.integers(0, 11), st.integers(0, 11), st.integers(0, 11), st.integers(0, 11)),
        min_size=2,
        max_size=5,
        unique_by=(lambda t: (t[0], t[1]), lambda t: (t[2], t[3])),
    ),
    st.integers(0, 2**31 - 1),
)
def test_prioritised_grid_plans_never_bring_two_robots_too_close(tasks: list, seed: int) -> None:
    rng = np.random.default_rng(seed)
    blocked = rng.random((12, 12)) < 0.15
    cells = [((sx, sy), (gx, gy)) for sx, sy, gx, gy in tasks]
    for start, goal in cells:
        blocked[start[1], start[0]] = blocked[goal[1], goal[0]] = False
    res = Reservations(0.801)
    for index, (start, _) in enumerate(cells):
        res.set(index, [(0.0, math.inf, _centre(start), _centre(start))])
    planned = {}
    for index, (start, goal) in enumerate(cells):
        found = sipp_grid(res, index, blocked, _centre, start, goal, 0.0, 1.0, max_expansions=3000)
        if not found.found:
            continue
        planned[index] = found.points
        res.set(index, _pieces(found.points))
    standing = {i: ((_centre(s), 0.0),) for i, (s, _) in enumerate(cells) if i not in planned}
    paths = {**planned, **standing}
    for i in paths:
        for j in paths:
            if i < j:
                assert _closest(paths[i], paths[j], step=0.02) >= 0.8 - 1e-3


pieces = st.lists(
    st.tuples(
        st.floats(0, 20),
        st.floats(0.1, 10),
        st.tuples(st.floats(0, 8), st.floats(0, 8)),
        st.tuples(st.floats(0, 8), st.floats(0, 8)),
    ),
    min_size=1,
    max_size=6,
)


def _first_met_by_loop(res: Reservations, a, b, t0: float, t1: float, owner):
    """The earliest meeting of a straight motion, entry by entry in plain Python (the reference)."""
    c2 = res.clearance**2
    vx, vy = (b[0] - a[0]) / (t1 - t0), (b[1] - a[1]) / (t1 - t0)
    first, seen = None, set()
    for key in res._keys((t0, t1, a, b)):
        for who, p0, p1, px, py, wx, wy, serial in res._buckets.get(key, ()):
            if who == owner or p1 < t0 or p0 > t1 or serial in seen:
                continue
            seen.add(serial)
            lo, hi = max(t0, p0), min(t1, p1)
            dx = a[0] + vx * (lo - t0) - px - wx * (lo - p0)
            dy = a[1] + vy * (lo - t0) - py - wy * (lo - p0)
            window = sipp._close_window(dx, dy, vx - wx, vy - wy, c2, 0.0, hi - lo)
            if window is not None and (first is None or lo + window[0] < first[0]):
                first = (lo + window[0], who, p1 - (lo + window[0]))
    return None if first is None else (first[1], first[2])


@settings(max_examples=80, deadline=None)
@given(
    st.lists(pieces, min_size=1, max_size=8),
    st.tuples(st.floats(0, 8), st.floats(0, 8)),
    st.tuples(st.floats(0, 8), st.floats(0, 8)),
    st.floats(0, 25),
    st.floats(0.1, 10),
)
def test_motion_conflicts_are_the_earliest_meeting_entry_by_entry(owners, a, b, t0, duration) -> None:
    res = Reservations(1.0)
    for owner, spans in enumerate(owners):
        timeline = [(t, t + d, p, q) for t, d, p, q in spans]
        timeline.append((30.0, math.inf, spans[-1][3], spans[-1][3]))
        res.set(owner + 1, timeline)
    for me in (1, 2, "nobody"):
        assert res.motion_conflict(a, b, t0, t0 + duration, me) == _first_met_by_loop(res, a, b, t0, t0 + duration, me)
