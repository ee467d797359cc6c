"""SignGraph: the encoding, the image and action queries, views, caches and cycles."""

from __future__ import annotations

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kb.graph import SignGraph, operator_label
from kb.model import (
    ActionCall,
    AgentSpec,
    CausalMatrix,
    KnowledgeBase,
    Literal,
    Meaning,
    Operator,
    Point,
    Sign,
    SignLink,
    World,
)


@pytest.fixture(scope="module")
def a1(world: World) -> SignGraph:
    return SignGraph.of_kb(world.knowledge_base("A1"))


@pytest.fixture(scope="module")
def a2(world: World) -> SignGraph:
    return SignGraph.of_kb(world.knowledge_base("A2"))


# ---- encoding ------------------------------------------------------------------------------


def test_image_matrix_of_an_obstacle_is_encoded_as_matrix_columns_and_links(a1: SignGraph) -> None:
    g = a1.graph
    sign = ("sign", "obstacle 1")
    matrices = [m for m in g.successors(sign) if m[0] == "matrix"]
    assert len(matrices) == 1
    (matrix,) = matrices
    assert (
        g.nodes[matrix].items()
        >= {
            "kind": "matrix",
            "owner": "obstacle 1",
            "component": "image",
            "index": 0,
            "agent": None,
            "procedural": False,
        }.items()
    )
    columns = sorted(g.successors(matrix), key=lambda c: g.nodes[c]["index"])
    assert [list(g.successors(c)) for c in columns] == [[("sign", "place X6")], [("sign", "ot1")]]
    assert all(g.nodes[c]["role"] == "condition" for c in columns)
    assert g.edges[sign, ("sign", "obstacle")]["kind"] == "isa"
    assert g.edges[matrix, columns[0]]["kind"] == "column"
    assert g.edges[columns[1], ("sign", "ot1")]["kind"] == "link"


def test_geometry_is_an_attribute_of_its_column(a1: SignGraph) -> None:
    g = a1.graph
    (matrix,) = [m for m in g.successors(("sign", "place X4")) if m[0] == "matrix"]
    (column,) = g.successors(matrix)
    assert g.nodes[column]["literals"] == (Point(5, 8),)
    assert g.out_degree(column) == 0


def test_procedural_matrix_splits_columns_into_conditions_and_effects(a1: SignGraph) -> None:
    g = a1.graph
    (matrix,) = [m for m in g.successors(("sign", "destroy")) if g.nodes[m].get("component") == "significance"]
    assert g.nodes[matrix]["procedural"] and g.nodes[matrix]["action"] == "destroy"
    columns = sorted((c for c in g.successors(matrix) if c[0] == "column"), key=lambda c: g.nodes[c]["index"])
    assert [g.nodes[c]["role"] for c in columns] == ["condition", "condition", "effect", "effect"]
    assert [g.nodes[c]["variables"] for c in columns] == [("a", "p"), ("o", "p"), ("a", "p"), ("o",)]
    assert list(g.successors(columns[3])) == [("sign", "empty")]
    types = {t: g.edges[matrix, t]["variables"] for t in g.successors(matrix) if t[0] == "sign"}
    assert types == {("sign", "agent"): ("a",), ("sign", "obstacle"): ("o",), ("sign", "place"): ("p",)}


def test_meaning_matrices_carry_their_agent_and_decomposition_steps(a1: SignGraph) -> None:
    g = a1.graph
    (meaning,) = [m for m in g.successors(("sign", "move 1")) if g.nodes[m].get("component") == "meaning"]
    assert g.nodes[meaning]["agent"] == "A1"
    assert g.edges[meaning, ("sign", "move 3")] == {"kind": "step", "positions": (0, 1)}


def test_linked_names_without_a_sign_are_undefined_nodes() -> None:
    kb = KnowledgeBase("A1", (Sign("x", isa=("ghost",)),), ())
    graph = SignGraph.of_kb(kb)
    assert graph.graph.nodes[("sign", "ghost")]["defined"] is False
    assert graph.image_ancestors("x") == frozenset({"ghost"})
    assert graph.image_ancestors("ghost") == frozenset()


