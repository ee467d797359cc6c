"""Grounding: significances with their variables bound to signs, as STRIPS-like actions.

A :class:`GroundAction` is a significance (or an agent's own version of it, a meaning with its
own matrix) whose variables are bound: its conditions ``pre`` and effects ``add`` are events,
and what it consumes is ``delete = pre - add``.

Grounding is driven by the goal, as the paper's M-step: effect columns are matched against goal
events first (a ground effect column *equals* a goal event), then the variables still free are
bound to typed candidates (signs whose image hierarchy reaches the parameter type). Nothing here
knows a domain name: actions, types and agents all come from the signs.

The A-step's rules are applied while binding, because they decide which bindings exist at all:

* the **actor** of a ground action is the first parameter bound to a coalition member;
* actor = the planning agent: it needs an own personal meaning whose parameter refinements and
  ``where`` constraints hold (mode ``"own"``);
* actor = another member: the planning agent may ask it (``may_ask``) and the member's capability
  for the action, with its constraints, must hold (mode ``"message"``). The requester does not
  plan the helper's part: conditions that mention the helper (where the helper has to be) are the
  helper's business and are left out of ``pre``; variables that occur only there stay unbound.

Given a start situation, a binding is dropped as soon as one of its conditions can neither hold
at the start nor be achieved by any action (no plan could use it). Signs that stand for a member
(``I``, isa the agent) never fill a variable, a parameter no column uses stays unbound, and the
link of a significance back to its own sign is not part of any event.

Examples
--------
>>> from kb import situation
>>> act = GroundAction("move", (("a", "A1"), ("from", "X4"), ("to", "X1")), "A1",
...                    situation(("A1", "X4")), situation(("A1", "X1")))
>>> act.label()
'move(A1, X4, X1)'
>>> sorted(sorted(e) for e in act.delete)
[['A1', 'X4']]
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Protocol

from kb import (
    Atom,
    Constraint,
    Event,
    KnowledgeBase,
    Literal,
    Meaning,
    Parameter,
    SignLink,
    Situation,
    Variable,
    World,
)
from kb.situations import quote_name

Binding = dict[str, str]


class TypeQueries(Protocol):
    """The part of :class:`kb.graph.SignGraph` grounding needs."""

    def has_type(self, name: str, type_name: str) -> bool: ...

    def instances_of(self, type_name: str) -> tuple[str, ...]: ...


def type_queries(source: KnowledgeBase | World) -> TypeQueries:
    """The type queries of a knowledge base (one agent's view) or of a world's common signs.

    A sign ``s`` has type ``T`` iff ``s == T`` or ``T`` is reachable from ``s`` through image
    links (``isa`` and image feature links), transitively: :class:`kb.graph.SignGraph` answers it.

    Examples
    --------
    >>> from kb import Sign, KnowledgeBase
    >>> kb = KnowledgeBase("A1", (Sign("place"), Sign("X1", isa=("place",))), ())
    >>> type_queries(kb).instances_of("place")
    ('X1',)
    """
    from kb.graph import SignGraph  # networkx takes a while: only when types are asked

    if isinstance(source, KnowledgeBase):
        return SignGraph.of_kb(source)
    return SignGraph.of_world(source)


# ---- ground actions ------------------------------------------------------------------------


@dataclass(frozen=True)
class GroundAction:
    """A significance with its variables bound: conditions ``pre`` and effects ``add``.

    ``bindings`` are ``(variable, sign name)`` in parameter order; ``actor`` is the member that
    performs it (the first parameter bound to an agent; the planning agent when none is).
    ``prevail`` are conditions that must hold but are not consumed (those added by
    :meth:`with_conditions`, e.g. "obstacle 1 is gone" for a move through its place).
    Ordered events (:class:`kb.Atom`) follow the STRIPS reading: ``removes`` are the explicit
    deletes, ``absent`` the events that must not hold (see :mod:`engine.reachability`).
    """

    action: str
    bindings: tuple[tuple[str, str], ...]
    actor: str
    pre: frozenset[Event]
    add: frozenset[Event]
    prevail: frozenset[Event] = frozenset()
    absent: frozenset[Event] = frozenset()
    removes: frozenset[Event] = frozenset()

    @cached_property
    def delete(self) -> frozenset[Event]:
        """What the action consumes: set-style conditions it does not restate as effects (nor
        prevail), and the explicit deletes."""
        consumed = self.pre - self.add - self.prevail
        if self.removes or any(type(e) is Atom for e in consumed):
            consumed = frozenset(e for e in consumed if type(e) is not Atom) | self.removes
        return consumed

    @cached_property
    def key(self) -> tuple[str, tuple[tuple[str, str], ...]]:
        """The identity of the ground action (for path feedback): ``(action, bindings)``."""
        return (self.action, self.bindings)

    def binding(self, variable: str) -> str:
        """The sign bound to ``variable`` (without the ``?``).

        Examples
        --------
        >>> GroundAction("move", (("a", "A1"),), "A1", frozenset(), frozenset()).binding("a")
        'A1'
        """
        for name, value in self.bindings:
            if name == variable:
                return value
        raise KeyError(f"{self.label()} binds no variable ?{variable}")

    def label(self) -> str:
        """``move(A1, "place X4", "place X1")``: the bound signs in parameter order."""
        return f"{self.action}({', '.join(quote_name(value) for _, value in self.bindings)})"

    def with_conditions(self, extra: Iterable[Event]) -> GroundAction:
        """The same action with more conditions (e.g. ``"obstacle 1", empty`` from path feedback).

        The extra conditions prevail: the action needs them but does not consume them.

        Examples
        --------
        >>> act = GroundAction("move", (("a", "A1"),), "A1", frozenset(), frozenset())
        >>> more = act.with_conditions([frozenset({"o1", "empty"})])
        >>> len(more.pre), len(more.delete)
        (1, 0)
        """
        extra = frozenset(extra) - self.pre
        return replace(self, pre=self.pre | extra, prevail=self.prevail | extra)


def key_matches(pattern: tuple[str, tuple[tuple[str, str], ...]], key: tuple) -> bool:
    """Whether a ground-action ``key`` matches ``pattern``: same action, pattern bindings included.

    A pattern with fewer bindings stands for every ground action that agrees on them (``("move",
    (("a", "A1"), ("from", "X4")))``: every move of A1 out of X4).

    Examples
    --------
    >>> key_matches(("move", (("a", "A1"),)), ("move", (("a", "A1"), ("to", "X1"))))
    True
    """
    action, bindings = pattern
    return action == key[0] and set(bindings) <= set(key[1])


class KeyPatterns:
    """Ground-action key patterns with what each stands for, indexed: :func:`key_matches` for many
    patterns at once (path feedback, exclusions, actions never to ground).

    Patterns are grouped by action and by the variables they bind; a key matches a group when
    its bindings projected on those variables are one of the group's.

    Examples
    --------
    >>> door = frozenset({"door", "open"})
    >>> patterns = KeyPatterns([(("move", (("a", "A1"),)), frozenset({door}))])
    >>> patterns.lookup(("move", (("a", "A1"), ("to", "X1")))) == {door}, patterns.lookup(("move", ()))
    (True, None)
    """

    def __init__(self, patterns: Iterable[tuple[tuple[str, tuple[tuple[str, str], ...]], frozenset[Event]]]) -> None:
        self._groups: dict[str, dict[tuple[str, ...], dict[tuple, frozenset[Event]]]] = {}
        for (action, bindings), events in patterns:
            ordered = tuple(sorted(bindings))
            variables = tuple(v for v, _ in ordered)
            group = self._groups.setdefault(action, {}).setdefault(variables, {})
            group[ordered] = group.get(ordered, frozenset()) | events

    def lookup(self, key: tuple[str, tuple[tuple[str, str], ...]]) -> frozenset[Event] | None:
        """The union of the events of every matching pattern; None when none matches."""
        groups = self._groups.get(key[0])
        if not groups:
            return None
        bound = dict(key[1])
        found: frozenset[Event] | None = None
        for variables, patterns in groups.items():
            if not all(v in bound for v in variables):
                continue
            events = patterns.get(tuple((v, bound[v]) for v in variables))
            if events is not None:
                found = events if found is None else found | events
        return found


# ---- templates: significances and own meanings prepared for matching -------------------------


@dataclass(frozen=True)
class _Column:
    """A column of a procedural matrix: constant sign links and variables."""

    links: frozenset[str]
    variables: tuple[str, ...]

    def ground(self, binding: Mapping[str, str]) -> Event:
        if not self.links:
            return frozenset([binding[v] for v in self.variables])
        return self.links.union([binding[v] for v in self.variables])

    def bound_in(self, binding: Mapping[str, str]) -> bool:
        return all(v in binding for v in self.variables)


def _column(features: Iterable[object], owner: str) -> _Column | None:
    links: list[str] = []
    variables: list[str] = []
    for feature in features:
        if isinstance(feature, Variable):
            if feature.name not in variables:
                variables.append(feature.name)
        elif isinstance(feature, SignLink):
            # The link back to the sign that owns the significance is structural (the paper
            # requires one), not part of the fact the column states.
            if feature.name != owner:
                links.append(feature.name)
        elif isinstance(feature, Literal):
            links.append(str(feature.value))
    if not links and not variables:
        return None
    return _Column(frozenset(links), tuple(variables))


@dataclass(frozen=True)
class Template:
    """One way an action can be grounded: its parameters, conditions and effects.

    ``meaning`` is set for the planning agent's own meaning with its own matrix: such a template
    is only grounded with the planning agent as actor.
    """

    action: str
    parameters: tuple[Parameter, ...]
    conditions: tuple[_Column, ...]
    effects: tuple[_Column, ...]
    meaning: Meaning | None = None
    keep: frozenset[str] = frozenset()

    @cached_property
    def variables(self) -> tuple[str, ...]:
        """Variables to bind: parameters in order, then undeclared ones, sorted.

        A parameter no column uses is left unbound (its value would change nothing) unless it
        is in ``keep``: one that may name a member decides who the actor is.
        """
        used = {v for c in self.conditions + self.effects for v in c.variables}
        names = [p.name for p in self.parameters if p.name in used or p.name in self.keep]
        return tuple(names + sorted(used - set(names)))

    def binding_order(self, bound: frozenset[str] = frozenset()) -> tuple[str, ...]:
        """:attr:`variables` not in ``bound``, those the effects use first; within each group, one
        at a time, the one that completes the most condition columns given what is bound (ties in
        parameter order), so that conditions are checked, and bindings pruned, as early as
        possible (with ``?o`` bound: ``?o, ?p`` before ``?a, ?p``, one place per obstacle instead
        of every place per actor).

        Examples
        --------
        >>> from kb import Parameter
        >>> t = Template("destroy", (Parameter("a"), Parameter("o"), Parameter("p")),
        ...              (_Column(frozenset(), ("a", "p")), _Column(frozenset(), ("o", "p"))),
        ...              (_Column(frozenset(), ("a", "p")), _Column(frozenset({"empty"}), ("o",))))
        >>> t.binding_order(frozenset({"o"}))
        ('p', 'a')
        """
        order: list[str] = []
        done = set(bound)
        for group in ([v for v in self.variables if v in self.effect_variables and v not in bound],
                      [v for v in self.variables if v not in self.effect_variables and v not in bound]):
            while group:

                def completes(variable: str) -> int:
                    return sum(1 for column in self.conditions
                               if variable in column.variables and set(column.variables) - {variable} <= done)

                best = max(group, key=lambda v: (completes(v), -group.index(v)))
                order.append(best)
                done.add(best)
                group.remove(best)
        return tuple(order)

    @cached_property
    def types(self) -> Mapping[str, str | None]:
        return {p.name: p.type for p in self.parameters}

    @cached_property
    def effect_variables(self) -> frozenset[str]:
        return frozenset(v for c in self.effects for v in c.variables)


def _templates(kb: KnowledgeBase) -> tuple[Template, ...]:
    templates: list[Template] = []
    for sign in sorted(kb.signs, key=lambda s: s.name):
        for significance in sign.significance:
            matrix = significance.matrix
            owner = significance.action
            templates.append(
                Template(
                    action=significance.action,
                    parameters=significance.parameters,
                    conditions=_columns(matrix.conditions, owner),
                    effects=_columns(matrix.effects, owner),
                )
            )
            for meaning in kb.own_meanings(significance.action):
                if meaning.matrix is None:
                    continue
                refined = {p.name: p for p in significance.parameters}
                refined.update({p.name: p for p in meaning.parameters})
                templates.append(
                    Template(
                        action=significance.action,
                        parameters=tuple(refined.values()),
                        conditions=_columns(meaning.matrix.conditions, owner),
                        effects=_columns(meaning.matrix.effects, owner),
                        meaning=meaning,
                    )
                )
    return tuple(templates)


def _columns(columns: Iterable[Iterable[object]], owner: str) -> tuple[_Column, ...]:
    result = []
    for features in columns:
        column = _column(features, owner)
        if column is not None:
            result.append(column)
    return tuple(result)


# ---- the grounder ----------------------------------------------------------------------------

OWN = "own"
MESSAGE = "message"


@dataclass(frozen=True)
class Candidate:
    """A ground action with what the A-step decided: how it is performed, and its M-step score."""

    action: GroundAction
    coverage: int
    mode: str
    meaning: Meaning | None
    helper: str | None


@dataclass(frozen=True)
class _StartMemo:
    """A memoised result that depended on the start only through which of the unachievable
    facts ``tested`` it holds (``present``): such a fact can only be true if it is true at the
    start, so bindings needing it are pruned exactly when it is absent."""

    present: frozenset[Event] | None  # None: computed without a start (nothing pruned)
    absent: frozenset[Event]  # the tested facts the start did not hold
    value: tuple
    asked: dict[tuple, bool] | None = None  # the keys a filter was asked about, and its answers

    @classmethod
    def of(cls, start: Situation | None, tested: set[Event], value: tuple) -> _StartMemo:
        if start is None:
            return cls(None, frozenset(), value)
        present = frozenset(tested).intersection(start)
        return cls(present, frozenset(tested) - present, value)

    def valid_for(self, start: Situation | None) -> bool:
        if start is None or self.present is None:
            return start is None and self.present is None
        return self.present <= start and self.absent.isdisjoint(start)


class Grounder:
    """Grounds the actions of one agent's knowledge base, lazily and with memoised matching.

    Parameters
    ----------
    kb
        The planning agent's knowledge base.
    agents
        Names of the coalition members (the planning agent is added).
    types
        Type queries (a :class:`kb.graph.SignGraph`); built when None.
    may_ask
        Whether communication meanings are allowed (the agent's ``may_ask`` parameter).
    never
        Ground-action keys, or partial ones (some of the bindings), that no plan may use: they are
        never grounded, and an event only they would state counts as not achievable, so bindings
        that need it are pruned early (a move to a sign without a place to go to).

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
    >>> grounder = Grounder(kb, {"A1"})
    >>> [c.action.label() for c in grounder.ground(situation(("A1", "X1")), situation(("A1", "X4")))]
    ['move(A1, X4, X1)', 'move(A1, X1, X1)']
    """

    def __init__(
        self,
        kb: KnowledgeBase,
        agents: Iterable[str],
        *,
        types: TypeQueries | None = None,
        may_ask: bool = True,
        never: Iterable[tuple[str, tuple[tuple[str, str], ...]]] = (),
    ) -> None:
        self.kb = kb
        self.agents = frozenset(agents) | {kb.agent}
        self._never = KeyPatterns((key, frozenset()) for key in never)
        self.types: TypeQueries = types if types is not None else type_queries(kb)
        self.may_ask = may_ask
        self.templates = tuple(
            replace(
                template,
                keep=frozenset(
                    p.name
                    for p in template.parameters
                    if p.type is None
                    or any(self.types.has_type(a, p.type) for a in sorted(self.agents))
                ),
            )
            for template in _templates(kb)
        )
        self._by_action: dict[str, list[int]] = {}
        for index, template in enumerate(self.templates):
            self._by_action.setdefault(template.action, []).append(index)
        self._helpers = {
            action: {m.name: m for m in kb.helpers_for(action)} for action in self._by_action
        }
        self._own = {action: kb.own_meanings(action) for action in self._by_action}
        # Effect columns indexed by one of their constant links; link-free columns by size.
        self._by_link: dict[str, list[tuple[int, int]]] = {}
        self._free: list[tuple[int, int]] = []
        for t, template in enumerate(self.templates):
            for c, column in enumerate(template.effects):
                if column.links:
                    self._by_link.setdefault(min(column.links), []).append((t, c))
                else:
                    self._free.append((t, c))
        self._matches: dict[Event, tuple[tuple[int, int, tuple[tuple[str, str], ...]], ...]] = {}
        self._domains: dict[object, tuple[str, ...]] = {}
        self._producers: dict[Event, tuple[tuple[int, int, tuple[tuple[str, str], ...]], ...]] = {}
        self._orders: dict[tuple[int, frozenset[str]], tuple[str, ...]] = {}
        # Start-dependent results, one per event: valid for any start that agrees with the one
        # they were computed for on the unachievable facts the computation asked about.
        self._candidates: dict[Event, _StartMemo] = {}
        self._effects: dict[Event, _StartMemo] = {}
        self._type_cache: dict[tuple[str, str], bool] = {}
        self._meanings_of: dict[int, tuple[Meaning, ...]] = {}
        self._domain_sets: dict[str, frozenset[str]] = {}
        all_names = sorted(s.name for s in kb.signs)
        # Signs that stand for a member (the ``I`` sign: isa the agent) never fill a variable:
        # events always use the member's real name.
        self._aliases = frozenset(
            s.name for s in kb.signs if s.name not in self.agents and set(s.isa) & self.agents
        )
        self._all_names = tuple(n for n in all_names if n not in self._aliases)

    # -- typing and the A-step --------------------------------------------------------------

    def domain(self, type_name: str | None) -> tuple[str, ...]:
        """Candidate signs for a variable of ``type_name`` (every sign when untyped), sorted."""
        cached = self._domains.get(type_name)
        if cached is None:
            if type_name is None:
                cached = self._all_names
            else:
                cached = tuple(
                    n for n in self.types.instances_of(type_name) if n not in self._aliases
                )
            self._domains[type_name] = cached
        return cached

    def has_type(self, name: str, type_name: str) -> bool:
        """The type test, memoised (the queries may walk a networkx graph)."""
        key = (name, type_name)
        known = self._type_cache.get(key)
        if known is None:
            known = self._type_cache[key] = self.types.has_type(name, type_name)
        return known

    def _domain_set(self, type_name: str) -> frozenset[str]:
        cached = self._domain_sets.get(type_name)
        if cached is None:
            cached = self._domain_sets[type_name] = frozenset(self.domain(type_name))
        return cached

    def _typed(self, template: Template, variable: str, value: str) -> bool:
        if value in self._aliases:
            return False
        type_name = template.types.get(variable)
        return type_name is None or self.has_type(value, type_name)

    def _holds(self, constraints: Iterable[Constraint | Parameter], binding: Binding) -> bool:
        for constraint in constraints:
            name = constraint.variable if isinstance(constraint, Constraint) else constraint.name
            type_name = constraint.type
            value = binding.get(name)
            if value is not None and type_name is not None:
                if not self.has_type(value, type_name):
                    return False
        return True

    def actor_of(self, template: Template, binding: Binding) -> str | None:
        """The first parameter bound to a member; None while an earlier one may still become one."""
        for variable in template.variables:
            value = binding.get(variable)
            if value is None:
                if any(a in self.agents for a in self._domain_of(template, variable)):
                    return None
                continue
            if value in self.agents:
                return value
        return self.kb.agent

    def _domain_of(self, template: Template, variable: str) -> tuple[str, ...]:
        return self.domain(template.types.get(variable))

    def own_meaning(self, template: Template, binding: Binding) -> Meaning | None:
        """The first own meaning whose refinements and ``where`` constraints hold."""
        meanings = self._meanings_of.get(id(template))
        if meanings is None:
            meanings = (template.meaning,) if template.meaning is not None else tuple(
                m for m in self._own.get(template.action, ()) if m.matrix is None
            )
            self._meanings_of[id(template)] = meanings
        for meaning in meanings:
            if not meaning.parameters and not meaning.constraints:
                return meaning
            if self._holds(meaning.parameters, binding) and self._holds(
                meaning.constraints, binding
            ):
                return meaning
        return None

    def can_ask(self, template: Template, helper: str, binding: Binding) -> bool:
        """Whether ``helper`` is a member that can do the action, with its constraints holding."""
        if not self.may_ask or template.meaning is not None:
            return False
        spec = self._helpers.get(template.action, {}).get(helper)
        if spec is None:
            return False
        return any(
            capability.action == template.action and self._holds(capability.constraints, binding)
            for capability in spec.capabilities
        )

    def _feasible(self, template: Template, binding: Binding) -> bool:
        """The A-step on a (partial) binding: False when no meaning can possibly apply.

        While the actor is not bound yet, every member it could still be bound to is tried.
        """
        for variable in template.variables:
            value = binding.get(variable)
            if value is not None:
                if value in self.agents:
                    return self._performs(template, binding, value)
                continue
            domain = self._domain_of(template, variable)
            members = self._members_in(template.types.get(variable))
            for member in members:
                binding[variable] = member
                possible = self._performs(template, binding, member)
                del binding[variable]
                if possible:
                    return True
            if len(members) == len(domain):
                return False  # it must be a member, and none can
        return self._performs(template, binding, self.kb.agent)

    def _members_in(self, type_name: str | None) -> tuple[str, ...]:
        key = ("members", type_name)
        cached = self._domains.get(key)  # type: ignore[call-overload]
        if cached is None:
            cached = tuple(n for n in self.domain(type_name) if n in self.agents)
            self._domains[key] = cached  # type: ignore[index]
        return cached

    def _performs(self, template: Template, binding: Binding, actor: str) -> bool:
        if actor == self.kb.agent:
            return self.own_meaning(template, binding) is not None
        return self.can_ask(template, actor, binding)

    # -- matching effects against events ----------------------------------------------------

    def _match_column(
        self, template: Template, column: _Column, fact: Event, binding: Binding
    ) -> list[Binding]:
        """Bindings extending ``binding`` under which ``column`` grounds to exactly ``fact``."""
        if not column.links <= fact:
            return []
        free: list[str] = []
        fixed: set[str] = set(column.links)
        for variable in column.variables:
            value = binding.get(variable)
            if value is None:
                free.append(variable)
            elif value not in fact:
                return []
            else:
                fixed.add(value)
        if len(fixed) + len(free) < len(fact):
            return []
        for variable in free:  # every free variable must take one of the event's signs
            type_name = template.types.get(variable)
            if type_name is not None and self._domain_set(type_name).isdisjoint(fact):
                return []
        results: list[Binding] = []
        choices = sorted(fact)

        def extend(i: int, current: Binding, used: frozenset[str]) -> None:
            if i == len(free):
                if used | fixed == fact:
                    results.append(dict(current))
                return
            variable = free[i]
            for value in choices:
                if self._typed(template, variable, value):
                    current[variable] = value
                    extend(i + 1, current, used | {value})
                    del current[variable]

        extend(0, dict(binding), frozenset())
        del extend  # a recursive closure is a reference cycle: break it, leave nothing to the collector
        return results

    def matches(self, fact: Event) -> tuple[tuple[int, int, tuple[tuple[str, str], ...]], ...]:
        """``(template, effect column, binding)`` for every effect column that can state ``fact``."""
        cached = self._matches.get(fact)
        if cached is not None:
            return cached
        found: list[tuple[int, int, tuple[tuple[str, str], ...]]] = []
        pairs = [p for name in sorted(fact) for p in self._by_link.get(name, ())]
        for t, c in sorted(set(pairs) | set(self._free)):
            template = self.templates[t]
            for binding in self._match_column(template, template.effects[c], fact, {}):
                if self._never.lookup((template.action, tuple(binding.items()))) is not None:
                    continue
                if self._feasible(template, binding):
                    found.append((t, c, tuple(sorted(binding.items()))))
        result = tuple(found)
        self._matches[fact] = result
        return result

    def achievable(self, fact: Event) -> bool:
        """Whether some ground action could make ``fact`` true: have it among its effects
        through a column that is not also one of its conditions (an action that restates an
        event needs it already)."""
        return bool(self.producers(fact))

    def producers(self, fact: Event) -> tuple[tuple[int, int, tuple[tuple[str, str], ...]], ...]:
        """The :meth:`matches` of ``fact`` through columns that are not also conditions: the
        actions that can make it true. One that only restates it needs it already, so choosing it
        for ``fact`` regresses to a goal that still holds ``fact`` (the M-step skips it; it is still
        a candidate for the other events it adds)."""
        cached = self._producers.get(fact)
        if cached is None:
            cached = self._producers[fact] = tuple(
                (t, c, binding) for t, c, binding in self.matches(fact)
                if self.templates[t].effects[c] not in self.templates[t].conditions
            )
        return cached

    # -- a state invariant: where the planning agent is ----------------------------------

    def single_valued(self) -> frozenset[str] | None:
        """Signs ``D`` such that, in every state reached by actions, at most one event ``{me, x}``
        with ``x`` in ``D`` holds (``me`` the planning agent), provided the start has at most one.

        Found from the significances, nothing hard-coded: a pattern like ``?a, ?from => ?a, ?to``
        (a consumed condition and an effect that differ in one variable) proposes ``D`` = the
        candidates of those variables; it is kept only if every effect that can state ``{me, x}``
        comes with a condition ``{me, y}`` (``y`` in ``D``) that it consumes or restates. None
        when there is no such invariant. Regressed goals that hold two such events are
        unreachable (in the case study: A1 in two places at once).
        """
        me = self.kb.agent
        proposals: list[frozenset[str]] = []
        for template in self.templates:
            for condition in template.conditions:
                if condition.links or len(condition.variables) != 2:
                    continue
                for effect in template.effects:
                    if effect.links or len(effect.variables) != 2:
                        continue
                    shared = set(condition.variables) & set(effect.variables)
                    if len(shared) != 1 or condition in template.effects:
                        continue
                    (subject,) = shared
                    if not self._may_be(template, subject, me):
                        continue
                    (before,) = set(condition.variables) - shared
                    (after,) = set(effect.variables) - shared
                    values = frozenset(self._domain_of(template, before)) | frozenset(
                        self._domain_of(template, after)
                    )
                    if values and not values & self.agents and values not in proposals:
                        proposals.append(values)
        for values in sorted(proposals, key=lambda v: (len(v), sorted(v))):
            if self._preserves(values):
                return values
        return None

    def _may_be(self, template: Template, variable: str, value: str) -> bool:
        type_name = template.types.get(variable)
        return type_name is None or self.has_type(value, type_name)

    def _slot_values(self, template: Template, column: _Column) -> list[frozenset[str] | None]:
        """Possible values of each slot of a column (None: any sign)."""
        slots: list[frozenset[str] | None] = [frozenset({link}) for link in sorted(column.links)]
        for variable in column.variables:
            type_name = template.types.get(variable)
            slots.append(None if type_name is None else frozenset(self.domain(type_name)))
        return slots

    def _preserves(self, values: frozenset[str]) -> bool:
        me = self.kb.agent
        for template in self.templates:
            for effect in template.effects:
                slots = self._slot_values(template, effect)
                if len(slots) < 2:
                    continue
                fits_me = [s is None or me in s for s in slots]
                fits_value = [s is None or bool(s & values) for s in slots]
                if not any(fits_me) or not any(fits_value):
                    continue
                if len(slots) > 2 or all(fits_me) or all(fits_value):
                    return False  # ambiguous roles: do not claim an invariant
                subject = 0 if fits_me[0] else 1
                if not self._balanced(template, effect, subject, values):
                    return False
        return True

    def _balanced(
        self, template: Template, effect: _Column, subject: int, values: frozenset[str]
    ) -> bool:
        """Whether ``effect`` (its slot ``subject`` being the agent) consumes or restates a
        condition that puts the same subject at a value of ``values``."""
        features = [("link", link) for link in sorted(effect.links)] + [
            ("var", v) for v in effect.variables
        ]
        who = features[subject]
        for condition in template.conditions:
            slots = [("link", link) for link in sorted(condition.links)] + [
                ("var", v) for v in condition.variables
            ]
            if len(slots) != 2 or who not in slots:
                continue
            other = slots[1 - slots.index(who)]
            if other[0] == "link":
                possible = frozenset({other[1]})
            else:
                type_name = template.types.get(other[1])
                if type_name is None:
                    continue
                possible = frozenset(self.domain(type_name))
            if not possible <= values:
                continue
            if condition == effect or condition not in template.effects:
                return True
        return False

    # -- grounding for a goal ---------------------------------------------------------------

    def ground(self, goal: Situation, start: Situation | None = None) -> list[Candidate]:
        """Every feasible ground action whose effects cover at least one goal event.

        With ``start``, bindings that make a condition neither true in ``start`` nor achievable
        by any action are pruned (no plan can use them). Sorted: most goal events covered first,
        then fewest conditions still to achieve, own meanings before messages, then by label.
        """
        # An action covers a goal event only through an effect column equal to it, so the
        # candidates of a goal are the union of those of its events (each computed once).
        found: dict[tuple, tuple[Candidate, int]] = {}
        for fact in sorted(goal, key=sorted):
            for item in self.candidates_for(fact, start):
                candidate = item[0]
                found.setdefault((candidate.action.key, candidate.action.pre), item)
        ranked = []
        for candidate, unsatisfied in found.values():
            coverage = len(candidate.action.add & goal)
            ranked.append(
                (
                    (-coverage, unsatisfied, candidate.mode != OWN, candidate.action.key),
                    candidate,
                    coverage,
                )
            )
        ranked.sort(key=lambda item: item[0])
        return [
            Candidate(c.action, coverage, c.mode, c.meaning, c.helper) for _, c, coverage in ranked
        ]

    def candidates_for(
        self, fact: Event, start: Situation | None = None
    ) -> tuple[tuple[Candidate, int], ...]:
        """Feasible ground actions with ``fact`` among their effects, with how many of their
        conditions do not hold in ``start`` (memoised across starts; ``coverage`` is left 0)."""
        memo = self._candidates.get(fact)
        if memo is None or not memo.valid_for(start):
            tested: set[Event] = set()
            found: dict[tuple, Candidate] = {}
            for t, _, binding in self.producers(fact):
                for candidate in self._complete(self.templates[t], dict(binding), start, tested=tested):
                    found.setdefault((candidate.action.key, candidate.action.pre), candidate)
            memo = _StartMemo.of(start, tested, tuple(found.values()))
            self._candidates[fact] = memo
        state = start if start is not None else frozenset()
        return tuple((candidate, len(candidate.action.pre - state)) for candidate in memo.value)

    def effects_for(
        self,
        fact: Event,
        start: Situation | None = None,
        usable: Callable[[tuple], bool] | None = None,
    ) -> tuple[frozenset[Event], ...]:
        """The distinct effect sets of the feasible ground actions with ``fact`` among their
        effects. ``usable`` filters by ground-action key; it is also asked about partial keys
        (the bindings so far) and must answer False only when every completion is unusable.
        Cheaper than :meth:`candidates_for`: per binding of the effect variables, one completion
        of the others is enough. Memoised across starts and filters: a result is reused when the
        start agrees on the unachievable facts it tested and ``usable`` gives the same answers
        to the keys it was asked about."""
        memo = self._effects.get(fact)
        if memo is not None and memo.valid_for(start) and (memo.asked is None) == (usable is None) and (
                usable is None or all(usable(key) == answer for key, answer in memo.asked.items())):
            return memo.value
        tested: set[Event] = set()
        asked: dict[tuple, bool] | None = None
        recording = None
        if usable is not None:
            asked = {}

            def recording(key: tuple) -> bool:
                answer = asked.get(key)
                if answer is None:
                    answer = asked[key] = usable(key)
                return answer

        found: dict[frozenset[Event], None] = {}
        for t, _, binding in self.producers(fact):
            for candidate in self._complete(
                self.templates[t], dict(binding), start, usable=recording, one_per_effects=True, tested=tested
            ):
                found.setdefault(candidate.action.add, None)
        result = tuple(found)
        self._effects[fact] = replace(_StartMemo.of(start, tested, result), asked=asked)
        return result

    def _complete(
        self,
        template: Template,
        binding: Binding,
        start: Situation | None,
        *,
        usable: Callable[[tuple], bool] | None = None,
        one_per_effects: bool = False,
        tested: set[Event] | None = None,
    ) -> list[Candidate]:
        """Bind the remaining variables (typed candidates), checking conditions as they ground.

        Effect variables are bound first; with ``one_per_effects`` the other variables stop at
        the first completion that gives a (usable) candidate. The unachievable conditions whose
        presence in ``start`` was asked go into ``tested`` (they are all the result depends on).
        """
        results: list[Candidate] = []
        key = (id(template), frozenset(binding))
        variables = self._orders.get(key)
        if variables is None:
            variables = self._orders[key] = template.binding_order(key[1])
        effect_variables = template.effect_variables

        def step(i: int) -> bool:
            if not self._feasible(template, binding):
                return False
            # ``usable`` sees partial keys too: a pattern whose variables are all bound already
            # excludes every completion
            if usable is not None and not usable((template.action, tuple(binding.items()))):
                return False
            actor = self.actor_of(template, binding)
            skipped = self._helper_only(template, binding, actor)
            while i < len(variables) and (variables[i] in binding or variables[i] in skipped):
                i += 1
            if i == len(variables):
                candidate = self._candidate(template, binding, actor, skipped)
                if candidate is None or (usable is not None and not usable(candidate.action.key)):
                    return False
                results.append(candidate)
                return True
            variable = variables[i]
            stop_early = one_per_effects and variable not in effect_variables
            found = False
            for value in self._domain_of(template, variable):
                binding[variable] = value
                if start is None or self._conditions_possible(
                    template, binding, variable, start, actor, tested
                ):
                    found = step(i + 1) or found
                del binding[variable]
                if found and stop_early:
                    break
            return found

        step(0)
        del step  # a recursive closure is a reference cycle: break it, leave nothing to the collector
        return results

    def _actor_columns(self, template: Template, binding: Binding, actor: str) -> set[int]:
        """Condition columns that mention the helper: the helper's own business."""
        return {
            index
            for index, column in enumerate(template.conditions)
            if actor in column.links or any(binding.get(v) == actor for v in column.variables)
        }

    def _helper_only(self, template: Template, binding: Binding, actor: str | None) -> frozenset[str]:
        """Variables a requester leaves to the helper: only in the helper's condition columns."""
        if actor is None or actor == self.kb.agent:
            return frozenset()
        mine = self._actor_columns(template, binding, actor)
        needed = set(template.effect_variables)
        for index, column in enumerate(template.conditions):
            if index not in mine:
                needed.update(column.variables)
        for variable, value in binding.items():
            if value == actor:
                needed.add(variable)
        return frozenset(
            v
            for index in mine
            for v in template.conditions[index].variables
            if v not in needed and v not in binding
        )

    def _conditions_possible(
        self,
        template: Template,
        binding: Binding,
        variable: str,
        start: Situation,
        actor: str | None,
        tested: set[Event] | None,
    ) -> bool:
        for column in template.conditions:
            if variable in column.variables and column.bound_in(binding):
                fact = column.ground(binding)
                if actor is not None and actor != self.kb.agent and actor in fact:
                    continue
                if not self.achievable(fact):
                    if tested is not None:
                        tested.add(fact)
                    if fact not in start:
                        return False
        return True

    def _candidate(
        self,
        template: Template,
        binding: Binding,
        actor: str | None,
        skipped: frozenset[str],
    ) -> Candidate | None:
        actor = actor if actor is not None else self.kb.agent
        if actor == self.kb.agent:
            meaning = self.own_meaning(template, binding)
            if meaning is None:
                return None
            mode, helper = OWN, None
            conditions = template.conditions
        else:
            if not self.can_ask(template, actor, binding):
                return None
            meaning, mode, helper = None, MESSAGE, actor
            mine = self._actor_columns(template, binding, actor)
            conditions = tuple(c for i, c in enumerate(template.conditions) if i not in mine)
        add = frozenset(column.ground(binding) for column in template.effects)
        pre = frozenset(column.ground(binding) for column in conditions)
        bindings = tuple((v, binding[v]) for v in template.variables if v not in skipped)
        action = GroundAction(template.action, bindings, actor, pre, add)
        return Candidate(action, 0, mode, meaning, helper)


def ground_for_goal(
    kb: KnowledgeBase,
    graph: TypeQueries | None,
    goal: Situation,
    agents: frozenset[str],
    *,
    start: Situation | None = None,
    may_ask: bool = True,
) -> list[tuple[GroundAction, int]]:
    """The M-step's candidates: ground actions covering goal events, with their coverage.

    Parameters
    ----------
    kb
        The planning agent's knowledge base.
    graph
        Type queries (a :class:`kb.graph.SignGraph`), or None to build one.
    goal
        The goal situation whose events effects are matched against.
    agents
        Names of the coalition members.
    start
        When given, prune bindings whose conditions can neither hold in it nor be achieved.
    may_ask
        Whether actions of other members (asked for by message) are included.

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
    >>> [(act.label(), coverage) for act, coverage in
    ...  ground_for_goal(kb, None, situation(("A1", "X1")), frozenset({"A1"}))]
    [('move(A1, X1, X1)', 1), ('move(A1, X4, X1)', 1)]
    """
    grounder = Grounder(kb, agents, types=graph, may_ask=may_ask)
    return [(c.action, c.coverage) for c in grounder.ground(goal, start)]


__all__ = [
    "Candidate",
    "GroundAction",
    "Grounder",
    "KeyPatterns",
    "MESSAGE",
    "OWN",
    "Template",
    "TypeQueries",
    "ground_for_goal",
    "key_matches",
    "type_queries",
]
