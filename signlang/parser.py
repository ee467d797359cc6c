"""Syntax of ``.sign`` files: the LALR parser (``grammar.lark``) and its Transformer into the AST.

The Lark parser is built once per process, on first use, with the transformer inlined into the
LALR callbacks (no parse tree is built). Syntax errors are reported with the expected tokens in
words; after the first error the file is re-parsed statement by statement (a statement starts
with a top-level keyword at the start of a line) so that every broken statement is reported.

Examples
--------
>>> module = parse('sign place\\nsign "place X1" : place { image { circle(52, 20, 3) } }')
>>> [s.name.value for s in module.statements]
['place', 'place X1']
"""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path
from collections.abc import Iterator
from typing import Any

from lark import Lark, Token, Transformer
from lark.lexer import Lexer
from lark.parse_tree_builder import ChildFilter, ExpandSingleChild
from lark.parsers.lalr_analysis import Shift as _SHIFT
from lark.utils import TextSlice
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from signlang import ast
from kb.gcpause import collector_paused
from signlang.cache import cached_lark
from signlang.diagnostics import Diagnostic, SignError

GRAMMAR_PATH = Path(__file__).with_name("grammar.lark")
MAX_SYNTAX_ERRORS = 50  # per file: past that, more messages rarely help

_ESCAPE = re.compile(r"\\(.)")
_INTEGER = re.compile(r"[+-]?\d+\Z")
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


def _unquote(token: str) -> str:
    body = token[1:-1]
    return _ESCAPE.sub(_escaped, body) if "\\" in body else body


def _escaped(match: re.Match[str]) -> str:
    return match.group(1)


def _number(token: str) -> int | float:
    return int(token) if token.isdecimal() or _INTEGER.match(token) else float(token)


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


# Positional constructors of the nodes made most often (see ast.maker).
_NAME, _VAR, _NUM, _TEXT = (ast.maker(c) for c in (ast.Name, ast.Var, ast.Num, ast.Text))
_ORDERED, _NEGATED, _EQUALITY = (ast.maker(c) for c in (ast.Ordered, ast.Negated, ast.Equality))
_POINT, _CIRCLE, _POLYGON = (ast.maker(c) for c in (ast.PointG, ast.CircleG, ast.PolygonG))
_SIGN, _IMAGE, _PARAM = (ast.maker(c) for c in (ast.SignDecl, ast.Image, ast.Param))
_SIGNIFICANCE = ast.maker(ast.SignificanceDecl)


def _string_leaf(value: str, line: int, column: int, end_line: int) -> ast.Name:
    return _NAME(_unquote(value), line, column, end_line)


def _variable_leaf(value: str, line: int, column: int, end_line: int) -> ast.Var:
    return _VAR(value[1:], line, column, end_line)


def _number_leaf(value: str, line: int, column: int, end_line: int) -> ast.Num:
    return _NUM(int(value) if value.isdecimal() else _number(value), line, column, end_line)


def _text_leaf(value: str, line: int, column: int, end_line: int) -> ast.Text:
    return _TEXT(_unquote(value), line, column, end_line)


# (rule, terminal) -> the node of that rule of one token, from the token's text and position:
# what ToAst makes of it, without a token. The fast parser calls them directly.
_LEAVES: dict[tuple[str, str], Any] = {
    ("name", "NAME"): _NAME,
    ("name", "STRING"): _string_leaf,
    ("variable", "VARIABLE"): _variable_leaf,
    ("number", "NUMBER"): _number_leaf,
    ("text", "TEXT"): _text_leaf,
}


class _Isa(tuple):
    """Marker for the ``: a, b`` part, to tell it apart from the body among optional children."""

    __slots__ = ()


class _Where(tuple):
    """Marker for a ``where`` clause."""

    __slots__ = ()


class _Body(tuple):
    """A sign body: its items, then its closing brace (the last element)."""

    __slots__ = ()


class _Proc(tuple):
    """``(conditions, effects)`` of a matrix; ``arrow`` is the line of its ``=>``."""

    arrow: int