def test_the_same_input_builds_the_same_graph(world: World) -> None:
    first = SignGraph.of_world(world).graph
    second = SignGraph.of_world(world).graph
    assert list(first.nodes(data=True)) == list(second.nodes(data=True))
    assert list(first.edges(data=True)) == list(second.edges(data=True))


# ---- image hierarchy -----------------------------------------------------------------------


def test_image_ancestors_follow_isa_and_image_features(a1: SignGraph) -> None:
    assert a1.image_ancestors("obstacle 1") == {"obstacle", "place X6", "place", "ot1", "obstacle_type"}
    assert a1.image_ancestors("I") == {"A1", "agent"}
    assert a1.image_ancestors("agent") == frozenset()


def test_has_type(a1: SignGraph) -> None:
    assert a1.has_type("obstacle 1", "obstacle")
    assert a1.has_type("obstacle 2", "ot1")
    assert a1.has_type("A2", "agent")
    assert a1.has_type("place", "place")
    assert not a1.has_type("place X4", "obstacle")
    assert not a1.has_type("obstacle", "obstacle 1")
    assert not a1.has_type("no such sign", "place")


def test_instances_of_are_sorted_and_exclude_the_type(a1: SignGraph) -> None:
    assert a1.instances_of("agent") == ("A1", "A2", "I")
    assert a1.instances_of("ot1") == ("obstacle 1", "obstacle 2")
    assert a1.instances_of("obstacle") == ("obstacle 1", "obstacle 2")
    # An image feature is an image link: an obstacle's place makes it an instance of place.
    assert a1.instances_of("place") == (
        "obstacle 1",
        "obstacle 2",
        "place X1",
        "place X4",
        "place X5",
        "place X6",
        "place Y3",
    )
    assert a1.instances_of("empty") == ()


def test_mentioned_by_lists_the_image_columns_linking_to_a_sign(a1: SignGraph) -> None:
    assert a1.mentioned_by("ot1") == (("obstacle 1", 0, 1), ("obstacle 2", 0, 1))
    assert a1.mentioned_by("place X6") == (("obstacle 1", 0, 0),)
    # isa is not a column, and significance columns are not image columns
    assert a1.mentioned_by("obstacle") == ()
    assert a1.mentioned_by("empty") == ()


def test_image_cycles_terminate_and_exclude_the_sign_itself() -> None:
    signs = (Sign("a", isa=("b",)), Sign("b", isa=("c",)), Sign("c", isa=("a", "d")), Sign("d"))
    graph = SignGraph.of_kb(KnowledgeBase("A1", signs, ()))
    assert graph.image_ancestors("a") == {"b", "c", "d"}
    assert graph.image_ancestors("c") == {"a", "b", "d"}
    assert graph.instances_of("a") == ("b", "c")
    assert graph.instances_of("d") == ("a", "b", "c")


def test_deep_hierarchies_need_no_recursion() -> None:
    signs = (Sign("s0"), *(Sign(f"s{i}", isa=(f"s{i - 1}",)) for i in range(1, 5000)))
    graph = SignGraph.of_kb(KnowledgeBase("A1", signs, ()))
    assert len(graph.image_ancestors("s4999")) == 4999
    assert len(graph.instances_of("s0")) == 4999


NAMES = [f"n{i}" for i in range(8)]


@st.composite
def linked_signs(draw: st.DrawFn) -> tuple[Sign, ...]:
    """Signs over a small name pool with random isa links and image columns (cycles included)."""
    names = draw(st.lists(st.sampled_from(NAMES), unique=True, min_size=1))
    link = st.sampled_from(NAMES)
    signs = []
    for name in names:
        isa = tuple(draw(st.lists(link, max_size=2, unique=True)))
        matrices = draw(st.lists(st.lists(st.lists(link.map(SignLink), max_size=2), max_size=2), max_size=2))
        signs.append(Sign(name, isa=isa, image=tuple(CausalMatrix(tuple(map(tuple, m))) for m in matrices)))
    return tuple(signs)


def _oracle(signs: tuple[Sign, ...]) -> nx.DiGraph:
    links = nx.DiGraph()
    links.add_nodes_from(s.name for s in signs)
    links.add_edges_from((s.name, target) for s in signs for target in s.image_links())
    return links


