"""Fact costs and h^2 mutexes of the integer task, on hand-made tasks and on the blocks data."""

from __future__ import annotations

import doctest
import importlib
import math
import random
from dataclasses import replace
from pathlib import Path as _Path

import pytest
from lmcut_reference import ReferenceLandmarkCut

from engine.heuristic import (
    INFINITE,
    LandmarkCut,
    StripsTask,
    bits,
    compile_task,
    fact_costs,
    mutexes,
    pair_costs,
    relaxed_plans,
)
from engine.regression import RegressionPlanner, _Search
from kb import Atom
from kb.params import CognitiveParameters
from signlang.pddl import load_pddl

DATA = _Path(__file__).with_name("data")


def _chain() -> StripsTask:
    # 0 -a-> 1 (deleting 0), 1 -b-> 2, and 3 needs 0 and 2 together: never
    f = frozenset
    return StripsTask(
        4,
        f({0}),
        f({3}),
        (
            (f({0}), f({1}), f({0})),
            (f({1}), f({2}), f()),
            (f({0, 2}), f({3}), f()),
        ),
    )


def test_h_add_and_h_max_differ_on_joint_conditions() -> None:
    f = frozenset
    task = StripsTask(3, f(), f({2}), ((f(), f({0}), f()), (f(), f({1}), f()), (f({0, 1}), f({2}), f())))
    assert fact_costs(task, "add") == [1, 1, 3]
    assert fact_costs(task, "max") == [1, 1, 2]


def test_h_max_is_blind_to_the_mutex_h2_sees() -> None:
    task = _chain()
    assert fact_costs(task, "max")[3] == 3  # h_max thinks 3 is reachable
    pairs = pair_costs(task)
    assert pairs[3, 3] >= 2**28 and mutexes(task)[0] >> 2 & 1


def test_negative_conditions_compile_to_complements() -> None:
    f = frozenset
    task, negated = compile_task(
        2,
        f({0}),
        f({1}),
        [
            (f(), f({0}), f({1}), f()),  # needs 0 absent
            (f({0}), f(), f(), f({0})),  # deletes 0
        ],
    )
    assert negated == {0: 2} and 2 not in task.init
    assert task.actions[1][1] == {2} and fact_costs(task, "add")[1] == 2


def test_blocks_mutexes_hand_and_towers() -> None:
    world = load_pddl(DATA / "blocks_domain.pddl", DATA / "blocks_reverse3.pddl")
    planner = RegressionPlanner(world.knowledge_base(world.agent_names[0]))
    prepared = planner.prepare(frozenset(world.facts), frozenset(world.goal), {}, frozenset())
    n = prepared.numbers

    def mutex(a: Atom, b: Atom) -> bool:
        return bool(prepared.mutex[n[a]] >> n[b] & 1)

    assert mutex(Atom("holding", "a"), Atom("handempty"))
    assert mutex(Atom("holding", "a"), Atom("holding", "b"))
    assert mutex(Atom("on", "a", "b"), Atom("on", "a", "c"))
    assert mutex(Atom("on", "a", "b"), Atom("clear", "b"))
    assert not mutex(Atom("on", "a", "b"), Atom("on", "b", "c"))


def test_mutex_bitsets_are_the_infinite_pairs_of_h2() -> None:
    for problem in ("reverse3", "swap"):
        world = load_pddl(DATA / "blocks_domain.pddl", DATA / f"blocks_{problem}.pddl")
        planner = RegressionPlanner(world.knowledge_base(world.agent_names[0]))
        task = planner.prepare(frozenset(world.facts), frozenset(world.goal), {}, frozenset()).task
        pairs, found = pair_costs(task), mutexes(task)
        reachable = [pairs[a, a] < INFINITE for a in range(task.size)]
        for a in range(task.size):
            expected = {b for b in range(task.size) if reachable[a] and reachable[b] and pairs[a, b] >= INFINITE}
            assert set(bits(found[a])) == expected


def test_relaxed_plans_count_shared_achievers_once() -> None:
    f = frozenset
    # one action adds 0 and 1, another needs both for 2: h_add(2) = 3, its relaxed plan 2 actions
    task = StripsTask(4, f(), f({2, 3}), ((f(), f({0, 1}), f()), (f({0, 1}), f({2}), f()), (f({0}), f({3}), f())))
    costs = fact_costs(task, "add")
    plans = relaxed_plans(task, costs)
    assert costs[2] == 3 and (plans[2] | plans[3]).bit_count() == 3


def test_landmark_cut_lies_between_h_max_and_the_optimal_cost() -> None:
    # h_max, LM-cut by hand (the relaxed plans), optimal plan length
    cases = (("blocks", "reverse3", 4, 5, 6), ("blocks", "swap", 3, 3, 4), ("rooms", "lamps", 3, 5, 7))
    for domain, problem, h_max_expected, lm_cut, optimal in cases:
        world = load_pddl(DATA / f"{domain}_domain.pddl", DATA / f"{domain}_{problem}.pddl")
        planner = RegressionPlanner(world.knowledge_base(world.agent_names[0]))
        prepared = planner.prepare(frozenset(world.facts), frozenset(world.goal), {}, frozenset())
        task = prepared.task
        h_max = max(fact_costs(task, "max")[g] for g in task.goal)
        value = LandmarkCut(task)(task.goal)
        assert (h_max, value) == (h_max_expected, lm_cut) and value <= optimal


