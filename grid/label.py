"""Connected components without scipy: a numba flood fill over cells, a union-find over an edge list.

Importing scipy costs about 0.3 s, more than a whole case-study plan; these kernels give the same
numbering as ``scipy.ndimage.label`` (components in raster order of their first cell) and as
``scipy.sparse.csgraph.connected_components`` (components in order of their smallest node), so
callers see identical results.

Examples
--------
>>> import numpy as np
>>> labels, n = label_cells(np.array([[1, 0, 1], [1, 0, 1]], bool))
>>> n, labels.tolist()
(2, [[1, 0, 2], [1, 0, 2]])
"""

from __future__ import annotations

from typing import Any

import numpy as np

from grid._jit import njit

# 4-neighbours first, then the diagonals
_DX = np.array([1, -1, 0, 0, 1, -1, 1, -1], dtype=np.int64)
_DY = np.array([0, 0, 1, -1, 1, 1, -1, -1], dtype=np.int64)


@njit(cache=True)
def _root(parent: np.ndarray, i: int | np.int64) -> int:
    while parent[i] != i:
        parent[i] = parent[parent[i]]  # path halving keeps the trees flat
        i = parent[i]
    return int(i)


@njit(cache=True)
def _join(parent: np.ndarray, a: int, b: int | np.int64) -> None:
    ra = _root(parent, a)
    rb = _root(parent, b)
    if ra < rb:
        parent[rb] = ra
    elif rb < ra:
        parent[ra] = rb


@njit(cache=True)
def _number(parent: np.ndarray, member: np.ndarray, first: int) -> tuple[np.ndarray, int]:
    # Label ``first``, ``first + 1``, ... in order of each component's smallest member (the root,
    # since joins keep the smaller index as root); non-members get ``first - 1``.
    n = parent.shape[0]
    labels = np.full(n, first - 1, np.int64)
    count = 0
    for i in range(n):
        if member[i]:
            r = _root(parent, i)
            if r == i:
                labels[i] = first + count
                count += 1
            else:
                labels[i] = labels[r]
    return labels, count


@njit(cache=True)
def _edge_kernel(size: int, rows: np.ndarray, cols: np.ndarray) -> tuple[np.ndarray, int]:
    parent = np.arange(size)
    for k in range(rows.shape[0]):
        _join(parent, rows[k], cols[k])
    return _number(parent, np.ones(size, np.bool_), 0)


@njit(cache=True)
def merge_freed_kernel(labels: np.ndarray, alias: np.ndarray, freed: np.ndarray, width: int, height: int) -> np.ndarray:
    """Update 4-connected free-cell labels in place after the cells ``freed`` became free.

    ``labels`` (flat) holds component ids, 0 for blocked cells; the component of a free cell is
    ``alias[labels[c]]`` (``alias`` is resolved: ``alias[alias[i]] == alias[i]``).  Each freed cell
    gets a fresh id and is joined with its free 4-neighbours; the returned alias (longer by
    ``len(freed)``) says which components merged.  The work is proportional to the freed cells and
    the number of components, not to the grid.
    """
    n_old = alias.shape[0]
    parent = np.empty(n_old + freed.shape[0], np.int64)
    for i in range(n_old):
        parent[i] = alias[i]
    for k in range(freed.shape[0]):
        parent[n_old + k] = n_old + k
        labels[freed[k]] = n_old + k
    for k in range(freed.shape[0]):
        c = freed[k]
        x = c % width
        y = c // width
        for j in range(4):
            nx = x + (1 if j == 0 else -1 if j == 1 else 0)
            ny = y + (1 if j == 2 else -1 if j == 3 else 0)
            if nx < 0 or ny < 0 or nx >= width or ny >= height:
                continue
            other = np.int64(labels[ny * width + nx])  # one variant of _join
            if other > 0:
                _join(parent, n_old + k, other)
    for i in range(parent.shape[0]):
        parent[i] = _root(parent, i)
    return parent


