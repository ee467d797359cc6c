"""Text for people: signs, features, operators, calls, events, cells and measurements written
out, features read back (the REPL's ``recognize``), and a rich renderable rendered to plain text.

Shared by the trace tree, the plan report, explanations, pictures and the REPL; nothing here
prints.

Examples
--------
>>> format_call("move", {"a": "A1", "to": "place X1"})
'move(A1, "place X1")'
"""

from __future__ import annotations

import io
import re
import sys
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from kb.hierarchy import number_label
from kb.model import (
    CausalMatrix,
    Circle,
    Column,
    Feature,
    Literal,
    Pattern,
    Point,
    Polygon,
    SignLink,
    Variable,
)
from kb.situations import Atom, format_event, quote_name

if TYPE_CHECKING:  # rich is imported when a console is made: the pictures use the formatters alone
    from rich.console import Console


def format_feature(feature: Feature) -> str:
    """A feature as written in ``.sign`` text.

    Examples
    --------
    >>> format_feature(Point(16.5, 7.0))
    'point(16.5, 7)'
    >>> format_feature(SignLink("place X1"))
    '"place X1"'
    """
    if isinstance(feature, SignLink):
        return quote_name(feature.name)
    if isinstance(feature, Variable):
        return f"?{feature.name}"
    if isinstance(feature, Literal):
        value = feature.value
        return f'"{value}"' if isinstance(value, str) else number_label(value)
    if isinstance(feature, Point):
        return f"point({number_label(feature.x)}, {number_label(feature.y)})"
    if isinstance(feature, Circle):
        return f"circle({number_label(feature.x)}, {number_label(feature.y)}, {number_label(feature.radius)})"
    if isinstance(feature, Polygon):
        corners = ", ".join(f"({number_label(x)},{number_label(y)})" for x, y in feature.vertices)
        return f"polygon({corners})"
    return str(feature)


# a number as a person types it: sign, digits, decimals, exponent
NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_POINT = re.compile(rf"point\s*\(\s*({NUMBER})\s*,\s*({NUMBER})\s*\)", re.IGNORECASE)
_PAIR = re.compile(rf"\(\s*({NUMBER})\s*,\s*({NUMBER})\s*\)")
_POLYGON = re.compile(r"polygon\s*\(((?:\s*\([^()]*\)\s*,?)+)\)", re.IGNORECASE)
_QUOTED = re.compile(r'"((?:[^"\\]|\\.)*)"')
_BARE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_NUM_TOKEN = re.compile(NUMBER)


def parse_features(text: str) -> list[Point | Polygon | SignLink | Literal]:
    """Features read from text, the inverse of :func:`format_feature`: ``point(x, y)``,
    ``polygon((x,y), ...)``, sign names (bare or quoted), numbers; separated by spaces or commas.

    Raises
    ------
    ValueError
        Naming the first thing that is not a feature.

    Examples
    --------
    >>> parse_features('point(16.5, 7.5) ot1 "place X6"')
    [Point(x=16.5, y=7.5), SignLink(name='ot1'), SignLink(name='place X6')]
    >>> parse_features(" , ")
    []
    """
    features: list[Point | Polygon | SignLink | Literal] = []
    position = 0
    while position < len(text):
        if text[position] in " \t,":
            position += 1
            continue
        rest = text[position:]
        if match := _POINT.match(rest):
            features.append(Point(float(match.group(1)), float(match.group(2))))
        elif match := _POLYGON.match(rest):
            corners = tuple((float(x), float(y)) for x, y in _PAIR.findall(match.group(1)))
            if len(corners) < 3:
                raise ValueError(f"a polygon needs at least 3 corners: {match.group(0)}")
            features.append(Polygon(corners))
        elif match := _QUOTED.match(rest):
            features.append(SignLink(match.group(1).replace('\\"', '"').replace("\\\\", "\\")))
        elif match := _NUM_TOKEN.match(rest):
            number = match.group(0)
            value = float(number)
            features.append(Literal(int(value) if value.is_integer() and "." not in number else value))
        elif match := _BARE.match(rest):
            if rest[match.end() :].lstrip().startswith("("):
                raise ValueError(f"cannot read the feature at {rest[:30]!r}: use point(x, y) or polygon((x,y), ...)")
            features.append(SignLink(match.group(0)))
        else:
            raise ValueError(f"cannot read a feature at {rest[:30]!r}")
        position += match.end()
    return features