class ToAst(Transformer):
    """LALR callbacks: each grammar rule's children (a list, anonymous tokens filtered) to its node.

    The methods take the children list as it is (no ``v_args`` wrappers): the callbacks run
    once per reduction, so every call layer saved counts.
    """

    # ---- features (the fast parser calls the leaf builders below directly, without a token)
    def name(self, c: list[Any]) -> ast.Name:
        token = c[0]
        return _LEAVES["name", token.type](str(token), token.line, token.column, token.line)

    def variable(self, c: list[Any]) -> ast.Var:
        token = c[0]
        return _variable_leaf(str(token), token.line, token.column, token.line)

    def number(self, c: list[Any]) -> ast.Num:
        token = c[0]
        return _number_leaf(str(token), token.line, token.column, token.line)

    def text(self, c: list[Any]) -> ast.Text:
        token = c[0]
        return _text_leaf(str(token), token.line, token.column, token.line)

    def point(self, c: list[Any]) -> ast.PointG:
        kw, x, y = c
        return _POINT(x.value, y.value, kw.line, kw.column, kw.line)

    def circle(self, c: list[Any]) -> ast.CircleG:
        kw, x, y, r = c
        return _CIRCLE(x.value, y.value, r.value, kw.line, kw.column, kw.line)

    def polygon(self, c: list[Any]) -> ast.PolygonG:
        kw = c[0]
        vertices = tuple([p for p in c[1:] if p is not None])
        return _POLYGON(vertices, kw.line, kw.column, kw.line)

    def pair(self, c: list[Any]) -> tuple[int | float, int | float]:
        return (c[0].value, c[1].value)

    # Rules whose node is just their children, as a tuple: the type itself is the callback.
    plain = matrix = start = staticmethod(tuple)

    def ordered(self, c: list[Any]) -> ast.Ordered:
        name = c[0]
        arguments = tuple([f for f in c[1:] if f is not None])
        return _ORDERED(name, arguments, name.line, name.column, name.line)

    def negated(self, c: list[Any]) -> ast.Negated:
        kw, column = c
        return _NEGATED(column, kw.line, kw.column, kw.line)

    def equal(self, c: list[Any]) -> ast.Equality:
        left, right = c
        return _EQUALITY(left, right, False, left.line, left.column, left.line)

    def unequal(self, c: list[Any]) -> ast.Equality:
        left, right = c
        return _EQUALITY(left, right, True, left.line, left.column, left.line)

    def proc(self, c: list[Any]) -> tuple[ast.Columns, ast.Columns]:
        proc = _Proc((c[0] or (), c[2] or ()))
        proc.arrow = c[1].line or 0
        return proc

    # ---- signs
    isa = staticmethod(_Isa)
    sign_body = staticmethod(_Body)  # the items, then the closing brace

    def image(self, c: list[Any]) -> ast.Image:
        kw, columns, end = c
        return _IMAGE(columns, kw.line or 0, kw.column or 0, end.line or 0)

    def params(self, c: list[Any]) -> tuple[ast.Param, ...]:
        return tuple(p for p in c if p is not None)

    def param(self, c: list[Any]) -> ast.Param:
        var, type_ = c
        return _PARAM(var[1:], type_, var.line, var.column, var.line)

    def significance(self, c: list[Any]) -> ast.SignificanceDecl:
        params = c[1] if len(c) == 4 else ()
        conditions, effects = c[-2]
        arrow = getattr(c[-2], "arrow", 0)
        kw, end = c[0], c[-1]
        return _SIGNIFICANCE(
            params, conditions, effects, arrow, kw.line or 0, kw.column or 0, end.line or 0
        )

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
        return _SIGN(
            name, isa, items, line, kw.column or 0, (end.line if end is not None else line) or 0
        )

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
        return _unquote(token) if token.type == "STRING" else str(token)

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
        return ast.Include(_unquote(path), **_pos(kw))


NO_TOKEN = "_NO_TOKEN"


