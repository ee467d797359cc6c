"""The common plan's graph type: order, cycles and reachability as the planner asks them."""

from __future__ import annotations

import random

import networkx as nx
import pytest

from engine.dependency_graph import DependencyGraph


def test_nodes_and_edges_keep_the_order_they_were_added_in() -> None:
    graph = DependencyGraph([("b", "a")])
    graph.add_node("c")
    graph.add_edge("b", "c")
    graph.add_edge("b", "a")  # already there: nothing moves
    assert list(graph) == ["b", "a", "c"]
    assert graph.edges == [("b", "a"), ("b", "c")]
    assert list(graph.predecessors("c")) == ["b"] and graph.in_degree("a") == 1


def test_the_topological_order_puts_every_node_after_all_before_it() -> None:
    graph = DependencyGraph([("A1.1", "m1"), ("m1", "A2.2"), ("A2.1", "A2.2"), ("A2.2", "A1.2")])
    order = graph.topological_order()
    assert sorted(order) == sorted(graph)
    assert all(order.index(before) < order.index(after) for before, after in graph.edges)


def test_a_cycle_is_reported_from_the_node_met_again() -> None:
    graph = DependencyGraph([("A1.1", "A1.2"), ("A1.2", "m1"), ("m1", "A2.1"), ("A2.1", "A1.2")])
    assert graph.find_cycle() == ["A1.2", "m1", "A2.1"]
    assert not graph.is_acyclic()
    with pytest.raises(ValueError, match="cycle"):
        graph.topological_order()


def test_a_self_loop_is_a_cycle() -> None:
    assert DependencyGraph([(1, 1)]).find_cycle() == [1]


@pytest.mark.parametrize("seed", range(40))
def test_the_cycle_found_is_the_one_networkx_found(seed: int) -> None:
    # the failure texts ("cyclic waits: A1.2 -> m1 -> ...") name this cycle, as they did when the
    # common plan was a networkx graph
    rng = random.Random(seed)
    edges = [(rng.randrange(8), rng.randrange(8)) for _ in range(rng.randrange(1, 14))]
    ours = DependencyGraph(edges)
    theirs = ours.to_networkx()
    assert list(theirs.edges) == ours.edges
    try:
        expected = [u for u, _ in nx.find_cycle(theirs)]
    except nx.NetworkXNoCycle:
        expected = None
    assert ours.find_cycle() == expected


def test_a_path_follows_the_edges_forward_only() -> None:
    graph = DependencyGraph([("a", "b"), ("b", "c"), ("d", "c")])
    assert graph.has_path("a", "c") and graph.has_path("a", "a")
    assert not graph.has_path("c", "a") and not graph.has_path("a", "d")


def test_a_copy_changes_on_its_own() -> None:
    graph = DependencyGraph([("a", "b")])
    copied = graph.copy()
    copied.add_edge("b", "c")
    assert graph.edges == [("a", "b")] and "c" not in graph
    assert copied.edges == [("a", "b"), ("b", "c")]
