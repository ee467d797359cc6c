"""Syntax of ``.sign`` files: the LALR parser (``grammar.lark``) and its Transformer into the AST.

The Lark parser is built once per process, on first use, with the transformer inlined into the
LALR callbacks (no parse tree is built). Syntax errors are reported with the expected tokens in
words; after the first error the file is re-parsed statement by statement (a statement starts
with a top-level keyword at the start of a line) so that every broken statement is reported.

Two parsers give the same trees, positions and diagnostics: the fast one
(:mod:`signlang.fastparse`, lark's tables run by a fused scanner + LALR loop; the default) and
stock lark (its contextual lexer and LALR parser, public API only). ``parse(..., fast=False)``
or the environment variable ``SIGNWORLD_PARSER=lark`` selects stock lark (``fast``, the
default, selects the fast one), e.g. to rule the fast path out when a newer lark misbehaves.

Why one module of this size: the transformer has one callback per rule of
``signlang/grammar.lark``, kept beside the layout pass and the translation of lark's errors,
which read the same positions.

Examples
--------
>>> module = parse('sign place\\nsign "place X1" : place { image { circle(52, 20, 3) } }')
>>> [s.name.value for s in module.statements]
['place', 'place X1']
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterator
from functools import lru_cache
from pathlib import Path
from typing import Any, cast

from lark import Lark, TextSlice, Token, Transformer
from lark.exceptions import (
    UnexpectedCharacters,
    UnexpectedEOF,
    UnexpectedInput,
    UnexpectedToken,
)

from kb.gcpause import collector_paused
from signlang import ast
from signlang.cache import cached_lark
from signlang.diagnostics import Diagnostic, SignError
from signlang.fastparse import FastParser, SignLexer
from signlang.leaves import (
    CIRCLE,
    EQUALITY,
    IMAGE,
    LEAVES,
    NEGATED,
    ORDERED,
    PARAM,
    POINT,
    POLYGON,
    SIGN,
    SIGNIFICANCE,
    SignLines,
    number_leaf,
    text_leaf,
    unquote,
    variable_leaf,
)

GRAMMAR_PATH = Path(__file__).with_name("grammar.lark")
MAX_SYNTAX_ERRORS = 50  # per file: past that, more messages rarely help
PARSER_VARIABLE = "SIGNWORLD_PARSER"  # "fast" (the default) or "lark"

# Strings are matched so that a '#' inside quotes does not start a comment.
_COMMENT_OR_STRING = re.compile(r"\"(?:[^\"\\\n]|\\.)*\"|'(?:[^'\\\n]|\\.)*'|#[^\n]*")
_STATEMENT_START = re.compile(r"^(?:include|workspace|sign|agent|goal|fact)\b", re.MULTILINE)

# Terminals with a pattern, in the words a user understands.
_WORDS = {
    "NAME": "a sign name",
    "STRING": "a sign name",
    "VARIABLE": "a variable (?name)",
    "NUMBER": "a number",
    "TEXT": "a text literal",
    "$END": "end of file",
}


def _pos(token: Token, end: Token | None = None) -> dict[str, int]:
    return {
        "line": token.line or 0,
        "column": token.column or 0,
        "end_line": (end.line if end is not None else token.line) or 0,
    }


def _node_pos(node: ast.Node) -> dict[str, int]:
    return {"line": node.line, "column": node.column, "end_line": node.end_line}


def _value(value: Any) -> ast.Value:
    """A ``value`` of a setting or an argument: numbers arrive as :class:`ast.Num` nodes."""
    return value.value if isinstance(value, ast.Num) else value


class _Isa(tuple[Any, ...]):
    """Marker for the ``: a, b`` part, to tell it apart from the body among optional children."""

    __slots__ = ()


class _Where(tuple[Any, ...]):
    """Marker for a ``where`` clause."""

    __slots__ = ()


class _Body(tuple[Any, ...]):
    """A sign body: its items, then its closing brace (the last element)."""

    __slots__ = ()


class _Proc(tuple[Any, ...]):
    """``(conditions, effects)`` of a matrix; ``arrow`` is the line of its ``=>``."""

    arrow: int


class ToAst(Transformer[Any, Any]):
    """LALR callbacks: each grammar rule's children (a list, anonymous tokens filtered) to its node.

    The methods take the children list as it is (no ``v_args`` wrappers): the callbacks run
    once per reduction, so every call layer saved counts.
    """

    # ---- features (the fast parser calls the leaf builders below directly, without a token)
    def name(self, c: list[Any]) -> ast.Name:
        token = c[0]
        leaf: ast.Name = LEAVES["name", token.type](str(token), token.line, token.column, token.line)
        return leaf

    def variable(self, c: list[Any]) -> ast.Var:
        token = c[0]
        return variable_leaf(str(token), token.line, token.column, token.line)

    def number(self, c: list[Any]) -> ast.Num:
        token = c[0]
        return number_leaf(str(token), token.line, token.column, token.line)

    def text(self, c: list[Any]) -> ast.Text:
        token = c[0]
        return text_leaf(str(token), token.line, token.column, token.line)

    def point(self, c: list[Any]) -> ast.PointG:
        kw, x, y = c
        return POINT(x.value, y.value, kw.line, kw.column, kw.line)

    def circle(self, c: list[Any]) -> ast.CircleG:
        kw, x, y, r = c
        return CIRCLE(x.value, y.value, r.value, kw.line, kw.column, kw.line)

    def polygon(self, c: list[Any]) -> ast.PolygonG:
        kw = c[0]
        vertices = tuple([p for p in c[1:] if p is not None])
        return POLYGON(vertices, kw.line, kw.column, kw.line)

    def pair(self, c: list[Any]) -> tuple[int | float, int | float]:
        return (c[0].value, c[1].value)

    # Rules whose node is just their children, as a tuple: the type itself is the callback.
    plain = matrix = start = staticmethod(tuple)

    def ordered(self, c: list[Any]) -> ast.Ordered:
        name = c[0]
        arguments = tuple([f for f in c[1:] if f is not None])
        return ORDERED(name, arguments, name.line, name.column, name.line)

    def negated(self, c: list[Any]) -> ast.Negated:
        kw, column = c
        return NEGATED(column, kw.line, kw.column, kw.line)

    def equal(self, c: list[Any]) -> ast.Equality:
        left, right = c
        return EQUALITY(left, right, False, left.line, left.column, left.line)

    def unequal(self, c: list[Any]) -> ast.Equality:
        left, right = c
        return EQUALITY(left, right, True, left.line, left.column, left.line)

    def proc(self, c: list[Any]) -> tuple[ast.Columns, ast.Columns]:
        proc = _Proc((c[0] or (), c[2] or ()))
        proc.arrow = c[1].line or 0
        return proc

    # ---- signs
    isa = staticmethod(_Isa)
    sign_body = staticmethod(_Body)  # the items, then the closing brace

    def image(self, c: list[Any]) -> ast.Image:
        kw, columns, end = c
        return IMAGE(columns, kw.line or 0, kw.column or 0, end.line or 0)

    def params(self, c: list[Any]) -> tuple[ast.Param, ...]:
        return tuple(p for p in c if p is not None)

    def param(self, c: list[Any]) -> ast.Param:
        var, type_ = c
        return PARAM(var[1:], type_, var.line, var.column, var.line)

    def significance(self, c: list[Any]) -> ast.SignificanceDecl:
        params = c[1] if len(c) == 4 else ()
        conditions, effects = c[-2]
        arrow = getattr(c[-2], "arrow", 0)
        kw, end = c[0], c[-1]
        return SIGNIFICANCE(params, conditions, effects, arrow, kw.line or 0, kw.column or 0, end.line or 0)

    def sign_def(self, c: list[Any]) -> ast.SignDecl:
        kw, name = c[0], c[1]
        isa: tuple[ast.Name, ...] = ()
        items: tuple[ast.SignItem, ...] = ()
        end = None
        for part in c[2:]:
            if isinstance(part, _Isa):
                isa = tuple(part)
            else:
                items, end = part[:-1], part[-1]
        line = kw.line or 0
        return SIGN(name, isa, items, line, kw.column or 0, (end.line if end is not None else line) or 0)

    # ---- workspace
    def workspace(self, c: list[Any]) -> ast.Workspace:
        return ast.Workspace(tuple(c[1:-1]), **_pos(c[0], c[-1]))

    def bounds(self, c: list[Any]) -> ast.Bounds:
        kw, low, high = c
        return ast.Bounds(low, high, **_pos(kw))

    def resolution(self, c: list[Any]) -> ast.Resolution:
        kw, value = c
        return ast.Resolution(value.value, **_pos(kw))

    def agent_radius(self, c: list[Any]) -> ast.AgentRadius:
        kw, value = c
        return ast.AgentRadius(value.value, **_pos(kw))

    def wall(self, c: list[Any]) -> ast.Wall:
        kw, polygon = c
        return ast.Wall(polygon, **_pos(kw))

    def role(self, c: list[Any]) -> ast.Role:
        kw, name = c
        return ast.Role(str(kw), name, **_pos(kw))

    # ---- agents
    def agent_def(self, c: list[Any]) -> ast.AgentDecl:
        kw, name = c[0], c[1]
        items = c[2:-1]
        isa: tuple[ast.Name, ...] = ()
        if items and isinstance(items[0], _Isa):
            isa = tuple(items.pop(0))
        return ast.AgentDecl(name, isa, tuple(items), **_pos(kw, c[-1]))

    def at(self, c: list[Any]) -> ast.At:
        kw, place = c
        return ast.At(place, **_pos(kw))

    def setting(self, c: list[Any]) -> ast.Setting:
        kw, name, value = c
        return ast.Setting(str(name), _value(value), **_pos(kw))

    def can(self, c: list[Any]) -> ast.Can:
        where = c[2] if len(c) > 2 else ()
        return ast.Can(c[1], tuple(where), **_pos(c[0]))

    def where(self, c: list[Any]) -> _Where:
        return _Where(c[1:])

    def constraint(self, c: list[Any]) -> ast.Constraint:
        var, type_ = c
        return ast.Constraint(var[1:], type_, **_pos(var))

    def meaning(self, c: list[Any]) -> ast.MeaningDecl:
        params: tuple[ast.Param, ...] = ()
        constraints: tuple[ast.Constraint, ...] = ()
        items = []
        for part in c[2:-1]:
            if isinstance(part, _Where):
                constraints = tuple(part)
            elif isinstance(part, tuple):
                params = part
            else:
                items.append(part)
        return ast.MeaningDecl(c[1], params, constraints, tuple(items), **_pos(c[0], c[-1]))

    def path_op(self, c: list[Any]) -> ast.PathOp:
        args = c[2] if len(c) > 2 else ()
        return ast.PathOp(str(c[1]), args, **_pos(c[0]))

    def skill_op(self, c: list[Any]) -> ast.SkillOp:
        args = c[2] if len(c) > 2 else ()
        return ast.SkillOp(c[1], args, **_pos(c[0]))

    def message_op(self, c: list[Any]) -> ast.MessageOp:
        args = c[1] if len(c) > 1 else ()
        return ast.MessageOp(args, **_pos(c[0]))

    def do_step(self, c: list[Any]) -> ast.DoStep:
        arguments = tuple(a for a in c[2:] if a is not None)
        return ast.DoStep(c[1], arguments, **_pos(c[0]))

    def matrix_override(self, c: list[Any]) -> ast.MatrixOverride:
        kw, proc, end = c
        return ast.MatrixOverride(proc[0], proc[1], **_pos(kw, end))

    def args(self, c: list[Any]) -> tuple[ast.Arg, ...]:
        return tuple(a for a in c if a is not None)

    def arg(self, c: list[Any]) -> ast.Arg:
        name, value = c
        return ast.Arg(str(name), _value(value), **_pos(name))

    def string(self, c: list[Any]) -> str:
        token = c[0]
        return unquote(token) if token.type == "STRING" else str(token)

    def true(self, c: list[Any]) -> bool:
        return True

    def false(self, c: list[Any]) -> bool:
        return False

    def tuple(self, c: list[Any]) -> tuple[int | float, ...]:
        return tuple(n.value for n in c if n is not None)

    # ---- task, files
    def goal(self, c: list[Any]) -> ast.Goal:
        kw, columns, end = c
        return ast.Goal(columns, **_pos(kw, end))

    def fact(self, c: list[Any]) -> ast.Fact:
        kw, columns, end = c
        return ast.Fact(columns, **_pos(kw, end))

    def include(self, c: list[Any]) -> ast.Include:
        kw, path = c
        return ast.Include(unquote(path), **_pos(kw))


class _LikeSignLexer:
    """Post-lexer of the stock-lark parser: the terminals that are not keywords are lexed in every
    parser state, so that lark's contextual lexer reads what :class:`SignLexer` reads.

    Lark's contextual lexer only tries the terminals the current state accepts. Where a keyword
    is accepted and a name is not, it would read ``signb`` as the keyword ``sign`` then the
    name ``b``; where ``=`` is accepted and ``=>`` is not, it would read ``=>`` as ``=`` then
    fail at ``>``. With every non-keyword terminal always tried, the longest token is read (a
    word is read whole: ``signb`` is a name, a syntax error there), and a word is a keyword only
    where the state accepts that keyword. Tokens pass through unchanged.
    """

    def __init__(self, always_accept: tuple[str, ...]) -> None:
        self.always_accept = always_accept

    def process(self, stream: Iterator[Token]) -> Iterator[Token]:
        return stream


_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def _non_keywords(grammar: str) -> tuple[str, ...]:
    """The names of the grammar's terminals that are not keywords (every pattern, and the
    literals that are not words: ``{``, ``=>``, ...), from a basic-lexer parser of it."""
    basic = cached_lark(grammar, "basic\0" + grammar, parser="lalr", lexer="basic")
    return tuple(
        sorted(t.name for t in basic.terminals if not (t.pattern.type == "str" and _WORD.match(t.pattern.value)))
    )


@lru_cache(maxsize=2)
def _lark(fast: bool) -> Lark:
    """The lark parser: with :class:`SignLexer` for the fast path (whose tables it runs, and which
    gives its exact syntax errors), else lark's own contextual lexer.

    Built once per process. strict: terminal collisions are grammar errors. No
    propagate_positions: every AST node takes its position from its first token, which is
    cheaper than lark's meta (it halves throughput).
    """
    grammar = GRAMMAR_PATH.read_text(encoding="utf-8")
    options: dict[str, Any] = dict(
        parser="lalr",
        transformer=ToAst(visit_tokens=False),
        maybe_placeholders=True,
        strict=True,
    )
    if fast:
        return cached_lark(grammar, grammar, lexer=SignLexer, **options)
    postlex = _LikeSignLexer(_non_keywords(grammar))
    return cached_lark(grammar, "contextual\0" + grammar, lexer="contextual", postlex=postlex, **options)


@lru_cache(maxsize=1)
def _fast_parser() -> FastParser:
    return FastParser(_lark(True), LEAVES, ToAst, SignLines)


def _use_fast(fast: bool | None) -> bool:
    """``fast`` as given, else from ``$SIGNWORLD_PARSER`` (``fast`` when unset or empty)."""
    if fast is not None:
        return fast
    chosen = os.environ.get(PARSER_VARIABLE, "").strip().lower() or "fast"
    if chosen not in ("fast", "lark"):
        # Bad input like a bad file: one diagnostic, exit 1 from the commands, no traceback.
        raise SignError([Diagnostic(f"${PARSER_VARIABLE}", 0, 0, f"must be 'fast' or 'lark', not {chosen!r}")])
    return chosen == "fast"


@lru_cache(maxsize=1)
def _terminal_words() -> dict[str, str]:
    words = dict(_WORDS)
    for terminal in _lark(True).terminals:
        if terminal.name not in words and terminal.pattern.type == "str":
            words[terminal.name] = f"'{terminal.pattern.value}'"
    return words


def _describe_expected(names: set[str] | frozenset[str]) -> str:
    words = _terminal_words()
    # Words first ("a sign name"), then the literal tokens, "end of file" last.
    described = sorted(
        {words.get(n, n) for n in names},
        key=lambda w: (w == "end of file", w.startswith("'"), w),
    )
    if not described:
        return "nothing"
    if len(described) == 1:
        return described[0]
    return ", ".join(described[:-1]) + " or " + described[-1]


def _acceptable(error: UnexpectedToken) -> set[str]:
    """The terminals the parser would really accept here.

    LALR lookahead sets are merged across contexts (a sign inside an agent block and at the top
    level share states), so ``error.expected`` can list tokens that would fail one step later;
    the interactive parser tries each of them.
    """
    parser = getattr(error, "interactive_parser", None)
    if parser is None:
        return set(error.expected)
    try:
        accepted = parser.accepts()
    except Exception:  # the parser state is unusable: fall back to lark's own list
        return set(error.expected)
    return set(accepted) or set(error.expected)


def _state_terminals(error: UnexpectedCharacters) -> set[str]:
    """The terminals of the parser state where the scan stopped (both parsers say the same;
    lark's contextual lexer would name the terminals of its own, narrower, pattern set)."""
    parser = getattr(error, "interactive_parser", None)
    if parser is None:
        return set(error.allowed)
    return {terminal for terminal in parser.choices() if terminal.isupper()}


def _describe_token(token: Token) -> str:
    if token.type == "$END":
        return "end of file"
    if token.type in ("NAME",):
        return f"name '{token}'"
    if token.type == "STRING":
        return f"name {token}"
    if token.type == "NUMBER":
        return f"number {token}"
    if token.type == "VARIABLE":
        return f"variable {token}"
    return f"'{token}'"


def _syntax_diagnostic(error: UnexpectedInput, filename: str, text: str) -> Diagnostic:
    if isinstance(error, UnexpectedCharacters):
        position = error.pos_in_stream or 0
        char = text[position] if position < len(text) else ""
        if char in "\"'":
            message = "unterminated string (strings end on the same line)"
        else:
            message = f"unexpected character {char!r}: expected {_describe_expected(_state_terminals(error))}"
        return Diagnostic(filename, error.line, error.column, message)
    if isinstance(error, UnexpectedToken):
        token = error.token
        expected = _describe_expected(_acceptable(error))
        if token.type == "$END":
            line, column = _end_position(text)
        else:
            line, column = token.line, token.column
        return Diagnostic(filename, line, column, f"expected {expected}, found {_describe_token(token)}")
    if isinstance(error, UnexpectedEOF):
        line, column = _end_position(text)
        return Diagnostic(
            filename, line, column, f"expected {_describe_expected(set(error.expected))}, found end of file"
        )
    line = getattr(error, "line", 1) or 1
    column = getattr(error, "column", 1) or 1
    return Diagnostic(filename, line, column, str(error))


def _end_position(text: str) -> tuple[int, int]:
    stripped = text.rstrip()
    line = stripped.count("\n") + 1
    column = len(stripped) - (stripped.rfind("\n") + 1) + 1
    return line, column


def _comments(text: str) -> tuple[ast.Comment, ...]:
    """The ``#`` comments of ``text``, found from the lines that hold a ``#`` only.

    Strings never span a line, so whether a ``#`` is inside one is decided by scanning its own
    line from the start; the other lines (most of a large file) are not scanned at all.
    """
    found = []
    line, counted = 1, 0
    hash_at = text.find("#")
    while hash_at >= 0:
        line_start = text.rfind("\n", 0, hash_at) + 1
        line_end = text.find("\n", hash_at)
        if line_end < 0:
            line_end = len(text)
        for match in _COMMENT_OR_STRING.finditer(text, line_start, line_end):
            if match.group().startswith("#"):
                start = match.start()
                line += text.count("\n", counted, start)
                counted = start
                trailing = bool(text[line_start:start].strip())
                found.append(ast.Comment(line, start - line_start + 1, match.group().rstrip(), trailing))
                break  # the comment runs to the end of the line
        hash_at = text.find("#", line_end)
    return tuple(found)


# A line break followed by a line of nothing but white space (``\s`` is ``str.isspace``).
_BLANK_LINE_AFTER = re.compile(r"\n[^\S\n]*(?=\n|\Z)")


def _blank_lines(text: str) -> frozenset[int]:
    """Numbers of the lines with nothing but white space: the pretty-printer keeps paragraphs.

    Found by a search for line breaks that start a blank line, not by splitting the text into
    lines (a large file would be copied line by line).
    """
    first_end = text.find("\n")
    numbers = [1] if not text[: first_end if first_end >= 0 else len(text)].strip() else []
    newlines, counted = 0, 0
    for match in _BLANK_LINE_AFTER.finditer(text):
        start = match.start()
        newlines += text.count("\n", counted, start)
        counted = start
        numbers.append(newlines + 2)  # the line after the break at `start`
    return frozenset(numbers)


def _parse_statements(
    text: str, fast: bool, start: int = 0, end: int | None = None, line: int = 1
) -> tuple[ast.Statement, ...]:
    """The statements of ``text[start:end]`` (``line``: the line number at ``start``)."""
    if fast:
        fast_statements: tuple[ast.Statement, ...] | None = _fast_parser().parse(text, start, end, line)
        if fast_statements is not None:
            return fast_statements
    # Raises the syntax error with lark's context (expected tokens, interactive parser).
    whole = start == 0 and end is None
    # the transformer runs during the parse: the result is the start rule's tuple, not a tree
    statements = _lark(fast).parse(text if whole else TextSlice(text, start, len(text) if end is None else end))
    return cast(tuple[ast.Statement, ...], statements)


def _recover(text: str, filename: str, fast: bool) -> tuple[list[ast.Statement], list[Diagnostic]]:
    """Parse top-level statements one by one: every broken statement gives one diagnostic."""
    starts = [m.start() for m in _STATEMENT_START.finditer(text)]
    if not starts or starts[0] != 0:
        starts.insert(0, 0)
    statements: list[ast.Statement] = []
    diagnostics: list[Diagnostic] = []
    line, counted = 1, 0
    for index, start in enumerate(starts):
        end = starts[index + 1] if index + 1 < len(starts) else len(text)
        line += text.count("\n", counted, start)
        counted = start
        try:
            statements.extend(_parse_statements(text, fast, start, end, line))
        except UnexpectedInput as error:
            if len(diagnostics) >= MAX_SYNTAX_ERRORS:
                diagnostics.append(
                    Diagnostic(filename, line, 1, f"too many syntax errors; stopped after {MAX_SYNTAX_ERRORS}")
                )
                break
            diagnostic = _syntax_diagnostic(error, filename, text)
            if isinstance(error, UnexpectedToken) and error.token.type == "$END" and end < len(text):
                # The statement ran into the next one: say so where the next one starts.
                line = text.count("\n", 0, end) + 1
                word = _STATEMENT_START.match(text, end)
                found = f"'{word.group()}'" if word else "a new statement"
                diagnostic = Diagnostic(
                    filename,
                    line,
                    1,
                    f"expected {_describe_expected(_acceptable(error))}, found {found}",
                )
            diagnostics.append(diagnostic)
    return statements, diagnostics


CHUNK_CHARS = 1 << 16  # about how much text statement_chunks parses at a time


def _parse_slice(text: str, fast: bool, start: int, end: int, line: int) -> tuple[ast.Statement, ...] | None:
    """The statements of ``text[start:end]``, or None when that slice is not a sequence of whole
    statements (a syntax error, or a slice that ends inside a statement)."""
    if fast:
        statements: tuple[ast.Statement, ...] | None = _fast_parser().parse(text, start, end, line)
        return statements
    try:
        return _parse_statements(text, False, start, end, line)
    except UnexpectedInput:
        return None


def statement_chunks(
    text: str, filename: str = "<string>", *, fast: bool | None = None, size: int = CHUNK_CHARS, line: int = 1
) -> Iterator[tuple[int, int, tuple[ast.Statement, ...]]]:
    """The statements of ``text`` as :func:`parse` reads them, a slice of about ``size``
    characters at a time: ``(start, end, statements)`` for consecutive slices ``text[start:end]``
    that cover the text, so that a caller can use each slice's statements and let them go
    before the next slice is parsed (a whole syntax tree is about 13 times the text).

    A slice ends where a line starts with a statement keyword (``sign``, ``agent``, ...). Such
    a line may also be inside a block (``agent A1 {`` then ``sign x`` at column 1): the slice then
    does not parse and is grown up to the next such line, and so on, so every slice that parses
    ends between two statements, and the slices' statements are the file's. A syntax error
    raises the :class:`SignError` of :func:`parse` (every broken statement of the file), after
    the slices before it were given; so does a file without statements. ``line`` is the line
    number of the text's first line (the rest of a file, its first statement on that line): the
    nodes' lines count from it, those of a syntax error from 1.

    Examples
    --------
    >>> text = "sign a\\nsign b : a\\nsign c\\n"
    >>> [(start, end, [s.name.value for s in found]) for start, end, found in statement_chunks(text, size=8)]
    [(0, 18, ['a', 'b']), (18, 25, ['c'])]
    """
    fast = _use_fast(fast)
    start, length, any_statement = 0, len(text), False
    while start < length:
        grow = size
        while True:
            boundary = _STATEMENT_START.search(text, start + grow) if start + grow < length else None
            end = boundary.start() if boundary is not None else length
            with collector_paused():
                statements = _parse_slice(text, fast, start, end, line)
            if statements is not None:
                break
            if end == length:
                parse(text, filename, layout=False, fast=fast)  # raises the file's syntax errors
                raise AssertionError("a slice of the text fails to parse, the whole text parses")
            grow *= 2
        any_statement = any_statement or bool(statements)
        yield start, end, statements
        line += text.count("\n", start, end)
        start = end
    if not any_statement:
        parse(text, filename, layout=False, fast=fast)  # raises: an empty file


def parse(text: str, filename: str = "<string>", *, layout: bool = True, fast: bool | None = None) -> ast.Module:
    """Parse ``.sign`` text into a :class:`signlang.ast.Module` (syntax only, no name checks).

    ``layout``: also collect the comments and blank lines (``Module.comments``,
    ``Module.blank_lines``) that the pretty-printer keeps; the loader does without.
    ``fast``: the fast parser (True) or stock lark (False), same results; None (the default)
    reads ``$SIGNWORLD_PARSER`` (``fast`` or ``lark``; unset: ``fast``).

    Raises
    ------
    SignError
        With one diagnostic per broken statement, or for a file without statements (or for
        ``$SIGNWORLD_PARSER`` set to something else than ``fast`` or ``lark``).

    Examples
    --------
    >>> parse("goal { A1, \\"place X1\\" }").statements[0].columns[0][1].value
    'place X1'
    """
    fast = _use_fast(fast)
    try:
        with collector_paused():
            statements = _parse_statements(text, fast)
    except UnexpectedInput as error:
        first = _syntax_diagnostic(error, filename, text)
        _, diagnostics = _recover(text, filename, fast)
        if first not in diagnostics:
            diagnostics.insert(0, first)
        raise SignError(sorted(set(diagnostics)), {filename: text}) from None
    if not statements:
        raise SignError(
            [Diagnostic(filename, 1, 1, "empty file: a .sign file needs at least one statement")],
            {filename: text},
        )
    if not layout:
        return ast.Module(statements, filename=filename, line=1, column=1)
    return ast.Module(
        statements,
        filename=filename,
        comments=_comments(text),
        blank_lines=_blank_lines(text),
        line=1,
        column=1,
    )


__all__ = ["CHUNK_CHARS", "GRAMMAR_PATH", "MAX_SYNTAX_ERRORS", "PARSER_VARIABLE", "parse", "statement_chunks"]
