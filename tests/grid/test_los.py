"""Line of sight: hand-checked cases, the no-corner-cutting equivalence and a shapely oracle."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, box

from grid.los import line_of_sight, line_of_sight_bresenham, segment_cells


def random_grid(seed: int, density: float, shape: tuple[int, int] = (10, 10)) -> np.ndarray:
    return np.random.default_rng(seed).random(shape) < density


def oracle_los(blocked: np.ndarray, a: tuple[int, int], b: tuple[int, int], clearance: float = 0.0) -> bool:
    geom = Point(a) if a == b else LineString([a, b])
    for y, x in zip(*np.nonzero(blocked)):
        square = box(x - 0.5, y - 0.5, x + 0.5, y + 0.5)
        if geom.intersects(square) or (clearance > 0 and geom.distance(square) < clearance):
            return False
    return True


def test_diagonal_step_is_the_no_corner_cutting_rule() -> None:
    for bits in itertools.product([False, True], repeat=3):
        g = np.zeros((2, 2), bool)
        g[0, 1], g[1, 0], g[1, 1] = bits
        expected = not any(bits)
        assert line_of_sight(g, (0, 0), (1, 1)) is expected


def test_corner_squeeze_exact_vs_bresenham() -> None:
    g = np.zeros((4, 4), bool)
    g[1, 2] = g[2, 1] = True  # two blocked cells touching at a corner on the diagonal
    assert not line_of_sight(g, (0, 0), (3, 3))
    assert line_of_sight_bresenham(g, (0, 0), (3, 3))


def test_grazing_a_blocked_cell() -> None:
    g = np.zeros((3, 5), bool)
    g[0, 2] = True
    # (0,0)-(4,1) passes (2, 0.5), a point of the blocked square's edge: the closed square counts.
    assert not line_of_sight(g, (0, 0), (4, 1))
    # The row below stays half a cell away from that square.
    assert line_of_sight(g, (0, 1), (4, 1))
    assert line_of_sight(g, (0, 2), (4, 2))


def test_segment_cells_hand_cases() -> None:
    assert segment_cells((0, 0), (2, 1)).tolist() == [[0, 0], [1, 0], [1, 1], [2, 1]]
    assert segment_cells((2, 0), (2, 3)).tolist() == [[2, 0], [2, 1], [2, 2], [2, 3]]
    assert segment_cells((3, 3), (3, 3)).tolist() == [[3, 3]]
    assert segment_cells((0, 0), (3, -1)).tolist() == [[0, 0], [1, -1], [1, 0], [2, -1], [2, 0], [3, -1]]


@settings(max_examples=60, deadline=None)
@given(ax=st.integers(-6, 6), ay=st.integers(-6, 6), bx=st.integers(-6, 6), by=st.integers(-6, 6))
def test_segment_cells_match_shapely(ax: int, ay: int, bx: int, by: int) -> None:
    cells = {tuple(c) for c in segment_cells((ax, ay), (bx, by)).tolist()}
    assert cells == {tuple(c) for c in segment_cells((bx, by), (ax, ay)).tolist()}
    geom = Point(ax, ay) if (ax, ay) == (bx, by) else LineString([(ax, ay), (bx, by)])
    expected = {
        (x, y)
        for x in range(min(ax, bx) - 1, max(ax, bx) + 2)
        for y in range(min(ay, by) - 1, max(ay, by) + 2)
        if geom.intersects(box(x - 0.5, y - 0.5, x + 0.5, y + 0.5))
    }
    assert cells == expected


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), density=st.floats(0.0, 0.4), clearance=st.sampled_from([0.0, 0.3, 0.7, 1.2]))
def test_exact_los_matches_shapely(seed: int, density: float, clearance: float) -> None:
    g = random_grid(seed, density, (8, 9))
    rng = np.random.default_rng(seed + 1)
    for _ in range(6):
        a = (int(rng.integers(9)), int(rng.integers(8)))
        b = (int(rng.integers(9)), int(rng.integers(8)))
        assert line_of_sight(g, a, b, clearance=clearance) == oracle_los(g, a, b, clearance), (a, b)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), density=st.floats(0.0, 0.4))
def test_bresenham_cells_free_when_exact_holds(seed: int, density: float) -> None:
    g = random_grid(seed, density, (8, 8))
    rng = np.random.default_rng(seed)
    for _ in range(6):
        a = (int(rng.integers(8)), int(rng.integers(8)))
        b = (int(rng.integers(8)), int(rng.integers(8)))
        if line_of_sight(g, a, b):  # exact is strictly stronger than the Bresenham test
            assert line_of_sight_bresenham(g, a, b)


def test_clearance_corridor() -> None:
    g = np.ones((5, 9), bool)
    g[2, :] = False  # a corridor one cell wide: walls 0.5 from the centre line
    assert line_of_sight(g, (0, 2), (8, 2))
    assert line_of_sight(g, (0, 2), (8, 2), clearance=0.5)  # tangent contact is allowed
    assert not line_of_sight(g, (0, 2), (8, 2), clearance=0.51)


@pytest.mark.parametrize(
    ("args", "kwargs", "word"),
    [
        ((np.zeros(4, bool), (0, 0), (1, 0)), {}, "blocked"),
        ((np.zeros((3, 3), float), (0, 0), (1, 0)), {}, "dtype"),
        ((np.zeros((3, 3), bool), (0, 0.5), (1, 0)), {}, "a:"),
        ((np.zeros((3, 3), bool), (0, 0), (3, 0)), {}, "outside"),
        ((np.zeros((3, 3), bool), (0, 0), (1, 0)), {"clearance": -1}, "clearance"),
    ],
)
def test_bad_arguments(args: tuple, kwargs: dict, word: str) -> None:
    with pytest.raises(ValueError, match=word):
        line_of_sight(*args, **kwargs)


def test_jit_cache_dir_follows_the_environment(monkeypatch: pytest.MonkeyPatch, tmp_path) -> None:
    from grid._jit import cache_dir

    monkeypatch.delenv("SIGNWORLD_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache_dir() == tmp_path / "signworld" / "numba"
    monkeypatch.setenv("SIGNWORLD_CACHE_DIR", str(tmp_path / "own"))
    assert cache_dir() == tmp_path / "own" / "numba"
