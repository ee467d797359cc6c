"""The PMA behaviour planner (paper, section 5): backward search in the situation space.

One iteration of the paper's procedure on a goal situation ``G``:

* **M-step** - ground significances whose effects cover goal events, ranked by how many they
  cover (the "maximal effect-covered" rule), see :mod:`engine.ground`;
* **A-step** - Ξ: the planning agent's own personal meaning when it is the actor, else a
  communication meaning (ask the member that is the actor), else the candidate is dropped;
* **P-step** - regression: valid only if ``add ∩ G ≠ ∅`` and ``delete ∩ G = ∅``; the new goal is
  ``G' = (G - add) ∪ pre``; the plan is complete when ``G' ⊆ S``.

The S-step (forward application, top-down activation to operators, path feedback) belongs to the
coalition; this module provides :func:`apply` and :func:`top_down` for it.

Two searches are available (:class:`kb.params.CognitiveParameters.search`):

``complete`` (default)
    best first on plan length (A*) over regressed goals, with a closed list (a goal reached
    again more cheaply is reopened) and an estimate that never overstates the actions still
    needed; ties go to the goal closer to the start, then to M-step order. It finds a plan
    whenever one of at most ``max_depth`` actions exists (within ``max_expansions``), and the
    plan it finds is a shortest one. Regressed goals are pruned only when no plan can pass
    through them: an event no action achieves, or (an invariant found in the significances)
    the planning agent in two places at once.
``satisficing``
    the same search ordered by the estimate alone (greedy best first): a plan sooner, not
    always a shortest one. Ordered worlds (PDDL tasks) are searched by
    :mod:`engine.regression` in every mode.
``greedy``
    the paper's rule: depth first, trying only the candidates of maximal coverage (ties), with
    backtracking among those ties. It can miss plans the complete search finds.

Examples
--------
>>> from kb import situation
>>> state = situation(("A1", "X4"))
>>> from engine.ground import GroundAction
>>> move = GroundAction("move", (("a", "A1"),), "A1", state, situation(("A1", "X1")))
>>> sorted(sorted(e) for e in apply(state, move))
[['A1', 'X1']]
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace

from engine.ground import (
    OWN,
    Candidate,
    GroundAction,
    Grounder,
    KeyPatterns,
    TypeQueries,
    type_queries,
)
from engine.reachability import IsaTypes, is_ordered
from engine.trace import Trace
from kb import (
    Event,
    KnowledgeBase,
    Meaning,
    Operator,
    Situation,
    format_event,
)
from kb.gcpause import collector_paused
from kb.hierarchy import activation_path
from kb.params import CognitiveParameters

ActionKey = tuple[str, tuple[tuple[str, str], ...]]

_TRACE_CANDIDATES = 8  # candidates listed per M-step record; the rest are counted


@dataclass(frozen=True)
class PlannedStep:
    """One step of a behaviour plan and why the planner chose it.

    ``mode`` is ``"own"`` (the planning agent performs it with ``meaning``) or ``"message"``
    (it asks ``helper``); ``serves`` are the events of the regressed goal its effects achieve;
    ``trace_id`` is the P-step record of the regression that chose it.
    """

    action: GroundAction
    mode: str
    meaning: Meaning | None
    helper: str | None
    serves: frozenset[Event]
    trace_id: int | None = None


@dataclass(frozen=True)
class PMAResult:
    """The outcome of one PMA run: ``steps`` in forward order, applicable from the start."""

    found: bool
    steps: tuple[PlannedStep, ...]
    reason: str
    expansions: int
    trace_id: int | None = None


def apply(state: Situation, action: GroundAction) -> Situation:
    """The situation after ``action``: ``(state - delete) | add``.

    Examples
    --------
    >>> from kb import situation
    >>> from engine.ground import GroundAction
    >>> act = GroundAction("go", (), "A1", situation(("A1", "X4")), situation(("A1", "X1")))
    >>> apply(situation(("A1", "X4"), ("A2", "X5")), act) == situation(("A1", "X1"), ("A2", "X5"))
    True
    """
    return (state - action.delete) | action.add


def applicable(state: Situation, action: GroundAction) -> bool:
    """Whether every condition of ``action`` holds in ``state`` (and no absence is violated)."""
    return action.pre <= state and not (action.absent and action.absent & state)


# exclusion sets whose lookup tables a planner keeps: a coalition member alternates between its
# own exclusions with and without the requests it leaves out (see engine.members.ask_tiers_of)
_KEPT_EXCLUSIONS = 4


class _Lookups(KeyPatterns):
    """Key patterns that remember their answers: a planner asks the same keys run after run."""

    def __init__(self, patterns: Iterable[tuple[ActionKey, frozenset[Event]]]) -> None:
        super().__init__(patterns)
        self._answers: dict[ActionKey, frozenset[Event] | None] = {}

    def lookup(self, key: ActionKey) -> frozenset[Event] | None:
        try:
            return self._answers[key]
        except KeyError:
            found = self._answers[key] = super().lookup(key)
            return found


# ---- the search --------------------------------------------------------------------------


@dataclass(frozen=True)
class _Node:
    goal: Situation
    parent: _Node | None
    candidate: Candidate | None
    depth: int


class _Search:
    """State shared by both searches of one PMA run."""

    def __init__(
        self,
        grounder: Grounder,
        places: frozenset[str] | None,
        start: Situation,
        params: CognitiveParameters,
        extra: KeyPatterns,
        excluded: KeyPatterns,
    ) -> None:
        self.kb = grounder.kb
        self.start = start
        self.params = params
        self.grounder = grounder
        self.extra = extra
        self.excluded = excluded
        self.expansions = 0
        self.generated = 0
        self.dead: Counter[Event] = Counter()
        self._successors: dict[Situation, list[tuple[Candidate, Situation]]] = {}
        self._add_sets: dict[Event, tuple[frozenset[Event], ...]] = {}
        self._by_event: dict[Event, list[tuple[Candidate, int]]] = {}
        self._where: dict[Event, frozenset[str] | None] = {}
        self._arrivals: dict[str, tuple[frozenset[Event], ...]] = {}
        self.me = self.kb.agent
        self.places = places
        if self.places is not None and self._placed(start) > 1:
            self.places = None
        self.impossible = 0

    def _adjust(self, candidate: Candidate) -> Candidate | None:
        """Path feedback: drop excluded ground actions, add the extra conditions of the others."""
        key = candidate.action.key
        if self.excluded.lookup(key) is not None:
            return None
        extra = self.extra.lookup(key)
        if extra:
            action = candidate.action.with_conditions(extra)
            return Candidate(
                action, candidate.coverage, candidate.mode, candidate.meaning, candidate.helper
            )
        return candidate

    def _candidates(self, fact: Event) -> list[tuple[Candidate, int]]:
        """The grounder's candidates for one event after path feedback, memoised."""
        cached = self._by_event.get(fact)
        if cached is None:
            cached = []
            for raw, unsatisfied in self.grounder.candidates_for(fact, self.start):
                candidate = self._adjust(raw)
                if candidate is not None:
                    if candidate is not raw:
                        unsatisfied = len(candidate.action.pre - self.start)
                    cached.append((candidate, unsatisfied))
            self._by_event[fact] = cached
        return cached

    def _adds(self, fact: Event) -> tuple[frozenset[Event], ...]:
        """The distinct effect sets of the usable actions that achieve ``fact`` (memoised)."""
        cached = self._add_sets.get(fact)
        if cached is None:
            cached = self.grounder.effects_for(fact, self.start, self._usable)
            self._add_sets[fact] = cached
        return cached

    def _usable(self, key: ActionKey) -> bool:
        return self.excluded.lookup(key) is None

    def successors(self, goal: Situation) -> list[tuple[Candidate, Situation]]:
        """Valid regressions of ``goal`` in M-step order: ``(candidate, regressed goal)``.

        The candidates are those of the goal's events (an action covers a goal event only
        through an effect column equal to it), after path feedback; memoised per goal.
        """
        cached = self._successors.get(goal)
        if cached is not None:
            return cached
        found: dict[tuple, tuple[Candidate, int]] = {}
        for fact in sorted(goal, key=sorted):
            for item in self._candidates(fact):
                action = item[0].action
                found.setdefault((action.key, action.pre), item)
        ranked = []
        for candidate, unsatisfied in found.values():
            action = candidate.action
            if action.delete & goal:
                continue  # the P-step: it would destroy what the goal still needs
            coverage = len(action.add & goal)
            ranked.append(
                ((-coverage, unsatisfied, candidate.mode != OWN, action.key), candidate, coverage)
            )
        ranked.sort(key=lambda item: item[0])
        result = [
            (
                Candidate(c.action, coverage, c.mode, c.meaning, c.helper),
                (goal - c.action.add) | c.action.pre,
            )
            for _, c, coverage in ranked
        ]
        self._successors[goal] = result
        return result

    def estimate(self, goal: Situation) -> float:
        """A lower bound on the actions still needed to reach ``goal`` from the start.

        The events still to achieve are grouped so that no usable action adds events of two
        groups; a group needs at least its size over the most of its events one action adds, and
        the groups add up. Infinite when some event cannot be achieved at all.
        """
        open_events = goal - self.start
        if not open_events:
            return 0
        group: dict[Event, Event] = {e: e for e in open_events}

        def root(e: Event) -> Event:
            while group[e] != e:
                group[e] = group[group[e]]
                e = group[e]
            return e

        most: dict[Event, int] = {}
        for fact in open_events:
            best = 0
            for add in self._adds(fact):
                gained = add & open_events
                best = max(best, len(gained))
                for other in gained:
                    a, b = root(fact), root(other)
                    if a != b:
                        group[max(a, b, key=sorted)] = min(a, b, key=sorted)
            if best == 0:
                return math.inf
            most[fact] = best
        members: dict[Event, list[Event]] = {}
        for fact in open_events:
            members.setdefault(root(fact), []).append(fact)
        return sum(
            -(-len(facts) // max(most[f] for f in facts)) for facts in members.values()
        ) + self._visits(open_events)

    def _visits(self, open_events: frozenset[Event]) -> int:
        """A lower bound on the moves that the groups of :meth:`estimate` do not count.

        An event whose every achiever needs the planning agent at one of a few places, none the
        one it starts at, needs a move there first (destroy an obstacle: be at its place). Events
        with pairwise disjoint such place sets need distinct moves (one action puts the agent at
        one single-valued place). Places a move to which would also add an open event are left
        out, since the groups may count that move already.
        """
        if self.places is None:
            return 0
        sets = []
        for fact in open_events:
            if self.me in fact:
                # about the agent itself (where it is): achieved by moves, which start anywhere
                continue
            places = self._places_for(fact)
            if places is None:
                continue
            if any(self._visit_counted(p, open_events) for p in places):
                continue
            sets.append(places)
        if not sets:
            return 0
        sets.sort(key=lambda places: (len(places), sorted(places)))
        taken: set[str] = set()
        count = 0
        for places in sets:
            if taken.isdisjoint(places):
                taken |= places
                count += 1
        return count

    def _places_for(self, fact: Event) -> frozenset[str] | None:
        """Where the planning agent must be for every achiever of ``fact`` (memoised); None when
        some achiever does not need it at a place other than its start place."""
        if fact in self._where:
            return self._where[fact]
        assert self.places is not None
        found: set[str] | None = set()
        for candidate, _ in self._candidates(fact):
            at = [next(iter(e - {self.me})) for e in candidate.action.pre
                  if len(e) == 2 and self.me in e and not (e - {self.me}) - self.places]
            if candidate.mode != OWN or len(at) != 1 or frozenset((self.me, at[0])) in self.start:
                found = None
                break
            found.add(at[0])
        result = frozenset(found) if found else None
        self._where[fact] = result
        return result

    def _visit_counted(self, place: str, open_events: frozenset[Event]) -> bool:
        """Whether an action that brings the agent to ``place`` also adds an open event (an action
        that needs the agent there already, restating it, brings it nowhere)."""
        adds = self._arrivals.get(place)
        if adds is None:
            there = frozenset((self.me, place))
            adds = tuple(dict.fromkeys(c.action.add for c, _ in self._candidates(there)
                                       if there not in c.action.pre))
            self._arrivals[place] = adds
        return any(add & open_events for add in adds)

    def _placed(self, goal: Situation) -> int:
        """How many events of ``goal`` put the planning agent at one of the single-valued signs."""
        assert self.places is not None
        return sum(
            1 for e in goal if len(e) == 2 and self.me in e and not (e - {self.me}) - self.places
        )

    def contradictory(self, goal: Situation) -> bool:
        """Whether ``goal`` needs the planning agent at two single-valued places at once."""
        return self.places is not None and self._placed(goal) > 1

    def dead_events(self, goal: Situation) -> list[Event]:
        """Events of ``goal`` that neither hold at the start nor are achieved by a usable action."""
        return [e for e in goal - self.start if not self._adds(e)]

    def over_budget(self) -> bool:
        return self.expansions >= self.params.max_expansions

    # -- complete: best first on plan length (A* with an admissible estimate) ---------------

    def best_first(self, root: _Node) -> tuple[_Node | None, str]:
        """A* over regressed goals: cost = actions so far, estimate = :meth:`estimate`.

        The estimate never overstates (and pathmax keeps ``f`` from decreasing along a path), so
        the first regressed goal generated that holds at the start ends a shortest plan; a goal
        reached again more cheaply is reopened. Ties prefer the goal closer to the start, then
        the earlier one (candidates in M-step order).
        """
        best: dict[Situation, int] = {root.goal: 0}
        nodes: dict[Situation, _Node] = {root.goal: root}
        order = itertools.count()
        estimate = self.estimate(root.goal)
        frontier: list[tuple[float, float, int, Situation, int]] = [
            (estimate, estimate, next(order), root.goal, 0)
        ]
        cut_by_depth = False
        while frontier:
            _, h, _, goal, depth = heapq.heappop(frontier)
            if best[goal] != depth:
                continue  # reached more cheaply since
            node = nodes[goal]
            if goal <= self.start:
                return node, ""
            if node.depth >= self.params.max_depth:
                cut_by_depth = True
                continue
            if self.over_budget():
                return None, self._budget_reason()
            self.expansions += 1
            depth = node.depth + 1
            for candidate, regressed in self.successors(goal):
                self.generated += 1
                if best.get(regressed, depth + 1) <= depth:
                    continue
                if regressed <= self.start:
                    # Optimal already: with pathmax, f never decreases along a path, so every
                    # other plan costs at least f(goal) >= depth (the goal popped is not done).
                    best[regressed] = depth
                    return _Node(regressed, node, candidate, depth), ""
                if self.contradictory(regressed):
                    self.impossible += 1
                    continue
                estimate = self.estimate(regressed)
                if estimate == math.inf:
                    self.dead.update(self.dead_events(regressed))
                    continue
                # pathmax: a child is at most one action closer than its parent
                estimate = max(estimate, h - 1)
                best[regressed] = depth
                nodes[regressed] = _Node(regressed, node, candidate, depth)
                # satisficing: best first on the estimate alone (a plan fast, maybe longer)
                first = estimate if self.params.search == "satisficing" else depth + estimate
                heapq.heappush(frontier, (first, estimate, next(order), regressed, depth))
        if cut_by_depth:
            return None, f"no plan of at most {self.params.max_depth} actions (max_depth)"
        return None, self._exhausted_reason()

    # -- greedy: the paper's ties-only depth-first rule --------------------------------------

    def greedy(self, root: _Node) -> tuple[_Node | None, str]:
        on_path = {root.goal}
        depth_limited = False

        def visit(node: _Node) -> _Node | None:
            nonlocal depth_limited
            if self.over_budget():
                return None
            self.expansions += 1
            options = self.successors(node.goal)
            if not options:
                return None
            best = options[0][0].coverage
            for candidate, regressed in options:
                if candidate.coverage != best:
                    break
                self.generated += 1
                if regressed in on_path:
                    continue
                child = _Node(regressed, node, candidate, node.depth + 1)
                if regressed <= self.start:
                    return child
                if self.contradictory(regressed):
                    self.impossible += 1
                    continue
                dead = self.dead_events(regressed)
                if dead:
                    self.dead.update(dead)
                    continue
                if child.depth >= self.params.max_depth:
                    depth_limited = True
                    continue
                on_path.add(regressed)
                found = visit(child)
                on_path.discard(regressed)
                if found is not None:
                    return found
            return None

        found = visit(root)
        del visit  # a recursive closure is a reference cycle: break it, leave nothing to the collector
        if found is not None:
            return found, ""
        if self.over_budget():
            return None, self._budget_reason()
        if depth_limited:
            return None, f"no plan of at most {self.params.max_depth} actions (max_depth, greedy)"
        return None, "the greedy search (maximal coverage only) found no plan; " + (
            self._exhausted_reason()
        )

    def _budget_reason(self) -> str:
        return (
            f"gave up after expanding {self.expansions} regressed goals (max_expansions)"
        )

    def _exhausted_reason(self) -> str:
        if self.dead:
            event, _ = min(self.dead.items(), key=lambda item: (-item[1], sorted(item[0])))
            return (
                f"no plan: every branch needs an event that no action {self.kb.agent} can do or "
                f"ask for achieves (most often {format_event(event)})"
            )
        return "no plan: every regression of the goal was tried"


def _args(action: GroundAction) -> dict[str, str]:
    return dict(action.bindings)


def _candidate_row(candidate: Candidate) -> dict[str, object]:
    return {
        "action": candidate.action.action,
        "args": _args(candidate.action),
        "coverage": candidate.coverage,
        "mode": candidate.mode,
    }


def _a_reason(kb: KnowledgeBase, candidate: Candidate) -> str:
    action = candidate.action
    if candidate.mode == OWN:
        return f"{kb.agent} performs {action.label()} with its own meaning of {action.action}"
    return (
        f"{action.actor} is the one to perform {action.label()}: {kb.agent} asks it "
        f"(a communication meaning; {action.actor} can {action.action})"
    )


def _record_plan(
    search: _Search, trace: Trace, pma_id: int, path: list[_Node]
) -> list[int]:
    """M-, A- and P-step records of the chosen branch; returns the P-step ids, goal side first."""
    agent = search.kb.agent
    p_ids = []
    for number, node in enumerate(path, start=1):
        parent = node.parent
        assert parent is not None and node.candidate is not None
        options = search.successors(parent.goal)
        chosen = next(
            i for i, (c, _) in enumerate(options) if c.action.key == node.candidate.action.key
        )
        listed = [c for c, _ in options[:_TRACE_CANDIDATES]]
        index = chosen
        if chosen >= _TRACE_CANDIDATES:
            listed.append(node.candidate)
            index = len(listed) - 1
        step = node.candidate
        m_id = trace.add(
            "m_step",
            f"regression {number}: {len(options)} candidates, {step.action.label()} covers "
            f"{step.coverage} goal event(s)",
            parent=pma_id,
            agent=agent,
            iteration=number,
            candidates=[_candidate_row(c) for c in listed],
            chosen=index,
            more=max(0, len(options) - len(listed)),
        )
        trace.add(
            "a_step",
            _a_reason(search.kb, step),
            parent=m_id,
            agent=agent,
            action=step.action.action,
            args=_args(step.action),
            meaning=step.mode,
            helper=step.helper,
            reason=_a_reason(search.kb, step),
        )
        p_ids.append(
            trace.add(
                "p_step",
                f"regressed over {step.action.label()}: "
                f"{len(node.goal - search.start)} event(s) still to achieve",
                parent=m_id,
                agent=agent,
                action=step.action.action,
                args=_args(step.action),
                goal=_situation_data(node.goal),
            )
        )
    return p_ids


def _situation_data(state: Iterable[Event]) -> list[list[str]]:
    return sorted(sorted(e) for e in state)


class Planner:
    """The PMA planner of one agent, kept across runs so that grounding work is reused.

    The coalition re-plans an agent many times (path feedback, requests): build one planner per
    agent and call :meth:`plan` each time; :func:`pma` is the one-shot form. ``never`` are
    (partial) ground-action keys no run may use, known once and for all (:class:`Grounder`).

    Examples
    --------
    >>> from kb import (CausalMatrix, KnowledgeBase, Meaning, Operator, Parameter, Sign,
    ...                 Significance, Variable, situation)
    >>> a, fr, to = Variable("a"), Variable("from"), Variable("to")
    >>> move = Significance("move", (Parameter("a", "agent"), Parameter("from", "place"),
    ...                              Parameter("to", "place")),
    ...                     CausalMatrix(((a, fr),), ((a, to),), procedural=True))
    >>> kb = KnowledgeBase("A1", (
    ...     Sign("agent"), Sign("place"), Sign("A1", isa=("agent",)),
    ...     Sign("X1", isa=("place",)), Sign("X4", isa=("place",)),
    ...     Sign("move", significance=(move,),
    ...          meanings=(Meaning("A1", "move", operator=Operator("path", "theta")),))), ())
    >>> planner = Planner(kb, agents={"A1"})
    >>> needs = {("move", (("a", "A1"), ("from", "X4"))): frozenset({frozenset({"door", "open"})})}
    >>> result = planner.plan(situation(("A1", "X4")), situation(("A1", "X1")),
    ...                       extra_conditions=needs)
    >>> result.found, result.reason.endswith("(most often door, open)")
    (False, True)
    """

    def __init__(
        self,
        kb: KnowledgeBase,
        *,
        agents: Iterable[str],
        params: CognitiveParameters = CognitiveParameters(),
        types: TypeQueries | None = None,
        never: Iterable[ActionKey] = (),
    ) -> None:
        self.kb = kb
        self.params = params
        # ordered (STRIPS-like) worlds: grounding by reachability, HSPr-style regression
        self._regression = None
        if is_ordered(kb):
            from engine.regression import RegressionPlanner  # it builds on this module

            types = types if types is not None else IsaTypes(kb)  # no sign graph needed
            self._regression = RegressionPlanner(kb, params=params, types=types)
        self.grounder = Grounder(kb, agents, types=types, may_ask=params.may_ask, never=never)
        self.places = self.grounder.single_valued()
        # the feedback of recent runs and its lookup tables: runs in a row mostly share it (a
        # coalition member alternates between its exclusions with and without the requests it
        # leaves out), and a table remembers its answers
        self._extra: tuple[dict[ActionKey, frozenset[Event]], _Lookups] = ({}, _Lookups(()))
        self._excluded: dict[frozenset[ActionKey], _Lookups] = {}

    def _patterns(
        self, extra: Mapping[ActionKey, frozenset[Event]], excluded: frozenset[ActionKey]
    ) -> tuple[_Lookups, _Lookups]:
        if extra != self._extra[0]:
            self._extra = (dict(extra), _Lookups((key, frozenset(events)) for key, events in extra.items()))
        excluding = self._excluded.get(excluded)
        if excluding is None:
            if len(self._excluded) >= _KEPT_EXCLUSIONS:
                del self._excluded[next(iter(self._excluded))]
            excluding = self._excluded[excluded] = _Lookups((key, frozenset()) for key in excluded)
        return self._extra[1], excluding

    def plan(
        self,
        start: Situation,
        goal: Situation,
        *,
        extra_conditions: Mapping[ActionKey, frozenset[Event]] | None = None,
        excluded: frozenset[ActionKey] = frozenset(),
        trace: Trace | None = None,
        parent: int | None = None,
        iteration: int = 1,
        max_expansions: int | None = None,
    ) -> PMAResult:
        """One PMA run from ``start`` to ``goal`` (the arguments are those of :func:`pma`;
        ``max_expansions`` lowers the parameter's budget for this run)."""
        if self._regression is not None:
            return self._regression.plan(start, goal, extra_conditions=extra_conditions,
                                         excluded=excluded, trace=trace, parent=parent,
                                         iteration=iteration)
        params = self.params
        if max_expansions is not None and max_expansions < params.max_expansions:
            params = replace(params, max_expansions=max_expansions)
        with collector_paused():
            return self._plan(start, goal, extra_conditions, excluded, trace, parent, iteration, params)

    def _plan(
        self,
        start: Situation,
        goal: Situation,
        extra_conditions: Mapping[ActionKey, frozenset[Event]] | None,
        excluded: frozenset[ActionKey],
        trace: Trace | None,
        parent: int | None,
        iteration: int,
        params: CognitiveParameters,
    ) -> PMAResult:
        kb = self.kb
        search = _Search(
            self.grounder, self.places, start, params, *self._patterns(extra_conditions or {}, frozenset(excluded))
        )
        pma_id = None
        if trace is not None:
            pma_id = trace.add(
                "pma",
                f"{kb.agent} plans (PMA run {iteration}, {params.search} search)",
                parent=parent,
                agent=kb.agent,
                iteration=iteration,
                start=_situation_data(start),
                goal=_situation_data(goal),
            )
        root = _Node(goal, None, None, 0)
        found: _Node | None
        if goal <= start:
            found, reason = root, ""
        elif dead := search.dead_events(goal):
            found = None
            reason = (
                f"no action {kb.agent} can do or ask for achieves "
                f"{format_event(min(dead, key=sorted))}"
            )
        elif params.search == "greedy":
            found, reason = search.greedy(root)
        else:
            found, reason = search.best_first(root)

        if found is None:
            if trace is not None:
                trace.add("failure", reason, parent=pma_id, agent=kb.agent, reason=reason,
                          expansions=search.expansions, generated=search.generated)
            return PMAResult(False, (), reason, search.expansions, pma_id)

        path: list[_Node] = []
        node = found
        while node.parent is not None:
            path.append(node)
            node = node.parent
        path.reverse()  # goal side first: the order of the regressions
        p_ids = (
            _record_plan(search, trace, pma_id, path)
            if trace is not None and pma_id is not None
            else [None] * len(path)
        )
        steps = []
        for node, p_id in zip(path, p_ids):
            assert node.parent is not None and node.candidate is not None
            candidate = node.candidate
            steps.append(
                PlannedStep(
                    action=candidate.action,
                    mode=candidate.mode,
                    meaning=candidate.meaning,
                    helper=candidate.helper,
                    serves=candidate.action.add & node.parent.goal,
                    trace_id=p_id,
                )
            )
        steps.reverse()  # forward order
        reason = (
            f"{kb.agent} has a plan of {len(steps)} step(s) "
            f"({search.expansions} regressed goals expanded)"
        )
        return PMAResult(True, tuple(steps), reason, search.expansions, pma_id)


def pma(
    kb: KnowledgeBase,
    start: Situation,
    goal: Situation,
    *,
    agents: frozenset[str],
    params: CognitiveParameters = CognitiveParameters(),
    extra_conditions: Mapping[ActionKey, frozenset[Event]] | None = None,
    excluded: frozenset[ActionKey] = frozenset(),
    trace: Trace | None = None,
    parent: int | None = None,
    iteration: int = 1,
    types: TypeQueries | None = None,
) -> PMAResult:
    """Plan for ``kb.agent`` from ``start`` to ``goal`` by the PMA procedure.

    Parameters
    ----------
    kb
        The planning agent's knowledge base.
    start, goal
        Situations (sets of events).
    agents
        Names of the coalition members.
    params
        The agent's cognitive parameters (search mode, bounds, ``may_ask``).
    extra_conditions
        Path feedback: ground-action key -> events added to its conditions (they prevail: not
        consumed). A key with fewer bindings applies to every action that agrees on them.
    excluded
        Ground-action keys (or such partial keys) known to be infeasible.
    trace, parent
        Where the ``pma`` record and its ``m_step``/``a_step``/``p_step`` children go.
    iteration
        The number of this PMA run for the agent (recorded in the trace).
    types
        Type queries (a :class:`kb.graph.SignGraph`); one is built
        when None.

    Examples
    --------
    >>> from kb import (CausalMatrix, KnowledgeBase, Meaning, Operator, Parameter, Sign,
    ...                 Significance, Variable, situation)
    >>> a, fr, to = Variable("a"), Variable("from"), Variable("to")
    >>> move = Significance("move", (Parameter("a", "agent"), Parameter("from", "place"),
    ...                              Parameter("to", "place")),
    ...                     CausalMatrix(((a, fr),), ((a, to),), procedural=True))
    >>> kb = KnowledgeBase("A1", (
    ...     Sign("agent"), Sign("place"), Sign("A1", isa=("agent",)),
    ...     Sign("X1", isa=("place",)), Sign("X4", isa=("place",)),
    ...     Sign("move", significance=(move,),
    ...          meanings=(Meaning("A1", "move", operator=Operator("path", "theta")),))), ())
    >>> result = pma(kb, situation(("A1", "X4")), situation(("A1", "X1")), agents={"A1"})
    >>> [step.action.label() for step in result.steps]
    ['move(A1, X4, X1)']
    """
    planner = Planner(kb, agents=agents, params=params, types=types)
    return planner.plan(
        start,
        goal,
        extra_conditions=extra_conditions,
        excluded=excluded,
        trace=trace,
        parent=parent,
        iteration=iteration,
    )


# ---- top-down activation (the S-step's walk down the action hierarchy) ------------------


@dataclass(frozen=True)
class Activated:
    """One level of a top-down activation: a meaning of an action with its bindings, or an operator.

    ``operator`` is None for the meaning levels; ``depth`` 0 is the planned action itself.
    """

    label: str
    operator: Operator | None
    action: str
    bindings: tuple[tuple[str, str], ...]
    depth: int


def operator_label(operator: Operator) -> str:
    """``path lian(alpha=30, delta=4)``, ``skill destroy``: how an operator is shown.

    Examples
    --------
    >>> operator_label(Operator("path", "lian", (("alpha", 30.0), ("delta", 4))))
    'path lian(alpha=30, delta=4)'
    """
    text = f"{operator.kind} {operator.name}".strip()
    if operator.arguments:
        text += "(" + ", ".join(f"{k}={_value(v)}" for k, v in operator.arguments) + ")"
    return text


def _value(value: object) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, tuple):
        return "(" + ", ".join(_value(v) for v in value) + ")"
    return str(value)


