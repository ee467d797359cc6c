"""The paper's case study (section 7, ``examples/relocation.sign``) as kb values, without the parser.

:func:`relocation_world` is exactly the world ``signlang.load(["examples/relocation.sign"])``
builds (tests/kb/test_casestudy.py checks it), made with the loader's own derivations
(:mod:`kb.build`): every agent a common sign with a specific ``I`` sign, its personal meanings on
its own copy of the action sign, its capabilities one per meaning, the workspace obstacles the
obstacle signs after the walls, the goal column naming both agents one event per agent. The kb,
engine and viewer tests share it; :func:`with_move_1` adds the paper's decomposed action (Table 1).
"""

from __future__ import annotations

from dataclasses import replace

from kb import (
    ActionCall,
    AgentSpec,
    CausalMatrix,
    Circle,
    Constraint,
    Meaning,
    Operator,
    Parameter,
    Point,
    Polygon,
    Sign,
    Significance,
    SignLink,
    Situation,
    Variable,
    WorkspaceObstacle,
    WorkspaceSpec,
    World,
    situation,
)
from kb.build import (
    agent_signs,
    expand_goal_column,
    start_position,
    workspace_obstacles,
)

X6 = Polygon(((16, 5), (17, 5), (17, 11), (16, 11)))  # the pocket's door: "obstacle 1"
Y3 = Polygon(((30, 16), (32, 16), (32, 24), (30, 24)))  # the barrier's gap: "obstacle 2"
WALLS = (
    Polygon(((0, 16), (17, 16), (17, 17), (0, 17))),
    Polygon(((16, 0), (17, 0), (17, 5), (16, 5))),
    Polygon(((16, 11), (17, 11), (17, 16), (16, 16))),
    Polygon(((30, 0), (32, 0), (32, 16), (30, 16))),
    Polygon(((30, 24), (32, 24), (32, 40), (30, 40))),
)

_a, _from, _to, _o, _p = (Variable(n) for n in ("a", "from", "to", "o", "p"))
MOVE = Significance(
    "move",
    (Parameter("a", "agent"), Parameter("from", "place"), Parameter("to", "place")),
    CausalMatrix(((_a, _from),), ((_a, _to),), procedural=True),
)
DESTROY = Significance(
    "destroy",
    (Parameter("a", "agent"), Parameter("o", "obstacle"), Parameter("p", "place")),
    CausalMatrix(
        ((_a, _p), (_o, _p)),
        ((_a, _p), (_o, SignLink("empty"))),
        procedural=True,
    ),
)


def _lian(alpha: int) -> Operator:
    return Operator("path", "lian", (("alpha", alpha), ("delta", 4)))


A1_MOVE = Meaning("A1", "move", operator=_lian(30))
A2_MOVE = Meaning("A2", "move", operator=_lian(45))
A2_DESTROY = Meaning(
    "A2",
    "destroy",
    parameters=(Parameter("o", "obstacle"),),
    constraints=(Constraint("o", "ot1"),),
    operator=Operator("skill", "destroy"),
)


def _located(name: str, geometry: Point | Circle | Polygon) -> Sign:
    return Sign(name, isa=("place",), image=(CausalMatrix(((geometry,),)),))


def _obstacle(name: str, place: str) -> Sign:
    return Sign(name, isa=("obstacle",), image=(CausalMatrix(((SignLink(place),), (SignLink("ot1"),))),))


def relocation_world() -> World:
    """Two agents, a pocket with the door "obstacle 1", a barrier with the gap "obstacle 2"; only
    A2 can destroy ``ot1`` obstacles."""
    common = (
        Sign("agent"),
        Sign("place"),
        Sign("obstacle"),
        Sign("empty"),
        Sign("obstacle_type"),
        Sign("ot1", isa=("obstacle_type",)),
        _located("place X1", Circle(52, 20, 3)),
        _located("place X4", Point(5, 8)),
        _located("place X5", Point(5, 32)),
        _located("place X6", X6),
        _located("place Y3", Y3),
        _obstacle("obstacle 1", "place X6"),
        _obstacle("obstacle 2", "place Y3"),
        Sign("move", significance=(MOVE,)),
        Sign("destroy", significance=(DESTROY,)),
        Sign("A1", isa=("agent",)),
        Sign("A2", isa=("agent",)),
    )
    by_name = {sign.name: sign for sign in common}
    a1_signs, a1_capabilities = agent_signs("A1", (A1_MOVE,), by_name)
    a2_signs, a2_capabilities = agent_signs("A2", (A2_MOVE, A2_DESTROY), by_name)
    agents = (
        AgentSpec("A1", "place X4", start_position(Point(5, 8)), a1_capabilities),
        AgentSpec("A2", "place X5", start_position(Point(5, 32)), a2_capabilities),
    )
    workspace = WorkspaceSpec(
        bounds=(0, 0, 60, 40),
        resolution=1.0,
        agent_radius=0.4,
        obstacles=tuple(WorkspaceObstacle(wall) for wall in WALLS)
        + workspace_obstacles(by_name, "obstacle", "obstacle_type"),
    )
    return World(
        signs=common,
        agents=agents,
        specific=(("A1", a1_signs), ("A2", a2_signs)),
        workspace=workspace,
        goal=expand_goal_column(("A1", "A2", "place X1"), ("A1", "A2")),
    )


def relocation_start() -> Situation:
    """Both agents at their start places, both obstacles where their images put them."""
    return situation(
        ("A1", "place X4"),
        ("A2", "place X5"),
        ("obstacle 1", "place X6"),
        ("obstacle 2", "place Y3"),
    )


MOVE_1 = Significance("move 1", MOVE.parameters, MOVE.matrix)
MOVE_3 = Significance("move 3", MOVE.parameters, MOVE.matrix)
A1_MOVE_1 = Meaning(
    "A1",
    "move 1",
    steps=(
        ActionCall("move 3", (Variable("a"), Variable("from"), SignLink("place X6"))),
        ActionCall("move 3", (Variable("a"), SignLink("place X6"), Variable("to"))),
    ),
)
A1_MOVE_3 = Meaning("A1", "move 3", operator=Operator("path", "theta"))


def with_move_1(world: World) -> World:
    """The case study plus the paper's Table 1: A1's ``"move 1"`` is ``"move 3"`` to the door,
    then ``"move 3"`` on; A2 tuned (``max_depth 10``, ``angle_ladder (45, 60)``).

    What ``sign "move 1" { significance ... }``, ``sign "move 3" {...}`` and A1's meanings
    ``meaning "move 1" { do "move 3"(?a, ?from, "place X6") do "move 3"(?a, "place X6", ?to) }``,
    ``meaning "move 3" { path theta }`` would load to.
    """
    common = (
        *world.signs[:-2],
        Sign("move 1", significance=(MOVE_1,)),
        Sign("move 3", significance=(MOVE_3,)),
        *world.signs[-2:],
    )
    by_name = {sign.name: sign for sign in common}
    a1_signs, a1_capabilities = agent_signs("A1", (A1_MOVE, A1_MOVE_1, A1_MOVE_3), by_name)
    a1, a2 = world.agents
    agents = (
        replace(a1, capabilities=a1_capabilities),
        replace(a2, parameters=(("max_depth", 10), ("angle_ladder", (45.0, 60.0)))),
    )
    return replace(world, signs=common, agents=agents, specific=(("A1", a1_signs), world.specific[1]))
