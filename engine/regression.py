"""Heuristic regression search over ordered worlds, in the spirit of HSPr (Bonet & Geffner 2001).

The PMA's P-step regresses a goal ``G`` over an action whose effects achieve part of it and
delete none of it: ``G' = (G - add) | pre``, until ``G'`` holds at the start. This module runs
that search for worlds with ordered significances (:func:`engine.reachability.is_ordered`):

* the actions are grounded by reachability from the start (:mod:`engine.reachability`);
* fact costs are computed once, forward from the start (:mod:`engine.heuristic`), and a regressed
  goal is estimated from them: the number of distinct actions in the relaxed plans (through the
  cheapest achievers by ``h_add``) of its atoms;
* regressed goals that cannot be reached are pruned: an atom with infinite cost (a static fact
  that is false, an atom nothing achieves) or two atoms that are mutex by ``h^2``; an action is
  also not regressed over when one of its effects is mutex with what the goal keeps.

Goals are bitsets (Python integers, bit ``i`` for atom ``i``): union, difference and the mutex
tests are single integer operations.

Search modes (:attr:`kb.params.CognitiveParameters.search`):

``complete``
    A* on plan length forward from the start, with LM-cut (admissible) from each situation: the
    plan found is a shortest one; its P-steps are the goals regressed over it (see
    :meth:`_Search.forward` for why this one search runs forward);
``satisficing``
    greedy best-first on the relaxed-plan count (ties: fewer actions so far, then generation
    order);
``greedy``
    the paper's rule: depth first over the candidates of maximal coverage of the goal only, with
    backtracking among them (ties ordered by ``h_add``); it can miss plans.

Examples
--------
>>> from signlang.pddl import world_from_text
>>> domain = '''(define (domain d) (:predicates (at ?x) (road ?x ?y))
...   (:action go :parameters (?x ?y) :precondition (and (at ?x) (road ?x ?y))
...    :effect (and (at ?y) (not (at ?x)))))'''
>>> problem = '''(define (problem p) (:domain d) (:objects a b c)
...   (:init (at a) (road a b) (road b c)) (:goal (at c)))'''
>>> world = world_from_text(domain, problem)
>>> kb = world.knowledge_base("planner")
>>> from engine.pma import Planner  # it plans ordered worlds with this module
>>> result = Planner(kb, agents={kb.agent}).plan(frozenset(world.facts), frozenset(world.goal))
>>> [step.action.label() for step in result.steps]
['go(a, b)', 'go(b, c)']
"""

from __future__ import annotations

import heapq
import itertools
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from engine.ground import OWN, GroundAction, KeyPatterns, TypeQueries
from engine.heuristic import (
    LandmarkCut,
    StripsTask,
    bits,
    compile_task,
    fact_costs,
    mask_of,
    mutexes,
    relaxed_plans,
)
from engine.pma import PlannedStep, PMAResult, no_plan
from engine.reachability import ground_reachable, schemas
from engine.trace import Trace
from kb import Event, KnowledgeBase, Meaning, Situation, event_key, format_event
from kb.params import CognitiveParameters
from kb.situations import situation_data

ActionKey = tuple[str, tuple[tuple[str, str], ...]]
_CLOCK_EVERY = 16  # expansions between two looks at the clock


@dataclass(frozen=True)
class Prepared:
    """What one start situation gives: the ground actions, the integer task and its costs."""

    actions: tuple[GroundAction, ...]
    numbers: Mapping[Event, int]
    task: StripsTask
    add_costs: tuple[float, ...]
    plans: tuple[int, ...]  # per atom: the actions of its relaxed plan (a bitset)
    mutex: tuple[int, ...]  # per atom: the atoms mutex with it (a bitset)
    # per action, bitsets: conditions, effects, deletes, the atoms mutex with an effect and with
    # a condition
    masks: tuple[tuple[int, int, int, int, int], ...]


class _Timeout(Exception):
    pass


