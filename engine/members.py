"""The state of one coalition run that the planning, the path feedback and the message protocol share.

A :class:`Member` is one agent's mutable planning state during one run (never shared between
runs); a :class:`Request` is a communication step of its plan (ask ``helper`` for ``effect``, the
inverse Xi), a :class:`MessageState` the request on its way; an :class:`Executed` step is one step
of a plan after the S-step. The functions build ground-action keys (partial ones stand for every
action that agrees on their bindings) and the A-step's tiers of requests an agent leaves out
while it can plan without them (its own meaning first).

Examples
--------
>>> from engine.ground import GroundAction
>>> move = GroundAction("move", (("a", "A1"), ("to", "X1")), "A1", frozenset(), frozenset())
>>> rebound(move, {"to": "X2"})
('move', (('a', 'A1'), ('to', 'X2')))
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace

from engine.goal_search import ConditionTable
from engine.ground import GroundAction
from engine.pathops import (
    PathOutcome,
)
from engine.pma import PlannedStep, Planner
from engine.recognition import Recognizer
from kb import KnowledgeBase, Significance, Variable
from kb.graph import SignGraph
from kb.params import CognitiveParameters
from kb.situations import Event, format_event

ActionKey = tuple[str, tuple[tuple[str, str], ...]]


def events_text(events: Iterable[Event]) -> str:
    return " and ".join(f"{{{format_event(e)}}}" for e in sorted(events, key=sorted))


@dataclass(frozen=True)
class Executed:
    """One step of an agent's plan after the S-step."""

    planned: PlannedStep
    kind: str  # move | skill | wait (a request)
    operator: str
    outcome: PathOutcome | None = None
    place: str | None = None
    removes: frozenset[str] = frozenset()


@dataclass(frozen=True)
class Request:
    """A communication step of a plan: ask ``helper`` for ``effect`` (inverse Xi)."""

    sender: str
    helper: str
    action: GroundAction
    effect: tuple[Event, ...]
    reason: str
    # what the sender knows of the signs in the effect (an obstacle's place): the receiver may
    # never have seen them, and it plans from its own beliefs (the paper's communication: the
    # sender's signs become the receiver's)
    facts: frozenset[Event] = frozenset()

    @property
    def key(self) -> tuple[str, str, ActionKey]:
        return (self.sender, self.helper, self.action.key)


@dataclass
class MessageState:
    id: int
    request: Request
    accepted: bool | None = None
    answer: str = ""
    trace_id: int | None = None
    merged: bool = False


@dataclass
class Member:
    """Mutable planning state of one member during one run (never shared between runs)."""

    name: str
    kb: KnowledgeBase
    graph: SignGraph
    recognizer: Recognizer
    params: CognitiveParameters
    planner: Planner
    beliefs: set[Event]
    own_goal: frozenset[Event]
    requested: list[tuple[int, tuple[Event, ...]]] = field(default_factory=list)
    # the ids of requests it accepted because its own plan achieved them already: commitments
    # like the others, planned with its own goal rather than served first
    merged: set[int] = field(default_factory=set)
    extra_conditions: ConditionTable = field(default_factory=ConditionTable)
    excluded: dict[ActionKey, str] = field(default_factory=dict)
    causes: dict[Event, str] = field(default_factory=dict)
    plan: tuple[Executed, ...] | None = None
    requests: tuple[Request, ...] = ()
    failure: str = ""
    runs: int = 0
    # The A-step's own meaning first: requests are left out in tiers, each dropped only when
    # planning without it fails: first every request, then those for what the agent can do itself.
    ask_tiers: tuple[frozenset[ActionKey], ...] = ()
    # obstacle ids other members remove anyway: a blocked move prefers them to new removals
    prefer: frozenset[int] = frozenset()

    def goal(self) -> frozenset[Event]:
        events = set(self.own_goal)
        for _, effect in self.requested:
            events.update(effect)
        return frozenset(events)

    def add_conditions(self, key: ActionKey, events: frozenset[Event]) -> None:
        """Path feedback: the ground action ``key`` (or every one it matches) needs ``events``."""
        known = self.extra_conditions.get(key)
        self.extra_conditions[key] = events if known is None else known | events

    def achiever(self, fact: Event) -> int | None:
        """The index of the first step of its plan (not a wait) that makes ``fact`` true."""
        return next(
            (i for i, step in enumerate(self.plan or ()) if step.kind != "wait" and fact in step.planned.action.add),
            None,
        )

    def achieves(self, fact: Event) -> bool:
        return self.achiever(fact) is not None


