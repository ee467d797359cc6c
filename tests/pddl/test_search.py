"""Regression search on ordered worlds: valid plans in every mode, shortest ones when complete."""

from __future__ import annotations

from collections import deque
from pathlib import Path
from pathlib import Path as _Path

import pytest

from engine.pma import Planner, applicable, apply
from engine.reachability import ground_reachable
from engine.symbolic import plan_symbolic
from kb import Atom, World
from kb.params import CognitiveParameters
from signlang.pddl import load_pddl

DATA = _Path(__file__).with_name("data")

TASKS = [
    ("blocks_domain.pddl", "blocks_swap.pddl"),
    ("blocks_domain.pddl", "blocks_reverse3.pddl"),
    ("rooms_domain.pddl", "rooms_lamps.pddl"),
]
MODES = ("complete", "satisficing", "greedy")


def _world(domain: str, problem: str) -> World:
    return load_pddl(DATA / domain, DATA / problem)


def _shortest(world: World) -> int:
    """Breadth first forward over the reachable ground actions: the optimal plan length."""
    kb = world.knowledge_base(world.agent_names[0])
    start, goal = frozenset(world.facts), frozenset(world.goal)
    actions = ground_reachable(kb, start).actions
    seen = {start}
    queue = deque([(start, 0)])
    while queue:
        state, depth = queue.popleft()
        if goal <= state:
            return depth
        for action in actions:
            if applicable(state, action):
                after = apply(state, action)
                if after not in seen:
                    seen.add(after)
                    queue.append((after, depth + 1))
    raise AssertionError("no plan")


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize(("domain", "problem"), TASKS)
def test_every_mode_finds_a_plan_the_validator_accepts(
    domain: str, problem: str, mode: str, validate, tmp_path: Path
) -> None:
    world = _world(domain, problem)
    result = plan_symbolic(world, CognitiveParameters(search=mode, max_depth=50))
    if mode == "greedy" and not result.success:
        # the paper's rule keeps only the candidates of maximal coverage: it may miss plans
        assert result.reason.startswith("the greedy search") and problem != "rooms_lamps.pddl"
        return
    assert result.success, result.reason
    assert validate(DATA / domain, DATA / problem, result.pddl_plan(), tmp_path)
    if mode == "complete":
        assert len(result.steps) == _shortest(world)


def test_ordered_events_keep_their_positions() -> None:
    result = plan_symbolic(_world("blocks_domain.pddl", "blocks_swap.pddl"), CognitiveParameters(search="complete"))
    assert result.pddl_plan() == ["(unstack b a)", "(put-down b)", "(pick-up a)", "(stack a b)"]


def test_negative_conditions_and_explicit_deletes_are_respected() -> None:
    result = plan_symbolic(_world("rooms_domain.pddl", "rooms_lamps.pddl"), CognitiveParameters(search="complete"))
    calls = result.pddl_plan()
    assert calls.index("(repair l2)") < calls.index("(switch-on l2 r2)")
    go = next(s.action for s in result.steps if s.action.action == "go")
    assert go.delete == {Atom("at", go.binding("from"))}


def test_an_unsolvable_task_is_reported() -> None:
    result = plan_symbolic(_world("rooms_domain.pddl", "rooms_unsolvable.pddl"))
    assert not result.success and "lit(l1)" in result.reason


def test_grounding_keeps_only_reachable_actions() -> None:
    world = _world("rooms_domain.pddl", "rooms_unsolvable.pddl")
    kb = world.knowledge_base(world.agent_names[0])
    labels = {a.label() for a in ground_reachable(kb, frozenset(world.facts)).actions}
    # r2 is never reached: no go into or out of it, no switch-on there; go(x, x) fails ?from != ?to
    assert labels == {"go(r1, main)", "go(main, r1)"}


def test_the_planner_is_reused_across_starts() -> None:
    world = _world("blocks_domain.pddl", "blocks_reverse3.pddl")
    kb = world.knowledge_base(world.agent_names[0])
    planner = Planner(kb, agents={kb.agent}, params=CognitiveParameters(search="complete"))
    goal = frozenset(world.goal)
    first = planner.plan(frozenset(world.facts), goal)
    middle = frozenset(world.facts)
    for step in first.steps[:2]:
        middle = apply(middle, step.action)
    again = planner.plan(middle, goal)
    assert again.found and len(again.steps) == len(first.steps) - 2


def test_timeout_and_budget_are_reported() -> None:
    world = _world("blocks_domain.pddl", "blocks_reverse3.pddl")
    result = plan_symbolic(world, CognitiveParameters(search="complete", max_expansions=1))
    assert not result.success and "max_expansions" in result.reason
    result = plan_symbolic(world, CognitiveParameters(search="complete", max_depth=3))
    assert not result.success and "max_depth" in result.reason
