"""A small directed graph of "must happen before" edges: the common plan's DAG and the waits between
members.

The engine asks few questions of these graphs (what comes before and after a node, an order that
respects every edge, a cycle if there is one, whether one node leads to another), on graphs of a
few hundred nodes, in every ``signworld plan``. networkx answers them too, but importing it costs
more than a whole small plan (~0.1 s); :meth:`DependencyGraph.to_networkx` gives a networkx copy
for its other algorithms.

Nodes and each node's edges keep the order they were added in, and every answer follows that
order, so the results are deterministic: the cycle :meth:`~DependencyGraph.find_cycle` reports is
the one networkx's ``find_cycle`` reports for the same graph.

Examples
--------
>>> graph = DependencyGraph([("A1.1", "m1"), ("m1", "A2.1"), ("A2.1", "A1.2")])
>>> graph.topological_order()
['A1.1', 'm1', 'A2.1', 'A1.2']
>>> graph.find_cycle() is None, graph.has_path("A1.1", "A1.2")
(True, True)
>>> graph.add_edge("A1.2", "A1.1")
>>> graph.find_cycle()
['A1.1', 'm1', 'A2.1', 'A1.2']
"""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable, Iterable, Iterator
from typing import TYPE_CHECKING, Generic, TypeVar

if TYPE_CHECKING:
    import networkx as nx

N = TypeVar("N", bound=Hashable)


class DependencyGraph(Generic[N]):
    """Nodes and directed edges ``before -> after``; adding an edge adds its missing nodes.

    Parameters
    ----------
    edges : iterable of (node, node)
        The first edges, in order.

    Examples
    --------
    >>> graph = DependencyGraph([(1, 2), (1, 3)])
    >>> list(graph), list(graph.successors(1)), list(graph.predecessors(3)), graph.edges
    ([1, 2, 3], [2, 3], [1], [(1, 2), (1, 3)])
    """

    def __init__(self, edges: Iterable[tuple[N, N]] = ()) -> None:
        # node -> its successors (predecessors), as dicts with no values: ordered sets
        self._after: dict[N, dict[N, None]] = {}
        self._before: dict[N, dict[N, None]] = {}
        for before, after in edges:
            self.add_edge(before, after)

    def add_node(self, node: N) -> None:
        """Add ``node`` unless it is there (a node keeps its first position)."""
        if node not in self._after:
            self._after[node] = {}
            self._before[node] = {}

    def add_edge(self, before: N, after: N) -> None:
        """Add the edge ``before -> after`` (and its nodes), unless it is there."""
        self.add_node(before)
        self.add_node(after)
        self._after[before][after] = None
        self._before[after][before] = None

    def copy(self) -> DependencyGraph[N]:
        """A graph with the same nodes and edges, in the same order, that can change on its own."""
        copied: DependencyGraph[N] = DependencyGraph()
        copied._after = {node: dict(after) for node, after in self._after.items()}
        copied._before = {node: dict(before) for node, before in self._before.items()}
        return copied

    def __contains__(self, node: object) -> bool:
        return node in self._after

    def __iter__(self) -> Iterator[N]:
        return iter(self._after)

    def __len__(self) -> int:
        return len(self._after)

    def __repr__(self) -> str:
        return f"DependencyGraph with {len(self)} nodes and {len(self.edges)} edges"

    @property
    def edges(self) -> list[tuple[N, N]]:
        """Every edge ``(before, after)``, by node, then in the order added."""
        return [(before, after) for before, nodes in self._after.items() for after in nodes]

    def successors(self, node: N) -> Iterator[N]:
        """The nodes right after ``node``; ``KeyError`` if it is not in the graph."""
        return iter(self._after[node])

    def predecessors(self, node: N) -> Iterator[N]:
        """The nodes right before ``node``; ``KeyError`` if it is not in the graph."""
        return iter(self._before[node])

    def in_degree(self, node: N) -> int:
        """How many nodes come right before ``node``."""
        return len(self._before[node])

    def has_edge(self, before: N, after: N) -> bool:
        return before in self._after and after in self._after[before]

    def has_path(self, source: N, target: N) -> bool:
        """Whether edges lead from ``source`` to ``target`` (a node leads to itself).

        Examples
        --------
        >>> graph = DependencyGraph([("a", "b"), ("c", "b")])
        >>> graph.has_path("a", "b"), graph.has_path("a", "c")
        (True, False)
        """
        seen = {source}
        todo = [source]
        while todo:
            node = todo.pop()
            if node == target:
                return True
            for after in self._after[node]:
                if after not in seen:
                    seen.add(after)
                    todo.append(after)
        return False

    def find_cycle(self) -> list[N] | None:
        """The nodes of a cycle in edge order, or None when the graph is acyclic.

        The cycle is the first one a depth-first search meets (roots in node order, successors in
        edge order), from the node the search met again: the one networkx's ``find_cycle`` finds.

        Examples
        --------
        >>> DependencyGraph([(0, 1), (1, 2), (2, 1), (2, 0)]).find_cycle()
        [1, 2]
        """
        finished: set[N] = set()
        for root in self._after:
            if root in finished:
                continue
            path = [root]
            on_path = {root}
            unexplored = [iter(self._after[root])]  # the rest of each path node's successors
            while unexplored:
                for after in unexplored[-1]:
                    if after in on_path:
                        return path[path.index(after) :]
                    if after not in finished:
                        path.append(after)
                        on_path.add(after)
                        unexplored.append(iter(self._after[after]))
                        break
                else:  # every successor explored: back up
                    unexplored.pop()
                    done = path.pop()
                    on_path.remove(done)
                    finished.add(done)
        return None

    def topological_order(self) -> list[N]:
        """Every node after all the nodes before it: Kahn's algorithm, the nodes that are ready
        taken in the order they became ready (first the sources, in node order).

        Raises
        ------
        ValueError
            When the graph has a cycle (:meth:`find_cycle` names it).
        """
        waiting = {node: len(before) for node, before in self._before.items()}
        ready = deque(node for node, count in waiting.items() if count == 0)
        order: list[N] = []
        while ready:
            node = ready.popleft()
            order.append(node)
            for after in self._after[node]:
                waiting[after] -= 1
                if waiting[after] == 0:
                    ready.append(after)
        if len(order) < len(waiting):
            raise ValueError(f"the graph has a cycle: {self.find_cycle()}")
        return order

    def is_acyclic(self) -> bool:
        """Whether no edges lead from a node back to itself."""
        return self.find_cycle() is None

    def to_networkx(self) -> nx.DiGraph[N]:
        """The same graph as a ``networkx.DiGraph`` (same node and edge order), for networkx's
        algorithms.

        Examples
        --------
        >>> DependencyGraph([("a", "b")]).to_networkx().number_of_edges()
        1
        """
        import networkx as nx

        graph: nx.DiGraph[N] = nx.DiGraph()
        graph.add_nodes_from(self._after)
        graph.add_edges_from(self.edges)
        return graph


__all__ = ["DependencyGraph"]