def rebound(action: GroundAction, values: Mapping[str, str]) -> ActionKey:
    """The key of ``action`` with some variables bound to other signs (the same move from
    another place, the same request to another member)."""
    return (action.action, tuple((v, values.get(v, value)) for v, value in action.bindings))


def with_actor(action: GroundAction, member: str) -> GroundAction:
    """The same requested action with another member as its actor (its events renamed)."""
    old = action.actor

    def renamed(events: frozenset[Event]) -> frozenset[Event]:
        return frozenset(frozenset(member if n == old else n for n in e) if old in e else e for e in events)

    bindings = tuple((v, member if value == old else value) for v, value in action.bindings)
    return replace(action, bindings=bindings, actor=member, pre=renamed(action.pre), add=renamed(action.add))


def ask_tiers_of(
    kb: KnowledgeBase, graph: SignGraph, agent: str, members: Iterable[str]
) -> tuple[frozenset[ActionKey], ...]:
    """The requests ``agent`` leaves out while it can plan without them, as partial keys: every
    request to another member, then the requests for what it can do itself (see
    :func:`asks_for_own`). Empty tiers are dropped."""
    others = [m for m in members if m != agent]
    every: set[ActionKey] = set()
    for sign in kb.signs:
        for significance in sign.significance:
            actor = actor_variable(significance, graph, agent, others)
            if actor is not None:
                every.update((significance.action, ((actor, other),)) for other in others)
    own = asks_for_own(kb, graph, agent, others)
    return tuple(tier for tier in (frozenset(every), own) if tier)


def actor_variable(significance: Significance, graph: SignGraph, agent: str, others: Iterable[str]) -> str | None:
    """The variable that names the actor: the first parameter of a type some other member has."""
    return next(
        (
            p.name
            for p in significance.parameters
            if p.type is not None and any(graph.has_type(m, p.type, agent=agent) for m in others)
        ),
        None,
    )


def asks_for_own(kb: KnowledgeBase, graph: SignGraph, agent: str, others: list[str]) -> frozenset[ActionKey]:
    """Partial keys of the requests ``agent`` would make for actions it can perform itself: the
    action with another member as actor and the variables its own meaning constrains bound to
    values that satisfy them (every binding when the meaning constrains nothing)."""
    keys: set[ActionKey] = set()
    for sign in kb.signs:
        for significance in sign.significance:
            meanings = [m for m in kb.own_meanings(significance.action) if m.matrix is None]
            if not meanings or not others:
                continue
            actor = actor_variable(significance, graph, agent, others)
            if actor is None:
                continue
            for meaning in meanings:
                constrained = [(c.variable, c.type) for c in meaning.constraints if c.variable != actor]
                constrained += [(p.name, p.type) for p in meaning.parameters if p.type is not None and p.name != actor]
                variables = sorted({v for v, _ in constrained})
                domains = []
                for variable in variables:
                    types = [t for v, t in constrained if v == variable]
                    candidates = set(graph.instances_of(types[0], agent=agent))
                    domains.append(
                        sorted(n for n in candidates if all(graph.has_type(n, t, agent=agent) for t in types))
                    )
                for values in itertools.product(*domains):
                    for other in others:
                        keys.add((significance.action, ((actor, other), *zip(variables, values))))
    return frozenset(keys)


def source_variables(action: GroundAction) -> list[str]:
    """The variables bound to where the actor is before a move: in a fact with the actor that
    the action consumes."""
    return [
        v
        for v, value in action.bindings
        if value != action.actor and any(value in fact and action.actor in fact for fact in action.delete)
    ]


