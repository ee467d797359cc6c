"""Grounding driven by the goal (the paper's M-step): ground actions whose effects cover it.

Effect columns are matched against goal events first (a ground effect column *equals* a goal
event), then the variables still free are bound to typed candidates (signs whose image hierarchy
reaches the parameter type). Nothing here knows a domain name: actions, types and agents all
come from the signs. The A-step's rules (:mod:`engine.astep`) are applied while binding, because
they decide which bindings exist at all. The requester does not plan a helper's part: conditions
that mention the helper (where the helper has to be) are the helper's business and are left out
of ``pre``; variables that occur only there stay unbound.

Given a start situation, a binding is dropped as soon as one of its conditions can neither hold
at the start nor be achieved by any action (no plan could use it). A parameter no column uses
stays unbound, and the link of a significance back to its own sign is not part of any event.

The ground actions themselves are :mod:`engine.actions`, the prepared significances
:mod:`engine.templates`; both are re-exported here. The module is one algorithm, the completion of
a binding with its pruning rules and the memos that make it cheap across starts (about 600 lines):
split, the rules would be read in one place and applied in another.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace
from typing import Any

from engine.actions import (
    GroundAction,
    KeyPatterns,
    TypeQueries,
    key_matches,
    type_queries,
)
from engine.astep import ActorRules, Binding
from engine.invariants import single_valued
from engine.templates import Template, TemplateColumn
from kb import Event, KnowledgeBase, Meaning, Situation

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
    start, so bindings needing it are pruned exactly when it is absent. A condition no action can
    ever state is tested for all its values at once: ``extended`` holds, for each of its bound
    parts, the start's facts that extend it by one sign."""

    present: frozenset[Event] | None  # None: computed without a start (nothing pruned)
    absent: frozenset[Event]  # the tested facts the start did not hold
    value: tuple[Any, ...]
    asked: dict[tuple[Any, ...], bool] | None = None  # the keys a filter was asked about, and its answers
    extended: tuple[tuple[frozenset[str], frozenset[Event]], ...] = ()

    @classmethod
    def of(
        cls,
        start: Situation | None,
        tested: set[Event],
        value: tuple[Any, ...],
        extended: dict[frozenset[str], frozenset[Event]] | None = None,
    ) -> _StartMemo:
        if start is None:
            return cls(None, frozenset(), value)
        present = frozenset(tested).intersection(start)
        return cls(present, frozenset(tested) - present, value, extended=tuple((extended or {}).items()))

    def valid_for(
        self, start: Situation | None, extending: Callable[[Situation, frozenset[str]], frozenset[Event]]
    ) -> bool:
        if start is None or self.present is None:
            return start is None and self.present is None
        return (
            self.present <= start
            and self.absent.isdisjoint(start)
            and all(extending(start, bound) == facts for bound, facts in self.extended)
        )