@settings(max_examples=150, deadline=None, database=None)
@given(linked_signs(), st.permutations(NAMES))
def test_queries_agree_with_plain_reachability_in_any_query_order(signs: tuple[Sign, ...], order: list[str]) -> None:
    graph = SignGraph.of_kb(KnowledgeBase("A1", signs, ()))
    oracle = _oracle(signs)
    defined = {s.name for s in signs}
    for name in order:  # the query order decides which closures are cached first
        expected = nx.descendants(oracle, name) - {name} if name in defined else set()
        assert graph.image_ancestors(name) == expected
    for name in order:
        expected = sorted(s for s in defined if s != name and name in nx.descendants(oracle, s))
        assert graph.instances_of(name) == tuple(expected)
        mentions = sorted(
            (s.name, m, c)
            for s in signs
            for m, matrix in enumerate(s.image)
            for c, column in enumerate(matrix.columns)
            if SignLink(name) in column
        )
        assert graph.mentioned_by(name) == tuple(mentions)


# ---- views ---------------------------------------------------------------------------------


@settings(max_examples=100, deadline=None, database=None)
@given(linked_signs(), linked_signs(), linked_signs())
def test_every_world_view_equals_its_knowledge_base_graph(
    common: tuple[Sign, ...], own1: tuple[Sign, ...], own2: tuple[Sign, ...]
) -> None:
    world = World(
        signs=common,
        agents=(AgentSpec("B1", "x", (0, 0)), AgentSpec("B2", "x", (0, 0))),
        specific=(("B1", own1), ("B2", own2)),
    )
    graph = SignGraph.of_world(world)
    for agent in ("B1", "B2"):
        alone = SignGraph.of_kb(world.knowledge_base(agent))
        for name in NAMES:
            assert graph.image_ancestors(name, agent=agent) == alone.image_ancestors(name)
            assert graph.instances_of(name, agent=agent) == alone.instances_of(name)
            assert graph.mentioned_by(name, agent=agent) == alone.mentioned_by(name)
    common_only = SignGraph.of_kb(KnowledgeBase("B0", common, ()))
    for name in NAMES:
        assert graph.image_ancestors(name) == common_only.image_ancestors(name)
        assert graph.instances_of(name) == common_only.instances_of(name)


def test_world_graph_keys_specific_signs_by_agent(world: World) -> None:
    graph = SignGraph.of_world(world)
    assert ("sign", "I", "A1") in graph.graph and ("sign", "I", "A2") in graph.graph
    assert ("sign", "I") not in graph.graph
    assert graph.instances_of("agent") == ("A1", "A2")
    assert graph.instances_of("agent", agent="A2") == ("A1", "A2", "I")
    assert graph.image_ancestors("I", agent="A2") == {"A2", "agent"}
    assert graph.performable("A1") == {"move", "move 1", "move 3"}
    assert graph.performable("A2") == {"move", "destroy"}


def test_specific_signs_of_two_agents_do_not_clash() -> None:
    common = (Sign("obstacle"), Sign("wall"), Sign("obstacle 3", isa=("obstacle",)))
    world = World(
        signs=common,
        agents=(AgentSpec("A1", "x", (0, 0)), AgentSpec("A2", "x", (0, 0))),
        specific=(("A1", (Sign("obstacle 3", isa=("wall",)),)), ("A2", ())),
    )
    graph = SignGraph.of_world(world)
    assert graph.image_ancestors("obstacle 3") == {"obstacle"}
    assert graph.image_ancestors("obstacle 3", agent="A1") == {"wall"}
    assert graph.image_ancestors("obstacle 3", agent="A2") == {"obstacle"}
    assert graph.instances_of("wall", agent="A1") == ("obstacle 3",)
    assert graph.instances_of("wall", agent="A2") == ()


def test_world_views_equal_the_knowledge_base_graphs(world: World) -> None:
    graph = SignGraph.of_world(world)
    for agent in world.agent_names:
        kb = world.knowledge_base(agent)
        alone = SignGraph.of_kb(kb)
        for sign in kb.signs:
            assert graph.image_ancestors(sign.name, agent=agent) == alone.image_ancestors(sign.name)
            assert graph.instances_of(sign.name, agent=agent) == alone.instances_of(sign.name)
            assert graph.mentioned_by(sign.name, agent=agent) == alone.mentioned_by(sign.name)
        assert graph.performable(agent) == alone.performable(agent)
        assert graph.askable(agent) == alone.askable(agent)


