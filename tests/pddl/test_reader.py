"""The PDDL reader: the supported fragment becomes a sign world, anything else a located error."""

from __future__ import annotations

from pathlib import Path

import pytest

from kb import Atom, Equality, Pattern, SignLink, Variable
from signlang import SignError
from signlang.pddl import load_pddl, world_from_text

DATA = Path(__file__).with_name("data")

DOMAIN = """(define (domain d) (:requirements {requirements})
  (:types block)
  (:predicates (on ?x - block ?y - block) (clear ?x - block))
  (:action put :parameters (?x - block ?y - block)
    :precondition {pre}
    :effect {eff}))"""
PROBLEM = "(define (problem p) (:domain d) (:objects a b - block) (:init (clear b)) (:goal (on a b)))"


def _domain(
    requirements: str = ":strips :typing", pre: str = "(clear ?y)", eff: str = "(and (on ?x ?y) (not (clear ?y)))"
) -> str:
    return DOMAIN.format(requirements=requirements, pre=pre, eff=eff)


def _error(domain: str, problem: str = PROBLEM) -> str:
    with pytest.raises(SignError) as caught:
        world_from_text(domain, problem)
    return caught.value.diagnostics[0].header()


def test_blocks_world_has_ordered_events_types_and_one_agent() -> None:
    world = load_pddl(DATA / "blocks_domain.pddl", DATA / "blocks_swap.pddl")
    assert world.goal == (Atom("on", "a", "b"),)
    assert Atom("on", "b", "a") in world.facts and Atom("handempty") in world.facts
    assert world.workspace is None and len(world.agents) == 1
    stack = world.sign("stack").significance[0]
    assert [p.type for p in stack.parameters] == ["block", "block"]
    x, y = Variable("x"), Variable("y")
    assert stack.matrix.effects[-1] == Pattern("on", (x, y))
    assert Pattern("clear", (y,)) in stack.matrix.deletes
    assert stack.matrix.equalities == (Equality(x, y, negated=True),)
    assert world.sign("a").isa == ("block",) and world.sign("block").isa == ("object",)


def test_names_are_case_insensitive() -> None:
    world = load_pddl(DATA / "blocks_domain.pddl", DATA / "blocks_swap.pddl")
    assert "pick-up" in world.by_name and "BLOCKS" not in world.by_name


def test_type_hierarchy_constants_and_negative_conditions() -> None:
    world = load_pddl(DATA / "rooms_domain.pddl", DATA / "rooms_lamps.pddl")
    assert world.sign("room").isa == ("place",) and world.sign("hall").isa == ("place",)
    assert world.sign("main").isa == ("hall",)
    switch = world.sign("switch-on").significance[0].matrix
    assert Pattern("lit", (Variable("l"),)) in switch.absent
    repair = world.sign("repair").significance[0].matrix
    assert repair.conditions[0] == Pattern("at", (SignLink("main"),))


def test_variables_become_sign_identifiers() -> None:
    text = _domain(pre="(clear ?y)").replace("?y", "?loc-to")
    world = world_from_text(text, PROBLEM)
    assert [p.name for p in world.sign("put").significance[0].parameters] == ["x", "loc_to"]


@pytest.mark.parametrize(
    ("domain", "expected"),
    [
        (
            _domain(":strips :conditional-effects"),
            "domain.pddl:1:43: error: unsupported requirement :conditional-effects",
        ),
        (_domain(":strips :fluents"), "domain.pddl:1:43: error: unsupported requirement :fluents"),
        (
            _domain(pre="(or (clear ?x) (clear ?y))"),
            "domain.pddl:5:20: error: unsupported requirement :disjunctive-preconditions (or)",
        ),
        (
            _domain(eff="(when (clear ?x) (on ?x ?y))"),
            "domain.pddl:6:14: error: unsupported requirement :conditional-effects (when)",
        ),
        (
            _domain(pre="(forall (?z - block) (clear ?z))"),
            "domain.pddl:5:20: error: unsupported requirement :universal-preconditions (forall)",
        ),
        (_domain(pre="(clear ?z)"), "domain.pddl:5:26: error: action put: undeclared variable ?z"),
        (_domain(pre="(clearer ?y)"), "domain.pddl:5:19: error: undeclared predicate clearer"),
        (_domain(pre="(clear ?x ?y)"), "domain.pddl:5:19: error: clear takes 1 argument(s), not 2"),
        (_domain(pre="(clear ?y"), "domain.pddl:6:47: error: unexpected end of file (an unclosed '(')"),
        (
            _domain().replace("(:types block)", "(:types block - (either a b))"),
            "domain.pddl:2:19: error: unsupported requirement either (union types)",
        ),
        (
            _domain().replace("(:action", "(:durative-action"),
            "domain.pddl:4:4: error: unsupported requirement :durative-action",
        ),
    ],
)
def test_unsupported_or_wrong_input_is_a_located_error(domain: str, expected: str) -> None:
    assert _error(domain) == expected


def test_problem_errors_are_located() -> None:
    assert _error(_domain(), PROBLEM.replace("(on a b)", "(on a z)")) == (
        "problem.pddl:1:87: error: undeclared object z"
    )
    assert _error(_domain(), PROBLEM.replace("(:init", "(:init (= (f a) 1)")).startswith(
        "problem.pddl:1:63: error: unsupported requirement :fluents"
    )
    assert _error(_domain(), PROBLEM.replace("(:domain d)", "(:domain e)")) == (
        "problem.pddl:1:30: error: the problem is for domain e, not d"
    )