def expand(
    kb: KnowledgeBase,
    action: GroundAction,
    meaning: Meaning | None,
    *,
    types: TypeQueries | None = None,
) -> tuple[Activated, ...]:
    """The activation path of ``action`` down the action hierarchy to operators, pre-order.

    A decomposed meaning is expanded into its sub-actions (their parameters bound positionally to
    the call's arguments, variables substituted), each through the agent's own meaning for it
    whose ``where`` constraints hold. ``meaning`` None is a communication meaning: the path ends
    in a ``message`` operator addressed to the actor.

    Raises
    ------
    ValueError
        When a sub-action has no applicable own meaning, or decompositions form a cycle.

    Examples
    --------
    >>> from engine.ground import GroundAction
    >>> act = GroundAction("destroy", (("a", "A2"),), "A2", frozenset(), frozenset())
    >>> [a.label for a in expand(KnowledgeBase("A1", (), ()), act, None)]
    ['A2 destroy', 'message']
    """
    if meaning is None:
        message = Operator("message", "", (("to", action.actor), ("action", action.action)))
        return (
            Activated(f"{action.actor} {action.action}", None, action.action, action.bindings, 0),
            Activated("message", message, action.action, action.bindings, 1),
        )
    queries = types if types is not None else type_queries(kb)
    return tuple(
        Activated(operator_label(level.operator), level.operator, level.action, level.bindings, level.depth)
        if level.operator is not None
        else Activated(f"I {level.action}", None, level.action, level.bindings, level.depth)
        for level in activation_path(kb, action.action, action.bindings, meaning, queries)
    )


def top_down(
    kb: KnowledgeBase, action: GroundAction, meaning: Meaning | None
) -> list[tuple[str, Operator | None]]:
    """``(label, operator)`` of each level of the activation path (see :func:`expand`).

    Examples
    --------
    >>> from engine.ground import GroundAction
    >>> act = GroundAction("destroy", (("a", "A2"),), "A2", frozenset(), frozenset())
    >>> [label for label, _ in top_down(KnowledgeBase("A1", (), ()), act, None)]
    ['A2 destroy', 'message']
    """
    return [(level.label, level.operator) for level in expand(kb, action, meaning)]


__all__ = [
    "Activated",
    "PMAResult",
    "PlannedStep",
    "Planner",
    "applicable",
    "apply",
    "expand",
    "operator_label",
    "pma",
    "top_down",
]
