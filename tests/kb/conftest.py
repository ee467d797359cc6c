"""The paper's case study (section 7) built directly from kb dataclasses, as the loader would.

Loader conventions followed: every agent is a common sign (isa ``agent``) and has a specific ``I``
sign (isa the agent); an agent's personal meanings live on its specific copy of the action sign,
so another agent's meanings are invisible in its knowledge base; obstacle signs are workspace
obstacles after the walls; the goal is expanded into atomic events. A1 also has the paper's
decomposed action ``"move 1"`` = ``"move 3"`` then ``"move 3"`` (Table 1).
"""

from __future__ import annotations

import pytest

from kb.model import (
    ActionCall,
    AgentSpec,
    Capability,
    CausalMatrix,
    Circle,
    Constraint,
    Meaning,
    Operator,
    Parameter,
    Point,
    Polygon,
    Sign,
    SignLink,
    Significance,
    Variable,
    World,
    WorkspaceObstacle,
    WorkspaceSpec,
)
from kb.situations import event

from casestudy import DESTROY, MOVE, WALLS, X6, Y3

V = Variable
A1_MOVE = Meaning("A1", "move", operator=Operator("path", "lian", (("alpha", 30), ("delta", 4))))
A2_MOVE = Meaning("A2", "move", operator=Operator("path", "lian", (("alpha", 45), ("delta", 4))))
A2_DESTROY = Meaning(
    "A2",
    "destroy",
    parameters=(Parameter("o", "obstacle"),),
    constraints=(Constraint("o", "ot1"),),
    operator=Operator("skill", "destroy"),
)
A1_MOVE_1 = Meaning(
    "A1",
    "move 1",
    steps=(
        ActionCall("move 3", (V("a"), V("from"), SignLink("place X6"))),
        ActionCall("move 3", (V("a"), SignLink("place X6"), V("to"))),
    ),
)
A1_MOVE_3 = Meaning("A1", "move 3", operator=Operator("path", "theta"))


def _located(name: str, *types: str, geometry: object) -> Sign:
    return Sign(name, isa=types, image=(CausalMatrix(((geometry,),)),))


def _obstacle(name: str, place: str) -> Sign:
    return Sign(name, isa=("obstacle",), image=(CausalMatrix(((SignLink(place),), (SignLink("ot1"),))),))


def make_world() -> World:
    """The relocation example of ``docs``/``examples``: two agents, two ot1 obstacles."""
    common = (
        Sign("agent"),
        Sign("place"),
        Sign("obstacle"),
        Sign("empty"),
        Sign("obstacle_type"),
        Sign("ot1", isa=("obstacle_type",)),
        _located("place X1", "place", geometry=Circle(52, 20, 3)),
        _located("place X4", "place", geometry=Point(5, 8)),
        _located("place X5", "place", geometry=Point(5, 32)),
        _located("place X6", "place", geometry=X6),
        _located("place Y3", "place", geometry=Y3),
        _obstacle("obstacle 1", "place X6"),
        _obstacle("obstacle 2", "place Y3"),
        Sign("move", significance=(MOVE,)),
        Sign("destroy", significance=(DESTROY,)),
        Sign("move 1", significance=(Significance("move 1", MOVE.parameters, MOVE.matrix),)),
        Sign("move 3", significance=(Significance("move 3", MOVE.parameters, MOVE.matrix),)),
        Sign("A1", isa=("agent",)),
        Sign("A2", isa=("agent",)),
    )
    a1_specific = (
        Sign("I", isa=("A1",)),
        Sign("move", significance=(MOVE,), meanings=(A1_MOVE,)),
        Sign("move 1", significance=common[15].significance, meanings=(A1_MOVE_1,)),
        Sign("move 3", significance=common[16].significance, meanings=(A1_MOVE_3,)),
    )
    a2_specific = (
        Sign("I", isa=("A2",)),
        Sign("move", significance=(MOVE,), meanings=(A2_MOVE,)),
        Sign("destroy", significance=(DESTROY,), meanings=(A2_DESTROY,)),
    )
    agents = (
        AgentSpec("A1", "place X4", (5.0, 8.0),
                  capabilities=(Capability("move"), Capability("move 1"), Capability("move 3"))),
        AgentSpec("A2", "place X5", (5.0, 32.0),
                  capabilities=(Capability("move"), Capability("destroy", (Constraint("o", "ot1"),))),
                  parameters=(("max_depth", 10), ("angle_ladder", (45.0, 60.0)))),
    )
    workspace = WorkspaceSpec(
        bounds=(0, 0, 60, 40),
        resolution=1.0,
        agent_radius=0.4,
        obstacles=(*(WorkspaceObstacle(p) for p in WALLS),
                   WorkspaceObstacle(X6, "ot1", "obstacle 1"),
                   WorkspaceObstacle(Y3, "ot1", "obstacle 2")),
    )
    return World(
        signs=common,
        agents=agents,
        specific=(("A1", a1_specific), ("A2", a2_specific)),
        workspace=workspace,
        goal=(event("A1", "place X1"), event("A2", "place X1")),
        facts=(),
    )


@pytest.fixture(scope="session")
def world() -> World:
    return make_world()
