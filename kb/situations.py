"""Events and situations: the state representation of the PMA planner.

An *event* is one column of a situation: a set of ground sign names that together state one fact
(``{"A1", "place X4"}``: A1 is at X4; ``{"obstacle 1", "empty"}``: obstacle 1 is gone). A
*situation* is a set of events. Both are frozensets, so situations hash and compare by content.

An :class:`Atom` is an *ordered* event: a predicate sign applied to arguments in positions
(``on(A, B)`` is not ``on(B, A)``), as the columns of the paper's causal matrices are sequences.
It is a frozenset of its names too, so every use of events keeps working, but it equals only an
atom with the same predicate and arguments in the same order.

Examples
--------
>>> start = situation(("A1", "place X4"), ("A2", "place X5"))
>>> event("A1", "place X4") in start
True
>>> format_situation(start)
'A1, "place X4" | A2, "place X5"'
>>> Atom("on", "A", "B") == Atom("on", "B", "A"), format_event(Atom("on", "A", "B"))
(False, 'on(A, B)')
"""

from __future__ import annotations

import re
from collections.abc import Iterable

Event = frozenset[str]
Situation = frozenset[Event]

_BARE_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


class Atom(frozenset):  # type: ignore[type-arg]
    """An ordered event: ``predicate(arguments...)``, compared by predicate and argument order.

    As a frozenset it holds the predicate and the argument names, so code that asks which signs
    an event mentions sees them; equality and hashing use the sequence instead.

    Examples
    --------
    >>> fact = Atom("on", "A", "B")
    >>> fact.predicate, fact.arguments, "A" in fact
    ('on', ('A', 'B'), True)
    >>> fact == frozenset({"on", "A", "B"}), len({fact, Atom("on", "A", "B")})
    (False, 1)
    """

    __slots__ = ("predicate", "arguments", "_hash_value")

    predicate: str
    arguments: tuple[str, ...]
    _hash_value: int  # not _hash: collections.abc.Set has a _hash method

    def __new__(cls, predicate: str, *arguments: str) -> Atom:
        made = super().__new__(cls, (predicate, *arguments))
        made.predicate = predicate
        made.arguments = tuple(arguments)
        made._hash_value = hash((predicate, made.arguments))
        return made

    def __eq__(self, other: object) -> bool:
        return type(other) is Atom and self.predicate == other.predicate and self.arguments == other.arguments

    def __ne__(self, other: object) -> bool:
        return not self.__eq__(other)

    def __hash__(self) -> int:
        return self._hash_value

    def __reduce__(self) -> tuple[type, tuple[str, ...]]:
        return (Atom, (self.predicate, *self.arguments))

    def __repr__(self) -> str:
        return f"Atom({', '.join(repr(n) for n in (self.predicate, *self.arguments))})"

    def names(self) -> tuple[str, ...]:
        """The predicate then the arguments, in order (a sort key that keeps positions)."""
        return (self.predicate, *self.arguments)


def event_key(fact: Event) -> tuple[str, ...]:
    """A deterministic sort key for any event: positions kept for atoms, sorted names else."""
    if type(fact) is Atom:
        return ("(",) + fact.names()
    return tuple(sorted(fact))


def event_data(fact: Event) -> list[str] | dict[str, list[str]]:
    """An event as JSON data: its names sorted; an atom as ``{"atom": [predicate, arguments...]}``.

    Examples
    --------
    >>> event_data(event("place X4", "A1")), event_data(Atom("on", "B", "A"))
    (['A1', 'place X4'], {'atom': ['on', 'B', 'A']})
    """
    if type(fact) is Atom:
        return {"atom": list(fact.names())}
    return sorted(fact)


def situation_data(state: Iterable[Event]) -> list[list[str] | dict[str, list[str]]]:
    """A situation as JSON data (the trace's records, the REPL's): its events in :func:`event_key` order.

    Examples
    --------
    >>> situation_data([event("A1", "place X4"), Atom("on", "A", "B")])
    [{'atom': ['on', 'A', 'B']}, ['A1', 'place X4']]
    """
    return [event_data(fact) for fact in sorted(state, key=event_key)]


def event(*names: str) -> Event:
    """The event made of the given sign names."""
    if not names:
        raise ValueError("an event needs at least one sign name")
    return frozenset(names)


def situation(*events: Iterable[str]) -> Situation:
    """The situation made of the given events (each an iterable of sign names)."""
    return frozenset(event(*names) for names in events)


def quote_name(name: str) -> str:
    """A sign name as written in ``.sign`` text: bare when it is an identifier, else quoted."""
    if _BARE_NAME.match(name):
        return name
    escaped = name.replace("\\", "\\\\").replace('"', '\\"')
    return f'"{escaped}"'


def counted(count: int, word: str, plural: str | None = None) -> str:
    """A count and its noun in the right number: ``1 record``, ``2 records``, ``0 records``.

    Examples
    --------
    >>> counted(1, "record"), counted(3, "match", "matches")
    ('1 record', '3 matches')
    """
    return f"{count} {word if count == 1 else plural or word + 's'}"


def format_call(action: str, bindings: Iterable[tuple[str, str]]) -> str:
    """An action called with its bound signs, in parameter order, names as in ``.sign`` text.

    Examples
    --------
    >>> format_call("move", (("a", "A1"), ("from", "place X4")))
    'move(A1, "place X4")'
    """
    return f"{action}({', '.join(quote_name(sign) for _, sign in bindings)})"


def format_event(fact: Event) -> str:
    """``A1, "place X4"``: the names sorted, so the text is deterministic; ``on(A, B)`` for an atom."""
    if type(fact) is Atom:
        return f"{quote_name(fact.predicate)}({', '.join(quote_name(a) for a in fact.arguments)})"
    return ", ".join(quote_name(name) for name in sorted(fact))


def format_situation(state: Iterable[Event]) -> str:
    """Events separated by ``|`` as in a causal matrix, in a deterministic order."""
    return " | ".join(sorted(format_event(fact) for fact in state))