def test_a_knowledge_base_graph_answers_only_for_its_agent(a1: SignGraph) -> None:
    with pytest.raises(KeyError, match="A1's knowledge base has no view of agent 'A2'"):
        a1.performable("A2")
    with pytest.raises(KeyError, match="no view of agent 'A3'"):
        a1.image_ancestors("place", agent="A3")
    assert a1.image_ancestors("I", agent="A1") == a1.image_ancestors("I")


# ---- what an agent can do ------------------------------------------------------------------


def test_performable_and_askable(a1: SignGraph, a2: SignGraph) -> None:
    assert a1.performable("A1") == {"move", "move 1", "move 3"}
    assert a2.performable("A2") == {"move", "destroy"}
    assert a1.askable("A1") == {"destroy": ("A2",), "move": ("A2",)}
    assert list(a2.askable("A2")) == ["move", "move 1", "move 3"]
    only_by_asking = set(a1.askable("A1")) - a1.performable("A1")
    assert only_by_asking == {"destroy"}


def test_meanings_of_another_agent_are_invisible(a1: SignGraph, a2: SignGraph) -> None:
    assert a1.meanings_of("A1", "destroy") == ()
    assert [m.constraints[0].type for m in a2.meanings_of("A2", "destroy")] == ["ot1"]


def test_askable_lists_helpers_in_declaration_order() -> None:
    from kb.model import Capability

    members = tuple(AgentSpec(n, "x", (0, 0), capabilities=(Capability("destroy"),)) for n in ("B", "A", "C"))
    graph = SignGraph.of_kb(KnowledgeBase("A", (Sign("destroy"),), members))
    assert graph.askable("A") == {"destroy": ("B", "C")}


# ---- action hierarchy ----------------------------------------------------------------------


def test_action_hierarchy_of_an_operator_meaning(a2: SignGraph) -> None:
    tree = a2.action_hierarchy("A2", "destroy")
    assert tree.graph["root"] == ("action", "destroy")
    assert list(nx.topological_sort(tree)) == [
        ("action", "destroy"),
        ("meaning", "destroy", 0),
        ("operator", "destroy", 0),
    ]
    assert tree.nodes[("operator", "destroy", 0)]["label"] == "skill destroy"
    assert tree.nodes[("action", "destroy")]["own"] is True


def test_action_hierarchy_expands_decompositions_through_own_meanings(a1: SignGraph) -> None:
    tree = a1.action_hierarchy("A1", "move 1")
    assert set(tree.edges) == {
        (("action", "move 1"), ("meaning", "move 1", 0)),
        (("meaning", "move 1", 0), ("action", "move 3")),
        (("action", "move 3"), ("meaning", "move 3", 0)),
        (("meaning", "move 3", 0), ("operator", "move 3", 0)),
    }
    step = tree.edges[("meaning", "move 1", 0), ("action", "move 3")]
    assert step["positions"] == (0, 1)
    assert [c.arguments[2] for c in step["calls"]][:1] == [SignLink("place X6")]
    assert tree.nodes[("operator", "move 3", 0)]["operator"] == Operator("path", "theta")


def test_sub_actions_without_own_meaning_are_leaves() -> None:
    top = Sign("fetch", meanings=(Meaning("A1", "fetch", steps=(ActionCall("move"), ActionCall("destroy"))),))
    move = Sign("move", meanings=(Meaning("A1", "move", operator=Operator("path", "auto")),))
    graph = SignGraph.of_kb(KnowledgeBase("A1", (top, move, Sign("destroy")), ()))
    tree = graph.action_hierarchy("A1", "fetch")
    assert tree.nodes[("action", "destroy")]["own"] is False
    assert tree.out_degree(("action", "destroy")) == 0
    assert tree.nodes[("action", "move")]["own"] is True
    empty = graph.action_hierarchy("A1", "unknown")
    assert list(empty.nodes(data="defined")) == [(("action", "unknown"), False)]


