"""The A-step's rules: who performs a ground action, under which meaning, and typed candidates.

While an action is bound, these rules decide which bindings exist at all:

* the **actor** of a ground action is the first parameter bound to a coalition member;
* actor = the planning agent: it needs an own personal meaning whose parameter refinements and
  ``where`` constraints hold (mode ``"own"``);
* actor = another member: the planning agent may ask it (``may_ask``) and the member's capability
  for the action, with its constraints, must hold (mode ``"message"``).

A variable of type ``T`` ranges over the signs whose image hierarchy reaches ``T``; signs that
stand for a member (``I``, isa the agent) never fill a variable. :class:`ActorRules` holds these
rules and their memoised answers for one agent's knowledge base; :class:`engine.ground.Grounder`
builds on it.

Examples
--------
>>> from kb import KnowledgeBase, Sign
>>> rules = ActorRules(KnowledgeBase("A1", (Sign("place"), Sign("X1", isa=("place",))), ()), {"A1"})
>>> rules.domain("place"), rules.has_type("X1", "place")
(('X1',), True)
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace

from engine.actions import TypeQueries, type_queries
from engine.templates import Template, templates_of
from kb import Constraint, KnowledgeBase, Meaning, Parameter

Binding = dict[str, str]


class ActorRules:
    """The A-step's rules and typed candidates of one agent's knowledge base, memoised.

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
    """

    def __init__(
        self,
        kb: KnowledgeBase,
        agents: Iterable[str],
        *,
        types: TypeQueries | None = None,
        may_ask: bool = True,
    ) -> None:
        self.kb = kb
        self.agents = frozenset(agents) | {kb.agent}
        self.types: TypeQueries = types if types is not None else type_queries(kb)
        self.may_ask = may_ask
        self.templates = tuple(
            replace(
                template,
                keep=frozenset(
                    p.name
                    for p in template.parameters
                    if p.type is None or any(self.types.has_type(a, p.type) for a in sorted(self.agents))
                ),
            )
            for template in templates_of(kb)
        )
        self._by_action: dict[str, list[int]] = {}
        for index, template in enumerate(self.templates):
            self._by_action.setdefault(template.action, []).append(index)
        self._helpers = {action: {m.name: m for m in kb.helpers_for(action)} for action in self._by_action}
        self._own = {action: kb.own_meanings(action) for action in self._by_action}
        self._domains: dict[object, tuple[str, ...]] = {}
        self._type_cache: dict[tuple[str, str], bool] = {}
        self._meanings_of: dict[int, tuple[Meaning, ...]] = {}
        self._domain_sets: dict[str, frozenset[str]] = {}
        all_names = sorted(s.name for s in kb.signs)
        # Signs that stand for a member (the ``I`` sign: isa the agent) never fill a variable:
        # events always use the member's real name.
        self._aliases = frozenset(s.name for s in kb.signs if s.name not in self.agents and set(s.isa) & self.agents)
        self._all_names = tuple(n for n in all_names if n not in self._aliases)

    def domain(self, type_name: str | None) -> tuple[str, ...]:
        """Candidate signs for a variable of ``type_name`` (every sign when untyped), sorted."""
        cached = self._domains.get(type_name)
        if cached is None:
            if type_name is None:
                cached = self._all_names
            else:
                cached = tuple(n for n in self.types.instances_of(type_name) if n not in self._aliases)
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

    def typed(self, template: Template, variable: str, value: str) -> bool:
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
                if any(a in self.agents for a in self.domain_of(template, variable)):
                    return None
                continue
            if value in self.agents:
                return value
        return self.kb.agent

    def domain_of(self, template: Template, variable: str) -> tuple[str, ...]:
        return self.domain(template.types.get(variable))

    def own_meaning(self, template: Template, binding: Binding) -> Meaning | None:
        """The first own meaning whose refinements and ``where`` constraints hold."""
        meanings = self._meanings_of.get(id(template))
        if meanings is None:
            meanings = (
                (template.meaning,)
                if template.meaning is not None
                else tuple(m for m in self._own.get(template.action, ()) if m.matrix is None)
            )
            self._meanings_of[id(template)] = meanings
        for meaning in meanings:
            if not meaning.parameters and not meaning.constraints:
                return meaning
            if self._holds(meaning.parameters, binding) and self._holds(meaning.constraints, binding):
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

    def feasible(self, template: Template, binding: Binding) -> bool:
        """The A-step on a (partial) binding: False when no meaning can possibly apply.

        While the actor is not bound yet, every member it could still be bound to is tried.
        """
        for variable in template.variables:
            value = binding.get(variable)
            if value is not None:
                if value in self.agents:
                    return self._performs(template, binding, value)
                continue
            domain = self.domain_of(template, variable)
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
        cached = self._domains.get(key)
        if cached is None:
            cached = tuple(n for n in self.domain(type_name) if n in self.agents)
            self._domains[key] = cached
        return cached

    def _performs(self, template: Template, binding: Binding, actor: str) -> bool:
        if actor == self.kb.agent:
            return self.own_meaning(template, binding) is not None
        return self.can_ask(template, actor, binding)


__all__ = ["ActorRules", "Binding"]
