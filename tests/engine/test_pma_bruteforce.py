"""PMA against an independent brute force on small random symbolic tasks (hypothesis).

A task is a kb world with one agent, a few places and obstacles, and random significances of the
form the language allows (typed variables, conditions => effects, columns of variables and sign
links), every action the agent's own. The brute force grounds every action over every typed
binding itself and searches forward, breadth first, with :func:`engine.pma.apply`.
"""

from __future__ import annotations

import itertools
from collections import deque
from collections.abc import Sequence

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from engine.ground import GroundAction
from engine.pma import PMAResult, apply, pma
from kb import (
    AgentSpec,
    Capability,
    CausalMatrix,
    Event,
    KnowledgeBase,
    Meaning,
    Operator,
    Parameter,
    Sign,
    Significance,
    SignLink,
    Situation,
    Variable,
)
from kb.params import CognitiveParameters

DEPTH = 4
STATE_LIMIT = 20_000
CONSTANTS = ("empty", "flag")


class Task:
    """A random task: its knowledge base and, independently, its ground actions."""

    def __init__(self, places: int, obstacles: int, actions: Sequence[tuple]) -> None:
        self.places = tuple(f"P{i}" for i in range(places))
        self.obstacles = tuple(f"O{i}" for i in range(obstacles))
        self.domains = {"agent": ("A1",), "place": self.places, "obstacle": self.obstacles}
        signs = [Sign("agent"), Sign("place"), Sign("obstacle"), Sign("A1", isa=("agent",)), Sign("I", isa=("A1",))]
        signs += [Sign(name) for name in CONSTANTS]
        signs += [Sign(p, isa=("place",)) for p in self.places]
        signs += [Sign(o, isa=("obstacle",)) for o in self.obstacles]
        self.actions = actions
        for name, types, conditions, effects in actions:
            parameters = (Parameter("a", "agent"),) + tuple(Parameter(f"v{i}", t) for i, t in enumerate(types))
            matrix = CausalMatrix(
                tuple(tuple(self._feature(f) for f in c) for c in conditions),
                tuple(tuple(self._feature(f) for f in c) for c in effects),
                procedural=True,
            )
            signs.append(
                Sign(
                    name,
                    significance=(Significance(name, parameters, matrix),),
                    meanings=(Meaning("A1", name, operator=Operator("skill", name)),),
                )
            )
        self.kb = KnowledgeBase("A1", tuple(signs), ())

    @staticmethod
    def _feature(token: str) -> Variable | SignLink:
        return Variable(token[1:]) if token.startswith("?") else SignLink(token)

    def ground_all(self) -> list[tuple[str, frozenset[Event], frozenset[Event]]]:
        """Every action over every binding of its parameters to typed signs."""
        result = []
        for name, types, conditions, effects in self.actions:
            variables = ["a"] + [f"v{i}" for i in range(len(types))]
            domains = [self.domains["agent"]] + [self.domains[t] for t in types]
            for values in itertools.product(*domains):
                binding = dict(zip(variables, values))

                def ground(column: Sequence[str]) -> Event:
                    return frozenset(binding[f[1:]] if f.startswith("?") else f for f in column)

                pre = frozenset(ground(c) for c in conditions)
                add = frozenset(ground(c) for c in effects)
                result.append((name, pre, add))
        return result


def breadth_first(task: Task, start: Situation, goal: Situation) -> int | None:
    """The length of a shortest forward plan of at most DEPTH actions, or None."""
    actions = [GroundAction(name, (), "A1", pre, add) for name, pre, add in task.ground_all()]
    if goal <= start:
        return 0
    seen = {start}
    frontier = deque([(start, 0)])
    while frontier:
        state, depth = frontier.popleft()
        if depth == DEPTH:
            continue
        for action in actions:
            if action.pre <= state:
                following = apply(state, action)
                if following in seen:
                    continue
                if goal <= following:
                    return depth + 1
                seen.add(following)
                assume(len(seen) < STATE_LIMIT)
                frontier.append((following, depth + 1))
    return None