def moves_to_nowhere(kb: KnowledgeBase, graph: SignGraph, agent: str) -> tuple[ActionKey, ...]:
    """Moves to signs that have no geometry to plan a path to, as partial ground-action keys.

    The type test lets an obstacle sign be a ``place`` (its image links to its place), so the
    grounder would offer ``move(A1, X4, "obstacle 1")``; no path operator can go there. The target
    variable of a move-like action (one with a ``path`` meaning) is one its effects introduce
    (absent from its conditions).
    """
    found = []
    for sign in kb.signs:
        if not any(m.operator is not None and m.operator.kind == "path" for m in kb.own_meanings(sign.name)):
            continue
        for significance in sign.significance:
            before = {f.name for c in significance.matrix.conditions for f in c if isinstance(f, Variable)}
            after = {f.name for c in significance.matrix.effects for f in c if isinstance(f, Variable)}
            for parameter in significance.parameters:
                if parameter.name not in after - before or parameter.type is None:
                    continue
                for name in graph.instances_of(parameter.type, agent=agent):
                    if name in kb and kb.sign(name).geometry() is None:
                        found.append((significance.action, ((parameter.name, name),)))
    return tuple(dict.fromkeys(found))


class AgentTypes:
    """Type queries of one agent's view of a :class:`SignGraph` (the interface ground expects)."""

    def __init__(self, graph: SignGraph, agent: str) -> None:
        self.graph = graph
        self.agent = agent

    def has_type(self, name: str, type_name: str) -> bool:
        return self.graph.has_type(name, type_name, agent=self.agent)

    def instances_of(self, type_name: str) -> tuple[str, ...]:
        return self.graph.instances_of(type_name, agent=self.agent)

    def image_ancestors(self, name: str) -> frozenset[str]:
        return self.graph.image_ancestors(name, agent=self.agent)


ROOT_CAUSE_CHARS = 400


def failure_text(search_reason: str, exclusions: Iterable[str]) -> str:
    """Why an agent has no plan, root causes first: the members that refused it (with their own
    reasons), then what it learned cannot be done (walled in, types nobody removes, turns it
    cannot make), then what the search says; the same cause once, places it holds for gathered."""
    causes = [r for r in dict.fromkeys(exclusions) if r]
    refusals = [r for r in causes if " refused " in r]
    rest = [r for r in causes if " refused " not in r]
    if causes and search_reason.startswith(_NO_PLAN):
        search_reason = search_reason[len(_NO_PLAN) :]  # the text is already about having no plan
    return "; ".join([*refusals, *_gathered(rest), search_reason] if search_reason else [*refusals, *_gathered(rest)])


_NO_PLAN = "no plan: "


def _gathered(reasons: list[str]) -> list[str]:
    """Reasons that differ only in the quoted place they name, said once with every place."""
    groups: dict[tuple[str, str], list[str]] = {}
    for reason in reasons:
        first = reason.find('"')
        second = reason.find('"', first + 1) if first >= 0 else -1
        if first < 0 or second < 0:
            groups.setdefault((reason, ""), [])
            continue
        groups.setdefault((reason[:first], reason[second + 1 :]), []).append(reason[first : second + 1])
    return [f"{head}{', '.join(places)}{tail}" if places else head for (head, tail), places in groups.items()]


def root_cause(failure: str) -> str:
    """The first cause of a failure text, for an answer or a refusal that quotes it: members that
    refuse each other in turn would otherwise quote each other's whole reasons, nested without
    bound. Causes are separated by ``"; "`` outside parentheses; the first is kept, at most
    :data:`ROOT_CAUSE_CHARS` long.

    Examples
    --------
    >>> root_cause('A2 refused to destroy(A2) (A2 is walled in; tried twice); no plan')
    'A2 refused to destroy(A2) (A2 is walled in; tried twice)'
    """
    depth = 0
    for index, char in enumerate(failure):
        if char == "(":
            depth += 1
        elif char == ")":
            depth -= 1
        elif depth == 0 and failure.startswith("; ", index):
            failure = failure[:index]
            break
    return failure if len(failure) <= ROOT_CAUSE_CHARS else failure[: ROOT_CAUSE_CHARS - 1] + "…"
