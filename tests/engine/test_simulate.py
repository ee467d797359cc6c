"""The simulator is an independent check: tampered plans of the case study are rejected."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

import signlang
from engine.coalition import plan_coalition
from engine.result import CoalitionResult, PlanStep
from engine.simulate import ground_effects, simulate

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "relocation.sign"


@pytest.fixture(scope="module")
def planned() -> CoalitionResult:
    result = plan_coalition(signlang.load([EXAMPLE]))
    assert result.success, result.reason
    return result


def _with(result: CoalitionResult, agent: str, steps: tuple[PlanStep, ...]) -> CoalitionResult:
    return replace(result, steps={**result.steps, agent: steps})


def _destroy(result: CoalitionResult, obstacle: str) -> PlanStep:
    return next(s for s in result.steps["A2"] if s.kind == "skill" and s.arg("o") == obstacle)


def test_the_planned_result_passes(planned: CoalitionResult) -> None:
    report = simulate(planned.world, planned)
    assert report.ok and report.problems == ()
    assert report.makespan == pytest.approx(max(s.end for s in planned.all_steps()))
    assert [entry["t0"] for entry in report.timeline] == sorted(entry["t0"] for entry in report.timeline)


def test_moving_before_the_door_is_destroyed_is_caught(planned: CoalitionResult) -> None:
    a1 = planned.steps["A1"]
    move = a1[-1]
    early = replace(move, start=0.0, end=move.end - move.start)
    report = simulate(planned.world, _with(planned, "A1", a1[:-1] + (early,)))
    assert not report.ok
    assert any("A1" in p and "segment" in p for p in report.problems)


def test_a_missing_destroy_leaves_the_path_blocked_and_the_wait_unanswered(planned: CoalitionResult) -> None:
    removed = _destroy(planned, "obstacle 1")
    a2 = tuple(s for s in planned.steps["A2"] if s.id != removed.id)
    report = simulate(planned.world, _with(planned, "A2", a2))
    assert not report.ok
    assert any("never happens" in p for p in report.problems)
    assert any(p.startswith("A1.") and "segment" in p for p in report.problems)


def test_an_incapable_destroyer_is_caught(planned: CoalitionResult) -> None:
    stolen = _destroy(planned, "obstacle 2")
    by_a1 = replace(stolen, id="A1.9", agent="A1", args=(("a", "A1"),) + stolen.args[1:], start=200.0, end=201.0)
    report = simulate(planned.world, _with(planned, "A1", planned.steps["A1"] + (by_a1,)))
    assert any("A1 cannot destroy" in p for p in report.problems)
    assert any("already removed" in p or "away from" in p for p in report.problems)


def test_an_agent_that_stops_short_is_not_in_the_goal(planned: CoalitionResult) -> None:
    a2 = planned.steps["A2"][:-1]
    report = simulate(planned.world, _with(planned, "A2", a2))
    assert not report.ok and report.in_goal["A2"] is False and report.in_goal["A1"] is True
    assert any("A2 ends at" in p for p in report.problems)


def test_a_wrong_duration_and_a_teleport_are_caught(planned: CoalitionResult) -> None:
    move = planned.steps["A2"][0]
    fast = replace(move, end=move.start + 1.0)
    report = simulate(planned.world, _with(planned, "A2", (fast,) + planned.steps["A2"][1:]))
    assert any("takes" in p for p in report.problems)
    jump = replace(move, path=((50.5, 20.5),) + move.path[1:])
    report = simulate(planned.world, _with(planned, "A2", (jump,) + planned.steps["A2"][1:]))
    assert any("starts at" in p for p in report.problems)


def test_ground_effects_substitute_the_bindings(planned: CoalitionResult) -> None:
    pre, add = ground_effects(planned.world, _destroy(planned, "obstacle 1"))
    assert frozenset({"obstacle 1", "place X6"}) in pre
    assert frozenset({"obstacle 1", "empty"}) in add
