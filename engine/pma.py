"""The PMA behaviour planner (paper, section 5): backward search in the situation space.

One iteration of the paper's procedure on a goal situation ``G``:

* **M-step** - ground significances whose effects cover goal events, ranked by how many they
  cover (the "maximal effect-covered" rule), see :mod:`engine.ground`;
* **A-step** - Ξ: the planning agent's own personal meaning when it is the actor, else a
  communication meaning (ask the member that is the actor), else the candidate is dropped;
* **P-step** - regression: valid only if ``add ∩ G ≠ ∅`` and ``delete ∩ G = ∅``; the new goal is
  ``G' = (G - add) ∪ pre``; the plan is complete when ``G' ⊆ S``.

The S-step (forward application, top-down activation to operators, path feedback) belongs to the
coalition; this module provides :func:`apply` for it, and :mod:`engine.activation` the walk down
the action hierarchy (:func:`engine.activation.top_down`). The searches themselves are in
:mod:`engine.goal_search`.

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

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace

from engine.goal_search import ConditionTable, FeedbackLookups, GoalSearch, RunFeedback, SearchNode, Travel
from engine.ground import (
    OWN,
    Candidate,
    GroundAction,
    Grounder,
    KeyPatterns,
    TypeQueries,
)
from engine.reachability import IsaTypes, is_ordered
from engine.trace import Trace
from kb import (
    Event,
    KnowledgeBase,
    Meaning,
    Situation,
    format_event,
)
from kb.gcpause import collector_paused
from kb.params import CognitiveParameters
from kb.situations import counted, situation_data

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


def open_run(
    kb: KnowledgeBase,
    params: CognitiveParameters,
    start: Situation,
    goal: Situation,
    trace: Trace | None,
    parent: int | None,
    iteration: int,
    method: str = "",
) -> int | None:
    """The ``pma`` record that opens a run, under ``parent`` (None without a trace); ``method``
    says how the run searches where it is not the PMA's own search.

    Examples
    --------
    >>> from kb import situation
    >>> from kb.samples import one_mover
    >>> trace = Trace()
    >>> run = open_run(one_mover(), CognitiveParameters(), situation(("A1", "X4")), situation(("A1", "X1")),
    ...                trace, None, 1)
    >>> trace.roots()[0].summary, trace.roots()[0].data["goal"]
    ('A1 plans (PMA run 1, complete search)', [['A1', 'X1']])
    """
    if trace is None:
        return None
    how = f"{params.search} search" + (f", {method}" if method else "")
    return trace.add(
        "pma",
        f"{kb.agent} plans (PMA run {iteration}, {how})",
        parent=parent,
        agent=kb.agent,
        iteration=iteration,
        start=situation_data(start),
        goal=situation_data(goal),
    )


def no_plan(
    kb: KnowledgeBase, reason: str, expansions: int, generated: int, trace: Trace | None, pma_id: int | None
) -> PMAResult:
    """The result of a run that found no plan, and its ``failure`` record under the run's.

    Examples
    --------
    >>> from kb.samples import one_mover
    >>> trace = Trace()
    >>> result = no_plan(one_mover(), "no action achieves X9", 3, 5, trace, None)
    >>> result.found, result.reason, trace.of_kind("failure")[0].data["generated"]
    (False, 'no action achieves X9', 5)
    """
    if trace is not None:
        trace.add(
            "failure",
            reason,
            parent=pma_id,
            agent=kb.agent,
            reason=reason,
            expansions=expansions,
            generated=generated,
        )
    return PMAResult(False, (), reason, expansions, pma_id)


def _record_plan(search: GoalSearch, trace: Trace, pma_id: int, path: list[SearchNode]) -> list[int]:
    """M-, A- and P-step records of the chosen branch; returns the P-step ids, goal side first."""
    agent = search.kb.agent
    p_ids = []
    for number, node in enumerate(path, start=1):
        parent = node.parent
        assert parent is not None and node.candidate is not None
        options = search.successors(parent.goal)
        chosen = next(i for i, (c, _) in enumerate(options) if c.action.key == node.candidate.action.key)
        listed = [c for c, _ in options[:_TRACE_CANDIDATES]]
        index = chosen
        if chosen >= _TRACE_CANDIDATES:
            listed.append(node.candidate)
            index = len(listed) - 1
        step = node.candidate
        m_id = trace.add(
            "m_step",
            f"regression {number}: {counted(len(options), 'candidate')}, {step.action.label()} covers "
            f"{counted(step.coverage, 'goal event')}",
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
                f"regressed over {step.action.label()}: {counted(len(node.goal - search.start), 'event')} still to achieve",
                parent=m_id,
                agent=agent,
                action=step.action.action,
                args=_args(step.action),
                goal=situation_data(node.goal),
            )
        )
    return p_ids


class Planner:
    """The PMA planner of one agent, kept across runs so that grounding work is reused.

    The coalition re-plans an agent many times (path feedback, requests): build one planner per
    agent and call :meth:`plan` each time; :func:`pma` is the one-shot form. ``never`` are
    (partial) ground-action keys no run may use, known once and for all (:class:`Grounder`).

    Examples
    --------
    >>> from kb import situation
    >>> from kb.samples import one_mover
    >>> kb = one_mover()  # A1 at places X1 and X4, with move(a, from, to) by path theta
    >>> planner = Planner(kb, agents={"A1"})
    >>> conditions = {("move", (("a", "A1"), ("from", "X4"))): frozenset({frozenset({"door", "open"})})}
    >>> result = planner.plan(situation(("A1", "X4")), situation(("A1", "X1")),
    ...                       extra_conditions=conditions)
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
        self._travel = Travel(kb, self.places)  # the geometry of the agent's moves, for every run
        # the feedback of recent runs and its lookup tables: runs in a row mostly share it (a
        # coalition member alternates between its exclusions with and without the requests it
        # leaves out), and a table remembers its answers
        self._conditions: tuple[dict[ActionKey, frozenset[Event]], FeedbackLookups] = ({}, FeedbackLookups(()))
        self._excluded: dict[frozenset[ActionKey], FeedbackLookups] = {}
        self._feedback: dict[tuple[FeedbackLookups, FeedbackLookups], RunFeedback] = {}
        self._last: tuple[FeedbackLookups, frozenset[ActionKey], RunFeedback] | None = None
        self._last_search: GoalSearch | None = None
        # the feedback table of the last run, its epoch and how much of its log was read then
        self._table: ConditionTable | None = None
        self._epoch = 0
        self._seen = 0

    def _changes(
        self, extra_conditions: Mapping[ActionKey, frozenset[Event]]
    ) -> tuple[list[tuple[ActionKey, frozenset[Event]]], bool]:
        """The entries of ``extra_conditions`` new or changed since the last run, and whether the
        table only grew (no entry lost events); the planner's copy of the table is brought up
        to date."""
        known = self._conditions[0]
        table = extra_conditions
        added: list[tuple[ActionKey, frozenset[Event]]]
        if isinstance(table, ConditionTable) and table is self._table and table.epoch == self._epoch:
            # the same table as last time: only the keys written since can have changed
            added, grows = [], True
            for key in dict.fromkeys(table.written[self._seen :]):
                events, before = table[key], known.get(key)
                if events != before:
                    grows = grows and (before is None or events >= before)
                    added.append((key, frozenset(events)))
                    known[key] = events
            if not grows:
                self._conditions = (dict(table), self._conditions[1])
        else:
            # set operations on the items (in C: the tables hold thousands of entries, few change)
            grows = all(table.get(key, frozenset()) >= events for key, events in known.items() - table.items())
            added = [(key, frozenset(events)) for key, events in table.items() - known.items()]
            if added or not grows:
                self._conditions = (dict(table), self._conditions[1])
        if isinstance(table, ConditionTable):
            self._table, self._epoch, self._seen = table, table.epoch, len(table.written)
        else:
            self._table = None
        return added, grows

    def _run_feedback(
        self, extra_conditions: Mapping[ActionKey, frozenset[Event]], excluded: frozenset[ActionKey]
    ) -> RunFeedback:
        added, grows = self._changes(extra_conditions)
        more = KeyPatterns(added)
        if added or not grows:
            # feedback only grows in general: then extend the last table with what is new
            known, lookups = self._conditions
            lookups = (
                FeedbackLookups((), base=lookups, more=more)
                if grows
                else FeedbackLookups((key, frozenset(events)) for key, events in known.items())
            )
            self._conditions = (known, lookups)
        lookups = self._conditions[1]
        excluding = self._excluded.get(excluded)
        if excluding is None:
            if len(self._excluded) >= _KEPT_EXCLUSIONS:
                del self._excluded[next(iter(self._excluded))]
            excluding = self._excluded[excluded] = FeedbackLookups((key, frozenset()) for key in excluded)
        pair = (lookups, excluding)
        feedback = self._feedback.get(pair)
        if feedback is None:
            if len(self._feedback) >= 2 * _KEPT_EXCLUSIONS:
                del self._feedback[next(iter(self._feedback))]
            earlier = None
            if self._last is not None and grows:
                # what changed since the last run: its adjusted candidates carry over (a member
                # asks for help after no plan of its own: fewer exclusions, the same conditions)
                last, before = self._last[2], self._last[1]
                last._earlier = None  # one step back is enough; keep no chain alive
                more_excluded = KeyPatterns((key, frozenset()) for key in excluded - before)
                earlier = (last, more, more_excluded, not before <= excluded)
            feedback = self._feedback[pair] = RunFeedback(*pair, earlier)
        self._last = (lookups, excluded, feedback)
        return feedback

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
        ``max_expansions`` lowers the parameter's budget for this run of the PMA search; an
        ordered world's regression search keeps the parameter's)."""
        extra = extra_conditions if extra_conditions is not None else {}
        excluded = frozenset(excluded)
        if self._regression is not None:
            method = "regression with fact costs from the start"
            pma_id = open_run(self.kb, self.params, start, goal, trace, parent, iteration, method)
            return self._regression.run(start, goal, extra, excluded, trace, pma_id)
        params = self.params
        if max_expansions is not None and max_expansions < params.max_expansions:
            params = replace(params, max_expansions=max_expansions)
        pma_id = open_run(self.kb, params, start, goal, trace, parent, iteration)
        with collector_paused():
            return self._plan(start, goal, extra, excluded, params, trace, pma_id)

    def _plan(
        self,
        start: Situation,
        goal: Situation,
        extra_conditions: Mapping[ActionKey, frozenset[Event]],
        excluded: frozenset[ActionKey],
        params: CognitiveParameters,
        trace: Trace | None,
        pma_id: int | None,
    ) -> PMAResult:
        kb = self.kb
        previous = self._last_search
        if previous is not None:
            previous.forget_previous()  # one run back is enough: keep no chain of searches alive
        search = GoalSearch(
            self.grounder,
            self.places,
            start,
            params,
            self._run_feedback(extra_conditions, excluded),
            previous,
            self._travel,
        )
        self._last_search = search
        root = SearchNode(goal, None, None, 0)
        found: SearchNode | None
        if goal <= start:
            found, reason = root, ""
        elif dead := search.dead_events(goal):
            found = None
            reason = f"no action {kb.agent} can do or ask for achieves {format_event(min(dead, key=sorted))}"
        elif params.search == "greedy":
            found, reason = search.greedy(root)
        else:
            found, reason = search.best_first(root)

        if found is None:
            return no_plan(kb, reason, search.expansions, search.generated, trace, pma_id)

        path: list[SearchNode] = []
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
            f"{kb.agent} has a plan of {counted(len(steps), 'step')} "
            f"({counted(search.expansions, 'regressed goal')} expanded)"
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
    >>> from kb import situation
    >>> from kb.samples import one_mover
    >>> kb = one_mover()  # A1 at places X1 and X4, with move(a, from, to) by path theta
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


__all__ = ["PMAResult", "PlannedStep", "Planner", "applicable", "apply", "no_plan", "open_run", "pma"]