class SignLexer(Lexer):
    """A contextual lexer in one compiled regular expression, built from the grammar's terminals.

    Lark's contextual lexer tries one pattern set per parser state; here a single alternation
    scans everything and a word that spells a keyword becomes that keyword only when the parser's
    current state accepts it (so ``agent`` is a keyword in ``agent A1 {`` and a sign name in
    ``sign agent``), which is what the contextual lexer does, several times faster.
    """

    __future_interface__ = 2

    def __init__(self, lexer_conf: Any) -> None:
        words = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
        self.keywords: dict[str, str] = {}
        literals: list[tuple[str, str]] = []
        patterns: list[tuple[str, str]] = []
        for terminal in lexer_conf.terminals:
            if terminal.name in lexer_conf.ignore:
                continue
            if terminal.pattern.type == "str":
                if words.match(terminal.pattern.value):
                    self.keywords[terminal.pattern.value] = terminal.name
                else:
                    literals.append((terminal.name, re.escape(terminal.pattern.value)))
            else:
                patterns.append((terminal.name, terminal.pattern.to_regexp()))
        ignored = [
            t.pattern.to_regexp() for t in lexer_conf.terminals if t.name in lexer_conf.ignore
        ]
        literals.sort(key=lambda item: -len(item[1]))  # "=>" before "="
        # Atomic: a comment must not give back characters for a token to match inside it.
        skip = f"(?>(?:{'|'.join(ignored)})*)"
        alternatives = "|".join(f"(?P<{name}>{pattern})" for name, pattern in patterns + literals)
        # White space and comments are folded into the token that follows them: one match per
        # token. Only the trailing ones match ``rest``.
        self.scanner = re.compile(f"{skip}(?:{alternatives})")
        self.rest = re.compile(skip)
        # For the fast parser: one match at every position, so that a scan never skips a
        # character; where no token matches, the next character alone is NO_TOKEN (trailing
        # white space and comments, or a syntax error).
        assert NO_TOKEN not in lexer_conf.terminals_by_name
        self.stream = re.compile(f"{skip}(?:{alternatives})|(?P<{NO_TOKEN}>[\\s\\S])")

    def lex(self, lexer_state: Any, parser_state: Any) -> Iterator[Token]:
        source = lexer_state.text
        text = source.text if isinstance(source, TextSlice) else source
        start = source.start if isinstance(source, TextSlice) else 0
        end = source.end if isinstance(source, TextSlice) else len(text)
        match = self.scanner.match
        keywords = self.keywords
        states = parser_state.parse_conf.parse_table.states
        stack = parser_state.state_stack
        line = text.count("\n", 0, start) + 1
        line_start = text.rfind("\n", 0, start) + 1
        pos = start
        while pos < end:
            found = match(text, pos, end)
            if found is None:
                skipped = self.rest.match(text, pos, end).end()
                line += text.count("\n", pos, skipped)
                line_start = text.rfind("\n", 0, skipped) + 1
                if skipped == end:
                    return
                accepted = {t for t in states[stack[-1]] if t.isupper()}
                raise UnexpectedCharacters(
                    text, skipped, line, skipped - line_start + 1, allowed=accepted, state=parser_state
                )
            kind = found.lastgroup
            pos, stop = found.span(kind)
            if pos > found.start():
                newlines = text.count("\n", found.start(), pos)
                if newlines:
                    line += newlines
                    line_start = text.rfind("\n", 0, pos) + 1
            value = found.group(kind)
            if kind == "NAME":
                keyword = keywords.get(value)
                if keyword is not None and keyword in states[stack[-1]]:
                    kind = keyword
            column = pos - line_start + 1
            yield Token(kind, value, pos, line, column, line, column + stop - pos, stop)
            pos = stop


@lru_cache(maxsize=1)
def _parser() -> Lark:
    # Built once per process. strict: terminal collisions are grammar errors. No
    # propagate_positions: every AST node takes its position from its first token, which is
    # cheaper than lark's meta (it halves throughput).
    grammar = GRAMMAR_PATH.read_text(encoding="utf-8")
    options: dict[str, Any] = dict(
        parser="lalr", lexer=SignLexer, transformer=ToAst(visit_tokens=False),
        maybe_placeholders=True, strict=True,
    )
    return cached_lark(grammar, grammar, **options)