def format_column(column: Column) -> str:
    if isinstance(column, Pattern):
        return f"{quote_name(column.predicate)}({', '.join(format_feature(f) for f in column.arguments)})"
    return ", ".join(format_feature(feature) for feature in column)


def format_matrix(matrix: CausalMatrix) -> str:
    """Columns separated by ``|``; a procedural matrix as ``conditions => effects``.

    Examples
    --------
    >>> m = CausalMatrix(((Variable("a"), Variable("from")),), ((Variable("a"), Variable("to")),), True)
    >>> format_matrix(m)
    '?a, ?from => ?a, ?to'
    """
    conditions = " | ".join(format_column(c) for c in matrix.conditions)
    if not matrix.procedural:
        return conditions
    effects = " | ".join(format_column(c) for c in matrix.effects)
    return f"{conditions} => {effects}".strip()


def binding_pairs(args: Any) -> list[tuple[str, str]]:
    """Bindings as (variable, sign) pairs from a mapping or a sequence of pairs (a bare value is a
    pair without a variable): the ``args`` of a step, a message or a trace record.

    Examples
    --------
    >>> binding_pairs({"a": "A1"}), binding_pairs([["to", "place X1"], "A2"])
    ([('a', 'A1')], [('to', 'place X1'), ('', 'A2')])
    """
    if isinstance(args, Mapping):
        return [(str(k), str(v)) for k, v in args.items()]
    pairs = []
    for item in args or ():
        if isinstance(item, (list, tuple)) and len(item) == 2:
            pairs.append((str(item[0]), str(item[1])))
        else:
            pairs.append(("", str(item)))
    return pairs


def format_call(action: str, args: Any) -> str:
    """``move(A1, "place X4", "place X1")`` from an action and its bindings.

    Examples
    --------
    >>> format_call("move", {"a": "A1", "from": "place X4", "to": "place X1"})
    'move(A1, "place X4", "place X1")'
    """
    return f"{action}({', '.join(quote_name(sign) for _, sign in binding_pairs(args))})"


def _event_of(raw: Any) -> frozenset[str]:
    if isinstance(raw, str):
        return frozenset((raw,))
    return frozenset(str(name) for name in raw)


def format_event_data(raw: Any) -> str:
    """An event given as JSON data (a list of sign names).

    Examples
    --------
    >>> format_event_data(["place X1", "A1"])
    'A1, "place X1"'
    >>> format_event_data({"atom": ["on", "a", "b"]})
    'on(a, b)'
    """
    if isinstance(raw, dict) and "atom" in raw:  # an ordered event keeps its positions
        return format_event(Atom(*(str(name) for name in raw["atom"])))
    return ", ".join(quote_name(name) for name in sorted(_event_of(raw)))


def format_situation_data(raw: Any, limit: int | None = None) -> str:
    """A situation given as JSON data (a list of events), at most ``limit`` events shown.

    Examples
    --------
    >>> format_situation_data([["A1", "place X4"], ["A2", "place X5"]])
    'A1, "place X4" | A2, "place X5"'
    """
    events = sorted(format_event_data(e) for e in raw or ())
    if not events:
        return "∅"
    if limit is not None and len(events) > limit:
        return " | ".join(events[:limit]) + f" | … {len(events) - limit} more"
    return " | ".join(events)


def _is_cell(item: Any) -> bool:
    return (
        isinstance(item, (list, tuple))
        and len(item) == 2
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in item)
    )


def _cell_list(cells: Any) -> list[tuple[int, int]]:
    """Cells from ``[[x, y], ...]``, per-obstacle ``[[[x, y], ...], ...]`` or ``{name: [[x, y], ...]}``."""
    if isinstance(cells, Mapping):
        cells = list(cells.values())
    out: list[tuple[int, int]] = []
    for item in cells or ():
        if _is_cell(item):
            out.append((int(item[0]), int(item[1])))
        elif isinstance(item, (list, tuple)):
            out.extend(_cell_list(item))
    return out


