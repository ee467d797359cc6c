"""Hand-made worlds and coalition results modelled on the paper's case study, and a recorded trace.

The world and the result let the explainer and picture tests run without the planner: every
value below is what the engine records for the relocation example (A1 blocked by obstacle 1, asks
A2). The ``trace`` fixture is the trace of a real run of ``examples/relocation.sign``, recorded
with ``signworld plan examples/relocation.sign --trace-json tests/viewer/data/relocation.trace.jsonl``.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from casestudy import relocation_world

from engine.dependency_graph import DependencyGraph
from engine.result import CoalitionResult, Message, PlanStep, SimulationReport
from engine.trace import Trace
from kb.model import World


def make_world() -> World:
    """The case study as the loader builds it (tests/support/casestudy.py)."""
    return relocation_world()


RECORDED_TRACE = Path(__file__).parent / "data" / "relocation.trace.jsonl"


def make_trace() -> tuple[Trace, dict[str, int]]:
    """The hand-made result's trace; returns the trace and the ids the result refers to."""
    t = Trace()
    ids: dict[str, int] = {}
    run = t.add("run", "plan the coalition", agents=["A1", "A2"])
    rnd = t.add("round", "planning round 1", parent=run, number=1)
    a1 = t.add(
        "agent",
        "A1 plans",
        parent=rnd,
        agent="A1",
        start=[["A1", "place X4"], ["A2", "place X5"]],
        goal=[["A1", "place X1"], ["A2", "place X1"]],
    )
    p1 = t.add(
        "pma",
        "A1: PMA iteration 1",
        parent=a1,
        agent="A1",
        iteration=1,
        start=[["A1", "place X4"]],
        goal=[["A1", "place X1"]],
    )
    move_args = {"a": "A1", "from": "place X4", "to": "place X1"}
    t.add(
        "m_step",
        "1 candidate covers the goal",
        parent=p1,
        agent="A1",
        iteration=1,
        candidates=[{"action": "move", "args": move_args, "coverage": 1, "mode": "own"}],
        chosen=0,
        more=0,
    )
    t.add(
        "a_step",
        "A1 has its own meaning for move",
        parent=p1,
        agent="A1",
        action="move",
        args=move_args,
        meaning="own",
        helper=None,
        reason="own personal meaning",
    )
    ps = t.add(
        "p_step", "regress move", parent=p1, agent="A1", action="move", args=move_args, goal=[["A1", "place X4"]]
    )
    s = t.add(
        "s_step",
        "A1 applies the plan",
        parent=ps,
        agent="A1",
        action="move",
        args=move_args,
        activation_path=["I move", "path lian(alpha=30, delta=4)"],
    )
    op = t.add(
        "operator",
        "path blocked",
        parent=s,
        agent="A1",
        operator="path lian(alpha=30, delta=4)",
        status="blocked",
        length=0.0,
        max_turn_deg=0.0,
        expansions=812,
        blocking=["obstacle 1", "obstacle 2"],
        cells=[[[16, 5], [16, 6], [16, 10]], [[30, 16], [31, 23]]],
        reason="",
        alphas=[30.0],
    )
    ids["operator"] = op
    rec = t.add(
        "recognition",
        "blocked cells recognised",
        parent=op,
        agent="A1",
        features=["cell(16,5)", "cell(16,6)", "ot1"],
        actualised=[{"sign": "place X6", "value": 1.0}, {"sign": "obstacle 1", "value": 1.0}],
    )
    ids["recognition"] = rec
    t.add(
        "activation",
        "cells activate place X6",
        parent=rec,
        agent="A1",
        source="cells (16,5)–(16,10)",
        target="place X6",
        value=1.0,
    )
    t.add(
        "activation",
        "place X6 activates obstacle 1",
        parent=rec,
        agent="A1",
        source="place X6",
        target="obstacle 1",
        value=0.5,
    )
    t.add(
        "activation", "ot1 activates obstacle 1", parent=rec, agent="A1", source="ot1", target="obstacle 1", value=1.0
    )
    p2 = t.add(
        "pma",
        "A1: PMA iteration 2",
        parent=a1,
        agent="A1",
        iteration=2,
        start=[["A1", "place X4"], ["obstacle 1", "place X6"]],
        goal=[["A1", "place X1"], ["empty", "obstacle 1"]],
    )
    destroy_args = {"a": "A2", "o": "obstacle 1", "p": "place X6"}
    for n in range(9):  # a long run of fruitless candidate lists, to be collapsed
        t.add(
            "m_step",
            f"candidate list {n}",
            parent=p2,
            agent="A1",
            iteration=n + 1,
            candidates=[{"action": "move", "args": move_args, "coverage": 0, "mode": "own"}],
            chosen=0,
            more=0,
        )
    t.add(
        "m_step",
        "destroy covers obstacle 1, empty",
        parent=p2,
        agent="A1",
        iteration=10,
        candidates=[{"action": "destroy", "args": destroy_args, "coverage": 1, "mode": "message"}],
        chosen=0,
        more=0,
    )
    pd = t.add(
        "p_step",
        "regress destroy",
        parent=p2,
        agent="A1",
        action="destroy",
        args=destroy_args,
        goal=[["A1", "place X1"], ["A2", "place X6"]],
    )
    ad = t.add(
        "a_step",
        "A1 cannot destroy: ask A2",
        parent=pd,
        agent="A1",
        action="destroy",
        args=destroy_args,
        meaning="message",
        helper="A2",
        reason="A2 can destroy ot1 obstacles",
    )
    ids["a_step"] = ad
    msg = t.add(
        "message",
        "A1 asks A2 to destroy obstacle 1",
        parent=ad,
        agent="A1",
        id=1,
        **{"from": "A1", "to": "A2"},
        action="destroy",
        args=destroy_args,
        reason='A1\'s path to "place X1" is blocked by "obstacle 1"',
        accepted=True,
    )
    ids["message"] = msg
    a2 = t.add(
        "agent",
        "A2 plans with the request",
        parent=rnd,
        agent="A2",
        start=[["A2", "place X5"]],
        goal=[["A2", "place X1"], ["empty", "obstacle 1"]],
    )
    q = t.add(
        "pma",
        "A2: PMA iteration 1",
        parent=a2,
        agent="A2",
        iteration=1,
        start=[["A2", "place X5"]],
        goal=[["A2", "place X1"], ["empty", "obstacle 1"]],
    )
    qd = t.add(
        "p_step",
        "regress destroy",
        parent=q,
        agent="A2",
        action="destroy",
        args=destroy_args,
        goal=[["A2", "place X6"], ["obstacle 1", "place X6"]],
    )
    ids["a2_destroy"] = qd
    t.add(
        "operator",
        "skill destroy",
        parent=qd,
        agent="A2",
        operator="skill destroy",
        status="ok",
        length=0.0,
        max_turn_deg=0.0,
        expansions=0,
        blocking=[],
        cells=[],
        reason="",
        alphas=[],
    )
    t.add("failure", "A3 is unknown", parent=rnd, agent="A3", reason="nobody called A3")
    t.add("simulation", "simulation passed", parent=run, ok=True, problems=[], makespan=80.5)
    return t, ids


