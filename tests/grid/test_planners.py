"""A* and Theta*: hand-checked cases and properties on random small grids against independent oracles."""

from __future__ import annotations

import json
import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from random_grids import random_case
from shapely.geometry import LineString, box

from grid.goal import GoalArea
from grid.los import as_grid
from grid.planners import astar, theta_star
from grid.search import finish, path_length, path_measures, problem_on, turn_angles


def grid8(blocked: np.ndarray) -> nx.Graph:
    """Independent 8-connected graph without corner cutting."""
    h, w = blocked.shape
    graph = nx.Graph()
    for y in range(h):
        for x in range(w):
            if blocked[y, x]:
                continue
            graph.add_node((x, y))
            for dx, dy in ((1, 0), (0, 1), (1, 1), (-1, 1)):
                nx_, ny = x + dx, y + dy
                if not (0 <= nx_ < w and 0 <= ny < h) or blocked[ny, nx_]:
                    continue
                if dx and dy and (blocked[y, nx_] or blocked[ny, x]):
                    continue
                graph.add_edge((x, y), (nx_, ny), weight=math.hypot(dx, dy))
    return graph


def segment_clear(blocked: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> bool:
    line = LineString([a, b])
    return not any(line.intersects(box(x - 0.5, y - 0.5, x + 0.5, y + 0.5)) for y, x in zip(*np.nonzero(blocked)))


def test_empty_grid() -> None:
    g = np.zeros((6, 8), bool)
    r = astar(g, (0, 0), (7, 3))
    assert r.found and r.status == "ok" and r.algorithm == "astar"
    assert r.length == pytest.approx(4 + 3 * math.sqrt(2))
    t = theta_star(g, (0, 0), (7, 3))
    assert t.path == ((0, 0), (7, 3)) and t.length == pytest.approx(math.hypot(7, 3))
    assert t.sections == 1 and t.max_turn_deg == 0.0


def test_wall_with_gap() -> None:
    g = np.zeros((7, 7), bool)
    g[:, 3] = True
    blocked = theta_star(g, (0, 3), (6, 3))
    assert not blocked.found and blocked.status == "blocked" and blocked.path == ()
    g[0, 3] = False
    r = theta_star(g, (0, 3), (6, 3))
    # Through the gap; touching the corner of (3, 1) is not allowed, so not via (3, 0) directly.
    assert r.found and r.path in (((0, 3), (2, 0), (4, 0), (6, 3)),)
    assert r.length < astar(g, (0, 3), (6, 3)).length


def test_no_corner_cutting_between_diagonal_blocks() -> None:
    g = np.zeros((2, 2), bool)
    g[0, 1] = g[1, 0] = True
    assert astar(g, (0, 0), (1, 1)).status == "blocked"
    assert theta_star(g, (0, 0), (1, 1)).status == "blocked"


def test_special_cases() -> None:
    g = np.zeros((4, 4), bool)
    g[1, 1] = True
    for planner in (astar, theta_star):
        same = planner(g, (2, 2), (2, 2))
        assert same.found and same.path == ((2, 2),) and same.length == 0.0 and same.sections == 0
        assert planner(g, (9, 0), (0, 0)).status == "invalid_start"
        assert planner(g, (1, 1), (0, 0)).status == "invalid_start"
        assert planner(g, (0, 0), (1, 1)).status == "no_free_goal_cell"
        inside = planner(g, (0, 0), (1, 1), goal_radius=1.0)
        assert inside.found and inside.length == 1.0 and inside.path[-1] in ((0, 1), (1, 0))


def test_goal_radius_stops_at_the_circle() -> None:
    g = np.zeros((1, 20), bool)
    r = theta_star(g, (0, 0), (19, 0), goal_radius=4.0)
    assert r.path == ((0, 0), (15, 0)) and r.length == 15.0


def test_step_limit() -> None:
    g = np.zeros((30, 30), bool)
    r = astar(g, (0, 0), (29, 29), step_limit=5)
    assert r.status == "step_limit" and not r.found and r.expansions == 5


def test_result_json() -> None:
    r = theta_star(np.zeros((3, 3), bool), (0, 0), (2, 1))
    d = json.loads(json.dumps(r.to_dict()))
    assert d["path"] == [[0, 0], [2, 1]] and d["status"] == "ok" and d["algorithm"] == "theta"


def test_validation_rejects_bad_paths() -> None:
    g = np.zeros((3, 3), bool)
    g[0, 1] = True
    p = problem_on(as_grid(g), (0, 0), (2, 0), 0.0)
    cut = finish(p, "theta", np.array([[0, 0], [1, 1], [2, 0]]), 1, 1, 0.0, 0, 0.0, None)
    assert not cut.found and "line of sight" in cut.reason
    short = finish(p, "theta", np.array([[0, 0], [0, 1]]), 1, 1, 0.0, 0, 0.0, None)
    assert not short.found and "goal" in short.reason
    sharp = finish(p, "lian", np.array([[0, 0], [0, 2], [1, 2], [2, 1], [2, 0]]), 1, 1, 0.0, 0, 0.0, 30.0)
    assert not sharp.found and "exceeds alpha" in sharp.reason
    through = finish(p, "theta", np.array([[0, 0], [1, 0], [2, 0]]), 1, 1, 0.0, 0, 0.0, None)
    assert not through.found and "blocked" in through.reason


@pytest.mark.parametrize(
    ("kwargs", "word"),
    [
        ({"blocked": np.zeros((2, 2, 2), bool)}, "blocked"),
        ({"start": (0, 0, 0)}, "start"),
        ({"start": "ab"}, "start"),
        ({"goal": (True, 0)}, "goal"),
        ({"goal_radius": -1.0}, "goal_radius"),
        ({"goal_radius": float("nan")}, "goal_radius"),
        ({"step_limit": 0}, "step_limit"),
        ({"los": "fuzzy"}, "los"),
    ],
)
def test_bad_arguments(kwargs: dict, word: str) -> None:
    args = {"blocked": np.zeros((3, 3), bool), "start": (0, 0), "goal": (2, 2)} | kwargs
    with pytest.raises(ValueError, match=word):
        theta_star(args.pop("blocked"), args.pop("start"), args.pop("goal"), **args)


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), density=st.floats(0.0, 0.3), radius=st.sampled_from([0.0, 0.0, 1.5, 3.0]))
def test_random_grids(seed: int, density: float, radius: float) -> None:
    g, s, t = random_case(seed, density)
    graph = grid8(g)
    goals = {tuple(c) for c in np.argwhere(~g)[:, ::-1].tolist() if math.dist(c, t) <= radius + 1e-9}
    reachable = nx.single_source_dijkstra_path_length(graph, s)
    best = min((reachable[c] for c in goals if c in reachable), default=None)
    a = astar(g, s, t, goal_radius=radius)
    th = theta_star(g, s, t, goal_radius=radius)
    assert a.found == th.found == (best is not None)
    if best is None:
        assert a.status == th.status == "blocked"
        return
    assert a.length == pytest.approx(best, abs=1e-9)  # A* is optimal on the 8-connected grid
    assert th.length <= a.length + 1e-9
    for r in (a, th):
        assert r.path[0] == s and r.path[-1] in goals
        assert r.sections == len(r.path) - 1
        assert all(segment_clear(g, p, q) for p, q in zip(r.path, r.path[1:]))
    again = theta_star(g, s, t, goal_radius=radius)
    assert (again.path, again.expansions, again.generated) == (th.path, th.expansions, th.generated)


def test_goal_area_with_blocked_centre() -> None:
    g = np.zeros((5, 9), bool)
    g[1:4, 6:9] = True
    r = theta_star(g, (0, 2), (7, 2), goal_radius=2.0)
    assert r.found and math.dist(r.path[-1], (7, 2)) <= 2.0 and not g[r.path[-1][1], r.path[-1][0]]
    assert GoalArea((7, 2), 2.0).radius == 2.0


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.integers(-60, 60), st.integers(-60, 60)), min_size=0, max_size=40))
def test_path_measures_are_the_length_and_turns_to_the_bit(points: list[tuple[int, int]]) -> None:
    # the validation measures a path's sections once for both: the very numbers of each function
    path = tuple(p for i, p in enumerate(points) if i == 0 or p != points[i - 1])  # no empty section
    length, turns = path_measures(path)
    assert length == path_length(path)
    assert turns.tolist() == turn_angles(path).tolist()
