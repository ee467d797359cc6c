"""The expected outcome of a ``.sign`` world, read from the header of the file (issue 9).

A world states what a correct planner must produce in its leading comment block, after the title
and the prose::

    # expect: plan                                  or: # expect: no plan exists (exit 2)
    # destroyed: "obstacle 1" by A2, "obstacle 2"   the exact set of obstacles destroyed; none
    # messages: A1 -> A2                            accepted requests, sender -> receiver; none
    # refused: none                                 optional: the refused requests, likewise
    # reason: A1, A2, cycle | cyclic                what the failure reason must contain

``destroyed`` and ``messages`` are required for a plan and not allowed without one; ``reason`` is
required without a plan and not allowed with one. ``by AGENT`` after an obstacle says who must
destroy it. ``messages`` is a multiset: ``A1 -> A2, A1 -> A2`` is two requests. ``refused``, when
given (only with a plan), is checked the same way against the requests that were refused: a world
where asking the wrong member first is a mistake says ``refused: none``.

Every item is one or more alternatives separated by ``|``. In ``destroyed`` and ``messages`` exactly
one alternative of each item happens (``rubble | boulder``: one of the two gaps is opened, not
both; ``A1 -> A3 | A2 -> A3``: one of the two asks); in ``reason`` the failure reason must contain
one alternative of each item (case-insensitive). Names are bare words or double-quoted strings, as
in ``.sign`` text.

Only the leading block of ``#`` lines is read; lines whose key is not one of these five are prose.

Examples
--------
>>> e = parse_header('# w.sign - title\\n# expect: plan\\n# destroyed: "door 1" by A2\\n# messages: A1 -> A2\\n')
>>> e.solvable, e.destroyed, e.messages
(True, ((('door 1', 'A2'),),), ((('A1', 'A2'),),))
>>> e.destroyed_matches({"door 1": "A2"}), e.messages_match([("A1", "A2")])
(True, True)
>>> parse_header('# expect: no plan exists (exit 2)\\n# reason: "door 1", walled in | cannot reach\\n').reason
(('door 1',), ('walled in', 'cannot reach'))
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

KEYS = ("expect", "destroyed", "messages", "refused", "reason")
PLAN = "plan"
NO_PLAN = "no plan exists (exit 2)"

_KEY_LINE = re.compile(r"#\s*(" + "|".join(KEYS) + r")\s*:(.*)$")
_NAME = r'"(?:[^"\\]|\\.)*"|[A-Za-z_][\w-]*'
_DESTROYED = re.compile(rf"\s*({_NAME})(?:\s+by\s+({_NAME}))?\s*$")
_MESSAGE = re.compile(rf"\s*({_NAME})\s*->\s*({_NAME})\s*$")

Group = tuple[tuple[str, str | None], ...]
"""One item of ``destroyed``: its alternatives as (obstacle, destroyer or None)."""


class HeaderError(ValueError):
    """The header of a world is malformed; the message is ``file:line: error: ...``."""


@dataclass(frozen=True)
class Expectation:
    """What a world's header says a correct planner produces.

    Attributes
    ----------
    solvable : bool
        ``expect: plan`` (True) or ``expect: no plan exists (exit 2)`` (False).
    destroyed : tuple of Group
        One entry per item: its alternatives as (obstacle, the agent that must destroy it or None).
    messages : tuple of tuple of (sender, receiver)
        One entry per accepted request: its alternatives.
    refused : tuple of tuple of (sender, receiver), or None
        The same for the refused requests; None when the header does not say.
    reason : tuple of tuple of str
        For a failure: each entry's alternatives; the reason must contain one of each entry's.
    """

    solvable: bool
    destroyed: tuple[Group, ...] = ()
    messages: tuple[tuple[tuple[str, str], ...], ...] = ()
    refused: tuple[tuple[tuple[str, str], ...], ...] | None = None
    reason: tuple[tuple[str, ...], ...] = ()

    @property
    def exit_code(self) -> int:
        """The exit code of ``signworld plan`` for this world: 0 with a plan, 2 without."""
        return 0 if self.solvable else 2

    def destroyed_matches(self, destroyers: Mapping[str, str]) -> bool:
        """Whether the obstacles destroyed, each with the agent that destroyed it, fit the header.

        Examples
        --------
        >>> e = parse_header("# expect: plan\\n# destroyed: gate by A3, rubble | boulder\\n# messages: none\\n")
        >>> e.destroyed_matches({"gate": "A3", "boulder": "A3"}), e.destroyed_matches({"gate": "A1", "rubble": "A1"})
        (True, False)
        >>> e.destroyed_matches({"gate": "A3", "rubble": "A1", "boulder": "A3"})
        False
        """
        for choice in itertools.product(*self.destroyed):
            if {name for name, _ in choice} == set(destroyers) and all(
                agent is None or destroyers[name] == agent for name, agent in choice
            ):
                return True
        return False

    def messages_match(self, messages: Iterable[tuple[str, str]]) -> bool:
        """Whether the accepted requests (sender, receiver), as a multiset, fit the header.

        Examples
        --------
        >>> e = parse_header("# expect: plan\\n# destroyed: none\\n# messages: A1 -> A3 | A2 -> A3\\n")
        >>> e.messages_match([("A2", "A3")]), e.messages_match([("A1", "A3"), ("A2", "A3")])
        (True, False)
        """
        return _multiset_matches(self.messages, messages)

    def refused_match(self, messages: Iterable[tuple[str, str]]) -> bool:
        """Whether the refused requests fit the header (always True when it does not say).

        Examples
        --------
        >>> e = parse_header("# expect: plan\\n# destroyed: none\\n# messages: none\\n# refused: none\\n")
        >>> e.refused_match([]), e.refused_match([("A1", "A2")])
        (True, False)
        """
        return self.refused is None or _multiset_matches(self.refused, messages)


def _multiset_matches(expected: tuple[tuple[tuple[str, str], ...], ...], actual: Iterable[tuple[str, str]]) -> bool:
    ordered = sorted(actual)
    return any(sorted(choice) == ordered for choice in itertools.product(*expected))


def _unquote(name: str) -> str:
    if name.startswith('"'):
        return re.sub(r"\\(.)", r"\1", name[1:-1])
    return name


def _split(text: str, separator: str) -> list[str]:
    """``text`` cut at every ``separator`` outside double quotes (``\\"`` escapes a quote)."""
    parts, current, quoted, escaped = [], [], False, False
    for char in text:
        if char == separator and not quoted:
            parts.append("".join(current).strip())
            current = []
            continue
        current.append(char)
        if escaped:
            escaped = False
        elif char == "\\" and quoted:
            escaped = True
        elif char == '"':
            quoted = not quoted
    parts.append("".join(current).strip())
    return parts


def _items(value: str) -> list[list[str]]:
    """The comma-separated items of a value, each split into its ``|`` alternatives.

    Examples
    --------
    >>> _items('"a, b" | c, d')
    [['"a, b"', 'c'], ['d']]
    """
    if value == "none":
        return []
    return [_split(item, "|") for item in _split(value, ",")]


def parse_header(text: str, source: str = "<header>") -> Expectation:
    """Read the expectation from the leading comment block of ``.sign`` text.

    Parameters
    ----------
    text : str
        The whole file (only its leading ``#`` lines are read).
    source : str
        The file name used in error messages.

    Raises
    ------
    HeaderError
        A missing or repeated key, a key that does not fit the expected outcome, or an item that
        does not parse.

    Examples
    --------
    >>> parse_header("# expect: plan\\n# destroyed: none\\n# messages: none\\n").messages
    ()
    >>> parse_header("# expect: maybe\\n", "w.sign")
    Traceback (most recent call last):
    ...
    expectations.HeaderError: w.sign:1: error: expect: 'maybe' is neither 'plan' nor 'no plan exists (exit 2)'
    """
    found: dict[str, tuple[int, str]] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.startswith("#"):
            break
        match = _KEY_LINE.match(line)
        if match is None:
            continue
        key, value = match.group(1), match.group(2).strip()
        if key in found:
            raise HeaderError(f"{source}:{number}: error: {key}: given twice (first on line {found[key][0]})")
        found[key] = (number, value)

    def fail(key: str, message: str) -> HeaderError:
        return HeaderError(f"{source}:{found[key][0] if key in found else 1}: error: {key}: {message}")

    if "expect" not in found:
        raise fail("expect", "missing (the header needs '# expect: plan' or '# expect: no plan exists (exit 2)')")
    outcome = found["expect"][1]
    if outcome not in (PLAN, NO_PLAN):
        raise fail("expect", f"{outcome!r} is neither {PLAN!r} nor {NO_PLAN!r}")
    solvable = outcome == PLAN
    needed, forbidden = (
        (("destroyed", "messages"), ("reason",)) if solvable else (("reason",), ("destroyed", "messages", "refused"))
    )
    for key in needed:
        if key not in found:
            raise fail(key, f"missing (required when the header expects {outcome!r})")
    for key in forbidden:
        if key in found:
            raise fail(key, f"not allowed when the header expects {outcome!r}")
    if not solvable:
        reason = _items(found["reason"][1])
        if not reason or not all(all(item) for item in reason):
            raise fail("reason", "needs at least one non-empty text the failure reason must contain")
        return Expectation(False, reason=tuple(tuple(_unquote(a) for a in item) for item in reason))

    def parse(key: str, pattern: re.Pattern[str], expected: str) -> list[list[tuple[str, str | None]]]:
        items = []
        for item in _items(found[key][1]):
            alternatives = []
            for alternative in item:
                match = pattern.fullmatch(alternative)
                if match is None:
                    raise fail(key, f"cannot read {alternative!r} (expected {expected})")
                first, second = match.group(1, 2)
                alternatives.append((_unquote(first), None if second is None else _unquote(second)))
            items.append(alternatives)
        return items

    destroyed = parse("destroyed", _DESTROYED, "a name, optionally 'by AGENT'")
    names = [name for item in destroyed for name, _ in item]
    twice = sorted({name for name in names if names.count(name) > 1})
    if twice:
        raise fail("destroyed", f"{twice[0]!r} listed twice")
    requests = {
        key: tuple(
            tuple((sender, receiver) for sender, receiver in item if receiver is not None)
            for item in parse(key, _MESSAGE, "'SENDER -> RECEIVER'")
        )
        for key in ("messages", "refused")
        if key in found
    }
    return Expectation(True, tuple(tuple(item) for item in destroyed), requests["messages"], requests.get("refused"))


def read_expectation(path: Path) -> Expectation:
    """The expectation in the header of the ``.sign`` file at ``path``."""
    return parse_header(path.read_text(encoding="utf-8"), str(path))


__all__ = ["Expectation", "Group", "HeaderError", "NO_PLAN", "PLAN", "parse_header", "read_expectation"]