def make_result(world: World | None = None) -> CoalitionResult:
    world = world if world is not None else make_world()
    trace, ids = make_trace()
    a1 = (
        PlanStep(
            "A1.1",
            "A1",
            "destroy",
            (("a", "A2"), ("o", "obstacle 1"), ("p", "place X6")),
            "message",
            "message",
            reason="A1 cannot destroy obstacle 1",
            message_id=1,
            trace_id=ids["a_step"],
        ),
        PlanStep(
            "A1.2",
            "A1",
            "wait",
            (),
            "wait",
            "wait",
            message_id=1,
            effects=(frozenset({"obstacle 1", "empty"}),),
            start=0.0,
            end=40.0,
        ),
        PlanStep(
            "A1.3",
            "A1",
            "move",
            (("a", "A1"), ("from", "place X4"), ("to", "place X1")),
            "move",
            "path lian(alpha=30, delta=4)",
            path=((5.0, 8.0), (16.5, 8.0), (40.0, 20.0), (50.0, 20.0)),
            length=46.9,
            max_turn_deg=27.0,
            serves=(frozenset({"A1", "place X1"}),),
            reason="A1 must reach place X1",
            start=40.0,
            end=86.9,
        ),
    )
    a2 = (
        PlanStep(
            "A2.1",
            "A2",
            "move",
            (("a", "A2"), ("from", "place X5"), ("to", "place X6")),
            "move",
            "path lian(alpha=45, delta=4)",
            path=((5.0, 32.0), (25.0, 20.0), (18.0, 8.0)),
            length=37.2,
            max_turn_deg=40.0,
            effects=(frozenset({"A2", "place X6"}),),
            reason="destroying obstacle 1 needs A2 at place X6",
            start=0.0,
            end=37.2,
        ),
        PlanStep(
            "A2.2",
            "A2",
            "destroy",
            (("a", "A2"), ("o", "obstacle 1"), ("p", "place X6")),
            "skill",
            "skill destroy",
            serves=(frozenset({"obstacle 1", "empty"}),),
            reason="requested by A1",
            message_id=1,
            trace_id=ids["a2_destroy"],
            start=37.2,
            end=38.2,
        ),
        PlanStep(
            "A2.3",
            "A2",
            "move",
            (("a", "A2"), ("from", "place X6"), ("to", "place X1")),
            "move",
            "path lian(alpha=45, delta=4)",
            path=((18.0, 8.0), (40.0, 20.0), (52.0, 21.0)),
            length=37.1,
            max_turn_deg=30.0,
            serves=(frozenset({"A2", "place X1"}),),
            start=38.2,
            end=75.3,
        ),
    )
    message = Message(
        1,
        "A1",
        "A2",
        "destroy",
        (("a", "A2"), ("o", "obstacle 1"), ("p", "place X6")),
        (frozenset({"obstacle 1", "empty"}),),
        "A1's path to place X1 was blocked by obstacle 1",
        True,
        "A2 can reach obstacle 1",
        trace_id=ids["message"],
    )
    graph = DependencyGraph(
        [("A1.1", "m1"), ("m1", "A2.2"), ("A2.2", "A1.2"), ("A1.2", "A1.3"), ("A2.1", "A2.2"), ("A2.2", "A2.3")]
    )
    simulation = SimulationReport(
        True, (), 86.9, final_positions={"A1": (50.0, 20.0), "A2": (52.0, 21.0)}, in_goal={"A1": True, "A2": True}
    )
    return CoalitionResult(True, "", {"A1": a1, "A2": a2}, (message,), ("obstacle 1",), graph, trace, simulation, world)


@pytest.fixture
def world() -> World:
    return make_world()


@pytest.fixture(scope="session")
def trace() -> Trace:
    with RECORDED_TRACE.open(encoding="utf-8") as stream:
        return Trace.read_jsonl(stream)


@pytest.fixture
def result() -> CoalitionResult:
    return make_result()
