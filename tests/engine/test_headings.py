"""Turn limits are kinematic: a robot's heading carries from one move to the next (issue 10)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import signlang
from engine.coalition import plan_coalition
from engine.generate import TaskSpec, generate_task
from engine.result import PlanStep

ROOT = Path(__file__).resolve().parents[2]
WORLDS = sorted([*ROOT.glob("examples/*.sign"), *(ROOT / "tests" / "engine" / "worlds").glob("*.sign")])
ALPHA = re.compile(r"alpha=([0-9.]+)")


def _direction(a: tuple[float, float], b: tuple[float, float]) -> float:
    return math.degrees(math.atan2(b[1] - a[1], b[0] - a[0]))


def _turn(before: float, after: float) -> float:
    return abs((after - before + 180.0) % 360.0 - 180.0)


def _sections(path: tuple[tuple[float, float], ...]) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    return [(a, b) for a, b in zip(path, path[1:]) if a != b]


def _turns_between_moves(steps: tuple[PlanStep, ...]) -> list[tuple[str, float, float]]:
    """(step id, turn, alpha) at the start of every move that follows a move directly."""
    found = []
    for before, after in zip(steps, steps[1:]):
        if before.kind != "move" or after.kind != "move":
            continue
        limit = ALPHA.search(after.operator)
        first, last = _sections(after.path), _sections(before.path)
        if limit is None or not first or not last:
            continue
        found.append((after.id, _turn(_direction(*last[-1]), _direction(*first[0])), float(limit.group(1))))
    return found


@pytest.mark.parametrize("path", WORLDS, ids=lambda p: p.name)
def test_a_move_right_after_a_move_turns_at_most_alpha_at_the_waypoint(path: Path) -> None:
    result = plan_coalition(signlang.load([str(path)]))
    for agent, steps in result.steps.items():
        for step_id, turn, alpha in _turns_between_moves(steps):
            assert turn <= alpha + 1e-6, f"{agent} turns {turn:.1f} deg > {alpha} at the start of {step_id}"


@pytest.mark.parametrize("name", ["own_door.sign", "chain_of_three.sign", "shut_in_self_opener_nearest_cells.sign"])
def test_a_robot_that_cannot_turn_in_place_keeps_its_heading_across_stops(name: str) -> None:
    # With turn_in_place false, every move starts within alpha of where the previous move ended,
    # skills and waits in between included; or the coalition finds no plan and says why.
    text = (ROOT / "tests" / "engine" / "worlds" / name).read_text(encoding="utf-8")
    car = _car_like(text)
    assert car != text
    result = plan_coalition(signlang.load_text(car, name))
    if not result.success:
        assert result.reason
        return
    _assert_every_move_starts_within_alpha(result)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(agents=st.integers(2, 4), obstacles=st.integers(1, 4), seed=st.integers(0, 10_000))
def test_every_turn_of_a_robot_that_cannot_turn_in_place_respects_alpha(agents: int, obstacles: int, seed: int) -> None:
    # Random coalitions whose robots cannot turn in place: in the produced (conflict-free) plan,
    # every move of an angle-limited robot starts within alpha of where its previous move ended,
    # stops included, or the coalition says it found no plan.
    text = generate_task(TaskSpec(agents, obstacles, 2, (40, 40), seed))
    car = _car_like(text)
    result = plan_coalition(signlang.load_text(car, "random.sign"))
    if not result.success:
        return
    _assert_every_move_starts_within_alpha(result)


def _car_like(text: str) -> str:
    """The world with every robot unable to turn in place."""
    return re.sub(r"(agent A\d+ : agent \{)", r"\1\n  param turn_in_place = false", text)


def _assert_every_move_starts_within_alpha(result: object) -> None:
    """Every move of an angle-limited robot starts within alpha of where its previous move ended."""
    for agent, steps in result.steps.items():  # type: ignore[attr-defined]
        moves = [s for s in steps if s.kind == "move" and _sections(s.path)]
        for before, after in zip(moves, moves[1:]):
            limit = ALPHA.search(after.operator)
            if limit is None:
                continue
            turn = _turn(_direction(*_sections(before.path)[-1]), _direction(*_sections(after.path)[0]))
            assert turn <= float(limit.group(1)) + 1e-6, f"{agent} turns {turn:.1f} deg at {after.id}"
