"""Shared fixtures of the engine tests: the paper's case study as a kb World built in Python.

It mirrors ``examples/relocation.sign`` (design/signlang.md) without the parser, so engine tests
do not depend on ``signlang``: A1 starts in a pocket whose door is "obstacle 1"; "obstacle 2"
closes the gap of a barrier; only A2 can destroy ``ot1`` obstacles.
"""

from __future__ import annotations

import pytest

from kb import (
    AgentSpec,
    Capability,
    CausalMatrix,
    Circle,
    Constraint,
    KnowledgeBase,
    Meaning,
    Operator,
    Parameter,
    Point,
    Polygon,
    Sign,
    SignLink,
    Significance,
    Situation,
    Variable,
    World,
    WorkspaceObstacle,
    WorkspaceSpec,
    situation,
)

from casestudy import DESTROY, MOVE, X6, Y3

def _place(name: str, geometry: object) -> Sign:
    return Sign(name, isa=("place",), image=(CausalMatrix(((geometry,),)),))


def _obstacle(name: str, place: str, kind: str) -> Sign:
    return Sign(
        name,
        isa=("obstacle",),
        image=(CausalMatrix(((SignLink(place),), (SignLink(kind),))),),
    )


def relocation_world() -> World:
    """The case study of the paper (section 7) as a World."""
    common = (
        Sign("agent"),
        Sign("place"),
        Sign("obstacle"),
        Sign("empty"),
        Sign("obstacle_type"),
        Sign("ot1", isa=("obstacle_type",)),
        _place("place X1", Circle(52, 20, 3)),
        _place("place X4", Point(5, 8)),
        _place("place X5", Point(5, 32)),
        _place("place X6", X6),
        _place("place Y3", Y3),
        _obstacle("obstacle 1", "place X6", "ot1"),
        _obstacle("obstacle 2", "place Y3", "ot1"),
        Sign("move", significance=(MOVE,)),
        Sign("destroy", significance=(DESTROY,)),
        Sign("A1", isa=("agent",)),
        Sign("A2", isa=("agent",)),
    )
    lian = lambda alpha: Operator("path", "lian", (("alpha", alpha), ("delta", 4)))  # noqa: E731
    a1_move = Meaning("A1", "move", operator=lian(30))
    a2_move = Meaning("A2", "move", operator=lian(45))
    a2_destroy = Meaning(
        "A2",
        "destroy",
        parameters=(Parameter("o", "obstacle"),),
        constraints=(Constraint("o", "ot1"),),
        operator=Operator("skill", "destroy"),
    )
    specific = (
        (
            "A1",
            (
                Sign("I", isa=("A1",)),
                Sign("move", significance=(MOVE,), meanings=(a1_move,)),
            ),
        ),
        (
            "A2",
            (
                Sign("I", isa=("A2",)),
                Sign("move", significance=(MOVE,), meanings=(a2_move,)),
                Sign("destroy", significance=(DESTROY,), meanings=(a2_destroy,)),
            ),
        ),
    )
    agents = (
        AgentSpec("A1", "place X4", (5.0, 8.0), (Capability("move"),)),
        AgentSpec(
            "A2",
            "place X5",
            (5.0, 32.0),
            (Capability("move"), Capability("destroy", (Constraint("o", "ot1"),))),
        ),
    )
    walls = tuple(
        WorkspaceObstacle(Polygon(vertices))
        for vertices in (
            ((0, 16), (17, 16), (17, 17), (0, 17)),
            ((16, 0), (17, 0), (17, 5), (16, 5)),
            ((16, 11), (17, 11), (17, 16), (16, 16)),
            ((30, 0), (32, 0), (32, 16), (30, 16)),
            ((30, 24), (32, 24), (32, 40), (30, 40)),
        )
    )
    workspace = WorkspaceSpec(
        bounds=(0, 0, 60, 40),
        resolution=1.0,
        agent_radius=0.4,
        obstacles=walls
        + (
            WorkspaceObstacle(X6, "ot1", "obstacle 1"),
            WorkspaceObstacle(Y3, "ot1", "obstacle 2"),
        ),
    )
    return World(
        signs=common,
        agents=agents,
        specific=specific,
        workspace=workspace,
        goal=situation(("A1", "place X1"), ("A2", "place X1")),
    )


def relocation_start() -> Situation:
    """Both agents at their start places, both obstacles where their images put them."""
    return situation(
        ("A1", "place X4"),
        ("A2", "place X5"),
        ("obstacle 1", "place X6"),
        ("obstacle 2", "place Y3"),
    )


@pytest.fixture
def relocation() -> World:
    return relocation_world()


@pytest.fixture
def kb_a1(relocation: World) -> KnowledgeBase:
    return relocation.knowledge_base("A1")


@pytest.fixture
def kb_a2(relocation: World) -> KnowledgeBase:
    return relocation.knowledge_base("A2")


@pytest.fixture
def start() -> Situation:
    """A1 at X4, A2 at X5, "obstacle 1" at X6, "obstacle 2" at Y3."""
    return relocation_start()


@pytest.fixture
def move_significance() -> Significance:
    return MOVE


@pytest.fixture
def destroy_significance() -> Significance:
    return DESTROY