class RegressionPlanner:
    """The regression search of one agent's planner over an ordered world, reused across runs.

    :class:`engine.pma.Planner` builds one for an ordered world and hands it each run
    (:meth:`run`); grounding and fact costs are kept for the last start.
    """

    def __init__(
        self,
        kb: KnowledgeBase,
        *,
        params: CognitiveParameters = CognitiveParameters(),
        types: TypeQueries | None = None,
    ) -> None:
        self.kb = kb
        self.params = params
        self.schemas = schemas(kb, types)
        self._prepared: tuple[tuple[Any, ...], Prepared] | None = None

    # -- preparation -------------------------------------------------------------------------

    def prepare(
        self,
        start: Situation,
        goal: Situation,
        extra: Mapping[ActionKey, frozenset[Event]],
        excluded: frozenset[ActionKey],
    ) -> Prepared:
        """Ground from ``start``, number the atoms, compute the fact costs (memoised)."""
        key = (start, goal, tuple(sorted((k, tuple(sorted(v, key=event_key))) for k, v in extra.items())), excluded)
        if self._prepared is not None and self._prepared[0] == key:
            return self._prepared[1]
        reached = ground_reachable(self.kb, start, schema_list=self.schemas)
        actions = list(reached.actions)
        if extra or excluded:
            extra_patterns = KeyPatterns((k, frozenset(v)) for k, v in extra.items())
            excluded_patterns = KeyPatterns((k, frozenset()) for k in excluded)
            adjusted = []
            for action in actions:
                if excluded_patterns.lookup(action.key) is not None:
                    continue
                more = extra_patterns.lookup(action.key)
                adjusted.append(action.with_conditions(more) if more else action)
            actions = adjusted
        events = set(start) | set(goal)
        for action in actions:
            events |= action.pre | action.add | action.absent | action.removes
        ordered = sorted(events, key=event_key)
        numbers = {e: i for i, e in enumerate(ordered)}

        def ids(facts: frozenset[Event]) -> frozenset[int]:
            return frozenset(numbers[e] for e in facts)

        task, _ = compile_task(
            len(ordered),
            ids(start),
            ids(goal),
            [(ids(a.pre), ids(a.absent), ids(a.add), ids(a.delete)) for a in actions],
        )
        add_costs = tuple(fact_costs(task, "add"))
        mutex = mutexes(task)

        def union(atoms: frozenset[int]) -> int:
            found = 0
            for atom in atoms:
                found |= mutex[atom]
            return found

        prepared = Prepared(
            tuple(actions),
            numbers,
            task,
            add_costs,
            relaxed_plans(task, add_costs),
            mutex,
            tuple(
                (mask_of(pre), mask_of(add), mask_of(delete), union(add), union(pre))
                for pre, add, delete in task.actions
            ),
        )
        self._prepared = (key, prepared)
        return prepared

    # -- the run -----------------------------------------------------------------------------

    def run(
        self,
        start: Situation,
        goal: Situation,
        extra_conditions: Mapping[ActionKey, frozenset[Event]],
        excluded: frozenset[ActionKey],
        trace: Trace | None,
        pma_id: int | None,
    ) -> PMAResult:
        """One run from ``start`` to ``goal``, its records under the ``pma`` record ``pma_id``
        that :meth:`engine.pma.Planner.plan` opened (see :func:`engine.pma.pma` for the rest)."""
        params = self.params
        prepared = self.prepare(start, goal, extra_conditions, excluded)
        search = _Search(prepared, params)
        try:
            path, reason = search.run()
        except _Timeout:
            path, reason = None, f"gave up after {params.timeout:g} s (timeout)"
        if path is None:
            return no_plan(self.kb, reason, search.expansions, search.generated, trace, pma_id)
        events = {i: e for e, i in prepared.numbers.items()}
        steps = []
        goal_ids = prepared.task.goal
        for number, (action_number, regressed) in enumerate(path, start=1):
            action = prepared.actions[action_number]
            serves = frozenset(events[i] for i in goal_ids if i in events) & action.add
            p_id = None
            if trace is not None:
                p_id = trace.add(
                    "p_step",
                    f"regressed over {action.label()}: {len(regressed - prepared.task.init)} atom(s) still to achieve",
                    parent=pma_id,
                    agent=self.kb.agent,
                    action=action.action,
                    args=dict(action.bindings),
                    iteration=number,
                    goal=situation_data(events[i] for i in regressed if i in events),
                )
            meaning = self.schemas_meaning(action.action)
            steps.append(PlannedStep(action, OWN, meaning, None, serves, p_id))
            goal_ids = regressed
        steps.reverse()
        reason = f"{self.kb.agent} has a plan of {len(steps)} step(s) ({search.expansions} regressed goals expanded)"
        return PMAResult(True, tuple(steps), reason, search.expansions, pma_id)

    def schemas_meaning(self, action: str) -> Meaning:
        for schema in self.schemas:
            if schema.action == action:
                return schema.meaning
        raise KeyError(action)


