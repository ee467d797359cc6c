"""Grounding by relaxed reachability: the ground actions whose conditions can become true.

For worlds whose significances are ordered (:class:`kb.Pattern` columns, explicit deletes and
absences, equalities: what a PDDL domain becomes), the planning agent's actions are grounded
forward from the start situation, as in a delete relaxation: starting from the start's atoms, an
action is grounded when every condition is an atom reached so far (absences are ignored, they may
become true), its effects are reached in turn, until nothing new is reached. Only these actions
can ever be part of a plan from that start; the full cross product of typed candidates is never
built. Each round matches only bindings that use an atom reached in the round before
(semi-naive evaluation), so no binding is enumerated twice.

Variables that no condition mentions range over their typed candidates: signs of the type that
are neither types of other signs nor actions. Equalities are tested once both sides are bound.

Examples
--------
>>> from kb import Atom, CausalMatrix, KnowledgeBase, Meaning, Operator, Parameter, Pattern, Sign
>>> from kb import Significance, Variable
>>> x, y = Variable("x"), Variable("y")
>>> go = Significance("go", (Parameter("x", "room"), Parameter("y", "room")), CausalMatrix(
...     (Pattern("at", (x,)), Pattern("door", (x, y))), (Pattern("at", (y,)),), procedural=True,
...     deletes=(Pattern("at", (x,)),)))
>>> kb = KnowledgeBase("me", (Sign("room"), Sign("r1", isa=("room",)), Sign("r2", isa=("room",)),
...     Sign("r3", isa=("room",)), Sign("go", significance=(go,),
...     meanings=(Meaning("me", "go", operator=Operator("skill", "go")),))), ())
>>> start = frozenset({Atom("at", "r1"), Atom("door", "r1", "r2"), Atom("door", "r3", "r1")})
>>> [a.label() for a in ground_reachable(kb, start).actions]
['go(r1, r2)']
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import cast

from engine.ground import GroundAction, TypeQueries
from kb import Atom, Event, KnowledgeBase, Literal, Meaning, Pattern, SignLink, Variable

# an argument of a pattern: the index of a variable of the schema, or a constant sign name
_Arg = int | str


@dataclass(frozen=True)
class Schema:
    """One action of the planning agent, ready to be grounded (variables numbered)."""

    action: str
    variables: tuple[str, ...]
    domains: tuple[frozenset[str], ...]
    pre: tuple[tuple[str, tuple[_Arg, ...]], ...]
    add: tuple[tuple[str, tuple[_Arg, ...]], ...]
    absent: tuple[tuple[str, tuple[_Arg, ...]], ...]
    deletes: tuple[tuple[str, tuple[_Arg, ...]], ...]
    equalities: tuple[tuple[_Arg, _Arg, bool], ...]
    meaning: Meaning


@dataclass(frozen=True)
class ReachableTask:
    """The outcome of :func:`ground_reachable`: the reachable atoms and the ground actions."""

    atoms: frozenset[Event]
    actions: tuple[GroundAction, ...]
    meanings: Mapping[str, Meaning]


def is_ordered(kb: KnowledgeBase) -> bool:
    """Whether the knowledge base has an ordered (STRIPS-like) significance.

    Examples
    --------
    >>> is_ordered(KnowledgeBase("me", (), ()))
    False
    """
    return any(s.matrix.ordered for sign in kb.signs for s in sign.significance)


def _argument(feature: object, index: Mapping[str, int], action: str) -> _Arg:
    if isinstance(feature, Variable):
        if feature.name not in index:
            raise ValueError(f"action {action}: ?{feature.name} is not a parameter")
        return index[feature.name]
    if isinstance(feature, SignLink):
        return feature.name
    if isinstance(feature, Literal):
        return str(feature.value)
    raise ValueError(f"action {action}: geometry cannot be an argument of an ordered event")


def _patterns(
    columns: Iterable[object], index: Mapping[str, int], action: str
) -> tuple[tuple[str, tuple[_Arg, ...]], ...]:
    result = []
    for column in columns:
        if not isinstance(column, Pattern):
            raise ValueError(
                f"action {action}: an ordered significance cannot mix set-style columns "
                "(write every column as predicate(arguments))"
            )
        result.append((column.predicate, tuple(_argument(f, index, action) for f in column.arguments)))
    return tuple(dict.fromkeys(result))


def schemas(kb: KnowledgeBase, types: TypeQueries | None = None) -> tuple[Schema, ...]:
    """The agent's ordered actions: one schema per significance it has an own meaning for.

    Raises
    ------
    ValueError
        When an ordered significance also has set-style columns or geometry arguments.
    """
    queries = types if types is not None else IsaTypes(kb)
    type_signs = {t for sign in kb.signs for t in sign.isa}
    excluded = type_signs | {s.name for s in kb.signs if s.significance} | {kb.agent}
    excluded |= {m.name for m in kb.members}
    everything = frozenset(s.name for s in kb.signs) - excluded
    found = []
    for sign in kb.signs:
        for significance in sign.significance:
            meanings = kb.own_meanings(significance.action)
            if not meanings:
                continue
            meaning = meanings[0]
            matrix = meaning.matrix or significance.matrix
            index = {p.name: i for i, p in enumerate(significance.parameters)}
            domains = []
            refined = {p.name: p.type for p in meaning.parameters}
            constraints: dict[str, list[str]] = {}
            for constraint in meaning.constraints:
                constraints.setdefault(constraint.variable, []).append(constraint.type)
            for parameter in significance.parameters:
                wanted = [t for t in (parameter.type, refined.get(parameter.name)) if t]
                wanted += constraints.get(parameter.name, [])
                domain = set(everything)
                for type_name in wanted:
                    domain &= set(queries.instances_of(type_name)) if type_name in kb else set()
                domains.append(frozenset(domain))
            found.append(
                Schema(
                    action=significance.action,
                    variables=tuple(p.name for p in significance.parameters),
                    domains=tuple(domains),
                    pre=_patterns(matrix.conditions, index, significance.action),
                    add=_patterns(matrix.effects, index, significance.action),
                    absent=_patterns(matrix.absent, index, significance.action),
                    deletes=_patterns(matrix.deletes, index, significance.action),
                    equalities=tuple(
                        (
                            _argument(e.left, index, significance.action),
                            _argument(e.right, index, significance.action),
                            e.negated,
                        )
                        for e in matrix.equalities
                    ),
                    meaning=meaning,
                )
            )
    return tuple(found)


class IsaTypes:
    """Type queries from the image links alone (``isa`` and image features, transitively): what
    :class:`kb.graph.SignGraph` answers, without building the graph."""

    def __init__(self, kb: KnowledgeBase) -> None:
        links = {sign.name: sign.image_links() for sign in kb.signs}
        self._instances: dict[str, list[str]] = {}
        for name in sorted(links):
            seen = {name}
            todo = [name]
            while todo:
                for parent in links.get(todo.pop(), ()):
                    if parent not in seen:
                        seen.add(parent)
                        todo.append(parent)
            for type_name in seen:
                self._instances.setdefault(type_name, []).append(name)

    def has_type(self, name: str, type_name: str) -> bool:
        return name in self._instances.get(type_name, ())

    def instances_of(self, type_name: str) -> tuple[str, ...]:
        return tuple(self._instances.get(type_name, ()))


class _Facts:
    """Reached atoms indexed by predicate and by (predicate, position, value)."""

    def __init__(self) -> None:
        self.seen: set[Atom] = set()
        self.by_predicate: dict[str, list[tuple[str, ...]]] = {}
        self.by_value: dict[tuple[str, int, str], list[tuple[str, ...]]] = {}

    def add(self, atom: Atom) -> bool:
        if atom in self.seen:
            return False
        self.seen.add(atom)
        self.by_predicate.setdefault(atom.predicate, []).append(atom.arguments)
        for position, value in enumerate(atom.arguments):
            self.by_value.setdefault((atom.predicate, position, value), []).append(atom.arguments)
        return True

    def matching(self, predicate: str, args: tuple[_Arg, ...], values: list[str | None]) -> list[tuple[str, ...]]:
        """The reached argument tuples of ``predicate`` that agree with what is bound."""
        best: list[tuple[str, ...]] | None = None
        for position, arg in enumerate(args):
            value = arg if isinstance(arg, str) else values[arg]
            if value is not None:
                rows = self.by_value.get((predicate, position, value), [])
                if best is None or len(rows) < len(best):
                    best = rows
        return self.by_predicate.get(predicate, []) if best is None else best


def _unify(
    args: tuple[_Arg, ...], row: tuple[str, ...], values: list[str | None], domains: tuple[frozenset[str], ...]
) -> list[int] | None:
    """Bind ``values`` so that ``args`` reads ``row``; the variables newly bound, None on a clash."""
    if len(args) != len(row):
        return None
    bound: list[int] = []
    for arg, value in zip(args, row):
        if isinstance(arg, str):
            if arg != value:
                break
        elif values[arg] is None:
            if value not in domains[arg]:
                break
            values[arg] = value
            bound.append(arg)
        elif values[arg] != value:
            break
    else:
        return bound
    for variable in bound:
        values[variable] = None
    return None


def _value(arg: _Arg, values: list[str | None]) -> str | None:
    return arg if isinstance(arg, str) else values[arg]


def _equalities_hold(schema: Schema, values: list[str | None]) -> bool:
    for left, right, negated in schema.equalities:
        if (_value(left, values) == _value(right, values)) == negated:
            return False
    return True


def _atoms(patterns: tuple[tuple[str, tuple[_Arg, ...]], ...], values: tuple[str, ...]) -> frozenset[Atom]:
    return frozenset(Atom(p, *(a if isinstance(a, str) else values[a] for a in args)) for p, args in patterns)


def ground_reachable(
    kb: KnowledgeBase,
    start: Iterable[Event],
    *,
    types: TypeQueries | None = None,
    schema_list: tuple[Schema, ...] | None = None,
) -> ReachableTask:
    """The actions of ``kb.agent`` reachable from ``start`` in the delete relaxation.

    Actions come out in a deterministic order (by schema, then by the round and the order in which
    they were reached); ``start`` events that are not atoms are kept as reached facts but never
    match an ordered condition.
    """
    all_schemas = schema_list if schema_list is not None else schemas(kb, types)
    facts = _Facts()
    reached: set[Event] = set()
    delta: list[Atom] = []
    for fact in sorted(start, key=lambda e: e.names() if isinstance(e, Atom) else sorted(e)):
        reached.add(fact)
        if isinstance(fact, Atom) and facts.add(fact):
            delta.append(fact)
    found: dict[tuple[int, tuple[str, ...]], None] = {}
    first_round = True
    while delta or first_round:
        delta_by_predicate: dict[str, list[tuple[str, ...]]] = {}
        for atom in delta:
            delta_by_predicate.setdefault(atom.predicate, []).append(atom.arguments)
        new: list[tuple[int, tuple[str, ...]]] = []
        for number, schema in enumerate(all_schemas):
            if not schema.pre:
                if first_round:
                    _complete(schema, number, [None] * len(schema.variables), (), facts, found, new)
                continue
            for i, (predicate, args) in enumerate(schema.pre):
                rows = delta_by_predicate.get(predicate)
                if not rows:
                    continue
                rest = schema.pre[:i] + schema.pre[i + 1 :]
                for row in rows:
                    values: list[str | None] = [None] * len(schema.variables)
                    if _unify(args, row, values, schema.domains) is None:
                        continue
                    _complete(schema, number, values, rest, facts, found, new)
        first_round = False
        delta = []
        for number, bound in new:
            for atom in _atoms(all_schemas[number].add, bound):
                if facts.add(atom):
                    delta.append(atom)
                    reached.add(atom)
    actions = []
    for number, bound in sorted(found, key=lambda key: key[0]):
        schema = all_schemas[number]
        actions.append(
            GroundAction(
                schema.action,
                tuple(zip(schema.variables, bound)),
                kb.agent,
                _atoms(schema.pre, bound),
                _atoms(schema.add, bound),
                absent=_atoms(schema.absent, bound),
                removes=_atoms(schema.deletes, bound),
            )
        )
    meanings = {schema.action: schema.meaning for schema in all_schemas}
    return ReachableTask(frozenset(reached), tuple(actions), meanings)


def _complete(
    schema: Schema,
    number: int,
    values: list[str | None],
    rest: tuple[tuple[str, tuple[_Arg, ...]], ...],
    facts: _Facts,
    found: dict[tuple[int, tuple[str, ...]], None],
    new: list[tuple[int, tuple[str, ...]]],
) -> None:
    """Extend ``values`` over the remaining conditions (joined with the reached atoms), then over
    the typed candidates of the variables no condition binds; record every new binding."""
    todo = list(rest)

    def join(k: int) -> None:
        if k == len(todo):
            free = [i for i, v in enumerate(values) if v is None]
            pools = [sorted(schema.domains[i]) for i in free]
            for combination in itertools.product(*pools):
                for i, value in zip(free, combination):
                    values[i] = value
                if _equalities_hold(schema, values):
                    key = (number, cast(tuple[str, ...], tuple(values)))  # every variable bound now
                    if key not in found:
                        found[key] = None
                        new.append(key)
            for i in free:
                values[i] = None
            return
        # the condition with the most bound arguments next: the smallest join
        best = max(
            range(k, len(todo)), key=lambda j: sum(1 for a in todo[j][1] if isinstance(a, str) or values[a] is not None)
        )
        todo[k], todo[best] = todo[best], todo[k]
        predicate, args = todo[k]
        for row in facts.matching(predicate, args, values):
            bound = _unify(args, row, values, schema.domains)
            if bound is None:
                continue
            join(k + 1)  # noqa: F821 (itself; deleted after use)
            for variable in bound:
                values[variable] = None
        todo[k], todo[best] = todo[best], todo[k]

    try:
        join(0)
    finally:
        del join  # a recursive closure is a reference cycle: break it


__all__ = ["IsaTypes", "ReachableTask", "Schema", "ground_reachable", "is_ordered", "schemas"]