@lru_cache(maxsize=1)
def _terminal_words() -> dict[str, str]:
    words = dict(_WORDS)
    for terminal in _parser().terminals:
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
        char = text[error.pos_in_stream] if error.pos_in_stream < len(text) else ""
        if char in "\"'":
            message = "unterminated string (strings end on the same line)"
        else:
            message = f"unexpected character {char!r}: expected {_describe_expected(error.allowed)}"
        return Diagnostic(filename, error.line, error.column, message)
    if isinstance(error, UnexpectedToken):
        token = error.token
        expected = _describe_expected(_acceptable(error))
        if token.type == "$END":
            line, column = _end_position(text)
        else:
            line, column = token.line, token.column
        return Diagnostic(
            filename, line, column, f"expected {expected}, found {_describe_token(token)}"
        )
    if isinstance(error, UnexpectedEOF):
        line, column = _end_position(text)
        return Diagnostic(filename, line, column, f"expected {_describe_expected(set(error.expected))}, found end of file")
    line = getattr(error, "line", 1) or 1
    column = getattr(error, "column", 1) or 1
    return Diagnostic(filename, line, column, str(error))


def _end_position(text: str) -> tuple[int, int]:
    stripped = text.rstrip()
    line = stripped.count("\n") + 1
    column = len(stripped) - (stripped.rfind("\n") + 1) + 1
    return line, column


def _comments(text: str) -> tuple[ast.Comment, ...]:
    found = []
    line, last = 1, 0
    for match in _COMMENT_OR_STRING.finditer(text):
        if match.group().startswith("#"):
            start = match.start()
            line += text.count("\n", last, start)
            last = start
            line_start = text.rfind("\n", 0, start) + 1
            trailing = bool(text[line_start:start].strip())
            found.append(ast.Comment(line, start - line_start + 1, match.group().rstrip(), trailing))
    return tuple(found)


def _blank_lines(text: str) -> frozenset[int]:
    """Numbers of the lines with nothing but white space: the pretty-printer keeps paragraphs."""
    return frozenset(
        number for number, line in enumerate(text.split("\n"), 1) if not line.strip()
    )


class _Token(str):
    """A token for the fast path: the text plus what the transformer reads (type and position)."""

    __slots__ = ("type", "line", "column", "end_line")


def _children(
    include: list[tuple[int, bool, int]], append_none: int, expand1: bool, builder: Any
) -> Any:
    """A reduction that shapes its children as lark's child filter does, then builds the node.

    ``include``: (index among the popped values, inline it (a ``_rule``'s list), placeholders
    to insert before it); ``append_none`` placeholders go at the end; ``expand1``: a ``?rule``
    with a single child is that child; ``builder`` None: the children list is the value (an
    inlined ``_rule``). The shape is fixed per rule, so it is written out as one list display:
    ``[None, *c[0], c[1]]``.
    """
    parts: list[str] = []
    for index, inline, nones in include:
        parts += ["None"] * nones
        parts.append(f"*c[{index}]" if inline else f"c[{index}]")
    parts += ["None"] * append_none
    if builder is None:
        result = "f"
    elif expand1:
        result = "f[0] if len(f) == 1 else builder(f)"
    else:
        result = "builder(f)"
    namespace: dict[str, Any] = {"builder": builder}
    exec(f"def reduce(c):\n    f = [{', '.join(parts)}]\n    return {result}\n", namespace)
    return namespace["reduce"]


_APPEND = object()  # reduction marker: `_rule: _rule item` appends the item to the list in place


class _Leaf(tuple):
    """Shift action of a token whose state only reduces it to a leaf node (``name: NAME``):
    ``(builder, state after the reductions, actions of the state the token was shifted to,
    callbacks of the single-child reductions that follow)``."""


