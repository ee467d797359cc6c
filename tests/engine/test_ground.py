"""Grounding: goal-driven binding, typed candidates, the A-step's own / message rules."""

from __future__ import annotations

import random
from dataclasses import replace

import pytest

from engine.ground import (
    MESSAGE,
    OWN,
    GroundAction,
    Grounder,
    ground_for_goal,
    key_matches,
    type_queries,
)
from kb import (
    AgentSpec,
    CausalMatrix,
    Constraint,
    KnowledgeBase,
    Meaning,
    Operator,
    Sign,
    SignLink,
    Variable,
    World,
    event,
    situation,
)

AGENTS = frozenset({"A1", "A2"})
PLACES = {"place X1", "place X4", "place X5", "place X6", "place Y3"}


def test_type_index_follows_isa_and_image_links(kb_a1: KnowledgeBase) -> None:
    types = type_queries(kb_a1)
    assert types.has_type("obstacle 1", "obstacle")
    assert types.has_type("obstacle 1", "ot1") and types.has_type("obstacle 1", "obstacle_type")
    assert types.has_type("obstacle 1", "place")  # its image links to "place X6"
    assert types.has_type("place", "place") and not types.has_type("place X4", "agent")
    assert set(types.instances_of("place")) == PLACES | {"obstacle 1", "obstacle 2"}
    assert "I" in types.instances_of("agent")  # I isa A1: the grounder must skip it


def test_move_to_the_goal_binds_actor_and_target_from_the_goal(kb_a1: KnowledgeBase) -> None:
    goal = situation(("A1", "place X1"))
    found = ground_for_goal(kb_a1, None, goal, AGENTS)
    assert found, "move covers the goal"
    for action, coverage in found:
        assert action.action == "move" and coverage == 1
        assert action.binding("a") == "A1" and action.binding("to") == "place X1"
        assert action.actor == "A1"
        assert action.add == goal
        assert action.pre == situation(("A1", action.binding("from")))
    sources = {action.binding("from") for action, _ in found}
    assert sources == PLACES | {"obstacle 1", "obstacle 2"}
    assert "I" not in {value for action, _ in found for _, value in action.bindings}


def test_the_best_candidate_makes_its_conditions_true(kb_a1: KnowledgeBase, start) -> None:
    found = ground_for_goal(kb_a1, None, situation(("A1", "place X1")), AGENTS, start=start)
    assert found[0][0].label() == 'move(A1, "place X4", "place X1")'


def test_a1_cannot_move_a2_without_asking(kb_a1: KnowledgeBase) -> None:
    goal = situation(("A2", "place X1"))
    asked = [(a, c) for a, c in ground_for_goal(kb_a1, None, goal, AGENTS) if a.action == "move"]
    assert asked and all(action.actor == "A2" for action, _ in asked)
    # the helper's own position is its business: ?from stays unbound and out of the conditions
    assert {action.bindings for action, _ in asked} == {(("a", "A2"), ("to", "place X1"))}
    assert asked[0][0].pre == frozenset()
    assert ground_for_goal(kb_a1, None, goal, AGENTS, may_ask=False) == []


def test_destroy_is_asked_of_a2_with_the_obstacle_place_from_the_start(kb_a1: KnowledgeBase, start) -> None:
    grounder = Grounder(kb_a1, AGENTS)
    found = grounder.ground(situation(("obstacle 1", "empty")), start)
    assert [c.action.label() for c in found] == ['destroy(A2, "obstacle 1", "place X6")']
    (candidate,) = found
    assert candidate.mode == MESSAGE and candidate.helper == "A2" and candidate.meaning is None
    assert candidate.action.pre == situation(("obstacle 1", "place X6"))
    assert candidate.action.add == situation(("A2", "place X6"), ("obstacle 1", "empty"))
    assert candidate.action.delete == situation(("obstacle 1", "place X6"))


