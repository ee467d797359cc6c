"""Nodes built straight from the text of tokens: the leaves of the syntax tree (names, variables,
numbers, texts) and, for the fast parser, whole sign declarations of the one-line shape that
large generated files are made of (:class:`SignLines`).

The transformer of :mod:`signlang.parser` builds the same nodes from lark's tokens; the fast
parser (:mod:`signlang.fastparse`) builds them from the text and positions alone, and the
suite checks both against each other (``tests/signlang/test_fast_parser.py``).

Examples
--------
>>> number("30"), number("-2.5e-3"), unquote('"a \\\\"b\\\\""')
(30, -0.0025, 'a "b"')
"""

from __future__ import annotations

import re
from collections.abc import Callable, Collection, Mapping
from typing import Any

from signlang import ast

_ESCAPE = re.compile(r"\\(.)")
_INTEGER = re.compile(r"[+-]?\d+\Z")


def unquote(token: str) -> str:
    """The text of a quoted token (a ``"sign name"`` or a ``'text'``), escapes undone."""
    body = token[1:-1]
    return _ESCAPE.sub(_escaped, body) if "\\" in body else body


def _escaped(match: re.Match[str]) -> str:
    return match.group(1)


def number(token: str) -> int | float:
    """The value of a ``NUMBER`` token: an int when it is written as one, else a float."""
    return int(token) if token.isdecimal() or _INTEGER.match(token) else float(token)


# Positional constructors of the nodes made most often (see ast.maker).
# (one per line, so that each keeps its node type)
NAME = ast.maker(ast.Name)
VAR = ast.maker(ast.Var)
NUM = ast.maker(ast.Num)
TEXT = ast.maker(ast.Text)
ORDERED = ast.maker(ast.Ordered)
NEGATED = ast.maker(ast.Negated)
EQUALITY = ast.maker(ast.Equality)
POINT = ast.maker(ast.PointG)
CIRCLE = ast.maker(ast.CircleG)
POLYGON = ast.maker(ast.PolygonG)
SIGN = ast.maker(ast.SignDecl)
IMAGE = ast.maker(ast.Image)
PARAM = ast.maker(ast.Param)
SIGNIFICANCE = ast.maker(ast.SignificanceDecl)


def string_leaf(value: str, line: int, column: int, end_line: int) -> ast.Name:
    return NAME(unquote(value), line, column, end_line)


def variable_leaf(value: str, line: int, column: int, end_line: int) -> ast.Var:
    return VAR(value[1:], line, column, end_line)


def number_leaf(value: str, line: int, column: int, end_line: int) -> ast.Num:
    return NUM(int(value) if value.isdecimal() else number(value), line, column, end_line)


def text_leaf(value: str, line: int, column: int, end_line: int) -> ast.Text:
    return TEXT(unquote(value), line, column, end_line)


# (rule, terminal) -> the node of that rule of one token, from the token's text and position:
# what the transformer makes of it, without a token. The fast parser calls them directly.
LEAVES: dict[tuple[str, str], Callable[[str, int, int, int], Any]] = {
    ("name", "NAME"): NAME,
    ("name", "STRING"): string_leaf,
    ("variable", "VARIABLE"): variable_leaf,
    ("number", "NUMBER"): number_leaf,
    ("text", "TEXT"): text_leaf,
}


