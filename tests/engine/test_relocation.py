"""The paper's case study end to end (examples/relocation.sign; the language: docs/signlang.md)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from fresh import fresh_outputs

import signlang
from engine.coalition import plan_coalition
from engine.result import CoalitionResult

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "relocation.sign"
GONE_1 = frozenset({"obstacle 1", "empty"})
GONE_2 = frozenset({"obstacle 2", "empty"})


@pytest.fixture(scope="module")
def result() -> CoalitionResult:
    return plan_coalition(signlang.load([EXAMPLE]))


def test_the_plan_succeeds_and_passes_the_simulation(result: CoalitionResult) -> None:
    assert result.success, result.reason
    assert result.simulation is not None and result.simulation.ok, result.simulation
    assert result.simulation.problems == ()
    assert dict(result.simulation.in_goal) == {"A1": True, "A2": True}


def test_a1_asks_a2_to_destroy_obstacle_1_and_the_obstacle_2_need_is_merged(result: CoalitionResult) -> None:
    by_obstacle = {dict(m.args)["o"]: m for m in result.messages}
    assert set(by_obstacle) <= {"obstacle 1", "obstacle 2"}
    first = by_obstacle["obstacle 1"]
    assert (first.sender, first.receiver, first.action, first.accepted) == ("A1", "A2", "destroy", True)
    assert first.effect == (GONE_1,)
    assert '"obstacle 1"' in first.reason and '"place X1"' in first.reason
    if "obstacle 2" in by_obstacle:
        second = by_obstacle["obstacle 2"]
        assert second.accepted and second.answer.startswith("merged")


def test_a2_destroys_both_obstacles_once_each(result: CoalitionResult) -> None:
    skills = [s for steps in result.steps.values() for s in steps if s.kind == "skill"]
    assert sorted((s.agent, s.arg("o")) for s in skills) == [("A2", "obstacle 1"), ("A2", "obstacle 2")]
    assert sorted(result.destroyed) == ["obstacle 1", "obstacle 2"]
    assert not any(s.kind == "skill" for s in result.steps["A1"])


def test_a1_waits_for_the_obstacles_then_moves_to_x1(result: CoalitionResult) -> None:
    a1 = result.steps["A1"]
    waits = [s for s in a1 if s.kind == "wait"]
    assert GONE_1 in {e for w in waits for e in w.effects}
    last = a1[-1]
    assert last.kind == "move" and last.arg("to") == "place X1"
    destroy_1 = next(s for s in result.steps["A2"] if s.kind == "skill" and s.arg("o") == "obstacle 1")
    destroy_2 = next(s for s in result.steps["A2"] if s.kind == "skill" and s.arg("o") == "obstacle 2")
    assert last.start >= destroy_1.end and last.start >= destroy_2.end
    assert result.steps["A2"][-1].arg("to") == "place X1"


def test_the_common_plan_is_an_acyclic_graph_with_message_edges(result: CoalitionResult) -> None:
    graph = result.plan_graph
    assert graph.find_cycle() is None
    message = next(m for m in result.messages if dict(m.args)["o"] == "obstacle 1")
    node = f"m{message.id}"
    achiever = next(s for s in result.steps["A2"] if s.kind == "skill" and s.arg("o") == "obstacle 1")
    assert graph.has_edge(node, achiever.id)
    wait = next(s for s in result.steps["A1"] if s.kind == "wait" and s.message_id == message.id)
    assert graph.has_edge(achiever.id, wait.id)


def test_paths_start_where_the_agents_are_and_the_json_is_deterministic(result: CoalitionResult) -> None:
    first_move = next(s for s in result.steps["A1"] if s.kind == "move")
    assert first_move.path[0] == pytest.approx((5.5, 8.5))
    code = (
        "import json, sys, signlang; from engine.coalition import plan_coalition\n"
        "print(json.dumps(plan_coalition(signlang.load([sys.argv[1]])).to_dict()))"
    )
    first, second = fresh_outputs(code, str(EXAMPLE))
    assert first == second == json.dumps(result.to_dict()) + "\n"
    data = result.to_dict()
    assert data["success"] and data["agents"]["A1"]["in_goal"] and data["agents"]["A2"]["in_goal"]
    assert data["makespan"] > 0 and data["stats"]["path_calls"] > 0


def test_the_trace_records_feedback_recognition_and_messages(result: CoalitionResult) -> None:
    kinds = {record.kind for record in result.trace}
    assert {
        "run",
        "round",
        "agent",
        "pma",
        "s_step",
        "operator",
        "recognition",
        "activation",
        "message",
        "simulation",
    } <= kinds
    blocked = [r for r in result.trace.of_kind("operator") if r.data["status"] == "blocked"]
    assert blocked and any("obstacle 1" in r.data["blocking"] for r in blocked)
    recognised = {a["sign"] for r in result.trace.of_kind("recognition") for a in r.data["actualised"]}
    assert {"obstacle 1", "obstacle 2"} <= recognised