def test_a2_destroys_with_its_own_meaning(kb_a2: KnowledgeBase, start) -> None:
    found = Grounder(kb_a2, AGENTS).ground(situation(("obstacle 2", "empty")), start)
    own = [c for c in found if c.mode == OWN]
    assert [c.action.label() for c in own] == ['destroy(A2, "obstacle 2", "place Y3")']
    assert own[0].meaning is not None and own[0].meaning.operator == Operator("skill", "destroy")
    assert own[0].action.pre == situation(("A2", "place Y3"), ("obstacle 2", "place Y3"))
    # A1 cannot destroy: A2 never asks it
    assert all(c.action.actor == "A2" for c in found)


def _with_ot2(world: World) -> World:
    """The case study plus "obstacle 3" of type ot2, which nobody can destroy."""
    extra = (
        Sign("ot2", isa=("obstacle_type",)),
        Sign("obstacle 3", isa=("obstacle",), image=(CausalMatrix(((SignLink("place X5"),), (SignLink("ot2"),))),)),
    )
    return replace(world, signs=world.signs + extra)


def test_where_constraints_restrict_who_can_destroy(relocation: World, start) -> None:
    world = _with_ot2(relocation)
    goal = situation(("obstacle 3", "empty"))
    start = start | situation(("obstacle 3", "place X5"))
    for agent in ("A1", "A2"):
        grounder = Grounder(world.knowledge_base(agent), AGENTS)
        assert grounder.ground(goal, start) == []
        assert not grounder.achievable(event("obstacle 3", "empty"))
        assert grounder.achievable(event("obstacle 1", "empty"))


def test_an_own_meaning_with_its_own_matrix_is_grounded_for_its_agent_only(
    move_significance,
) -> None:
    jump = Meaning(
        "A1",
        "move",
        operator=Operator("path", "theta"),
        matrix=CausalMatrix(((Variable("a"), SignLink("pad")),), ((Variable("a"), Variable("to")),), procedural=True),
    )
    signs = (
        Sign("agent"),
        Sign("place"),
        Sign("pad"),
        Sign("A1", isa=("agent",)),
        Sign("X1", isa=("place",)),
        Sign("X2", isa=("place",)),
        Sign("move", significance=(move_significance,), meanings=(jump,)),
    )
    kb = KnowledgeBase("A1", signs, (AgentSpec("A1", "X2", (0.0, 0.0)),))
    found = Grounder(kb, {"A1"}).ground(situation(("A1", "X1")))
    assert [c.action.pre for c in found] == [situation(("A1", "pad"))]
    assert found[0].meaning is jump


def test_columns_match_events_exactly_and_respect_types(kb_a1: KnowledgeBase) -> None:
    grounder = Grounder(kb_a1, AGENTS)
    assert grounder.ground(situation(("A1", "place X1", "place X4"))) == []
    assert grounder.ground(situation(("place X1", "place X4"))) == []  # nobody is an agent
    assert grounder.ground(situation(("A1",))) == []


def test_the_owner_link_of_a_significance_is_not_part_of_events(move_significance) -> None:
    linked = replace(
        move_significance,
        matrix=CausalMatrix(
            ((Variable("a"), Variable("from"), SignLink("move")),), ((Variable("a"), Variable("to")),), procedural=True
        ),
    )
    signs = (
        Sign("agent"),
        Sign("place"),
        Sign("A1", isa=("agent",)),
        Sign("X1", isa=("place",)),
        Sign("move", significance=(linked,), meanings=(Meaning("A1", "move", operator=Operator("path", "auto")),)),
    )
    kb = KnowledgeBase("A1", signs, ())
    (candidate,) = Grounder(kb, {"A1"}).ground(situation(("A1", "X1")))
    assert candidate.action.pre == situation(("A1", "X1"))


def test_grounding_is_independent_of_sign_order(relocation: World, start) -> None:
    kb = relocation.knowledge_base("A1")
    goal = situation(("A1", "place X1"), ("obstacle 1", "empty"), ("A2", "place X1"))
    expected = ground_for_goal(kb, None, goal, AGENTS, start=start)
    rng = random.Random(7)
    for _ in range(5):
        signs = list(kb.signs)
        rng.shuffle(signs)
        shuffled = KnowledgeBase(kb.agent, tuple(signs), kb.members)
        assert ground_for_goal(shuffled, None, goal, AGENTS, start=start) == expected


