"""The simulator is an independent state machine: produced plans pass, doctored ones are rejected."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest

import signlang
from engine.coalition import plan_coalition
from engine.conflicts import first_conflict
from engine.generate import TaskSpec, generate_task
from engine.result import CoalitionResult, PlanStep
from engine.simulate import ground_effects, initial_situation, simulate

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
EXAMPLE = EXAMPLES / "relocation.sign"


@pytest.fixture(scope="module")
def planned() -> CoalitionResult:
    result = plan_coalition(signlang.load([EXAMPLE]), conflict_free=False)
    assert result.success, result.reason
    return result


def _with(result: CoalitionResult, agent: str, steps: tuple[PlanStep, ...]) -> CoalitionResult:
    return replace(result, steps={**result.steps, agent: steps})


def _destroy(result: CoalitionResult, obstacle: str) -> PlanStep:
    return next(s for s in result.steps["A2"] if s.kind == "skill" and s.arg("o") == obstacle)


def test_the_planned_result_passes(planned: CoalitionResult) -> None:
    report = simulate(planned.world, planned, conflicts=False)
    assert report.ok and report.problems == () and report.not_executed == {}
    assert report.makespan == pytest.approx(max(s.end for s in planned.all_steps()))
    assert [entry["t0"] for entry in report.timeline] == sorted(entry["t0"] for entry in report.timeline)
    assert len(report.timeline) == len(planned.all_steps())


@pytest.mark.parametrize("name", sorted(p.name for p in EXAMPLES.glob("*.sign")))
def test_every_plan_of_the_examples_passes(name: str) -> None:
    result = plan_coalition(signlang.load([EXAMPLES / name]), conflict_free=False)
    if result.success:
        report = simulate(result.world, result, conflicts=False)
        assert report.ok, report.problems


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_every_plan_of_generated_tasks_passes(seed: int) -> None:
    world = signlang.load_text(generate_task(TaskSpec(agents=3, obstacles=5, types=2, size=(60, 60), seed=seed)))
    result = plan_coalition(world, conflict_free=False)
    assert result.success, result.reason
    assert simulate(world, result, conflicts=False).ok


def test_the_initial_situation_holds_positions_facts_and_obstacle_places(planned: CoalitionResult) -> None:
    start = initial_situation(planned.world)
    assert frozenset({"A1", "place X4"}) in start and frozenset({"A2", "place X5"}) in start
    assert frozenset({"obstacle 1", "place X6"}) in start and frozenset({"obstacle 2", "place Y3"}) in start


def test_a_removed_destroy_leaves_the_wait_unanswered_and_the_move_unexecuted(planned: CoalitionResult) -> None:
    removed = _destroy(planned, "obstacle 1")
    a2 = tuple(s for s in planned.steps["A2"] if s.id != removed.id)
    report = simulate(planned.world, _with(planned, "A2", a2), conflicts=False)
    assert not report.ok
    assert any(p.startswith("A1.4") and "does not hold" in p for p in report.problems)
    # the move after the refused wait never ran: A1 stays in its pocket
    assert set(report.not_executed) == {"A1.4", "A1.5"}
    assert report.final_positions["A1"] == planned.world.agent("A1").position
    assert report.in_goal["A1"] is False
    assert "A1.5" not in {entry["step"] for entry in report.timeline}


def test_a_destroy_by_an_incapable_agent_is_rejected(planned: CoalitionResult) -> None:
    stolen = _destroy(planned, "obstacle 2")
    by_a1 = replace(stolen, id="A1.9", agent="A1", args=(("a", "A1"),) + stolen.args[1:], start=200.0, end=201.0)
    report = simulate(planned.world, _with(planned, "A1", planned.steps["A1"] + (by_a1,)), conflicts=False)
    assert not report.ok and "A1.9" in report.not_executed
    assert any(p.startswith("A1.9") and "A1 has no meaning of destroy" in p for p in report.problems)


def test_a_wait_before_its_event_is_rejected(planned: CoalitionResult) -> None:
    a1 = list(planned.steps["A1"])
    wait = next(i for i, s in enumerate(a1) if s.kind == "wait" and s.args[1] == ("o", "obstacle 2"))
    a1[wait] = replace(a1[wait], start=10.0, end=10.0)
    report = simulate(planned.world, _with(planned, "A1", tuple(a1)), conflicts=False)
    assert not report.ok
    assert report.not_executed[a1[wait].id].startswith(f"{a1[wait].id} ends at 10.000 s")


def test_a_move_through_a_standing_obstacle_is_rejected(planned: CoalitionResult) -> None:
    move = planned.steps["A1"][-1]
    # no waits: A1 leaves its pocket at once, through the door A2 has not destroyed yet
    early = replace(move, start=0.0, end=move.end - move.start)
    report = simulate(planned.world, _with(planned, "A1", (early,)), conflicts=False)
    assert not report.ok and "A1.5" in report.not_executed
    assert any(p.startswith("A1.5 at 0.000 s") and "obstacle 1" in p for p in report.problems)
    assert report.final_positions["A1"] == planned.world.agent("A1").position


def test_a_goal_event_that_holds_from_the_start_and_one_deleted_at_the_end(planned: CoalitionResult) -> None:
    ready = frozenset({"A1", "ready"})
    world = replace(planned.world, facts=(ready,), goal=planned.world.goal + (ready,))
    assert simulate(world, replace(planned, world=world), conflicts=False).ok
    # "obstacle 2" stands at Y3 at the start; A2's destroy deletes that event
    standing = frozenset({"obstacle 2", "place Y3"})
    world = replace(planned.world, goal=planned.world.goal + (standing,))
    report = simulate(world, replace(planned, world=world), conflicts=False)
    assert report.problems == ('the goal event "obstacle 2", "place Y3" does not hold at the end',)


def test_a_goal_event_nobody_produces_does_not_hold(planned: CoalitionResult) -> None:
    world = replace(planned.world, goal=planned.world.goal + (frozenset({"A1", "ready"}),))
    report = simulate(world, replace(planned, world=world), conflicts=False)
    assert not report.ok and report.in_goal["A1"] is False


def test_an_agent_that_stops_short_is_not_in_the_goal(planned: CoalitionResult) -> None:
    a2 = planned.steps["A2"][:-1]
    report = simulate(planned.world, _with(planned, "A2", a2), conflicts=False)
    assert not report.ok and report.in_goal["A2"] is False and report.in_goal["A1"] is True
    assert any("A2 ends at" in p for p in report.problems)


def test_a_wrong_duration_and_a_teleport_are_caught(planned: CoalitionResult) -> None:
    move = planned.steps["A2"][0]
    fast = replace(move, end=move.start + 1.0)
    report = simulate(planned.world, _with(planned, "A2", (fast,) + planned.steps["A2"][1:]), conflicts=False)
    assert any("takes" in p for p in report.problems) and "A2.1" in report.not_executed
    jump = replace(move, path=((50.5, 20.5),) + move.path[1:])
    report = simulate(planned.world, _with(planned, "A2", (jump,) + planned.steps["A2"][1:]), conflicts=False)
    assert any("starts at" in p for p in report.problems)


def test_an_unknown_symbolic_condition_blocks_the_step(planned: CoalitionResult) -> None:
    # a destroy at the wrong place: its conditions ("obstacle 1" at Y3) never hold
    wrong = replace(_destroy(planned, "obstacle 1"), args=(("a", "A2"), ("o", "obstacle 1"), ("p", "place Y3")))
    a2 = tuple(wrong if s.id == wrong.id else s for s in planned.steps["A2"])
    report = simulate(planned.world, _with(planned, "A2", a2), conflicts=False)
    assert report.not_executed["A2.2"].startswith("A2.2 cannot start") and "A2.5" in report.not_executed


def test_the_json_marks_unexecuted_steps(planned: CoalitionResult) -> None:
    a2 = tuple(s for s in planned.steps["A2"] if s.id != _destroy(planned, "obstacle 1").id)
    doctored = _with(planned, "A2", a2)
    doctored = replace(doctored, simulation=simulate(planned.world, doctored, conflicts=False))
    data = doctored.to_dict()
    assert [s["executed"] for s in data["agents"]["A1"]["steps"]] == [True, True, True, False, False]
    assert list(data["simulation"]["not_executed"]) == ["A1.4", "A1.5"]


def test_ground_effects_substitute_the_bindings(planned: CoalitionResult) -> None:
    pre, add = ground_effects(planned.world, _destroy(planned, "obstacle 1"))
    assert frozenset({"obstacle 1", "place X6"}) in pre
    assert frozenset({"obstacle 1", "empty"}) in add
    assert frozenset({"A2", "place X6"}) in pre & add


# ---- robot-robot conflicts ------------------------------------------------------------------

WORLDS = Path(__file__).resolve().parent / "worlds_schedule"


def test_a_head_on_meeting_in_a_corridor_is_a_conflict_with_pair_place_and_time() -> None:
    world = signlang.load([WORLDS / "corridor.sign"])
    result = plan_coalition(world, conflict_free=False)
    assert simulate(world, result, conflicts=False).ok
    report = simulate(world, result, conflicts=True)
    assert not report.ok and len(report.conflicts) == 1
    conflict = report.conflicts[0]
    assert (conflict.first, conflict.second) == ("A1", "A2")
    # both move at speed 1 towards each other along y = 4.5: discs touch when 0.8 apart
    assert conflict.place[1] == pytest.approx(4.5) and 0.0 < conflict.time < 20.0
    assert conflict.describe() in report.problems
    assert report.to_dict()["conflicts"][0]["agents"] == ["A1", "A2"]


def test_robots_standing_in_the_goal_area_conflict() -> None:
    world = signlang.load([WORLDS / "tight_goal.sign"])
    report = simulate(world, plan_coalition(world, conflict_free=False), conflicts=True)
    assert report.conflicts and all(c.distance < 0.8 for c in report.conflicts)


def test_a_meeting_between_sample_times_is_found_exactly() -> None:
    # closest approach 2.12 at t = 0.515; sampled every 0.1 s they are never closer than 2.9
    a = [(0.0, 1.0, (0.0, 0.0), (100.0, 0.0))]
    b = [(0.03, 1.03, (50.0, -50.0), (50.0, 50.0))]
    hit = first_conflict((0.0, 0.0), a, (50.0, -50.0), b, 2.5)
    assert hit is not None and 0.4 < hit[0] < 0.52 and hit[3] == pytest.approx(math.sqrt(4.5))
    assert first_conflict((0.0, 0.0), a, (50.0, -50.0), b, 2.0) is None


def test_a_robot_before_its_first_move_and_after_its_last_one_is_an_obstacle() -> None:
    passing = [(0.0, 10.0, (0.0, 0.0), (10.0, 0.0))]
    # B stands at (5, 0) until it leaves at t = 20: A passes it at t = 5
    later = [(20.0, 25.0, (5.0, 0.0), (5.0, 5.0))]
    hit = first_conflict((0.0, 0.0), passing, (5.0, 0.0), later, 0.8)
    assert hit is not None and hit[0] == pytest.approx(4.2)
    # B arrived at (5, 0) at t = 1 and stays there: A, passing at t = 5, meets it
    arrived = [(0.0, 1.0, (5.0, 5.0), (5.0, 0.0))]
    hit = first_conflict((0.0, 0.0), passing, (5.0, 5.0), arrived, 0.8)
    assert hit is not None and hit[0] == pytest.approx(4.2)
    # while one waits (stands) between two moves
    waiting = [(0.0, 1.0, (5.0, 5.0), (5.0, 0.0)), (8.0, 9.0, (5.0, 0.0), (5.0, -5.0))]
    hit = first_conflict((0.0, 0.0), passing, (5.0, 5.0), waiting, 0.8)
    assert hit is not None and hit[0] == pytest.approx(4.2)
    assert first_conflict((0.0, 0.0), passing, (5.0, 5.0), [(0.0, 1.0, (5.0, 5.0), (6.0, 5.0))], 0.8) is None