class _Search:
    """One regression search over a prepared task; goals are bitsets of atoms."""

    def __init__(self, prepared: Prepared, params: CognitiveParameters) -> None:
        self.p = prepared
        self.task = prepared.task
        self.params = params
        self.init = mask_of(prepared.task.init)
        self.expansions = 0
        self.generated = 0
        self.deadline = (time.monotonic() + params.timeout) if params.timeout else math.inf
        # the complete search estimates with LM-cut; the others need no landmarks
        self.landmarks = LandmarkCut(prepared.task) if params.search == "complete" else None

    def _tick(self) -> None:
        self.expansions += 1
        if self.expansions % _CLOCK_EVERY == 0 and time.monotonic() > self.deadline:
            raise _Timeout

    def h_add(self, goal: int) -> float:
        costs = self.p.add_costs
        return sum(costs[i] for i in bits(goal & ~self.init))

    def h_plans(self, goal: int) -> float:
        """The number of distinct actions in the relaxed plans of the goal's atoms (inf if one
        is unreachable)."""
        costs, plans = self.p.add_costs, self.p.plans
        union = 0
        for atom in bits(goal & ~self.init):
            if math.isinf(costs[atom]):
                return math.inf
            union |= plans[atom]
        return union.bit_count()

    def successors(self, goal: int) -> list[tuple[int, int]]:
        """Valid, consistent regressions of ``goal`` in action order: ``(action, regressed)``."""
        achievers, masks = self.task.achievers, self.p.masks
        relevant: set[int] = set()
        for atom in bits(goal):
            relevant.update(achievers[atom])
        result = []
        for number in sorted(relevant):
            pre, add, delete, after, before = masks[number]
            if delete & goal:
                continue  # the P-step: it would destroy what the goal still needs
            kept = goal & ~add
            if after & kept:
                continue  # after the action, its effects and what the goal keeps hold together
            regressed = kept | pre
            if before & regressed:
                continue
            result.append((number, regressed))
        return result

    def run(self) -> tuple[list[tuple[int, frozenset[int]]] | None, str]:
        goal = mask_of(self.task.goal)
        if not goal & ~self.init:
            return [], ""
        if math.isinf(self.h_add(goal)):
            dead = [i for i in bits(goal) if math.isinf(self.p.add_costs[i])]
            name = min((e for e, i in self.p.numbers.items() if i in dead), key=event_key)
            return None, f"no plan: nothing reachable from the start achieves {format_event(name)}"
        if self.params.search == "greedy":
            return self.greedy(goal)
        if self.params.search == "complete":
            return self.forward(goal)
        return self.best_first(goal)

    def forward(self, goal: int) -> tuple[list[tuple[int, frozenset[int]]] | None, str]:
        """A* forward from the start on plan length, estimated by LM-cut from each situation.

        Why not backward as the other modes: LM-cut of a regressed goal is computed from the
        start, where it keeps every atom of the start true for good (deletes are relaxed), so a
        plan that must come back to one (the lift to its first floor) looks a step cheaper from
        every regressed goal, and the goals below the optimal cost grow without bound (miconic
        task 9: over 110,000 expanded, none of them ending a plan). From a situation the same
        estimate sees where the plan stands. Ties: the lower estimate, then generation order.
        The plan's P-steps are the goals regressed over it, as the backward search reports them.
        """
        assert self.landmarks is not None
        estimate = self.landmarks.from_state
        masks = self.p.masks
        start = self.init
        h0 = estimate(start)
        if math.isinf(h0):
            return None, "no plan: the goal cannot be reached even with deletes ignored"
        best: dict[int, int] = {start: 0}
        parent: dict[int, tuple[int, int]] = {}
        known: dict[int, float] = {start: h0}  # the estimate of every situation met
        order = itertools.count(1)
        # (priority, estimate, generation order, situation, actions so far)
        frontier: list[tuple[float, float, int, int, int]] = [(h0, h0, 0, start, 0)]
        max_depth, budget = self.params.max_depth, self.params.max_expansions
        cut = False
        while frontier:
            _, h, _, state, depth = heapq.heappop(frontier)
            if best[state] != depth:
                continue
            if state & goal == goal:
                plan = []
                while state in parent:
                    state, number = parent[state]
                    plan.append(number)
                return self._regressed(goal, plan), ""
            if depth >= max_depth:
                cut = True
                continue
            if self.expansions >= budget:
                return None, f"gave up after expanding {self.expansions} situations (max_expansions)"
            self._tick()
            child_depth = depth + 1
            for number, (pre, add, delete, _, _) in enumerate(masks):
                if pre & state != pre:
                    continue
                self.generated += 1
                after = (state & ~delete) | add
                if best.get(after, child_depth + 1) <= child_depth:
                    continue
                value = known.get(after)
                if value is None:
                    value = known[after] = estimate(after)
                if math.isinf(value):
                    continue
                value = max(value, h - 1)  # pathmax
                best[after] = child_depth
                parent[after] = (state, number)
                heapq.heappush(frontier, (child_depth + value, value, next(order), after, child_depth))
        if cut:
            return None, f"no plan of at most {max_depth} actions (max_depth)"
        return None, "no plan: every situation reachable from the start was tried"

    def _regressed(self, goal: int, backward: list[int]) -> list[tuple[int, frozenset[int]]]:
        """``(action, goal regressed over it)`` for a plan given last action first."""
        masks = self.p.masks
        result = []
        for number in backward:
            pre, add = masks[number][0], masks[number][1]
            goal = (goal & ~add) | pre
            result.append((number, frozenset(bits(goal))))
        return result

    def best_first(self, root: int) -> tuple[list[tuple[int, frozenset[int]]] | None, str]:
        """Greedy best first over regressed goals on the relaxed-plan count (ties: fewer actions
        so far, then generation order); a goal that holds at the start ends the search when it is
        generated."""
        init = self.init
        best: dict[int, int] = {root: 0}
        parent: dict[int, tuple[int, int]] = {}
        order = itertools.count()
        h0 = self.h_plans(root)
        if math.isinf(h0):
            return None, "no plan: the goal holds two atoms that are never true together"
        # (estimate, actions so far, generation order, goal, actions so far)
        frontier: list[tuple[float, int, int, int, int]] = [(h0, 0, 0, root, 0)]
        max_depth, budget = self.params.max_depth, self.params.max_expansions
        cut = False
        while frontier:
            _, _, _, goal, depth = heapq.heappop(frontier)
            if best[goal] != depth:
                continue
            if not goal & ~init:
                return self._path(parent, goal), ""
            if depth >= max_depth:
                cut = True
                continue
            if self.expansions >= budget:
                return None, f"gave up after expanding {self.expansions} regressed goals (max_expansions)"
            self._tick()
            child_depth = depth + 1
            for number, regressed in self.successors(goal):
                self.generated += 1
                if best.get(regressed, child_depth + 1) <= child_depth:
                    continue
                value = self.h_plans(regressed)
                if math.isinf(value):
                    continue
                best[regressed] = child_depth
                parent[regressed] = (goal, number)
                if not regressed & ~init:
                    return self._path(parent, regressed), ""
                heapq.heappush(frontier, (value, child_depth, next(order), regressed, child_depth))
        if cut:
            return None, f"no plan of at most {max_depth} actions (max_depth)"
        return None, "no plan: every consistent regression of the goal was tried"

    def greedy(self, root: int) -> tuple[list[tuple[int, frozenset[int]]] | None, str]:
        """The paper's rule: depth first, maximal coverage only, backtracking among the ties."""
        init = self.init
        masks = self.p.masks
        visited = {root}
        stack: list[tuple[int, list[tuple[int, int]]]] = []
        path: list[tuple[int, int]] = []

        def options(goal: int) -> list[tuple[int, int]]:
            found = self.successors(goal)
            if not found:
                return []
            cover = [(masks[n][1] & goal).bit_count() for n, _ in found]
            top = max(cover)
            tied = [item for item, c in zip(found, cover) if c == top]
            tied.sort(key=lambda item: self.h_add(item[1]))
            return [item for item in reversed(tied) if not math.isinf(self.h_add(item[1]))]

        self._tick()
        stack.append((root, options(root)))
        limited = False
        while stack:
            _, todo = stack[-1]
            if not todo:
                stack.pop()
                if path:
                    path.pop()
                continue
            number, regressed = todo.pop()
            self.generated += 1
            if regressed in visited:
                continue
            visited.add(regressed)
            path.append((number, regressed))
            if not regressed & ~init:
                return [(n, frozenset(bits(g))) for n, g in path], ""
            if len(path) >= self.params.max_depth:
                limited = True
                path.pop()
                continue
            if self.expansions >= self.params.max_expansions:
                return None, f"gave up after expanding {self.expansions} regressed goals (max_expansions)"
            self._tick()
            stack.append((regressed, options(regressed)))
        if limited:
            return None, f"no plan of at most {self.params.max_depth} actions (max_depth, greedy)"
        return None, "the greedy search (maximal coverage only) found no plan"

    @staticmethod
    def _path(parent: Mapping[int, tuple[int, int]], goal: int) -> list[tuple[int, frozenset[int]]]:
        """``(action, regressed goal)`` from the root goal down to ``goal``."""
        result = []
        while goal in parent:
            previous, number = parent[goal]
            result.append((number, frozenset(bits(goal))))
            goal = previous
        result.reverse()
        return result


__all__ = ["Prepared", "RegressionPlanner"]