@lru_cache(maxsize=1)
def _tables() -> tuple[dict[str, Any], dict[str, Any], frozenset[str]]:
    """Lark's LALR tables and rule callbacks, laid out for :func:`_fast_parse`.

    Per state, a dict from a terminal or rule name to the next state's dict (shift, goto), to a
    reduction ``(callback, symbols popped, values popped, rule name)``, or to a :class:`_Leaf`;
    the dicts of the start and the end state come first.
    Tokens that every rule filters out (anonymous punctuation such as ``(`` and ``,``) get no
    value on the value stack, so they are never built; each reduction shapes its children
    exactly as lark's child filter (placeholders for ``[optional]`` parts, ``_rule`` lists
    inlined) and calls the same transformer method. A token shifted into a state whose only
    action is one reduction of that token alone (a *default reduction*: ``name: NAME``) is
    reduced at once, and so are the single-child reductions that follow in the same way
    (``?feature: name``); a goto into a state that only passes its single child on
    (``?statement: sign_def``) goes on to that rule's goto. A valid input takes these
    reductions whatever comes next, and an invalid one is still rejected at the next token.
    The last item is the set of terminals that get a value.
    """
    lark = _parser()
    parser = lark.parser.parser.parser  # frontend -> LALR_Parser -> _Parser
    table = parser.parse_table
    transformer = lark.options.transformer
    shaped: dict[Any, tuple[list[tuple[int, bool, int]], int, bool, Any]] = {}
    pushed: set[str] = set()
    for rule, callback in parser.callbacks.items():
        include = [(i, False, 0) for i in range(len(rule.expansion))]
        append_none = 0
        if isinstance(callback, ChildFilter):
            include = [(i, inline, nones[0] if nones else 0) for i, inline, *nones in callback.to_include]
            append_none = getattr(callback, "append_none", 0)
            callback = callback.node_builder
        expand1 = isinstance(callback, ExpandSingleChild)
        if expand1:
            callback = callback.node_builder
        name = rule.origin.name
        if name.startswith("_") and not hasattr(transformer, name):
            callback = None  # an inlined rule: its value is the list of its children
        shaped[rule] = (include, append_none, expand1, callback)
        pushed.update(rule.expansion[i].name for i, _, _ in include if rule.expansion[i].is_term)
    reductions = {}
    for rule, (include, append_none, expand1, builder) in shaped.items():
        # Where each symbol's value is on the value stack (terminals without a value have none).
        slots = [i for i, s in enumerate(rule.expansion) if not s.is_term or s.name in pushed]
        where = {i: j for j, i in enumerate(slots)}
        include = [(where[i], inline, nones) for i, inline, nones in include]
        count = len(slots)
        plain = include == [(j, False, 0) for j in range(count)] and not append_none
        if plain and expand1 and count == 1:
            callback = None  # `?rule: one_symbol`: the value stays as it is
        elif plain and builder is not None:
            callback = builder  # the popped values are the children
        elif builder is None and include == [(0, True, 0), (1, False, 0)] and not append_none:
            callback = _APPEND
        elif plain and builder is None:
            callback = list
        else:
            callback = _children(include, append_none, expand1, builder)
        reductions[rule] = (callback, len(rule.expansion), count, str(rule.origin.name))
    raw = table.states

    def default_reduction(state: Any) -> Any:
        """The rule of a one-symbol default reduction in ``state``, else None."""
        actions = {arg for action, arg in raw[state].values() if action is not _SHIFT}
        if len(actions) != 1 or len(actions) != len({id(a) for _, a in raw[state].values()}):
            return None
        (rule,) = actions
        return rule if len(rule.expansion) == 1 else None

    # The state stack holds each state's action dict itself: shifts and gotos name the dict of
    # the next state, so the loop never looks a state number up.
    states: dict[Any, dict[str, Any]] = {state: {} for state in raw}
    for state, actions in raw.items():
        states[state].update({
            str(symbol): states[arg] if action is _SHIFT else reductions[arg]
            for symbol, (action, arg) in actions.items()
        })
    for state, actions in raw.items():
        for symbol, (action, target) in actions.items():
            if action is not _SHIFT or not symbol.isupper() or str(symbol) not in pushed:
                continue
            rule = default_reduction(target)
            if rule is None or not rule.expansion[0].is_term or reductions[rule][2] != 1:
                continue
            method = rule.alias or rule.options.template_source or rule.origin.name
            leaf = _LEAVES.get((method, rule.expansion[0].name))
            builder = getattr(shaped[rule][3], "__func__", None)
            if leaf is None or builder is None or builder is not getattr(ToAst, method):
                continue  # only ToAst's own leaf methods are known to equal their builders
            goto = raw[state][rule.origin.name][1]
            then = []
            while (follow := default_reduction(goto)) is not None and not follow.expansion[0].is_term:
                callback = reductions[follow][0]
                if callback is _APPEND or reductions[follow][2] != 1:
                    break
                if callback is not None:
                    then.append(callback)
                goto = raw[state][follow.origin.name][1]
            states[state][str(symbol)] = _Leaf((leaf, states[goto], states[target], tuple(then)))
    # A goto into a state whose only action is `?rule: one_symbol` (the value stays) goes on
    # to that rule's goto at once: the same steps, without a turn of the loop of their own.
    for state, actions in raw.items():
        for symbol, (action, target) in actions.items():
            if action is not _SHIFT or symbol.isupper():
                continue  # gotos are the shifts of rule names
            final = target
            while (
                (rule := default_reduction(final)) is not None
                and not rule.expansion[0].is_term and reductions[rule][0] is None
            ):
                final = raw[state][rule.origin.name][1]
            states[state][str(symbol)] = states[final]
    start, end = table.start_states["start"], table.end_states["start"]
    return states[start], states[end], frozenset(pushed)


