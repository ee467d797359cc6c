"""What every compiled grid search kernel keeps to: its status codes and the binary heap.

The heap holds ``(f, g, item)`` entries ordered by f ascending, then g descending (deeper first),
then item ascending, which makes every search deterministic.  Its arrays, like the other buffers a
kernel works in, are given to it (:class:`grid.search.Scratch` owns them) and never grown by it.
"""

from __future__ import annotations

import numpy as np

from grid._jit import njit

# Kernel status codes.  A kernel never allocates its growable buffers (heap, LIAN's state pool and
# node arrays): when one is full it stops with the status of that buffer, and the caller grows it
# and runs the query again from the start (the search is deterministic, so the answer is the one an
# unbounded buffer would give; the buffers are kept, so this happens on a planner's first large
# queries only).  Returning only the path keeps the call's fixed cost low: numba boxes every array
# a kernel returns, about a microsecond each.
FOUND = 0
EXHAUSTED = 1
STEP_LIMIT = 2
FULL_HEAP = 3
FULL_NODES = 4
FULL_POOL = 5

# A count kept as np.int64 inside the kernels (a literal 0 would make numba compile a variant
# of the helper it is passed to per literal value).
Index = int | np.int64


@njit(cache=True)
def _before(f1: float, g1: float, v1: Index, f2: float, g2: float, v2: Index) -> bool:
    if f1 != f2:
        return f1 < f2
    if g1 != g2:
        return g1 > g2
    return bool(v1 < v2)


@njit(cache=True)
def heap_push(hf: np.ndarray, hg: np.ndarray, hv: np.ndarray, n: Index, f: float, g: float, v: Index) -> None:
    """Insert an entry into a heap of size ``n``; the arrays must have room (``n < len(hf)``).

    Examples
    --------
    >>> hf, hg, hv = np.empty(2), np.empty(2), np.empty(2, np.int64)
    >>> heap_push(hf, hg, hv, 0, 5.0, 1.0, 7)
    >>> heap_push(hf, hg, hv, 1, 3.0, 0.0, 8)
    >>> heap_pop(hf, hg, hv, 2)
    (3.0, 0.0, 8)
    """
    i = n
    while i > 0:
        p = (i - 1) >> 1
        if _before(f, g, v, hf[p], hg[p], hv[p]):
            hf[i] = hf[p]
            hg[i] = hg[p]
            hv[i] = hv[p]
            i = p
        else:
            break
    hf[i] = f
    hg[i] = g
    hv[i] = v


@njit(cache=True)
def heap_pop(hf: np.ndarray, hg: np.ndarray, hv: np.ndarray, n: Index) -> tuple[float, float, int]:
    """Remove the first entry of a heap of size ``n`` (> 0); returns ``(f, g, item)``.

    The caller decrements its size; see :func:`heap_push` for an example.
    """
    f0 = hf[0]
    g0 = hg[0]
    v0 = hv[0]
    n -= 1
    f = hf[n]
    g = hg[n]
    v = hv[n]
    i = 0
    while True:
        c = 2 * i + 1
        if c >= n:
            break
        if c + 1 < n and _before(hf[c + 1], hg[c + 1], hv[c + 1], hf[c], hg[c], hv[c]):
            c += 1
        if _before(hf[c], hg[c], hv[c], f, g, v):
            hf[i] = hf[c]
            hg[i] = hg[c]
            hv[i] = hv[c]
            i = c
        else:
            break
    if n > 0:
        hf[i] = f
        hg[i] = g
        hv[i] = v
    return f0, g0, v0
