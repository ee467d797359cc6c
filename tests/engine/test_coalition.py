"""Generated tasks: solvable ones are solved and pass the simulator, unsolvable ones name the obstacle."""

from __future__ import annotations

import json
import re
from pathlib import Path

from fresh import fresh_outputs
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import signlang
from engine.coalition import plan_coalition
from engine.generate import TaskSpec, generate_task

REGRESSIONS = Path(__file__).resolve().parent / "regressions"  # past bugs, as literal worlds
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
    removals = [step.arg("o") for steps in result.steps.values() for step in steps if step.kind == "skill"]
    assert sorted(removals) == sorted(set(removals))  # never destroyed twice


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


def test_chain_of_help() -> None:
    first = plan_coalition(signlang.load([REGRESSIONS / "chain_of_help.sign"]))
    assert first.success, first.reason
    # A1 is released by A2, which A3 released first
    pairs = {(m.sender, m.receiver, dict(m.args)["o"]) for m in first.messages if m.accepted}
    assert ("A1", "A2", "obstacle 1") in pairs and ("A2", "A3", "obstacle 2") in pairs


def test_the_chain_of_help_plans_the_same_in_fresh_processes() -> None:
    code = (
        "import json, sys, signlang; from engine.coalition import plan_coalition\n"
        "print(json.dumps(plan_coalition(signlang.load([sys.argv[1]])).to_dict()))"
    )
    first, second = fresh_outputs(code, str(REGRESSIONS / "chain_of_help.sign"))
    assert first == second and json.loads(first)["success"]


def _removers(result: object, obstacle: str) -> list[str]:
    """Every skill step that removes ``obstacle``, by its agent (a list: twice is visible)."""
    return [
        agent
        for agent, steps in result.steps.items()  # type: ignore[attr-defined]
        for step in steps
        if step.kind == "skill" and step.arg("o") == obstacle
    ]


def _awaited(result: object, agent: str) -> set[str]:
    """The obstacles ``agent``'s plan waits for."""
    return {step.arg("o") for step in result.steps[agent] if step.kind == "wait"}  # type: ignore[attr-defined]


def test_a_removal_many_members_need_is_done_once_by_the_one_asked() -> None:
    # Eight members need "obstacle 10" gone: exactly one skill step removes it, and every accepted
    # request for it went to the member that removes it.
    result = plan_coalition(signlang.load([REGRESSIONS / "removal_many_need_done_once.sign"]))
    assert result.success, result.reason
    assert result.simulation is not None and result.simulation.ok
    removals = [step.arg("o") for steps in result.steps.values() for step in steps if step.kind == "skill"]
    assert sorted(removals) == sorted(set(removals))
    [remover] = _removers(result, "obstacle 10")
    asked = [m for m in result.messages if m.accepted and dict(m.args)["o"] == "obstacle 10"]
    assert len({m.sender for m in asked}) >= 2
    for message in asked:
        assert message.receiver == remover or "obstacle 10" in _awaited(result, message.receiver)


def test_a_member_asked_for_several_removals_serves_them_all() -> None:
    result = plan_coalition(signlang.load([REGRESSIONS / "member_asked_several_removals.sign"]))
    assert result.success, result.reason
    served = 0
    for agent, steps in result.steps.items():
        asked = {dict(m.args)["o"] for m in result.messages if m.accepted and m.receiver == agent}
        done = {step.arg("o") for step in steps if step.kind == "skill"}
        # what it does not do itself it waits for, from the member that does
        assert asked <= done | _awaited(result, agent), agent
        served = max(served, len(asked))
    assert served >= 2


def test_a_shut_in_member_is_not_asked_while_a_free_one_can_help() -> None:
    # A2 is shut in and needs its door opened; A3 could destroy it but is shut in too (and would
    # wait for A2): the free A5 is asked, at once, and nothing is withdrawn.
    result = plan_coalition(signlang.load([REGRESSIONS / "shut_in_not_asked_while_free_helps.sign"]))
    assert result.success, result.reason
    assert result.simulation is not None and result.simulation.ok
    door = [m for m in result.messages if m.sender == "A2" and dict(m.args)["o"] == "obstacle 2"]
    assert [(m.receiver, m.accepted) for m in door] == [("A5", True)]
    assert not any(m.answer.startswith("withdrawn") for m in result.messages)


def test_a_member_that_once_took_a_removal_from_the_keeper_can_still_ask_it() -> None:
    # Ten members need "obstacle 11" gone: it is removed once, and whoever removes it is the
    # member every accepted request for it went to.
    result = plan_coalition(signlang.load([REGRESSIONS / "keeper_removal_asked_again.sign"]))
    assert result.success, result.reason
    assert result.simulation is not None and result.simulation.ok
    [remover] = _removers(result, "obstacle 11")
    for message in result.messages:
        if message.accepted and dict(message.args)["o"] == "obstacle 11":
            assert message.receiver == remover or "obstacle 11" in _awaited(result, message.receiver)


def test_an_agent_that_may_ask_when_faster_asks_for_the_short_way() -> None:
    # The world of tests/engine/worlds/ask_when_faster_off.sign, where A1 opens the long way itself;
    # with ask_when_faster it asks A2, who stands at the short way's gate, and the plan is shorter.
    path = Path(__file__).resolve().parent / "worlds" / "ask_when_faster_off.sign"
    text = path.read_text(encoding="utf-8")
    faster = text.replace(
        "{ skill destroy }\n}\n\nagent A2", "{ skill destroy }\n  param ask_when_faster = true\n}\n\nagent A2", 1
    )
    assert faster != text
    own = plan_coalition(signlang.load_text(text, "own.sign"))
    helped = plan_coalition(signlang.load_text(faster, "faster.sign"))
    assert own.success and helped.success, (own.reason, helped.reason)
    assert own.destroyed == ("rock",) and helped.destroyed == ("steel gate",)
    assert [(m.sender, m.receiver) for m in helped.messages if m.accepted] == [("A1", "A2")]
    assert helped.makespan < own.makespan


def test_a_merged_request_stays_a_commitment_when_its_receiver_replans() -> None:
    # A helper accepted requests because its own plan removed the obstacle already (merged); a
    # later request made it re-plan along another way without that removal, and the senders
    # waited for it forever ("nobody's plan achieves ... that A8 waits for")
    result = plan_coalition(signlang.load([REGRESSIONS / "merged_request_kept.sign"]), conflict_free=False)
    assert result.success, result.reason
    assert result.simulation is not None and result.simulation.ok
    merged = [m for m in result.messages if m.accepted and m.answer.startswith("merged")]
    assert merged
    for message in merged:
        assert _removers(result, dict(message.args)["o"]) == [message.receiver], message.label()
