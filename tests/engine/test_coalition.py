"""Generated tasks: solvable ones are solved and pass the simulator, unsolvable ones name the obstacle."""

from __future__ import annotations

import json
import re

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import signlang
from engine.coalition import plan_coalition
from engine.generate import TaskSpec, generate_task

SLOW = settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])

specs = st.builds(
    TaskSpec,
    agents=st.integers(1, 3),
    obstacles=st.integers(1, 4),
    types=st.integers(1, 2),
    size=st.just((40, 40)),
    seed=st.integers(0, 10_000),
)


@SLOW
@given(specs)
def test_every_solvable_task_is_solved_and_passes_the_simulation(spec: TaskSpec) -> None:
    world = signlang.load_text(generate_task(spec), "generated.sign")
    result = plan_coalition(world)
    assert result.success, result.reason
    assert result.simulation is not None and result.simulation.ok
    assert all(result.simulation.in_goal.values())
    destroyed = list(result.destroyed)
    assert len(destroyed) == len(set(destroyed))  # never destroyed twice


@SLOW
@given(specs)
def test_every_unsolvable_task_fails_naming_an_obstacle_nobody_can_destroy(spec: TaskSpec) -> None:
    spec = TaskSpec(spec.agents, spec.obstacles, spec.types, spec.size, spec.seed, unsolvable=True)
    world = signlang.load_text(generate_task(spec), "generated.sign")
    result = plan_coalition(world)
    assert not result.success
    culprit = f"ot{spec.types}"
    stuck = {o.name for o in world.workspace.obstacles if o.type == culprit}
    named = set(re.findall(r'"(obstacle \d+)"', result.reason))
    assert named & stuck, result.reason


def test_chain_of_help_and_determinism() -> None:
    text = generate_task(TaskSpec(3, 4, 2, (40, 40), 1))
    first = plan_coalition(signlang.load_text(text, "chain.sign"))
    assert first.success, first.reason
    # A1 is released by A2, which A3 released first
    pairs = {(m.sender, m.receiver, dict(m.args)["o"]) for m in first.messages if m.accepted}
    assert ("A1", "A2", "obstacle 1") in pairs and ("A2", "A3", "obstacle 2") in pairs
    second = plan_coalition(signlang.load_text(text, "chain.sign"))
    assert json.dumps(first.to_dict()) == json.dumps(second.to_dict())


def test_a_removal_planned_by_two_members_is_done_once_by_the_one_asked() -> None:
    # In this task A4 plans to destroy "obstacle 10" itself while A10, asked by eight members,
    # plans it too: A10 keeps it, A4 asks A10 instead (merged), and nobody destroys it twice.
    result = plan_coalition(signlang.load_text(generate_task(TaskSpec(10, 14, 3, (160, 160), 884)), "dup.sign"))
    assert result.success, result.reason
    assert result.simulation is not None and result.simulation.ok
    assert sorted(result.destroyed) == sorted(set(result.destroyed))
    merged = [(m.sender, m.receiver) for m in result.messages
              if dict(m.args)["o"] == "obstacle 10" and m.accepted and m.answer.startswith("merged")]
    assert ("A4", "A10") in merged
    removers = [agent for agent, steps in result.steps.items()
                if any(step.kind == "skill" and dict(step.args)["o"] == "obstacle 10" for step in steps)]
    assert removers == ["A10"]


def test_a_member_asked_for_several_removals_serves_them_all() -> None:
    result = plan_coalition(signlang.load_text(generate_task(TaskSpec(6, 10, 2, (80, 80), 1)), "many.sign"))
    asked = {dict(m.args)["o"] for m in result.messages if m.accepted and m.receiver == "A3"}
    done = {dict(step.args)["o"] for step in result.steps["A3"] if step.kind == "skill"}
    assert len(asked) >= 3 and asked <= done


def test_a_request_that_would_make_two_members_wait_for_each_other_is_refused_at_once() -> None:
    # A2 is shut in and asks A3 to open its door; A3 is shut in too and waits for A2 to open its
    # own: A3 refuses (naming the cycle), and A2 asks A5, which is free.
    result = plan_coalition(signlang.load_text(generate_task(TaskSpec(5, 8, 2, (60, 60), 1)), "cycle.sign"))
    assert result.success, result.reason
    assert result.simulation is not None and result.simulation.ok
    door = [m for m in result.messages if m.sender == "A2" and dict(m.args)["o"] == "obstacle 2"]
    assert [(m.receiver, m.accepted) for m in door] == [("A3", False), ("A5", True)]
    assert "would wait for help that waits for it (A2 -> A3 -> A2)" in door[0].answer
    assert not any(m.answer.startswith("withdrawn") for m in result.messages)


def test_a_member_that_once_took_a_removal_from_the_keeper_can_still_ask_it() -> None:
    # A3 accepted A11's request for "obstacle 11" (so it may not pass that removal on), A11 then
    # planned the removal itself for ten members; A3, no longer asked, must leave it to A11 and ask
    # it rather than keep its own removal: nobody destroys an obstacle twice.
    result = plan_coalition(signlang.load_text(generate_task(TaskSpec(11, 15, 2, (100, 100), 8011)), "keep.sign"))
    assert result.success, result.reason
    assert result.simulation is not None and result.simulation.ok
    removers = [agent for agent, steps in result.steps.items()
                if any(step.kind == "skill" and dict(step.args)["o"] == "obstacle 11" for step in steps)]
    assert removers == ["A11"]