class SignLines:
    """Reads a sign declaration of the common shapes: one line and one image, ``sign NAME [: NAME, ...] { image {
    FEATURE, ... | ... } }``, the features names and geometry, into the node the parser builds.

    A generated world is mostly such lines (places with a point, a circle or a polygon,
    obstacles naming their place and type): read by one regular expression and built at once,
    they cost a fraction of their tokens' turns through the LALR loop. Only what is surely that
    shape is read: blanks and tabs alone between its tokens (no line break, no comment), no
    bare word that is a keyword where a name can stand too (``point`` alone is no name where a
    feature stands), features that are names, quoted names, ``point``, ``circle`` or a
    ``polygon`` with vertices. So is a sign of one significance over several lines, its
    features names and variables (``sign move {``, ``significance (?a: agent, ?p: place) {``,
    ``?a => ?a, ?p``, ``}``, ``}``), blanks and line breaks between its tokens. Anything else is
    left to the parser (:meth:`read` gives None), which reads it token by token.

    ``patterns``: the regular expressions of the terminals ``NAME``, ``STRING``, ``NUMBER``
    and ``VARIABLE``, as the lexer reads them; ``keywords``: the words that are keywords in
    some parser state where a name can stand too (any other word is a name wherever a name
    can stand).

    Examples
    --------
    >>> from signlang.parser import _fast_parser
    >>> lines = _fast_parser().signs
    >>> text = 'sign "place X1" : place { image { point(1, 2) } }'
    >>> node, stop = lines.read(text, 4, len(text), 1, 0, 1)
    >>> node.name.value, node.items[0].columns[0][0], stop == len(text)
    ('place X1', PointG(x=1, y=2), True)
    """

    def __init__(self, patterns: Mapping[str, str], keywords: Collection[str]) -> None:
        blank = r"[ \t]*"
        name, string, num = patterns["NAME"], patterns["STRING"], patterns["NUMBER"]
        either = f"(?:{name}|{string})"
        pair = rf"\({blank}{num}{blank},{blank}{num}{blank}\)"
        vertices = f"{blank}{pair}(?:{blank},{blank}{pair})*{blank}"

        def feature(captured: bool) -> str:
            """A feature; ``captured``: its parts in the groups x, y, cx, cy, cr, vertices, word,
            string (that order: see _feature). The keywords come first: `point(` is a point,
            not the name `point` then `(`."""

            def group(label: str, pattern: str) -> str:
                return f"(?P<{label}>{pattern})" if captured else pattern

            return (
                rf"(?:point\({blank}{group('x', num)}{blank},{blank}{group('y', num)}{blank}\)"
                rf"|circle\({blank}{group('cx', num)}{blank},{blank}{group('cy', num)}{blank},"
                rf"{blank}{group('cr', num)}{blank}\)"
                rf"|polygon\({group('vertices', vertices)}\)|{group('word', name)}|{group('string', string)})"
            )

        self.keywords = frozenset(keywords)
        # The groups, in order: name, its first parent, the other parents, image (the keyword),
        # at (the first feature) and its parts, then the other features.
        self.shape = re.compile(
            rf"{blank}(?P<name>{either})(?:{blank}:{blank}(?P<isa>{either})(?P<more>(?:{blank},{blank}{either})*))?"
            rf"{blank}\{{{blank}(?P<image>image){blank}\{{{blank}(?P<at>{feature(True)})"
            rf"(?P<rest>(?:{blank}[,|]{blank}{feature(False)})*){blank}\}}{blank}\}}"
        )
        # One of the other features, after its separator: groups bar, at, then the parts.
        self.feature = re.compile(rf"{blank}(?:(?P<bar>\|)|,){blank}(?P<at>{feature(True)})")
        self.names = re.compile(rf"{blank},{blank}(?:(?P<word>{name})|(?P<string>{string}))")
        self.pairs = re.compile(rf"\({blank}({num}){blank},{blank}({num}){blank}\)")

        # A sign of one significance, over several lines: `sign NAME [: ...] {`, `significance
        # [(?a: type, ...)] {`, `?a, name | ... => ...`, `}`, `}`; its features variables and names.
        space = r"[ \t\n]*"
        variable = patterns["VARIABLE"]
        param = rf"{variable}(?:{space}:{space}{either})?"
        plain = f"(?:{variable}|{name}|{string})"
        matrix = rf"{plain}(?:{space}[,|]{space}{plain})*"
        # The groups, in order: name, its first parent, the other parents, significance (the
        # keyword), the parameters, the conditions, the arrow, the effects, the two braces.
        self.significance = re.compile(
            rf"{space}(?P<name>{either})(?:{space}:{space}(?P<isa>{either})(?P<more>(?:{space},{space}{either})*))?"
            rf"{space}\{{{space}(?P<significance>significance){space}"
            rf"(?:\((?P<params>{space}(?:{param}(?:{space},{space}{param})*{space})?)\){space})?"
            rf"\{{{space}(?P<conditions>{matrix})?{space}(?P<arrow>=>){space}(?P<effects>{matrix})?"
            rf"{space}(?P<close>\}}){space}(?P<end>\}})"
        )
        self.parents = re.compile(rf"{space},{space}(?:(?P<word>{name})|(?P<string>{string}))")
        self.params = re.compile(
            rf"{space},?{space}(?P<variable>{variable})(?:{space}:{space}(?:(?P<word>{name})|(?P<string>{string})))?"
        )
        self.plain = re.compile(
            rf"(?:{space}(?P<bar>\|)|{space},)?{space}(?:(?P<variable>{variable})|(?P<word>{name})|(?P<string>{string}))"
        )

    def read(
        self, text: str, pos: int, end: int, line: int, line_start: int, column: int
    ) -> tuple[ast.SignDecl, int] | None:
        """The sign declaration whose ``sign`` keyword ends at ``pos`` (at ``line`` and
        ``column``; ``line_start``: where its line starts), and where it ends; None when the
        text from ``pos`` is not of the one-line shape (or the shape ends past ``end``)."""
        found = self.shape.match(text, pos, end)
        if found is None:
            return self._significance(text, pos, end, line, line_start, column)
        name_text, parent, more, _, _, *parts, rest = found.groups()
        name = self._name(name_text, line, found.start(1) - line_start + 1)
        if name is None:
            return None
        isa: tuple[ast.Name, ...] = ()
        if parent is not None:
            first = self._name(parent, line, found.start(2) - line_start + 1)
            if first is None:
                return None
            isa = (first,)
            if more:
                for other in self.names.finditer(text, found.start(3), found.end(3)):
                    word, quoted = other.groups()
                    next_one = self._name(word or quoted, line, other.start(1 if word else 2) - line_start + 1)
                    if next_one is None:
                        return None
                    isa += (next_one,)
        feature = self._feature(parts, line, found.start(5) - line_start + 1)
        if feature is None:
            return None
        if not rest:
            columns: tuple[tuple[ast.Feature, ...], ...] = ((feature,),)
        else:
            done: list[tuple[ast.Feature, ...]] = []
            features = [feature]
            for other in self.feature.finditer(text, found.start(14), found.end(14)):
                bar, _, *parts = other.groups()
                if bar is not None:
                    done.append(tuple(features))
                    features = []
                feature = self._feature(parts, line, other.start(2) - line_start + 1)
                if feature is None:
                    return None
                features.append(feature)
            done.append(tuple(features))
            columns = tuple(done)
        image = IMAGE(columns, line, found.start(4) - line_start + 1, line)
        return SIGN(name, isa, (image,), line, column, line), found.end()

    def _significance(
        self, text: str, pos: int, end: int, line: int, line_start: int, column: int
    ) -> tuple[ast.SignDecl, int] | None:
        """:meth:`read` for a sign of one significance (see __init__), over several lines."""
        found = self.significance.match(text, pos, end)
        if found is None:
            return None
        at = _Lines(text, pos, line, line_start).at
        name_text, parent, more, _, params_text, conditions, _, effects, _, _ = found.groups()
        name = self._name(name_text, *at(found.start(1)))
        if name is None:
            return None
        isa: tuple[ast.Name, ...] = ()
        if parent is not None:
            first = self._name(parent, *at(found.start(2)))
            if first is None:
                return None
            isa = (first,)
            for other in self.parents.finditer(text, found.start(3), found.end(3)) if more else ():
                word, quoted = other.groups()
                next_one = self._name(word or quoted, *at(other.start(1 if word else 2)))
                if next_one is None:
                    return None
                isa += (next_one,)
        keyword_line, keyword_column = at(found.start(4))
        params: list[ast.Param] = []
        for part in self.params.finditer(text, found.start(5), found.end(5)) if params_text else ():
            variable, word, quoted = part.groups()
            variable_line, variable_column = at(part.start(1))
            kind = None
            if word is not None or quoted is not None:
                kind = self._name(word or quoted, *at(part.start(2 if word else 3)))
                if kind is None:
                    return None
            params.append(PARAM(variable[1:], kind, variable_line, variable_column, variable_line))
        before = self._plain(text, found.start(6), found.end(6), at) if conditions is not None else ()
        arrow = at(found.start(7))[0]
        after = self._plain(text, found.start(8), found.end(8), at) if effects is not None else ()
        if before is None or after is None:
            return None
        significance = SIGNIFICANCE(
            tuple(params), before, after, arrow, keyword_line, keyword_column, at(found.start(9))[0]
        )
        return SIGN(name, isa, (significance,), line, column, at(found.start(10))[0]), found.end()

    def _plain(
        self, text: str, start: int, end: int, at: Callable[[int], tuple[int, int]]
    ) -> tuple[tuple[ast.Feature, ...], ...] | None:
        """The columns of a matrix of variables and names in ``text[start:end]``; None for a bare
        keyword."""
        columns: list[tuple[ast.Feature, ...]] = []
        features: list[ast.Feature] = []
        for part in self.plain.finditer(text, start, end):
            bar, variable, word, quoted = part.groups()
            if bar is not None:
                columns.append(tuple(features))
                features = []
            line, column = at(part.start(part.lastindex))  # type: ignore[arg-type]  # the feature's group
            if variable is not None:
                features.append(VAR(variable[1:], line, column, line))
            elif word is not None:
                if word in self.keywords:
                    return None
                features.append(NAME(word, line, column, line))
            else:
                features.append(string_leaf(quoted, line, column, line))
        columns.append(tuple(features))
        return tuple(columns)

    def _name(self, value: str, line: int, column: int) -> ast.Name | None:
        """A sign name's node (None for a bare keyword: the parser decides what it is there)."""
        if value[0] == '"':
            return NAME(unquote(value), line, column, line)  # string_leaf's node
        return None if value in self.keywords else NAME(value, line, column, line)

    def _feature(self, parts: list[str | None], line: int, column: int) -> ast.Feature | None:
        """The node of a feature from its groups (see __init__); None for a bare keyword."""
        x, y, cx, cy, cr, vertices, word, string = parts
        if word is not None:
            return None if word in self.keywords else NAME(word, line, column, line)
        if string is not None:
            return string_leaf(string, line, column, line)
        if x is not None:
            return POINT(_value(x), _value(y), line, column, line)  # type: ignore[arg-type]
        if cx is not None:
            return CIRCLE(_value(cx), _value(cy), _value(cr), line, column, line)  # type: ignore[arg-type]
        pairs = self.pairs.findall(vertices)  # type: ignore[arg-type]
        return POLYGON(tuple([(_value(x), _value(y)) for x, y in pairs]), line, column, line)


class _Lines:
    """The line and column of positions in a text, asked in increasing order: the line breaks
    are counted only for a position past the next one (most positions are on the line of the
    one asked before)."""

    __slots__ = ("line", "next", "start", "text")

    def __init__(self, text: str, pos: int, line: int, line_start: int) -> None:
        self.text, self.line, self.start = text, line, line_start
        self.next = _next_break(text, pos)

    def at(self, pos: int) -> tuple[int, int]:
        if pos > self.next:
            text = self.text
            self.line += text.count("\n", self.next, pos)
            self.start = text.rfind("\n", self.next, pos) + 1
            self.next = _next_break(text, pos)
        return self.line, pos - self.start + 1


def _next_break(text: str, pos: int) -> int:
    """The position of the first line break at or after ``pos`` (the text's length if none)."""
    found = text.find("\n", pos)
    return len(text) if found < 0 else found


def _value(token: str) -> int | float:
    """What the parser makes of a ``NUMBER`` token (:func:`number_leaf`'s value)."""
    return int(token) if token.isdecimal() else number(token)
