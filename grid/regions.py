"""The free regions of a grid under any set of removed obstacles, without a flood fill per set.

A coalition asks "which cells can an agent reach if these obstacles were gone?" for hundreds of
obstacle sets on one workspace. :class:`RemovalRegions` answers each with the same labels as
``label_cells(~grid.without(removed).blocked)`` (4-connected, numbered in raster order of each
region's first cell), from a decomposition computed once:

* the free regions of the grid with every obstacle standing;
* its blocked cells split into *pieces*: 4-connected cells covered by exactly the same obstacles
  (a cell is free once all of them are removed; cells blocked by something that is no obstacle
  never are);
* which pieces and regions touch.

A removal set then frees the pieces all of whose obstacles it contains, and the regions they
touch merge: the work is a union-find over those pieces plus one pass over the cells to write the
labels, not a flood over the grid.

Examples
--------
>>> import shapely
>>> from grid.raster import rasterize
>>> from grid.workspace import Obstacle, Workspace
>>> wall = Obstacle(0, shapely.box(2, 0, 3, 3), "door")  # splits a 5 x 3 workspace in two
>>> regions = RemovalRegions(rasterize(Workspace((0, 0, 5, 3), obstacles=(wall,))))
>>> regions.labels(()).tolist()
[[1, 1, 0, 2, 2], [1, 1, 0, 2, 2], [1, 1, 0, 2, 2]]
>>> regions.labels({0}).max()
np.int64(1)
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from grid.label import label_cells
from grid.raster import Grid


class RemovalRegions:
    """Free-region labels of ``grid`` with any obstacles removed (see the module docstring).

    Parameters
    ----------
    grid : Grid
        The grid the removals start from (its own removed obstacles stay removed).
    """

    def __init__(self, grid: Grid) -> None:
        self.shape = grid.blocked.shape
        height, width = self.shape
        blocked = grid.blocked.reshape(-1)
        base, regions = label_cells(~grid.blocked)
        node = base.reshape(-1).copy()  # regions are nodes 1..regions; pieces follow; 0: never free
        self._regions = regions
        self._base = _readonly(base)

        # the present obstacles covering each blocked cell, and whether they are all that blocks it
        cells = np.flatnonzero(blocked)
        which, owners = grid.covering(cells)
        present = ~np.isin(owners, np.fromiter(grid.removed, np.int64, len(grid.removed)))
        which, owners = which[present], owners[present]
        covers = np.bincount(which, minlength=len(cells))
        count = grid.count.reshape(-1)[cells]
        starts = np.concatenate(([0], np.cumsum(covers)))
        atoms: dict[tuple[int, ...], list[int]] = {}
        for k, cell in enumerate(cells.tolist()):
            if covers[k] == 0 or count[k] > covers[k]:
                continue  # blocked by more than obstacles (a wall of the map): never free
            atoms.setdefault(tuple(owners[starts[k] : starts[k + 1]].tolist()), []).append(cell)

        # each atom's cells split into 4-connected pieces
        covered_by: list[frozenset[int]] = []
        for ids, members in atoms.items():
            flat = np.asarray(members, np.int64)
            ys, xs = flat // width, flat % width
            y0, x0 = int(ys.min()), int(xs.min())
            mask = np.zeros((int(ys.max()) - y0 + 1, int(xs.max()) - x0 + 1), np.bool_)
            mask[ys - y0, xs - x0] = True
            pieces, count_pieces = label_cells(mask)
            first = regions + len(covered_by)
            node[flat] = first + pieces[ys - y0, xs - x0]
            covered_by.extend([frozenset(ids)] * count_pieces)
        nodes = regions + len(covered_by) + 1
        self._covered_by = covered_by  # piece index (node - regions - 1) -> its obstacles
        self._pieces_of: dict[int, list[int]] = {}
        for index, covering in enumerate(covered_by):
            for obstacle in covering:
                self._pieces_of.setdefault(obstacle, []).append(regions + 1 + index)

        # which nodes touch (4-neighbours); two regions never do, so each pair has a piece
        grid_nodes = node.reshape(height, width)
        pairs = [
            np.stack((grid_nodes[:, :-1].ravel(), grid_nodes[:, 1:].ravel())),
            np.stack((grid_nodes[:-1, :].ravel(), grid_nodes[1:, :].ravel())),
        ]
        edges = np.concatenate(pairs, axis=1)
        edges = edges[:, (edges[0] != edges[1]) & (edges[0] > 0) & (edges[1] > 0)]
        edges = np.unique(np.sort(edges, axis=0), axis=1)
        self._touching: dict[int, list[int]] = {}
        for a, b in edges.T.tolist():
            self._touching.setdefault(a, []).append(b)
            self._touching.setdefault(b, []).append(a)

        # each node's first cell in raster order (how label_cells numbers regions)
        order, first_cells = np.unique(node, return_index=True)
        self._first = np.zeros(nodes, np.int64)
        self._first[order] = first_cells
        self._node = node
        self._nodes = nodes

    def labels(self, removed: Iterable[int]) -> np.ndarray:
        """The labels of the free regions with ``removed`` gone: ``int64 [H, W]``, 0 for blocked
        cells, regions numbered 1, 2, ... in raster order of their first cell (read-only)."""
        removed = frozenset(removed)
        freed = sorted(
            {
                piece
                for obstacle in removed
                for piece in self._pieces_of.get(obstacle, ())
                if self._covered_by[piece - self._regions - 1] <= removed
            }
        )
        if not freed:
            return self._base
        parent: dict[int, int] = {}

        def root(i: int) -> int:
            while parent.get(i, i) != i:
                parent[i] = parent.get(parent[i], parent[i])
                i = parent[i]
            return i

        is_free = set(freed)
        for piece in freed:
            for other in self._touching.get(piece, ()):
                if other <= self._regions or other in is_free:
                    a, b = root(piece), root(other)
                    if a != b:
                        parent[max(a, b)] = min(a, b)
        root_of = np.arange(self._nodes)
        for i in list(parent):
            root_of[i] = root(i)
        active = np.concatenate((np.arange(1, self._regions + 1), np.asarray(freed, np.int64)))
        roots = root_of[active]
        first = np.full(self._nodes, np.iinfo(np.int64).max)
        np.minimum.at(first, roots, self._first[active])
        heads = np.unique(roots)
        rank = np.zeros(self._nodes, np.int64)
        rank[heads[np.argsort(first[heads], kind="stable")]] = np.arange(1, len(heads) + 1)
        number = np.zeros(self._nodes, np.int64)
        number[active] = rank[roots]
        return _readonly(number[self._node].reshape(self.shape))


def _readonly(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


__all__ = ["RemovalRegions"]