@st.composite
def tasks(draw: st.DrawFn) -> tuple[Task, Situation, Situation]:
    places = draw(st.integers(2, 5))
    obstacles = draw(st.integers(0, 2))
    actions = []
    roads = draw(st.booleans())
    if roads:  # walking along roads between places makes longer plans common
        actions.append(("go", ("place", "place"), [["?a", "?v0"], ["?v0", "?v1"]], [["?a", "?v1"], ["?v0", "?v1"]]))
    for index in range(draw(st.integers(1, 3))):
        # with roads, other actions do not take places (they would teleport the agent)
        kinds = ([] if roads else ["place"]) + (["obstacle"] if obstacles else [])
        types = draw(st.lists(st.sampled_from(kinds), max_size=2)) if kinds else []
        tokens = ["?a"] + [f"?v{i}" for i in range(len(types))]
        tokens += list(CONSTANTS) + [f"P{i}" for i in range(places)][:2]
        column = st.lists(st.sampled_from(tokens), min_size=1, max_size=2)
        conditions = draw(st.lists(column, min_size=1, max_size=2))
        effects = draw(st.lists(column, min_size=1, max_size=2))
        actions.append((f"act{index}", tuple(types), conditions, effects))
    task = Task(places, obstacles, actions)
    ground = task.ground_all()
    conditions_pool = sorted({e for _, pre, _ in ground for e in pre}, key=sorted)
    effects_pool = sorted({e for _, _, add in ground for e in add}, key=sorted)
    # start from conditions and aim at effects, so that most tasks need a few steps
    if roads:
        # a road along a random order of the places (plus maybe a shortcut), A1 on it
        order = draw(st.permutations(task.places))
        pairs = [frozenset(p) for p in itertools.combinations(task.places, 2)]
        start = frozenset(frozenset(p) for p in zip(order, order[1:]))
        start |= frozenset(draw(st.lists(st.sampled_from(pairs), max_size=1)))
        start |= {frozenset({"A1", order[0]})}
        others = [e for e in conditions_pool if not e & set(task.places) or e & set(CONSTANTS)]
        if others:
            start |= frozenset(draw(st.lists(st.sampled_from(others), max_size=2)))
    else:
        start = frozenset(draw(st.lists(st.sampled_from(conditions_pool), min_size=1, max_size=5)))
    how = draw(st.sampled_from(["walk", "random"] + (["place"] * 2 if roads else [])))
    if how == "place":
        # somewhere along the roads, plus maybe another effect
        far = order[-draw(st.integers(1, len(order) - 1))]
        goal = frozenset({frozenset({"A1", far})})
        goal |= frozenset(draw(st.lists(st.sampled_from(effects_pool), max_size=1)))
    elif how == "walk":
        # a goal reached by a random walk: a plan of at most DEPTH actions exists
        state = start
        for _ in range(draw(st.integers(1, DEPTH))):
            usable = [(pre, add) for _, pre, add in ground if pre <= state]
            if not usable:
                break
            pre, add = draw(st.sampled_from(usable))
            state = (state - (pre - add)) | add
        new = sorted(state - start, key=sorted)
        assume(new)
        goal = frozenset(draw(st.lists(st.sampled_from(new), min_size=1, max_size=2)))
        goal |= frozenset(draw(st.lists(st.sampled_from(sorted(state, key=sorted)), max_size=1)))
    else:
        goal = frozenset(draw(st.lists(st.sampled_from(effects_pool), min_size=1, max_size=2)))
    assume(not goal <= start)
    return task, start, goal


def replay(start: Situation, result: PMAResult) -> Situation:
    state = start
    for step in result.steps:
        assert step.action.pre <= state, f"{step.action.label()} is not applicable"
        state = apply(state, step.action)
    return state


PARAMS = CognitiveParameters(max_depth=DEPTH, max_expansions=1_000_000)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tasks())
def test_pma_finds_a_plan_iff_breadth_first_search_does(case) -> None:
    task, start, goal = case
    shortest = breadth_first(task, start, goal)
    result = pma(task.kb, start, goal, agents=frozenset({"A1"}), params=PARAMS)
    assert result.found == (shortest is not None), result.reason
    if result.found:
        assert shortest is not None
        assert len(result.steps) <= shortest
        assert goal <= replay(start, result)
        ground = {(name, pre, add) for name, pre, add in task.ground_all()}
        for step in result.steps:
            assert step.mode == "own"
            assert (step.action.action, step.action.pre, step.action.add) in ground


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tasks())
def test_greedy_plans_are_valid_and_never_shorter(case) -> None:
    task, start, goal = case
    greedy = pma(
        task.kb, start, goal, agents=frozenset({"A1"}), params=CognitiveParameters(search="greedy", max_depth=DEPTH)
    )
    if greedy.found:
        assert goal <= replay(start, greedy)
        complete = pma(task.kb, start, goal, agents=frozenset({"A1"}), params=PARAMS)
        assert complete.found and len(complete.steps) <= len(greedy.steps)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tasks(), st.data())
def test_plans_with_a_helper_are_valid_and_ask_only_what_it_can_do(case, data) -> None:
    """A second member A2 can do some of the actions; A1 keeps its meanings for the others."""
    task, start, goal = case
    # actions whose effects do not mention the actor achieve the same for whoever does them
    neutral = [name for name, _, _, effects in task.actions if all("?a" not in c for c in effects)]
    assume(neutral)
    helped = set(data.draw(st.lists(st.sampled_from(neutral), min_size=1, unique=True)))
    signs = []
    for sign in task.kb.signs:
        if sign.name in helped:  # A1 cannot do it itself: only A2 can
            sign = Sign(sign.name, sign.isa, sign.image, sign.significance, ())
        signs.append(sign)
    signs.append(Sign("A2", isa=("agent",)))
    helper = AgentSpec("A2", "P0", (0.0, 0.0), tuple(Capability(n) for n in sorted(helped)))
    kb = KnowledgeBase("A1", tuple(signs), (helper,))
    result = pma(kb, start, goal, agents=frozenset({"A1", "A2"}), params=PARAMS)
    if not result.found:
        return
    assert goal <= replay(start, result)
    for step in result.steps:
        assert (step.mode == "own") == (step.action.actor == "A1")
        if step.mode == "message":
            assert step.helper == "A2" and step.action.action in helped
            assert all("A2" not in e for e in step.action.pre)  # A2's part is A2's business
        else:
            assert step.action.action not in helped