@njit(cache=True)
def flood_labels_kernel(
    cells: np.ndarray, member: bool, labels: np.ndarray, seed: int, next_id: int, diagonal: bool
) -> int:
    """Label connected components by flood fill, in place; returns the next unused id.

    The cells to label are those with ``cells[y, x] == member`` (``member=False`` labels the free
    cells of a ``blocked`` grid without inverting it); ``labels`` (flat, int64) is 0 where no
    component is known yet.  With ``seed >= 0`` only the component of that cell is labelled (if it
    is not already), so the work is proportional to that component.  With ``seed < 0`` every
    unlabelled cell's component is, numbered in raster order of its first cell.  4-connected, or
    8-connected with ``diagonal``.
    """
    h, w = cells.shape
    flat = cells.ravel()
    lo = max(seed, 0)
    hi = seed + 1 if seed >= 0 else h * w
    steps = 8 if diagonal else 4
    stack = np.empty(0, np.int64)
    for s in range(lo, hi):
        if flat[s] != member or labels[s] != 0:
            continue
        if stack.shape[0] == 0:
            stack = np.empty(h * w, np.int64)  # untouched pages cost nothing
        label = next_id
        next_id += 1
        labels[s] = label
        stack[0] = s
        top = 1
        while top > 0:
            top -= 1
            c = stack[top]
            x = c % w
            y = c // w
            for j in range(steps):
                nx = x + _DX[j]
                ny = y + _DY[j]
                if nx < 0 or ny < 0 or nx >= w or ny >= h:
                    continue
                m = ny * w + nx
                if flat[m] == member and labels[m] == 0:
                    labels[m] = label
                    stack[top] = m
                    top += 1
    return next_id


def label_cells(mask: Any, *, diagonal: bool = False) -> tuple[np.ndarray, int]:
    """Connected components of the True cells of a 2-d mask.

    Parameters
    ----------
    mask : array_like of bool, shape (H, W)
    diagonal : bool
        8-connectivity when True, else 4-connectivity.

    Returns
    -------
    labels : numpy.ndarray of int64, shape (H, W)
        0 for False cells, components numbered 1, 2, ... in raster order of their first cell
        (as ``scipy.ndimage.label``).
    count : int

    Examples
    --------
    >>> import numpy as np
    >>> m = np.array([[1, 0], [0, 1]], bool)
    >>> label_cells(m)[1], label_cells(m, diagonal=True)[1]
    (2, 1)
    """
    array = np.ascontiguousarray(mask, dtype=np.bool_)
    if array.ndim != 2:
        raise ValueError(f"mask: expected a 2-d array, got shape {array.shape}")
    if array.flags.writeable:  # the kernel is compiled for read-only grids only (one variant)
        array = array.view()
        array.setflags(write=False)
    labels = np.zeros(array.size, np.int64)
    count = flood_labels_kernel(array, True, labels, -1, 1, bool(diagonal)) - 1
    return labels.reshape(array.shape), int(count)


def edge_components(size: int, rows: Any, cols: Any) -> tuple[int, np.ndarray]:
    """Connected components of an undirected graph on nodes ``0 .. size-1`` given by edges.

    Returns ``(count, labels)`` like ``scipy.sparse.csgraph.connected_components(directed=False)``:
    components numbered 0, 1, ... in order of their smallest node.

    Examples
    --------
    >>> edge_components(5, [3, 1], [4, 0])
    (3, array([0, 0, 1, 2, 2]))
    """
    r = np.ascontiguousarray(rows, dtype=np.int64)
    c = np.ascontiguousarray(cols, dtype=np.int64)
    if r.shape != c.shape or r.ndim != 1:
        raise ValueError("rows, cols: expected two 1-d sequences of the same length")
    if r.size and (min(r.min(), c.min()) < 0 or max(r.max(), c.max()) >= size):
        raise ValueError(f"rows, cols: node indices must lie in 0..{size - 1}")
    labels, count = _edge_kernel(int(size), r, c)
    return int(count), labels


__all__ = ["edge_components", "label_cells"]