def _fast_parse(
    text: str, start: int = 0, end: int | None = None, line: int = 1
) -> tuple[ast.Statement, ...] | None:
    """The statements of ``text``, by a fused scanner + LALR loop over lark's own tables.

    Same tokens (:class:`SignLexer`), same tables and callbacks as the lark parser, without the
    per-token generator, token class and parser-state overhead. Punctuation that no rule keeps
    is never made into a token, leaves (names, numbers, variables) are built straight from the
    text, and positions are counted only for the tokens that are kept. Returns None at the first
    syntax problem: the lark parser then re-parses to produce its exact error.
    """
    start_actions, end_actions, pushed = _tables()
    lexer = _parser().parser.lexer
    keywords, rest = lexer.keywords, lexer.rest.match
    stack = [start_actions]  # the action dicts of the states
    values: list[Any] = []
    end = len(text) if end is None else end
    line_start = text.rfind("\n", 0, start) + 1
    new = str.__new__
    count, find = text.count, text.find
    newline = find("\n", start)  # the next line break not yet counted (tokens never span one)
    if newline < 0:
        newline = end
    # The actions of the state the last token was shifted to: keywords are recognised there,
    # as by lark's contextual lexer (a leaf's reductions have moved the stack on since).
    lexed = start_actions
    actions = start_actions
    for found in lexer.stream.finditer(text, start, end):
        kind = found.lastgroup
        value = None
        if kind in pushed:
            begin = found.start(kind)
            value = found.group(kind)
            if kind == "NAME":
                keyword = keywords.get(value)
                if keyword is not None and keyword in lexed:
                    kind = keyword
            if begin > newline:  # the token is past the next line break: count the lines
                line += count("\n", newline, begin)
                line_start = text.rfind("\n", newline, begin) + 1
                newline = find("\n", begin)
                if newline < 0:
                    newline = end
        while True:
            action = actions.get(kind)
            if action is None:
                if kind == NO_TOKEN and rest(text, found.start(), end).end() == end:
                    return _end_of_input(stack, values, actions, end_actions)
                return None
            cls = action.__class__
            if cls is tuple:  # reduce
                callback, size, popped, origin = action
                if size:
                    del stack[-size:]
                if callback is None:
                    pass  # the value stays
                elif callback is _APPEND:
                    item = values.pop()
                    values[-1].append(item)
                elif popped == 1:
                    values[-1] = callback([values[-1]])
                elif popped:
                    children = values[-popped:]
                    del values[-popped:]
                    values.append(callback(children))
                else:
                    values.append(callback([]))
                actions = stack[-1][origin]
                stack.append(actions)
            elif cls is dict:  # shift
                stack.append(action)
                actions = lexed = action
                if value is not None:
                    token = new(_Token, value)
                    token.type, token.line, token.end_line = kind, line, line
                    token.column = begin - line_start + 1
                    values.append(token)
                break
            else:  # shift a leaf and reduce it
                leaf, actions, lexed, then = action
                node = leaf(value, line, begin - line_start + 1, line)
                if then:
                    for callback in then:
                        node = callback([node])
                stack.append(actions)
                values.append(node)
                break
    return _end_of_input(stack, values, actions, end_actions)