def cells_by_obstacle(blocking: Sequence[Any], cells: Any) -> dict[str, list[tuple[int, int]]]:
    """The cells of each blocking obstacle from an ``operator`` record's data.

    ``cells`` is either a dict by obstacle name or a list aligned with ``blocking`` (one list of
    cells per obstacle); a flat list of cells belongs to the only obstacle, or to none.

    Examples
    --------
    >>> cells_by_obstacle(["obstacle 1", "obstacle 2"], [[[16, 5], [16, 6]], [[30, 16]]])
    {'obstacle 1': [(16, 5), (16, 6)], 'obstacle 2': [(30, 16)]}
    """
    names = [str(b) for b in blocking or ()]
    if isinstance(cells, Mapping):
        return {str(k): _cell_list(v) for k, v in cells.items()}
    items = list(cells or ())
    if items and all(_is_cell(item) for item in items):
        return {names[0]: _cell_list(items)} if len(names) == 1 else {}
    return {name: _cell_list(group) for name, group in zip(names, items)}


def format_cells(cells: Any) -> str:
    """The cells' bounding corners, ``(16,5)–(16,10)``, or one cell ``(3,4)``; empty string if none.

    Examples
    --------
    >>> format_cells([[16, 5], [16, 7], [16, 10]])
    '(16,5)–(16,10)'
    """
    listed = _cell_list(cells)
    if not listed:
        return ""
    low = (min(x for x, _ in listed), min(y for _, y in listed))
    high = (max(x for x, _ in listed), max(y for _, y in listed))
    if low == high:
        return f"({low[0]},{low[1]})"
    return f"({low[0]},{low[1]})–({high[0]},{high[1]})"


# How many decimals a measurement is shown with, for people: the one table of the reports, the
# trace tree, the pictures, the explanations and the shell. Machine output (JSON, the trace's data)
# keeps 6 decimal places instead, so that it can be compared and recomputed (docs/engine.md,
# "Numbers"); numbers of the model (an operator's alpha) print as written (kb.hierarchy.number_label).
DECIMALS: dict[str, int] = {
    "length": 2,  # world units: a hundredth is finer than any grid cell
    "angle": 1,  # degrees, a path's sharpest turn
    "mark": 0,  # the plan table's turn mark (∠30°): whole degrees keep its column narrow
    "duration": 2,  # the makespan of a report or a trace record, seconds
    "clock": 1,  # a time on the plan's clock: a step's start and end, the animation's clock and the
    # makespan a picture's title reads off it (a tenth of a second is what a timeline resolves)
    "activation": 2,  # a sign's activation, in [0, 1]
}


def measure(value: Any, quantity: str) -> str:
    """A measurement as people read it, with the decimals :data:`DECIMALS` gives its quantity; a
    value that is no number (a trace record from elsewhere) is shown as it is.

    Examples
    --------
    >>> measure(97.9361, "length"), measure(29.96, "angle"), measure(1, "activation"), measure(None, "length")
    ('97.94', '30.0', '1.00', 'None')
    """
    try:
        number = float(value)
    except (TypeError, ValueError):
        return str(value)
    return f"{number:.{DECIMALS[quantity]}f}"


PIPE_WIDTH = 10_000  # "no wrapping" for output that is not a terminal (rich needs some width)


def report_console(width: int | None = None, *, file: Any = None) -> Console:
    """The console reports are printed on: ``width`` columns when given, else the terminal's
    width, and no wrapping at all when the output is piped (rich would wrap at 80 columns).

    Examples
    --------
    >>> import io
    >>> report_console(file=io.StringIO()).width
    10000
    """
    from rich.console import Console

    stream = file if file is not None else sys.stdout
    if width is None and not (hasattr(stream, "isatty") and stream.isatty()):
        width = PIPE_WIDTH
    return Console(highlight=False, width=width, file=file)


def render_text(renderable: Any, width: int = 100) -> str:
    """A renderable as plain text (for tests, explanations and non-terminal output).

    Examples
    --------
    >>> from rich.text import Text
    >>> render_text(Text("hello"))
    'hello\\n'
    """
    from rich.console import Console

    console = Console(record=True, width=width, file=io.StringIO(), color_system=None)
    console.print(renderable)
    return console.export_text()


__all__ = [
    "DECIMALS",
    "NUMBER",
    "PIPE_WIDTH",
    "binding_pairs",
    "cells_by_obstacle",
    "format_call",
    "format_cells",
    "format_column",
    "format_event_data",
    "format_feature",
    "format_matrix",
    "format_situation_data",
    "measure",
    "parse_features",
    "render_text",
    "report_console",
]