class Grounder(ActorRules):
    """Grounds the actions of one agent's knowledge base, lazily and with memoised matching.

    Parameters
    ----------
    kb, agents, types, may_ask
        As for :class:`engine.astep.ActorRules`: the knowledge base, the coalition members, the
        type queries and whether the agent may ask others.
    never
        Ground-action keys, or partial ones (some of the bindings), that no plan may use: they are
        never grounded, and an event only they would state counts as not achievable, so bindings
        that need it are pruned early (a move to a sign without a place to go to).

    Examples
    --------
    >>> from kb import situation
    >>> from kb.samples import one_mover
    >>> kb = one_mover()  # A1 at places X1 and X4, with move(a, from, to) by path theta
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
        super().__init__(kb, agents, types=types, may_ask=may_ask)
        self._never = KeyPatterns((key, frozenset()) for key in never)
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
        self._producers: dict[Event, tuple[tuple[int, int, tuple[tuple[str, str], ...]], ...]] = {}
        self._orders: dict[tuple[int, frozenset[str]], tuple[str, ...]] = {}
        self._columns_with: dict[tuple[int, str], tuple[TemplateColumn, ...]] = {}
        self._unstated_columns: dict[tuple[int, str], tuple[TemplateColumn, ...]] = {}
        self._start_index: tuple[Situation, dict[str, list[Event]]] | None = None
        # Start-dependent results, one per event: valid for any start that agrees with the one
        # they were computed for on the unachievable facts the computation asked about.
        self._candidates: dict[Event, _StartMemo] = {}
        self._effects: dict[Event, _StartMemo] = {}

    # -- matching effects against events ----------------------------------------------------

    def _match_column(self, template: Template, column: TemplateColumn, fact: Event, binding: Binding) -> list[Binding]:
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
                if self.typed(template, variable, value):
                    current[variable] = value
                    extend(i + 1, current, used | {value})  # noqa: F821 (itself; deleted after use)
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
                if self.feasible(template, binding):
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
                (t, c, binding)
                for t, c, binding in self.matches(fact)
                if self.templates[t].effects[c] not in self.templates[t].conditions
            )
        return cached

    # -- a state invariant: where the planning agent is ----------------------------------

    def single_valued(self) -> frozenset[str] | None:
        """Signs ``D`` of which the planning agent is at most at one in every reachable state
        (see :func:`engine.invariants.single_valued`); None when there is no such invariant."""
        return single_valued(self)

    # -- grounding for a goal ---------------------------------------------------------------

    def ground(self, goal: Situation, start: Situation | None = None) -> list[Candidate]:
        """Every feasible ground action whose effects cover at least one goal event.

        With ``start``, bindings that make a condition neither true in ``start`` nor achievable
        by any action are pruned (no plan can use them). Sorted: most goal events covered first,
        then fewest conditions still to achieve, own meanings before messages, then by label.
        """
        # An action covers a goal event only through an effect column equal to it, so the
        # candidates of a goal are the union of those of its events (each computed once).
        found: dict[tuple[Any, ...], tuple[Candidate, int]] = {}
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
        return [Candidate(c.action, coverage, c.mode, c.meaning, c.helper) for _, c, coverage in ranked]

    def candidates_for(self, fact: Event, start: Situation | None = None) -> tuple[tuple[Candidate, int], ...]:
        """Feasible ground actions with ``fact`` among their effects, with how many of their
        conditions do not hold in ``start`` (memoised across starts; ``coverage`` is left 0)."""
        state = start if start is not None else frozenset()
        return tuple((candidate, len(candidate.action.pre - state)) for candidate in self.candidates_of(fact, start))

    def candidates_of(self, fact: Event, start: Situation | None = None) -> tuple[Candidate, ...]:
        """:meth:`candidates_for` without the counts: the same tuple as long as the memo holds."""
        memo = self._candidates.get(fact)
        if memo is None or not memo.valid_for(start, self._extending):
            tested: set[Event] = set()
            extended: dict[frozenset[str], frozenset[Event]] = {}
            found: dict[tuple[Any, ...], Candidate] = {}
            for t, _, binding in self.producers(fact):
                for candidate in self._complete(
                    self.templates[t], dict(binding), start, tested=tested, extended=extended
                ):
                    found.setdefault((candidate.action.key, candidate.action.pre), candidate)
            memo = _StartMemo.of(start, tested, tuple(found.values()), extended)
            self._candidates[fact] = memo
        return memo.value

    def effects_for(
        self,
        fact: Event,
        start: Situation | None = None,
        usable: Callable[[tuple[Any, ...]], bool] | None = None,
    ) -> tuple[frozenset[Event], ...]:
        """The distinct effect sets of the feasible ground actions with ``fact`` among their
        effects. ``usable`` filters by ground-action key; it is also asked about partial keys
        (the bindings so far) and must answer False only when every completion is unusable.
        Cheaper than :meth:`candidates_for`: per binding of the effect variables, one completion
        of the others is enough. Memoised across starts and filters: a result is reused when the
        start agrees on the unachievable facts it tested and ``usable`` gives the same answers
        to the keys it was asked about."""
        memo = self._effects.get(fact)
        if (
            memo is not None
            and memo.valid_for(start, self._extending)
            and (memo.asked is None) == (usable is None)
            and (usable is None or all(usable(key) == answer for key, answer in (memo.asked or {}).items()))
        ):
            return memo.value
        tested: set[Event] = set()
        extended: dict[frozenset[str], frozenset[Event]] = {}
        asked: dict[tuple[Any, ...], bool] | None = None
        recording = None
        if usable is not None:
            asked = {}

            def recording(key: tuple[Any, ...]) -> bool:
                answer = asked.get(key)
                if answer is None:
                    answer = asked[key] = usable(key)
                return answer

        found: dict[frozenset[Event], None] = {}
        for t, _, binding in self.producers(fact):
            for candidate in self._complete(
                self.templates[t],
                dict(binding),
                start,
                usable=recording,
                one_per_effects=True,
                tested=tested,
                extended=extended,
            ):
                found.setdefault(candidate.action.add, None)
        result = tuple(found)
        self._effects[fact] = replace(_StartMemo.of(start, tested, result, extended), asked=asked)
        return result

    def _complete(
        self,
        template: Template,
        binding: Binding,
        start: Situation | None,
        *,
        usable: Callable[[tuple[Any, ...]], bool] | None = None,
        one_per_effects: bool = False,
        tested: set[Event] | None = None,
        extended: dict[frozenset[str], frozenset[Event]] | None = None,
    ) -> list[Candidate]:
        """Bind the remaining variables (typed candidates), checking conditions as they ground.

        Effect variables are bound first; with ``one_per_effects`` the other variables stop at
        the first completion that gives a (usable) candidate. The unachievable conditions whose
        presence in ``start`` was asked go into ``tested`` (they are all the result depends on);
        a condition no action can state at all restricts a variable to the values the start's
        facts give it, and its bound part goes into ``extended`` with those facts.
        """
        results: list[Candidate] = []
        key = (id(template), frozenset(binding))
        variables = self._orders.get(key)
        if variables is None:
            variables = self._orders[key] = template.binding_order(key[1])
        effect_variables = template.effect_variables

        def step(i: int) -> bool:
            if not self.feasible(template, binding):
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
            allowed = (
                self._given_by_start(template, binding, variable, start, actor, extended)
                if start is not None and extended is not None
                else None
            )
            for value in self.domain_of(template, variable):
                if allowed is not None and value not in allowed:
                    continue  # a condition no action states, and the start does not hold
                binding[variable] = value
                if start is None or self._conditions_possible(template, binding, variable, start, actor, tested):
                    found = step(i + 1) or found  # noqa: F821 (itself; deleted after use)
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
            v for index in mine for v in template.conditions[index].variables if v not in needed and v not in binding
        )

    def _given_by_start(
        self,
        template: Template,
        binding: Binding,
        variable: str,
        start: Situation,
        actor: str | None,
        extended: dict[frozenset[str], frozenset[Event]],
    ) -> set[str] | None:
        """The values of ``variable`` that :meth:`_conditions_possible` can accept, when binding it
        completes a condition no action can ever state (an obstacle's place): those the start's
        facts give it. None when there is no such condition (every value is tried)."""
        allowed: set[str] | None = None
        helper = actor if actor is not None and actor != self.kb.agent else None
        for column in self._unstated(template, variable):
            others = [v for v in column.variables if v != variable]
            if any(v not in binding for v in others):
                continue
            bound = column.links.union([binding[v] for v in others])
            if helper is not None and helper in bound:
                continue  # the helper's business, not checked
            facts = extended[bound] = self._extending(start, bound)
            values = {next(iter(f - bound)) for f in facts if len(f) > len(bound)}
            if bound in start:
                values |= bound  # a value already in the bound part states the bound part itself
            if helper is not None:
                values.add(helper)  # then the condition names the helper: not checked
            allowed = values if allowed is None else allowed & values
        return allowed

    def _unstated(self, template: Template, variable: str) -> tuple[TemplateColumn, ...]:
        """Condition columns with ``variable`` that no effect column of any template can state
        (memoised): every sign of a grounding must fit the effect column's links or typed
        variables, and the effect column's links must fit the grounding."""
        key = (id(template), variable)
        cached = self._unstated_columns.get(key)
        if cached is None:
            cached = self._unstated_columns[key] = tuple(
                column
                for column in template.conditions
                if variable in column.variables
                and not any(
                    self._may_state(effect, other, column, template)
                    for other in self.templates
                    for effect in other.effects
                )
            )
        return cached

    def _may_state(self, effect: TemplateColumn, owner: Template, column: TemplateColumn, template: Template) -> bool:
        """Whether some grounding of ``effect`` (of ``owner``) might equal one of ``column`` (a
        condition of ``template``): a necessary test, never False when they can meet."""

        def signs(of: Template, variable: str) -> frozenset[str]:
            type_name = of.types.get(variable)
            return self._domain_set(type_name) if type_name is not None else frozenset(self._all_names)

        effect_signs = [signs(owner, v) for v in effect.variables]
        column_signs = [signs(template, v) for v in column.variables]

        def fits(
            links: frozenset[str], domains: list[frozenset[str]], into: frozenset[str], spaces: list[frozenset[str]]
        ) -> bool:
            # each sign and variable of one side can be some sign of the other side
            return all(s in into or any(s in d for d in spaces) for s in links) and all(
                not d.isdisjoint(into) or any(not d.isdisjoint(e) for e in spaces) for d in domains
            )

        return fits(column.links, column_signs, effect.links, effect_signs) and fits(
            effect.links, effect_signs, column.links, column_signs
        )

    def _extending(self, start: Situation, bound: frozenset[str]) -> frozenset[Event]:
        """The facts of ``start`` that hold ``bound`` and at most one sign more."""
        index = self._start_index
        if index is None or index[0] is not start:
            by_sign: dict[str, list[Event]] = {}
            for fact in start:
                for sign in fact:
                    by_sign.setdefault(sign, []).append(fact)
            index = self._start_index = (start, by_sign)
        if not bound:
            return frozenset(f for f in start if len(f) <= 1)
        size = len(bound) + 1
        return frozenset(f for f in index[1].get(min(bound), ()) if len(f) <= size and bound <= f)

    def _conditions_possible(
        self,
        template: Template,
        binding: Binding,
        variable: str,
        start: Situation,
        actor: str | None,
        tested: set[Event] | None,
    ) -> bool:
        """Whether the conditions that binding ``variable`` completes can hold: each is true at the
        start or achievable by some action (a helper's own conditions are its business)."""
        key = (id(template), variable)
        columns = self._columns_with.get(key)
        if columns is None:
            columns = self._columns_with[key] = tuple(c for c in template.conditions if variable in c.variables)
        helper = actor if actor is not None and actor != self.kb.agent else None
        for column in columns:
            if not column.bound_in(binding):
                continue
            fact = column.ground(binding)
            if helper is not None and helper in fact:
                continue
            producers = self._producers.get(fact)
            if producers is None:
                producers = self.producers(fact)
            if not producers:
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
    >>> from kb import situation
    >>> from kb.samples import one_mover
    >>> kb = one_mover()  # A1 at places X1 and X4, with move(a, from, to) by path theta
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
