"""LIAN: turn limits, validity, options, and properties on random small grids."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from random_grids import random_case
from shapely.geometry import LineString, box

from grid.liansearch import circle_table, delta_levels, midpoint_circle, turn_fans
from grid.los import los_exact_kernel
from grid.planners import lian, theta_star
from grid.search import read_only
from grid.smoothing import smooth_kernel


def blocked_boxes(blocked: np.ndarray) -> list:
    return [box(x - 0.5, y - 0.5, x + 0.5, y + 0.5) for y, x in zip(*np.nonzero(blocked))]


def turns(path: tuple[tuple[int, int], ...]) -> list[float]:
    out = []
    for a, b, c in zip(path, path[1:], path[2:]):
        u = (b[0] - a[0], b[1] - a[1])
        v = (c[0] - b[0], c[1] - b[1])
        cos = (u[0] * v[0] + u[1] * v[1]) / (math.hypot(*u) * math.hypot(*v))
        out.append(math.degrees(math.acos(max(-1.0, min(1.0, cos)))))
    return out


def any_angle_optimum(blocked: np.ndarray, s: tuple[int, int], t: tuple[int, int]) -> float:
    """Shortest path over all pairs of mutually visible free cell centres (LoS is checked against
    shapely in test_los): a lower bound for any path of cell centres, LIAN's and Theta*'s alike."""
    cells = [(int(x), int(y)) for y, x in np.argwhere(~blocked)]
    graph = nx.Graph()
    for i, a in enumerate(cells):
        for b in cells[i + 1 :]:
            if los_exact_kernel(blocked, a[0], a[1], b[0], b[1]):
                graph.add_edge(a, b, weight=math.dist(a, b))
    return nx.dijkstra_path_length(graph, s, t)


def pocket() -> np.ndarray:
    """Start pocket: row 0 free for x <= 3, row 1 blocked except (3, 1), open room below."""
    g = np.zeros((12, 30), bool)
    g[0, 4:] = True
    g[1, :] = True
    g[1, 3] = False
    return g


def test_midpoint_circle() -> None:
    for r in (1, 2, 3, 5, 8):
        c = midpoint_circle(r)
        assert len({tuple(p) for p in c.tolist()}) == len(c)
        d = np.hypot(c[:, 0], c[:, 1])
        assert np.all(np.abs(d - r) <= 0.5 + 1e-9) or r == 1
        assert {tuple(p) for p in (c * [-1, 1]).tolist()} == {tuple(p) for p in c.tolist()}
    assert delta_levels(5, False) == [5] and delta_levels(8, True) == [8, 4, 2, 1]


def test_open_grid_straight_and_turn_limit() -> None:
    g = np.zeros((30, 30), bool)
    r = lian(g, (0, 0), (25, 0), alpha=30, delta=5)
    assert r.found and r.path[0] == (0, 0) and r.path[-1] == (25, 0)
    assert r.length == pytest.approx(25.0) and r.max_turn_deg == 0.0
    bent = lian(g, (0, 0), (20, 20), alpha=20, delta=4)
    assert bent.found and bent.max_turn_deg <= 20 + 1e-9 and max(turns(bent.path), default=0) <= 20 + 1e-9


def test_start_near_or_at_goal() -> None:
    g = np.zeros((10, 10), bool)
    assert lian(g, (3, 3), (3, 3)).path == ((3, 3),)
    near = lian(g, (3, 3), (5, 4), delta=5)
    assert near.found and near.path == ((3, 3), (5, 4))
    area = lian(g, (0, 0), (9, 9), goal_radius=20.0)
    assert area.found and area.path == ((0, 0),)


def test_variable_delta_escapes_a_pocket() -> None:
    g = pocket()
    fixed = lian(g, (0, 0), (20, 8), alpha=90, delta=5)
    assert not fixed.found and fixed.status == "blocked"
    var = lian(g, (0, 0), (20, 8), alpha=90, delta=5, variable_delta=True)
    assert var.found and (3, 1) in var.path and var.max_turn_deg <= 90 + 1e-9
    assert theta_star(g, (0, 0), (20, 8)).length <= var.length + 1e-9


def test_smoothing_keeps_validity_and_does_not_lengthen() -> None:
    g = np.zeros((40, 40), bool)
    g[10:30, 18:22] = True
    raw = lian(g, (2, 20), (37, 20), alpha=30, delta=3)
    smooth = lian(g, (2, 20), (37, 20), alpha=30, delta=3, smoothing=True)
    assert raw.found and smooth.found
    assert smooth.length <= raw.length + 1e-9 and smooth.sections < raw.sections
    assert smooth.max_turn_deg <= 30 + 1e-9
    boxes = blocked_boxes(g)
    assert all(not LineString([a, b]).intersects(q) for a, b in zip(smooth.path, smooth.path[1:]) for q in boxes)


def sections(path: tuple[tuple[int, int], ...]) -> list[float]:
    return [math.dist(a, b) for a, b in zip(path, path[1:])]


# A LIAN path on this grid (alpha 90, delta 3) runs right, turns back and ends 4 cells from its
# start: smoothing jumped from the start to the last turn, a section of 1.4 cells where every
# section LIAN made is at least 3.
LOOP_GRID = [
    "@...@.@.........",
    "......@@@.......",
    "....@......@....",
    ".........@......",
    "..@..@........@.",
    ".@.@.@.@.@.@....",
    "@.....@..@@.....",
    "@....@..@@..@...",
    "@.@@...@.@.@.@..",
    "@@....@..@......",
    ".@...@@.@..@@...",
    "@.@.@...@.......",
    ".@..............",
    "..@......@...@..",
    "@.@......@..@...",
    "..@....@.@....@.",
]


def test_smoothing_never_makes_a_section_shorter_than_lians_shortest() -> None:
    g = np.array([[c == "@" for c in row] for row in LOOP_GRID])
    raw = lian(g, (4, 13), (3, 9), alpha=90, delta=3)
    smooth = lian(g, (4, 13), (3, 9), alpha=90, delta=3, smoothing=True)
    assert raw.found and smooth.found and min(sections(raw.path)[:-1]) == 3.0
    assert min(sections(smooth.path)[:-1]) >= 3.0  # the goal attachment aside, as in LIAN
    assert smooth.length <= raw.length and smooth.max_turn_deg <= 90 + 1e-9


def test_smoothing_returns_a_path_it_cannot_keep_valid_unchanged() -> None:
    # a path whose first section crosses a wall: smoothing can shorten the rest, but the result
    # would still fail line of sight, so the path comes back as it was
    g = np.zeros((3, 12), bool)
    g[0:2, 2] = True
    path = np.array([(0, 0), (3, 0), (6, 0), (9, 0), (11, 0)], dtype=np.int64)
    out = smooth_kernel(read_only(g), path, math.cos(math.radians(30)), 0, 0.0, False, 0.0, 0.0)
    assert out.tolist() == path.tolist()
    g[0:2, 2] = False
    out = smooth_kernel(read_only(g), path, math.cos(math.radians(30)), 0, 0.0, False, 0.0, 0.0)
    assert out.tolist() == [[0, 0], [11, 0]]


def test_corner_squeeze_only_with_bresenham() -> None:
    g = np.ones((9, 9), bool)
    for i in range(9):
        g[i, i] = False  # a diagonal chain: exact LoS forbids squeezing between corners
    assert lian(g, (0, 0), (8, 8), delta=3, alpha=30).status == "blocked"
    assert lian(g, (0, 0), (8, 8), delta=3, alpha=30, los="bresenham").found


def test_clearance_keeps_distance() -> None:
    g = np.zeros((30, 30), bool)
    g[8:22, 12:16] = True
    r = lian(g, (2, 15), (27, 15), alpha=45, delta=4, clearance=1.5)
    assert r.found
    boxes = blocked_boxes(g)
    assert all(LineString([a, b]).distance(q) >= 1.5 - 1e-9 for a, b in zip(r.path, r.path[1:]) for q in boxes)
    corridor = np.ones((5, 20), bool)
    corridor[2, :] = False
    assert lian(corridor, (0, 2), (19, 2), clearance=0.4).found
    assert not lian(corridor, (0, 2), (19, 2), clearance=0.6).found


def test_step_limit_and_statuses() -> None:
    g = np.zeros((60, 60), bool)
    g[:, 30] = True
    g[59, 30] = False
    r = lian(g, (0, 0), (59, 0), alpha=30, step_limit=10)
    assert r.status == "step_limit" and r.expansions == 10
    assert lian(g, (30, 5), (0, 0)).status == "invalid_start"
    assert lian(g, (0, 0), (30, 5)).status == "no_free_goal_cell"


@pytest.mark.parametrize(
    ("kwargs", "word"),
    [
        ({"alpha": 0.0}, "alpha"),
        ({"alpha": 180.5}, "alpha"),
        ({"alpha": "wide"}, "alpha"),
        ({"delta": 0}, "delta"),
        ({"delta": 2.5}, "delta"),
        ({"hweight": -1}, "hweight"),
        ({"clearance": -0.1}, "clearance"),
        ({"step_limit": -3}, "step_limit"),
        ({"los": "ray"}, "los"),
    ],
)
def test_bad_arguments(kwargs: dict, word: str) -> None:
    with pytest.raises(ValueError, match=word):
        lian(np.zeros((5, 5), bool), (0, 0), (4, 4), **kwargs)


@settings(max_examples=80, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    density=st.floats(0.0, 0.3),
    alpha=st.sampled_from([30.0, 60.0, 90.0, 180.0]),
    delta=st.integers(1, 4),
    variable=st.booleans(),
    smoothing=st.booleans(),
)
def test_random_grids(seed: int, density: float, alpha: float, delta: int, variable: bool, smoothing: bool) -> None:
    g, s, t = random_case(seed, density)
    r = lian(g, s, t, alpha=alpha, delta=delta, variable_delta=variable, smoothing=smoothing)
    th = theta_star(g, s, t)
    if not r.found:
        assert r.status == "blocked" and r.path == ()
        return
    # Basic Theta* is not optimal, so LIAN may beat it slightly; it can never beat the optimum.
    assert th.found and r.length >= any_angle_optimum(g, s, t) - 1e-9
    assert th.length >= any_angle_optimum(g, s, t) - 1e-9
    assert r.path[0] == s and r.path[-1] == t
    assert max(turns(r.path), default=0.0) <= alpha + 1e-7
    assert r.max_turn_deg == pytest.approx(max(turns(r.path), default=0.0), abs=1e-7)
    boxes = blocked_boxes(g)
    assert all(not LineString([a, b]).intersects(q) for a, b in zip(r.path, r.path[1:]) for q in boxes)
    if smoothing:  # it keeps every limit of the path LIAN found, the length of its sections too
        raw = lian(g, s, t, alpha=alpha, delta=delta, variable_delta=variable)
        shortest = min(sections(raw.path)[:-1], default=math.inf)
        assert r.length <= raw.length + 1e-9
        assert all(length >= shortest - 1e-9 for length in sections(r.path)[:-1])
    again = lian(g, s, t, alpha=alpha, delta=delta, variable_delta=variable, smoothing=smoothing)
    assert (again.path, again.expansions, again.generated) == (r.path, r.expansions, r.generated)


def test_goal_area_with_blocked_centre() -> None:
    g = np.zeros((30, 30), bool)
    g[12:19, 22:29] = True  # the centre (25, 15) and its neighbourhood are blocked
    r = lian(g, (2, 15), (25, 15), alpha=30, delta=4, goal_radius=5.0)
    end = r.path[-1]
    assert r.found and math.dist(end, (25, 15)) <= 5.0 and not g[end[1], end[0]]
    assert r.max_turn_deg <= 30 + 1e-9
    assert lian(g, (2, 15), (25, 15), goal_radius=2.0).status == "no_free_goal_cell"


def test_a_goal_area_is_entered_at_any_of_its_cells_not_only_its_centre() -> None:
    # An empty room: the centre (8, 12) lies beyond the turn limit from every state within delta
    # of it, a nearer cell of the area does not (only the centre could be attached: "angle")
    g = np.zeros((17, 24), bool)
    r = lian(g, (13, 10), (8, 12), alpha=20, delta=4, goal_radius=1.29)
    assert r.found, r.status
    assert math.dist(r.path[-1], (8, 12)) <= 1.29 and r.max_turn_deg <= 20 + 1e-9
    # with radius 0 the centre stays the only goal cell
    exact = lian(g, (13, 10), (8, 12), alpha=20, delta=3)
    assert exact.found and exact.path[-1] == (8, 12)


def test_turn_fans_hold_exactly_the_offsets_within_the_turn_limit() -> None:
    offs, lo, hi, _, norms = circle_table([5, 2, 1])
    for alpha in (10.0, 30.0, 45.0, 90.0, 180.0):
        cos_alpha = math.cos(math.radians(alpha))
        fan, fan_lo = turn_fans(offs, lo, hi, norms, cos_alpha)
        for d in range(len(offs)):
            for level in range(len(lo)):
                got = fan[fan_lo[d * len(lo) + level] : fan_lo[d * len(lo) + level + 1]].tolist()
                turn = [
                    math.degrees(math.acos(max(-1.0, min(1.0, float(offs[d] @ offs[j]) / (norms[d] * norms[j])))))
                    for j in range(lo[level], hi[level])
                ]
                assert got == [j for j, t in zip(range(lo[level], hi[level]), turn) if t <= alpha + 1e-6]