def test_landmark_cut_never_overestimates_along_a_shortest_plan() -> None:
    # the regressed goals of a shortest plan: the i-th needs exactly i actions from the start
    for domain, problem in (("blocks", "reverse3"), ("rooms", "lamps")):
        world = load_pddl(DATA / f"{domain}_domain.pddl", DATA / f"{domain}_{problem}.pddl")
        planner = RegressionPlanner(world.knowledge_base(world.agent_names[0]))
        prepared = planner.prepare(frozenset(world.facts), frozenset(world.goal), {}, frozenset())
        path, _ = _Search(prepared, replace(CognitiveParameters(), search="complete")).run()
        assert path is not None
        estimate = LandmarkCut(prepared.task)
        goals = [prepared.task.goal] + [goal for _, goal in path]
        for needed, goal in zip(range(len(path), -1, -1), goals):
            assert estimate(goal) <= needed
        h_max = max(fact_costs(prepared.task, "max")[g] for g in prepared.task.goal)
        assert estimate(goals[0]) >= h_max


_f = frozenset
# (atoms, start, actions as (conditions, effects, deletes), goal, LM-cut worked out by hand)
_BY_HAND = {
    # three single-action landmarks, one per round: {2}, then {1}, then {0}; h_max is only 2
    "joint conditions": (4, {0}, (({0}, {1}, ()), ({0}, {2}, ()), ({1, 2}, {3}, ())), {3}, 3),
    # two achievers of atom 1 form one disjunctive landmark {0, 1}: counted once
    "either of two": (3, {0}, (({0}, {1}, ()), ({0}, {1}, ()), ({1}, {2}, ())), {2}, 2),
    # one action gives both conditions of the next: 2, where h_add counts 3
    "shared effect": (4, {0}, (({0}, {1, 2}, ()), ({1, 2}, {3}, ())), {3}, 2),
    # the plan must undo action 0 (3 actions); deletes are ignored, and atom 0 holds at the start
    "deletes ignored": (3, {0}, (({0}, {1}, {0}), ({1}, {0}, {1}), ({1}, {2}, ())), {0, 2}, 2),
    # an action without conditions starts the chain
    "no conditions": (2, set(), ((set(), {0}, ()), ({0}, {1}, ())), {1}, 2),
    "holds at the start": (2, {0, 1}, (({0}, {1}, ()),), {0, 1}, 0),
    "nothing achieves atom 2": (3, {0}, (({0}, {1}, ()),), {1, 2}, math.inf),
}


@pytest.mark.parametrize("case", sorted(_BY_HAND))
def test_landmark_cut_on_tiny_tasks_worked_out_by_hand(case: str) -> None:
    size, start, actions, goal, expected = _BY_HAND[case]
    task = StripsTask(size, _f(start), _f(goal), tuple((_f(p), _f(a), _f(d)) for p, a, d in actions))
    assert LandmarkCut(task)(_f(goal)) == expected
    assert ReferenceLandmarkCut(task)(_f(goal)) == expected


def _prepared(domain: str, problem: str):
    world = load_pddl(DATA / f"{domain}_domain.pddl", DATA / f"{domain}_{problem}.pddl")
    planner = RegressionPlanner(world.knowledge_base(world.agent_names[0]))
    return planner.prepare(frozenset(world.facts), frozenset(world.goal), {}, frozenset())


_SMALL = [("blocks", "reverse3"), ("blocks", "swap"), ("rooms", "lamps")]


@pytest.mark.parametrize(("domain", "problem"), _SMALL)
def test_compiled_landmark_cut_gives_the_values_of_the_python_one_from_the_start(domain: str, problem: str) -> None:
    # the goals regressed over a shortest plan, then random sets of atoms
    prepared = _prepared(domain, problem)
    path, _ = _Search(prepared, replace(CognitiveParameters(), search="complete")).run()
    assert path
    pick = random.Random(len(problem))
    atoms = range(prepared.task.size)
    goals = [prepared.task.goal, *(goal for _, goal in path)]
    goals += [_f(pick.sample(atoms, pick.randint(1, 6))) for _ in range(300)]
    compiled, reference = LandmarkCut(prepared.task), ReferenceLandmarkCut(prepared.task)
    values = [compiled(goal) for goal in goals]
    assert values == [reference(goal) for goal in goals]
    assert len(set(values)) > 3  # the goals are not all alike


@pytest.mark.parametrize(("domain", "problem"), _SMALL)
def test_compiled_landmark_cut_gives_the_values_of_the_python_one_from_every_situation_met(
    domain: str, problem: str
) -> None:
    # the situations the complete (forward) search estimates: the reference starts from each
    prepared = _prepared(domain, problem)
    task = prepared.task
    search = _Search(prepared, replace(CognitiveParameters(), search="complete"))
    assert search.landmarks is not None
    estimate, met = search.landmarks.from_state, {}

    def recorded(state: int) -> float:
        met[state] = estimate(state)
        return met[state]

    search.landmarks.from_state = recorded  # type: ignore[method-assign]
    assert search.run()[0]
    assert len(met) >= 5 and len(set(met.values())) > 2
    for state, value in met.items():
        assert ReferenceLandmarkCut(replace(task, init=_f(bits(state))))(task.goal) == value


@pytest.mark.parametrize("module", ["engine.heuristic", "engine.lmcut_kernel", "engine.regression"])
def test_docstring_examples(module: str) -> None:
    result = doctest.testmod(importlib.import_module(module))
    assert result.failed == 0 and result.attempted > 0
