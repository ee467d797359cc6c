"""grid.label numbers components exactly as scipy does (scipy is the oracle here, not a dependency
of the planning path)."""

import numpy as np
import pytest
import scipy.sparse as sparse
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy import ndimage
from scipy.sparse.csgraph import connected_components

from grid.label import edge_components, label_cells

masks = arrays(np.bool_, st.tuples(st.integers(1, 14), st.integers(1, 14)))


@settings(max_examples=80, deadline=None)
@given(masks, st.booleans())
def test_cell_labels_equal_scipy_ndimage(mask: np.ndarray, diagonal: bool) -> None:
    structure = np.ones((3, 3), bool) if diagonal else ndimage.generate_binary_structure(2, 1)
    expected, expected_count = ndimage.label(mask, structure=structure)
    labels, count = label_cells(mask, diagonal=diagonal)
    assert count == expected_count
    np.testing.assert_array_equal(labels, expected)


@settings(max_examples=80, deadline=None)
@given(
    st.integers(1, 30).flatmap(
        lambda n: st.tuples(st.just(n), st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), max_size=40))
    )
)
def test_edge_components_equal_scipy_csgraph(case: tuple[int, list[tuple[int, int]]]) -> None:
    size, edges = case
    rows = [a for a, _ in edges]
    cols = [b for _, b in edges]
    graph = sparse.coo_matrix((np.ones(len(edges)), (rows, cols)), shape=(size, size))
    expected_count, expected = connected_components(graph, directed=False)
    count, labels = edge_components(size, rows, cols)
    assert count == expected_count
    np.testing.assert_array_equal(labels, expected)


def test_bad_input_is_named() -> None:
    with pytest.raises(ValueError, match="mask"):
        label_cells(np.zeros(3, bool))
    with pytest.raises(ValueError, match="node indices"):
        edge_components(2, [0], [5])
