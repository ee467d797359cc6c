"""Ground actions: significances with their variables bound to signs, as STRIPS-like actions.

A :class:`GroundAction` is a significance (or an agent's own version of it, a meaning with its
own matrix) whose variables are bound: its conditions ``pre`` and effects ``add`` are events,
and what it consumes is ``delete = pre - add``. Ground actions are named by their key
``(action, bindings)``; :func:`key_matches` and :class:`KeyPatterns` match keys against partial
ones (path feedback, exclusions). :class:`TypeQueries` is what grounding asks of the signs' types.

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
from dataclasses import dataclass
from operator import itemgetter
from typing import Any, Generic, Protocol, TypeVar, overload

from kb import Atom, Event, KnowledgeBase, World
from kb.situations import format_call

_Value = TypeVar("_Value")


class _computed_once(Generic[_Value]):
    """``functools.cached_property`` without its lock: Python 3.11 takes a lock on every first
    access, and a plan grounds hundreds of thousands of actions whose key and deletes are read
    once each. The value goes into the instance's ``__dict__`` (frozen dataclasses allow that),
    where later reads find it without calling the descriptor."""

    def __init__(self, compute: Callable[[Any], _Value]) -> None:
        self._compute = compute
        self._name = compute.__name__
        self.__doc__ = compute.__doc__

    @overload
    def __get__(self, instance: None, owner: type | None = None) -> _computed_once[_Value]: ...

    @overload
    def __get__(self, instance: object, owner: type | None = None) -> _Value: ...

    def __get__(self, instance: object | None, owner: type | None = None) -> _Value | _computed_once[_Value]:
        if instance is None:
            return self
        value = instance.__dict__[self._name] = self._compute(instance)
        return value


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

    @_computed_once
    def delete(self) -> frozenset[Event]:
        """What the action consumes: set-style conditions it does not restate as effects (nor
        prevail), and the explicit deletes."""
        consumed = self.pre - self.add - self.prevail
        if self.removes or any(type(e) is Atom for e in consumed):
            consumed = frozenset(e for e in consumed if type(e) is not Atom) | self.removes
        return consumed

    @_computed_once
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
        return format_call(self.action, self.bindings)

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
        # the constructor, not dataclasses.replace: feedback adjusts thousands of actions a run
        return GroundAction(
            self.action,
            self.bindings,
            self.actor,
            self.pre | extra,
            self.add,
            self.prevail | extra,
            self.absent,
            self.removes,
        )


def key_matches(pattern: tuple[str, tuple[tuple[str, str], ...]], key: tuple[Any, ...]) -> bool:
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

    _by_variables: dict[str, dict[tuple[str, ...], dict[Any, frozenset[Event]]]]

    def __init__(
        self,
        patterns: Iterable[tuple[tuple[str, tuple[tuple[str, str], ...]], frozenset[Event]]],
        base: KeyPatterns | None = None,
        more: KeyPatterns | None = None,
    ) -> None:
        # action -> the variables a group's patterns bind -> their values -> events; with ``base``
        # and ``more``, their patterns as well (a feedback table grows run after run: merging the
        # tables' groups is cheaper than adding each pattern again)
        by_variables: dict[str, dict[tuple[str, ...], dict[Any, frozenset[Event]]]] = {}
        for table in (base, more):
            if table is None:
                continue
            for action, groups in table._by_variables.items():
                into = by_variables.setdefault(action, {})
                for variables, group in groups.items():
                    known = into.get(variables)
                    if known is None:
                        into[variables] = dict(group)
                        continue
                    for bound, events in group.items():
                        before = known.get(bound)
                        known[bound] = events if before is None else before | events
        for (action, bindings), events in patterns:
            ordered = tuple(sorted(bindings))
            variables = tuple(v for v, _ in ordered)
            values: Any = tuple(value for _, value in ordered)
            if len(values) == 1:
                values = values[0]  # what a one-item itemgetter returns
            group = by_variables.setdefault(action, {}).setdefault(variables, {})
            group[values] = group.get(values, frozenset()) | events
        self._by_variables = by_variables
        # per action: how to read a key's values of a group's variables, and the group's patterns
        self._groups: dict[str, tuple[tuple[Callable[[Mapping[str, str]], Any], dict[Any, frozenset[Event]]], ...]] = {
            action: tuple((_values_of(variables), group) for variables, group in groups.items())
            for action, groups in by_variables.items()
        }

    def lookup(self, key: tuple[str, tuple[tuple[str, str], ...]]) -> frozenset[Event] | None:
        """The union of the events of every matching pattern; None when none matches."""
        groups = self._groups.get(key[0])
        if not groups:
            return None
        bound = dict(key[1])
        found: frozenset[Event] | None = None
        for values_of, patterns in groups:
            try:
                events = patterns.get(values_of(bound))
            except KeyError:  # the key binds fewer variables than the group's patterns
                continue
            if events is not None:
                found = events if found is None else found | events
        return found


def _values_of(variables: tuple[str, ...]) -> Callable[[Mapping[str, str]], Any]:
    """The values of ``variables`` in a binding (KeyError when one is unbound), as keyed in a group."""
    if not variables:
        return lambda bound: ()
    return itemgetter(*variables)


__all__ = ["GroundAction", "KeyPatterns", "TypeQueries", "key_matches", "type_queries"]
