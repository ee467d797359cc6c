"""Goal areas and the paper's consistency check."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from grid.goal import GoalArea, consistent_goal, goal_cells


def test_goal_cells_radius_zero_is_the_centre() -> None:
    g = np.zeros((4, 5), bool)
    assert goal_cells(g, GoalArea((3, 2))).tolist() == [[3, 2]]
    g[2, 3] = True
    assert goal_cells(g, GoalArea((3, 2))).shape == (0, 2)


def test_goal_cells_circle_is_inclusive_and_clipped() -> None:
    g = np.zeros((3, 3), bool)
    cells = goal_cells(g, GoalArea((0, 0), 1.0)).tolist()
    assert cells == [[0, 0], [1, 0], [0, 1]]  # (1, 1) is at sqrt(2) > 1; negatives are off the grid
    assert len(goal_cells(g, GoalArea((1, 1), 1.5))) == 9


def test_consistent_goal_keeps_a_free_centre() -> None:
    g = np.zeros((5, 5), bool)
    area = GoalArea((2, 2), 2.0)
    assert consistent_goal(g, area) == area


def test_consistent_goal_rings_and_ties() -> None:
    g = np.zeros((7, 7), bool)
    g[2:5, 2:5] = True  # the 8-neighbourhood of (3, 3) is blocked
    out = consistent_goal(g, GoalArea((3, 3), 3.0))
    # Ring 2 has free cells at Euclidean distance 2 (e.g. (3, 1)); among those, (y, x) order decides.
    assert out == GoalArea((3, 1), 3.0)
    g2 = np.ones((7, 7), bool)
    g2[1, 1] = False  # ring 2 corner at sqrt(8)
    g2[6, 3] = False  # ring 3, Euclidean 3 (nearer in Euclid, but farther ring)
    assert consistent_goal(g2, GoalArea((3, 3), 3.0)) == GoalArea((1, 1), 3.0)


def test_consistent_goal_only_inside_the_area() -> None:
    g = np.ones((5, 5), bool)
    g[1, 1] = False  # diagonal neighbour of (2, 2), at sqrt(2)
    assert consistent_goal(g, GoalArea((2, 2), 1.0)) is None
    assert consistent_goal(g, GoalArea((2, 2), 1.5)) == GoalArea((1, 1), 1.5)
    assert consistent_goal(g, GoalArea((2, 2))) is None


def test_centre_outside_the_grid() -> None:
    g = np.zeros((3, 3), bool)
    assert consistent_goal(g, GoalArea((-1, 1), 1.0)) == GoalArea((0, 1), 1.0)
    assert consistent_goal(g, GoalArea((-5, 1), 1.0)) is None


@settings(max_examples=50, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    density=st.floats(0.0, 1.0),
    r=st.floats(0.0, 4.0),
    cx=st.integers(-2, 9),
    cy=st.integers(-2, 9),
)
def test_consistent_goal_properties(seed: int, density: float, r: float, cx: int, cy: int) -> None:
    g = np.random.default_rng(seed).random((8, 8)) < density
    area = GoalArea((cx, cy), r)
    cells = goal_cells(g, area)
    out = consistent_goal(g, area)
    if len(cells) == 0:
        assert out is None
        return
    assert out is not None and out.radius == area.radius
    x, y = out.center
    assert not g[y, x] and [x, y] in cells.tolist()
    ring = max(abs(x - cx), abs(y - cy))
    assert all(max(abs(a - cx), abs(b - cy)) >= ring for a, b in cells.tolist())


def test_bad_goal_area() -> None:
    with pytest.raises(ValueError, match="goal_radius"):
        GoalArea((0, 0), -1.0)
    with pytest.raises(ValueError, match="goal"):
        GoalArea((0.5, 0))  # type: ignore[arg-type]


def test_goal_offset_measures_from_the_true_centre() -> None:
    g = np.zeros((5, 5), bool)
    # centre of cell (2, 2) moved half a cell right: (3, 2) is as close as (2, 2), (1, 2) is not
    cells = goal_cells(g, GoalArea((2, 2), 0.5, (0.5, 0.0))).tolist()
    assert cells == [[2, 2], [3, 2]]
    assert GoalArea((2, 2), 0.5, (0.5, 0.0)).reach == 1.0
    # radius 0 is the centre cell whatever the offset
    assert goal_cells(g, GoalArea((2, 2), 0.0, (0.5, 0.5))).tolist() == [[2, 2]]
    # a centre cell outside the area is not kept by the consistency check
    out = consistent_goal(g, GoalArea((2, 2), 0.3, (0.5, 0.0)))
    assert out is None
    with pytest.raises(ValueError, match="goal_offset"):
        GoalArea((2, 2), 1.0, (0.7, 0.0))
