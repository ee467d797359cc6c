"""Events and situations: the state representation of the PMA planner.

An *event* is one column of a situation: a set of ground sign names that together state one fact
(``{"A1", "place X4"}``: A1 is at X4; ``{"obstacle 1", "empty"}``: obstacle 1 is gone). A
*situation* is a set of events. Both are frozensets, so situations hash and compare by content.

Examples
--------
>>> start = situation(("A1", "place X4"), ("A2", "place X5"))
>>> event("A1", "place X4") in start
True
>>> format_situation(start)
'A1, "place X4" | A2, "place X5"'
"""

from __future__ import annotations

import re
from collections.abc import Iterable

Event = frozenset[str]
Situation = frozenset[Event]

_BARE_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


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


def format_event(fact: Event) -> str:
    """``A1, "place X4"``: the names sorted, so the text is deterministic."""
    return ", ".join(quote_name(name) for name in sorted(fact))


def format_situation(state: Iterable[Event]) -> str:
    """Events separated by ``|`` as in a causal matrix, in a deterministic order."""
    return " | ".join(sorted(format_event(fact) for fact in state))
