"""The paper's protocol: blocked / angle / ok classification on constructed cases."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from random_grids import random_case

from grid.planners import lian, theta_star
from grid.protocol import plan_with_protocol, smallest_feasible_alpha


def wall(gap: bool) -> np.ndarray:
    g = np.zeros((9, 9), bool)
    g[:, 4] = True
    if gap:
        g[8, 4] = False
    return g


def test_blocked() -> None:
    r = plan_with_protocol(wall(False), (0, 0), (8, 8))
    assert r.status == "blocked" and not r.found and r.algorithm == "theta" and "obstacles" in r.reason


def test_angle_then_ok() -> None:
    g = wall(True)
    tight = plan_with_protocol(g, (0, 0), (8, 8), alpha=10, delta=2)
    assert tight.status == "angle" and not tight.found and tight.path == ()
    assert "angle constraint is too strict" in tight.reason
    ok = plan_with_protocol(g, (0, 0), (8, 8), alpha=120, delta=2)
    assert ok.status == "ok" and ok.algorithm == "lian" and ok.max_turn_deg <= 120 + 1e-9
    single = lian(g, (0, 0), (8, 8), alpha=120, delta=2)
    # a LIAN success needs no Theta* run; an angle failure is confirmed by one (and counts it)
    assert ok.path == single.path and ok.expansions == single.expansions
    assert tight.expansions > lian(g, (0, 0), (8, 8), alpha=10, delta=2).expansions


def test_smallest_feasible_alpha() -> None:
    g = wall(True)
    a = smallest_feasible_alpha(g, (0, 0), (8, 8), delta=2, tolerance=0.5)
    assert a is not None and 10 < a <= 120
    assert lian(g, (0, 0), (8, 8), alpha=a, delta=2).found
    assert smallest_feasible_alpha(wall(False), (0, 0), (8, 8), delta=2) is None


def test_failures_before_search() -> None:
    g = wall(False)
    assert plan_with_protocol(g, (4, 0), (8, 8)).status == "invalid_start"
    assert plan_with_protocol(g, (-1, 0), (8, 8)).status == "invalid_start"
    none = plan_with_protocol(g, (0, 0), (4, 4))
    assert none.status == "no_free_goal_cell" and none.expansions == 0
    moved = plan_with_protocol(g, (0, 0), (4, 4), goal_radius=1.0, alpha=90, delta=2)
    assert moved.found and moved.path[-1] == (3, 4)


def test_single_algorithms_and_step_limit() -> None:
    g = wall(True)
    assert plan_with_protocol(g, (0, 0), (8, 8), algorithm="astar").algorithm == "astar"
    assert plan_with_protocol(g, (0, 0), (8, 8), algorithm="theta").algorithm == "theta"
    assert plan_with_protocol(g, (0, 0), (8, 8), algorithm="lian", alpha=120, delta=2).algorithm == "lian"
    assert plan_with_protocol(g, (0, 0), (8, 8), step_limit=1).status == "step_limit"


@pytest.mark.parametrize(
    ("kwargs", "word"),
    [
        ({"algorithm": "dijkstra"}, "algorithm"),
        ({"alpha": 0}, "alpha"),
        ({"delta": 0}, "delta"),
        ({"los": "x"}, "los"),
        ({"step_limit": 0}, "step_limit"),
    ],
)
def test_bad_arguments(kwargs: dict, word: str) -> None:
    with pytest.raises(ValueError, match=word):
        plan_with_protocol(wall(True), (0, 0), (8, 8), **kwargs)


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), density=st.floats(0.0, 0.35), alpha=st.sampled_from([20.0, 45.0, 90.0]))
def test_classification_is_consistent(seed: int, density: float, alpha: float) -> None:
    g, s, t = random_case(seed, density)
    r = plan_with_protocol(g, s, t, alpha=alpha, delta=3)
    th = theta_star(g, s, t).found
    li = lian(g, s, t, alpha=alpha, delta=3).found
    expected = "ok" if li else ("angle" if th else "blocked")
    assert r.status == expected and r.found == li