def test_shared_sub_actions_are_not_cycles() -> None:
    def decomposed(name: str, *subs: str) -> Sign:
        return Sign(name, meanings=(Meaning("A1", name, steps=tuple(ActionCall(s) for s in subs)),))

    leaf = Sign("d", meanings=(Meaning("A1", "d", operator=Operator("skill", "push")),))
    signs = (decomposed("a", "b", "c"), decomposed("b", "d"), decomposed("c", "d", "b"), leaf)
    tree = SignGraph.of_kb(KnowledgeBase("A1", signs, ())).action_hierarchy("A1", "a")
    assert nx.is_directed_acyclic_graph(tree)
    assert tree.in_degree(("action", "d")) == 2


@pytest.mark.parametrize(
    ("decompositions", "message"),
    [
        ({"a": ["a"]}, "A1's decomposition of 'a' is cyclic: 'a' -> 'a'"),
        ({"a": ["b"], "b": ["c"], "c": ["b"]}, "A1's decomposition of 'a' is cyclic: 'b' -> 'c' -> 'b'"),
        ({"a": ["x", "b"], "b": ["a"], "x": []}, "A1's decomposition of 'a' is cyclic: 'a' -> 'b' -> 'a'"),
    ],
)
def test_decomposition_cycles_are_reported(decompositions: dict[str, list[str]], message: str) -> None:
    signs = []
    for name, subs in decompositions.items():
        meaning = (
            Meaning("A1", name, steps=tuple(ActionCall(s) for s in subs))
            if subs
            else Meaning("A1", name, operator=Operator("skill", "wait"))
        )
        signs.append(Sign(name, meanings=(meaning,)))
    graph = SignGraph.of_kb(KnowledgeBase("A1", tuple(signs), ()))
    with pytest.raises(ValueError) as error:
        graph.action_hierarchy("A1", "a")
    assert str(error.value) == message


def test_long_decomposition_chains_need_no_recursion() -> None:
    n = 3000
    signs = [Sign(f"a{i}", meanings=(Meaning("A1", f"a{i}", steps=(ActionCall(f"a{i + 1}"),)),)) for i in range(n)]
    signs.append(Sign(f"a{n}", meanings=(Meaning("A1", f"a{n}", operator=Operator("skill", "x")),)))
    tree = SignGraph.of_kb(KnowledgeBase("A1", tuple(signs), ())).action_hierarchy("A1", "a0")
    assert tree.number_of_nodes() == 2 * (n + 1) + 1


# ---- operator labels -----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("operator", "label"),
    [
        (Operator("path", "lian", (("alpha", 30), ("delta", 4))), "path lian(alpha=30, delta=4)"),
        (Operator("path", "theta"), "path theta"),
        (Operator("skill", "destroy"), "skill destroy"),
        (Operator("message", ""), "message"),
        (
            Operator("path", "lian", (("alpha", 22.5), ("smooth", True), ("ladder", (30, 45.0)))),
            "path lian(alpha=22.5, smooth=true, ladder=(30, 45))",
        ),
        (Operator("path", "lian", (("alpha", 30.0), ("delta", 1e-7))), "path lian(alpha=30, delta=1e-07)"),
        # infinity as the text that reads back as it (it said inf)
        (Operator("path", "lian", (("delta", float("inf")),)), "path lian(delta=1e999)"),
        (Operator("skill", "say", (("text", "hello world"),)), 'skill say(text="hello world")'),
    ],
)
def test_operator_label(operator: Operator, label: str) -> None:
    assert operator_label(operator) == label


def test_literal_features_never_become_links() -> None:
    sign = Sign("s", image=(CausalMatrix(((Literal("ot1"), SignLink("ot1")),)),))
    graph = SignGraph.of_kb(KnowledgeBase("A1", (sign, Sign("ot1")), ()))
    (matrix,) = graph.graph.successors(("sign", "s"))
    (column,) = graph.graph.successors(matrix)
    assert graph.graph.nodes[column]["literals"] == (Literal("ot1"),)
    assert list(graph.graph.successors(column)) == [("sign", "ot1")]
