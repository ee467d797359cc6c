"""Fact costs and h^2 mutexes of the integer task, on hand-made tasks and on the blocks data."""

from __future__ import annotations

from pathlib import Path as _Path

from engine.heuristic import (
    INFINITE,
    StripsTask,
    bits,
    compile_task,
    fact_costs,
    mutexes,
    pair_costs,
    relaxed_plans,
)
from engine.regression import RegressionPlanner
from kb import Atom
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
    from engine.heuristic import LandmarkCut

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
    from dataclasses import replace

    from engine.heuristic import LandmarkCut
    from engine.regression import _Search
    from kb.params import CognitiveParameters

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