def test_ground_action_basics() -> None:
    move = GroundAction(
        "move",
        (("a", "A1"), ("from", "place X4"), ("to", "place X1")),
        "A1",
        situation(("A1", "place X4")),
        situation(("A1", "place X1")),
    )
    assert move.label() == 'move(A1, "place X4", "place X1")'
    assert move.key == ("move", move.bindings)
    assert move.delete == situation(("A1", "place X4"))
    with pytest.raises(KeyError, match="binds no variable"):
        move.binding("o")
    gone = event("obstacle 1", "empty")
    needs = move.with_conditions([gone])
    assert gone in needs.pre and gone not in needs.delete and needs.key == move.key
    assert key_matches(("move", (("a", "A1"),)), move.key)
    assert key_matches(move.key, move.key)
    assert not key_matches(("move", (("a", "A2"),)), move.key)
    assert not key_matches(("destroy", ()), move.key)


def test_the_fixture_world_is_the_case_study(relocation: World, destroy_significance) -> None:
    assert [p.name for p in destroy_significance.parameters] == ["a", "o", "p"]
    world = relocation
    assert world.knowledge_base("A2").own_meanings("destroy")
    assert not world.knowledge_base("A1").own_meanings("destroy")
    assert world.agent("A2").capabilities[1].constraints == (Constraint("o", "ot1"),)


def test_key_patterns_extended_from_a_base_answer_as_patterns_built_at_once() -> None:
    from engine.actions import KeyPatterns

    door, gone = frozenset({"door", "open"}), frozenset({"o1", "empty"})
    first = [
        (("move", (("a", "A1"),)), frozenset({door})),
        (("move", (("a", "A1"), ("from", "X4"), ("to", "X1"))), frozenset({gone})),
    ]
    more = [(("move", (("a", "A1"), ("from", "X4"))), frozenset({gone})), (("destroy", ()), frozenset({door}))]
    whole = KeyPatterns(first + more)
    grown = KeyPatterns(more, base=KeyPatterns(first))
    keys = [
        ("move", (("a", "A1"), ("from", "X4"), ("to", "X1"))),
        ("move", (("a", "A1"), ("from", "X2"), ("to", "X1"))),
        ("move", (("a", "A2"), ("from", "X4"), ("to", "X1"))),
        ("destroy", (("a", "A2"), ("o", "o1"))),
        ("move", ()),
    ]
    assert [grown.lookup(k) for k in keys] == [whole.lookup(k) for k in keys]
    assert grown.lookup(keys[0]) == {door, gone}
    assert KeyPatterns(first).lookup(keys[1]) == {door}  # the base is not changed by extending it


def test_an_obstacle_learned_at_another_place_is_grounded_there_regression(kb_a1: KnowledgeBase, start) -> None:
    # Where an obstacle is, no action states: destroy's place comes from the start's facts, and a
    # start that learns the obstacle at a second place must not reuse the answer of the first.
    grounder = Grounder(kb_a1, AGENTS)
    gone = situation(("obstacle 1", "empty"))
    assert [c.action.label() for c in grounder.ground(gone, start)] == ['destroy(A2, "obstacle 1", "place X6")']
    learned = start | situation(("obstacle 1", "place X5"))
    assert sorted(c.action.label() for c in grounder.ground(gone, learned)) == [
        'destroy(A2, "obstacle 1", "place X5")',
        'destroy(A2, "obstacle 1", "place X6")',
    ]
    assert [c.action.label() for c in grounder.ground(gone, start)] == ['destroy(A2, "obstacle 1", "place X6")']
    fresh = Grounder(kb_a1, AGENTS)  # the same answers without any memo
    assert [c.action.label() for c in fresh.ground(gone, learned)] == [
        c.action.label() for c in grounder.ground(gone, learned)
    ]