def _end_of_input(
    stack: list[dict[str, Any]], values: list[Any], actions: dict[str, Any],
    end_actions: dict[str, Any],
) -> tuple[ast.Statement, ...] | None:
    """The reductions of :func:`_fast_parse` at the end of the input; None if it cannot end here."""
    while True:
        action = actions.get("$END")
        if action is None or action.__class__ is not tuple:
            return None
        callback, size, popped, origin = action
        if size:
            del stack[-size:]
        if callback is None:
            pass
        elif callback is _APPEND:
            item = values.pop()
            values[-1].append(item)
        elif popped:
            children = values[-popped:]
            del values[-popped:]
            values.append(callback(children))
        else:
            values.append(callback([]))
        actions = stack[-1][origin]
        stack.append(actions)
        if actions is end_actions:
            return values[-1]


def _parse_statements(
    text: str, start: int = 0, end: int | None = None, line: int = 1
) -> tuple[ast.Statement, ...]:
    """The statements of ``text[start:end]`` (``line``: the line number at ``start``)."""
    statements = _fast_parse(text, start, end, line)
    if statements is None:
        # Raises the syntax error with lark's context (expected tokens, interactive parser).
        statements = _parser().parse(TextSlice(text, start, len(text) if end is None else end))
    return statements


def _recover(text: str, filename: str) -> tuple[list[ast.Statement], list[Diagnostic]]:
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
            statements.extend(_parse_statements(text, start, end, line))
        except UnexpectedInput as error:
            if len(diagnostics) >= MAX_SYNTAX_ERRORS:
                diagnostics.append(Diagnostic(
                    filename, line, 1, f"too many syntax errors; stopped after {MAX_SYNTAX_ERRORS}"
                ))
                break
            diagnostic = _syntax_diagnostic(error, filename, text)
            if isinstance(error, UnexpectedToken) and error.token.type == "$END" and end < len(text):
                # The statement ran into the next one: say so where the next one starts.
                line = text.count("\n", 0, end) + 1
                word = _STATEMENT_START.match(text, end)
                found = f"'{word.group()}'" if word else "a new statement"
                diagnostic = Diagnostic(
                    filename, line, 1,
                    f"expected {_describe_expected(_acceptable(error))}, found {found}",
                )
            diagnostics.append(diagnostic)
    return statements, diagnostics


def parse(text: str, filename: str = "<string>", *, layout: bool = True) -> ast.Module:
    """Parse ``.sign`` text into a :class:`signlang.ast.Module` (syntax only, no name checks).

    ``layout``: also collect the comments and blank lines (``Module.comments``,
    ``Module.blank_lines``) that the pretty-printer keeps; the loader does without.

    Raises
    ------
    SignError
        With one diagnostic per broken statement, or for a file without statements.

    Examples
    --------
    >>> parse("goal { A1, \\"place X1\\" }").statements[0].columns[0][1].value
    'place X1'
    """
    try:
        with collector_paused():
            statements = _parse_statements(text)
    except UnexpectedInput as error:
        first = _syntax_diagnostic(error, filename, text)
        _, diagnostics = _recover(text, filename)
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
        statements, filename=filename, comments=_comments(text), blank_lines=_blank_lines(text),
        line=1, column=1,
    )


__all__ = ["GRAMMAR_PATH", "MAX_SYNTAX_ERRORS", "parse"]
