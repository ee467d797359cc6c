"""The searches of one PMA run over regressed goals (paper, section 5: M-, A- and P-steps).

:class:`GoalSearch` holds what one run learns about its candidates (the grounder's candidates of
each event after path feedback, their effect sets, where the agent must be for them) and
searches with it: best first on plan length (``complete``, A* with an estimate that never
overstates), on the estimate alone (``satisficing``), or the paper's greedy rule. The planner,
its trace records and the plan's assembly are :mod:`engine.pma`'s.

Why one module of this size: the three searches read the same memos of one run (candidates after
feedback, effect sets, the estimate's groups, the travel tie-break), and the estimate's exactness
argument (never overstating, pathmax) spans the search and the memos it is built on.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from engine.ground import OWN, Candidate, GroundAction, Grounder, KeyPatterns
from kb import Event, KnowledgeBase, Polygon, Situation, format_event
from kb.params import CognitiveParameters

ActionKey = tuple[str, tuple[tuple[str, str], ...]]


class ConditionTable(dict[ActionKey, frozenset[Event]]):
    """Path feedback's extra conditions per ground-action key, with a log of the keys written.

    A planner given the same table run after run reads the keys written since its last run
    instead of comparing the whole table (thousands of entries, few change). Only item
    assignment is logged: any other change starts a new ``epoch``, and the planner compares the
    whole table again.

    Examples
    --------
    >>> table = ConditionTable()
    >>> table[("move", (("a", "A1"),))] = frozenset()
    >>> table.written, table.epoch
    ([('move', (('a', 'A1'),))], 0)
    """

    __slots__ = ("written", "epoch")

    def __init__(
        self, items: Iterable[tuple[ActionKey, frozenset[Event]]] | Mapping[ActionKey, frozenset[Event]] = ()
    ) -> None:
        super().__init__(items)
        self.written: list[ActionKey] = []
        self.epoch = 0

    def __setitem__(self, key: ActionKey, value: frozenset[Event]) -> None:
        super().__setitem__(key, value)
        self.written.append(key)

    def _changed(self) -> None:
        self.epoch += 1
        self.written = []

    def __delitem__(self, key: ActionKey) -> None:
        super().__delitem__(key)
        self._changed()

    def pop(self, *args: Any) -> Any:
        self._changed()
        return super().pop(*args)

    def popitem(self) -> tuple[ActionKey, frozenset[Event]]:
        self._changed()
        return super().popitem()

    def clear(self) -> None:
        self._changed()
        super().clear()

    def update(self, *args: Any, **kwargs: Any) -> None:
        self._changed()
        super().update(*args, **kwargs)

    def setdefault(self, key: ActionKey, default: frozenset[Event] = frozenset()) -> frozenset[Event]:
        self._changed()
        return super().setdefault(key, default)

    def __ior__(self, other: Any) -> ConditionTable:  # type: ignore[override,misc]
        self._changed()
        return super().__ior__(other)


class FeedbackLookups(KeyPatterns):
    """Key patterns that remember their answers: a planner asks the same keys run after run."""

    def __init__(
        self,
        patterns: Iterable[tuple[ActionKey, frozenset[Event]]],
        base: KeyPatterns | None = None,
        more: KeyPatterns | None = None,
    ) -> None:
        super().__init__(patterns, base, more)
        self._answers: dict[ActionKey, frozenset[Event] | None] = {}

    def lookup(self, key: ActionKey) -> frozenset[Event] | None:
        try:
            return self._answers[key]
        except KeyError:
            found = self._answers[key] = super().lookup(key)
            return found


class RunFeedback:
    """The path feedback a PMA run plans under: ground actions excluded, and the extra conditions of
    the others, with the candidates adjusted by it.

    A planner keeps one per feedback state across runs: the grounder's candidates of an event stay
    the same objects while its memo holds, so each is adjusted once per feedback state. Feedback
    mostly grows from one run to the next: given the ``earlier`` state, the patterns added since
    (``more_conditions``, ``more_excluded``) and whether some exclusions were dropped, a candidate
    none of them concerns keeps its earlier adjustment.
    """

    def __init__(
        self,
        extra_conditions: KeyPatterns,
        excluded: KeyPatterns,
        earlier: tuple[RunFeedback, KeyPatterns, KeyPatterns, bool] | None = None,
    ) -> None:
        self.extra_conditions = extra_conditions
        self.excluded = excluded
        self._earlier = earlier
        # event -> (the grounder's candidates, those kept after the feedback, each one's fate)
        self._adjusted: dict[
            Event, tuple[tuple[Candidate, ...], tuple[Candidate, ...], tuple[Candidate | None, ...]]
        ] = {}

    def adjust(self, candidate: Candidate) -> Candidate | None:
        """Drop an excluded ground action; add its extra conditions to any other."""
        key = candidate.action.key
        if self.excluded.lookup(key) is not None:
            return None
        extra = self.extra_conditions.lookup(key)
        if extra:
            action = candidate.action.with_conditions(extra)
            return Candidate(action, candidate.coverage, candidate.mode, candidate.meaning, candidate.helper)
        return candidate

    def adjusted(self, fact: Event, raw: tuple[Candidate, ...]) -> tuple[Candidate, ...]:
        """``raw`` (the grounder's candidates of ``fact``) after the feedback, memoised."""
        known = self._adjusted.get(fact)
        if known is not None and known[0] is raw:
            return known[1]
        before = self._earlier[0]._adjusted.get(fact) if self._earlier is not None else None
        if before is not None and before[0] is raw:
            assert self._earlier is not None
            _, more_conditions, more_excluded, fewer_excluded = self._earlier
            fates: list[Candidate | None] = []
            for candidate, fate in zip(raw, before[2]):
                key = candidate.action.key
                if fate is None and fewer_excluded:
                    fates.append(self.adjust(candidate))  # its exclusion may be gone
                elif fate is None or more_excluded.lookup(key) is not None:
                    fates.append(None)  # excluded before, or now
                elif more_conditions.lookup(key) is None:
                    fates.append(fate)  # nothing new about it
                else:
                    fates.append(self.adjust(candidate))
            if all(fate is earlier for fate, earlier in zip(fates, before[2])):
                self._adjusted[fact] = before  # the same objects: searches may share their work
                return before[1]
        else:
            fates = [self.adjust(c) for c in raw]
        found = tuple(c for c in fates if c is not None)
        self._adjusted[fact] = (raw, found, tuple(fates))
        return found

    def usable(self, key: ActionKey) -> bool:
        return self.excluded.lookup(key) is None


class Travel:
    """How far the planning agent's moves take it, in straight lines between the centres of the
    places they leave and reach: the best-first search's tie-break among plans of one length.

    ``places`` are the signs the agent is at one of at a time (:meth:`Grounder.single_valued`);
    a place's centre is its point, its circle's centre or the mean of its polygon's vertices. The
    answers depend on the knowledge base alone, so a planner keeps one for all its runs.
    """

    def __init__(self, kb: KnowledgeBase, places: frozenset[str] | None) -> None:
        self.kb = kb
        self.me = kb.agent
        self.places = places if places is not None else frozenset()
        self._centres: dict[str, tuple[float, float] | None] = {}
        self._moves: dict[ActionKey, float] = {}

    def place_in(self, events: Iterable[Event]) -> str | None:
        """The place of the planning agent that ``events`` name, if exactly one."""
        found = [name for e in events if len(e) == 2 and self.me in e for name in e - {self.me} if name in self.places]
        return found[0] if len(found) == 1 else None

    def between(self, here: str | None, there: str | None) -> float:
        """The straight line between two places; 0 when one is missing or has no geometry."""
        a = self._centre(here) if here is not None else None
        b = self._centre(there) if there is not None else None
        return math.dist(a, b) if a is not None and b is not None else 0.0

    def of(self, action: GroundAction) -> float:
        """How far ``action`` takes the planning agent: from the place it leaves to the place it
        reaches; 0 for an action that moves no one, or someone else (memoised)."""
        known = self._moves.get(action.key)
        if known is None:
            known = 0.0
            if action.actor == self.me:
                known = self.between(self.place_in(action.pre - action.add), self.place_in(action.add - action.pre))
            self._moves[action.key] = known
        return known

    def _centre(self, name: str) -> tuple[float, float] | None:
        if name in self._centres:
            return self._centres[name]
        centre = None
        geometry = self.kb.sign(name).geometry() if name in self.kb else None
        if isinstance(geometry, Polygon):
            xs, ys = zip(*geometry.vertices)
            centre = (sum(xs) / len(xs), sum(ys) / len(ys))
        elif geometry is not None:
            centre = (geometry.x, geometry.y)
        self._centres[name] = centre
        return centre


@dataclass(frozen=True)
class SearchNode:
    """A regressed goal reached from its parent by ``candidate``, ``depth`` actions from the goal."""

    goal: Situation
    parent: SearchNode | None
    candidate: Candidate | None
    depth: int


class GoalSearch:
    """One PMA run's search over regressed goals: the candidates after path feedback, the
    estimate, and the complete (A*), satisficing and greedy searches; memoised per run."""

    def __init__(
        self,
        grounder: Grounder,
        places: frozenset[str] | None,
        start: Situation,
        params: CognitiveParameters,
        feedback: RunFeedback,
        previous: GoalSearch | None = None,
        travel: Travel | None = None,
    ) -> None:
        self.kb = grounder.kb
        self.start = start
        self.params = params
        self.grounder = grounder
        self.feedback = feedback
        self.expansions = 0
        self.generated = 0
        self.dead: Counter[Event] = Counter()
        self._successors: dict[Situation, list[tuple[Candidate, Situation]]] = {}
        self._add_sets: dict[Event, tuple[frozenset[Event], ...]] = {}
        self._by_event: dict[Event, list[tuple[Candidate, int]]] = {}
        self._adjusted: dict[Event, tuple[Candidate, ...]] = {}  # the feedback's answer per event
        # the planner's last search, when it started from the same situation: a goal whose events
        # have the very same candidates regresses the same way, so its successors are shared
        self._previous = previous if previous is not None and previous.start == start else None
        self._where: dict[Event, frozenset[str] | None] = {}
        self._arrivals: dict[frozenset[str], frozenset[Event]] = {}
        self._rest_sets: dict[Event, tuple[frozenset[Event], ...] | None] = {}
        self.me = self.kb.agent
        self.places = places
        if self.places is not None and self._placed(start) > 1:
            self.places = None
        self.impossible = 0
        self._depth_limited = False  # the greedy search stopped at max_depth somewhere
        self.travel = travel if travel is not None else Travel(self.kb, places)
        self._start_place = self.travel.place_in(start) if self.places is not None else None

    def forget_previous(self) -> None:
        """Stop sharing with the search before this one (the planner keeps one search back)."""
        self._previous = None

    def _candidates(self, fact: Event) -> list[tuple[Candidate, int]]:
        """The grounder's candidates for one event after path feedback, with how many of their
        conditions do not hold at the start; memoised."""
        cached = self._by_event.get(fact)
        if cached is None:
            start = self.start
            adjusted = self._adjusted[fact] = self.feedback.adjusted(fact, self.grounder.candidates_of(fact, start))
            previous = self._previous
            if previous is not None and previous._adjusted.get(fact) is adjusted:
                cached = previous._by_event[fact]
            else:
                cached = [(c, len(c.action.pre - start)) for c in adjusted]
            self._by_event[fact] = cached
        return cached

    def _adds(self, fact: Event) -> tuple[frozenset[Event], ...]:
        """The distinct effect sets of the usable actions that achieve ``fact`` (memoised)."""
        cached = self._add_sets.get(fact)
        if cached is None:
            cached = self.grounder.effects_for(fact, self.start, self.feedback.usable)
            self._add_sets[fact] = cached
        return cached

    def successors(self, goal: Situation) -> list[tuple[Candidate, Situation]]:
        """Valid regressions of ``goal`` in M-step order: ``(candidate, regressed goal)``.

        The candidates are those of the goal's events (an action covers a goal event only
        through an effect column equal to it), after path feedback; memoised per goal.
        """
        cached = self._successors.get(goal)
        if cached is not None:
            return cached
        facts = sorted(goal, key=sorted)
        lists = [self._candidates(fact) for fact in facts]
        previous = self._previous
        if previous is not None:
            shared = previous._successors.get(goal)
            if shared is not None and all(previous._by_event.get(f) is c for f, c in zip(facts, lists)):
                self._successors[goal] = shared
                return shared
        found: dict[tuple[ActionKey, frozenset[Event]], tuple[Candidate, int]] = {}
        for candidates in lists:
            for item in candidates:
                action = item[0].action
                found.setdefault((action.key, action.pre), item)
        ranked = []
        for candidate, unsatisfied in found.values():
            action = candidate.action
            if action.delete & goal:
                continue  # the P-step: it would destroy what the goal still needs
            coverage = len(action.add & goal)
            ranked.append(((-coverage, unsatisfied, candidate.mode != OWN, action.key), candidate, coverage))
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
        # most[fact]: the most open events one achiever of ``fact`` adds (``fact`` included);
        # links: the open events an achiever adds together with ``fact``
        most: dict[Event, int] = {}
        links: list[tuple[Event, frozenset[Event]]] = []
        for fact in open_events:
            rests = self._rests(fact)
            if rests is None:
                return math.inf
            best = 0
            for rest in rests:
                gained = rest & open_events
                if gained:
                    best = max(best, len(gained))
                    links.append((fact, gained))
            most[fact] = best + 1
        if not links:  # every open event its own group of one
            return len(open_events) + self._visits(open_events)
        group: dict[Event, Event] = {e: e for e in open_events}

        def root(e: Event) -> Event:
            while group[e] != e:
                group[e] = group[group[e]]
                e = group[e]
            return e

        for fact, gained in links:
            for other in gained:
                a, b = root(fact), root(other)
                if a != b:
                    group[max(a, b, key=sorted)] = min(a, b, key=sorted)
        members: dict[Event, list[Event]] = {}
        for fact in open_events:
            members.setdefault(root(fact), []).append(fact)
        return sum(-(-len(facts) // max(most[f] for f in facts)) for facts in members.values()) + self._visits(
            open_events
        )

    def _rests(self, fact: Event) -> tuple[frozenset[Event], ...] | None:
        """What the usable achievers of ``fact`` add besides it: their distinct non-empty rests
        (memoised); None when no usable action achieves ``fact``."""
        try:
            return self._rest_sets[fact]
        except KeyError:
            adds = self._adds(fact)
            rests = tuple(dict.fromkeys(add - {fact} for add in adds if len(add) > 1)) if adds else None
            self._rest_sets[fact] = rests
            return rests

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
            if not self._arrival_adds(places).isdisjoint(open_events):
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
        found: set[str] = set()
        for candidate, _ in self._candidates(fact):
            at = [
                next(iter(e - {self.me}))
                for e in candidate.action.pre
                if len(e) == 2 and self.me in e and not (e - {self.me}) - self.places
            ]
            if candidate.mode != OWN or len(at) != 1 or frozenset((self.me, at[0])) in self.start:
                found.clear()
                break
            found.add(at[0])
        result = frozenset(found) if found else None
        self._where[fact] = result
        return result

    def _arrival_adds(self, places: frozenset[str]) -> frozenset[Event]:
        """Every event an action that brings the agent to one of ``places`` adds (memoised): a
        visit there is counted by the groups when one of them is open. An action that needs the
        agent there already, restating it, brings it nowhere."""
        adds = self._arrivals.get(places)
        if adds is None:
            found: set[Event] = set()
            for place in sorted(places):
                there = frozenset((self.me, place))
                for candidate, _ in self._candidates(there):
                    if there not in candidate.action.pre:
                        found |= candidate.action.add
            adds = self._arrivals[places] = frozenset(found)
        return adds

    def _placed(self, goal: Situation) -> int:
        """How many events of ``goal`` put the planning agent at one of the single-valued signs."""
        assert self.places is not None
        return sum(1 for e in goal if len(e) == 2 and self.me in e and not (e - {self.me}) - self.places)

    # -- how far a plan travels: the tie-break among plans of one length --------------------

    def _travel(self, action: GroundAction) -> float:
        """How far a move of the planning agent takes it (see :class:`Travel`); 0 for any other
        action, and when the agent is not at one place at a time."""
        return self.travel.of(action) if self.places is not None else 0.0

    def _still_to_travel(self, goal: Situation) -> float:
        """The straight line from the agent's start place to the place ``goal`` needs it at (0
        when it names none): with the moves chosen, a lower bound on a plan's travel."""
        if self._start_place is None:
            return 0.0
        return self.travel.between(self._start_place, self.travel.place_in(goal))

    def contradictory(self, goal: Situation) -> bool:
        """Whether ``goal`` needs the planning agent at two single-valued places at once."""
        return self.places is not None and self._placed(goal) > 1

    def dead_events(self, goal: Situation) -> list[Event]:
        """Events of ``goal`` that neither hold at the start nor are achieved by a usable action."""
        return [e for e in goal - self.start if not self._adds(e)]

    def over_budget(self) -> bool:
        return self.expansions >= self.params.max_expansions

    # -- complete: best first on plan length (A* with an admissible estimate) ---------------

    def best_first(self, root: SearchNode) -> tuple[SearchNode | None, str]:
        """A* over regressed goals: cost = actions so far, estimate = :meth:`estimate`.

        The estimate never overstates (and pathmax keeps ``f`` from decreasing along a path), so
        the first regressed goal generated that holds at the start ends a shortest plan; a goal
        reached again more cheaply is reopened. Ties prefer the plan that travels less (see
        :class:`Travel`), then the goal closer to the start, then the earlier one (candidates in
        M-step order).

        A regressed goal is estimated when it is first popped, not when it is generated: it waits
        under the key pathmax guarantees (its parent's estimate less one), which is never above
        its true key, and goes back with its true key once estimated. Most goals generated are
        never popped, and the goals expanded, their order and the plan are those of estimating
        every goal at once; so are the counts of dead events behind the failure reason (a goal
        found dead counts once for every time it was generated).
        """
        satisficing = self.params.search == "satisficing"
        best: dict[Situation, int] = {root.goal: 0}
        nodes: dict[Situation, SearchNode] = {root.goal: root}
        order = itertools.count()
        estimate = self.estimate(root.goal)
        travelled: dict[Situation, float] = {root.goal: 0.0}  # by the moves chosen so far
        # (key, travel, estimate, tie, goal, depth, parent's estimate or None once estimated)
        frontier: list[tuple[float, float, float, int, Situation, int, float | None]] = [
            (estimate, self._still_to_travel(root.goal), estimate, next(order), root.goal, 0, None)
        ]
        waiting: dict[Situation, int] = {}  # generated, not estimated yet: how many times generated
        dead: set[Situation] = set()
        cut_by_depth = False
        while frontier:
            first, travel, h, tie, goal, depth, parent_h = heapq.heappop(frontier)
            if best.get(goal) != depth:
                continue  # reached more cheaply since (or found dead)
            if parent_h is not None:
                estimate = self.estimate(goal)
                if estimate == math.inf:
                    for _ in range(waiting.pop(goal)):
                        self.dead.update(self.dead_events(goal))
                    dead.add(goal)
                    del best[goal], nodes[goal]
                    continue
                waiting.pop(goal, None)
                estimate = max(estimate, parent_h - 1)  # pathmax: one action closer at most
                first = estimate if satisficing else depth + estimate
                heapq.heappush(frontier, (first, travel, estimate, tie, goal, depth, None))
                continue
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
            bound = max(h - 1, 0)  # the least estimate pathmax allows a child
            for candidate, regressed in self.successors(goal):
                self.generated += 1
                if regressed in dead:
                    self.dead.update(self.dead_events(regressed))
                    continue
                if best.get(regressed, depth + 1) <= depth:
                    if regressed in waiting:
                        waiting[regressed] += 1  # had it been dead, this would have counted
                    continue
                if regressed <= self.start:
                    # Optimal already: with pathmax, f never decreases along a path, so every
                    # other plan costs at least f(goal) >= depth (the goal popped is not done).
                    best[regressed] = depth
                    return SearchNode(regressed, node, candidate, depth), ""
                if self.contradictory(regressed):
                    self.impossible += 1
                    continue
                best[regressed] = depth
                nodes[regressed] = SearchNode(regressed, node, candidate, depth)
                so_far = travelled[regressed] = travelled[goal] + self._travel(candidate.action)
                waiting[regressed] = waiting.get(regressed, 0) + 1
                # not done yet, so at least one more action (the estimate says so too)
                least = max(bound, 1)
                # satisficing: best first on the estimate alone (a plan fast, maybe longer)
                key = least if satisficing else depth + least
                travel = so_far + self._still_to_travel(regressed)
                heapq.heappush(frontier, (key, travel, least, next(order), regressed, depth, h))
        if cut_by_depth:
            return None, f"no plan of at most {self.params.max_depth} actions (max_depth)"
        return None, self._exhausted_reason()

    # -- greedy: the paper's ties-only depth-first rule --------------------------------------

    def greedy(self, root: SearchNode) -> tuple[SearchNode | None, str]:
        """The paper's rule: depth first through the candidates of maximal coverage only."""
        self._depth_limited = False
        found = self._greedy_visit(root, {root.goal})
        if found is not None:
            return found, ""
        if self.over_budget():
            return None, self._budget_reason()
        if self._depth_limited:
            return None, f"no plan of at most {self.params.max_depth} actions (max_depth, greedy)"
        return None, "the greedy search (maximal coverage only) found no plan; " + (self._exhausted_reason())

    def _greedy_visit(self, node: SearchNode, on_path: set[Situation]) -> SearchNode | None:
        """Depth first below ``node``, avoiding the goals on the current path."""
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
            child = SearchNode(regressed, node, candidate, node.depth + 1)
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
                self._depth_limited = True
                continue
            on_path.add(regressed)
            found = self._greedy_visit(child, on_path)
            on_path.discard(regressed)
            if found is not None:
                return found
        return None

    def _budget_reason(self) -> str:
        return f"gave up after expanding {self.expansions} regressed goals (max_expansions)"

    def _exhausted_reason(self) -> str:
        if self.dead:
            event, _ = min(self.dead.items(), key=lambda item: (-item[1], sorted(item[0])))
            return (
                f"no plan: every branch needs an event that no action {self.kb.agent} can do or "
                f"ask for achieves (most often {format_event(event)})"
            )
        return "no plan: every regression of the goal was tried"
