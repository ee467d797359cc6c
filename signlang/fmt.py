"""The canonical pretty-printer of ``.sign`` modules.

Layout rules (the canonical form): two-space indentation; one item per line inside
``workspace``, ``agent`` and multi-item blocks; a sign whose body is a single image, and a meaning
with a single operator, stay on one line; a blank line between statements unless both are
one-line statements of the same kind; numbers as Python writes them (``30``, ``1.0``); names bare
when they are identifiers, quoted otherwise. ``parse(fmt(m)) == m`` and ``fmt`` is idempotent.

Comments are kept: a comment on its own line stays before the item that follows it, a comment
after code stays at the end of that item's (first) line.

Examples
--------
>>> print(fmt_text('sign   move{significance(?a:agent){?a=>?a}}'), end="")
sign move {
  significance (?a: agent) {
    ?a => ?a
  }
}
"""

from __future__ import annotations

import bisect
import re

from kb.gcpause import collector_paused
from kb.hierarchy import number_text, quoted, value_text  # one rule for values (fmt re-exports)
from kb.situations import quote_name
from signlang import ast
from signlang.diagnostics import Diagnostic, SignError
from signlang.parser import CHUNK_CHARS, _blank_lines, _comments, parse, statement_chunks

INDENT = "  "
# Keywords that may stand where a feature (a sign name) is expected, so such names need quotes.
_FEATURE_KEYWORDS = frozenset({"point", "circle", "polygon", "not"})
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def name_text(name: str) -> str:
    """A sign name as canonical ``.sign`` text.

    Examples
    --------
    >>> name_text("ot1"), name_text("place X1"), name_text("point")
    ('ot1', '"place X1"', '"point"')
    """
    if name in _FEATURE_KEYWORDS:
        return '"' + name + '"'
    return quote_name(name)


def _pair(pair: tuple[ast.Number, ast.Number]) -> str:
    return f"({number_text(pair[0])}, {number_text(pair[1])})"


def _feature_text(feature: ast.Feature) -> str:
    if isinstance(feature, ast.Name):
        return name_text(feature.value)
    if isinstance(feature, ast.Var):
        return "?" + feature.name
    if isinstance(feature, ast.Num):
        return number_text(feature.value)
    if isinstance(feature, ast.Text):
        return quoted(feature.value, "'")
    if isinstance(feature, ast.PointG):
        return f"point({number_text(feature.x)}, {number_text(feature.y)})"
    if isinstance(feature, ast.CircleG):
        return f"circle({number_text(feature.x)}, {number_text(feature.y)}, {number_text(feature.radius)})"
    return "polygon(" + ", ".join(_pair(p) for p in feature.vertices) + ")"


def _column_text(column: ast.Column) -> str:
    if isinstance(column, tuple):
        return ", ".join(_feature_text(f) for f in column)
    if isinstance(column, ast.Ordered):
        arguments = ", ".join(_feature_text(f) for f in column.arguments)
        return f"{name_text(column.predicate.value)}({arguments})"
    if isinstance(column, ast.Negated):
        return "not " + _column_text(column.inner)
    return f"{_feature_text(column.left)} {'!=' if column.negated else '='} {_feature_text(column.right)}"


def _columns_text(columns: ast.Columns) -> str:
    return " | ".join(_column_text(column) for column in columns)


def _column_line(column: ast.Column) -> int:
    if isinstance(column, tuple):
        return column[0].line if column else 0
    return column.line


def _proc(conditions: ast.Columns, effects: ast.Columns) -> str:
    return " ".join(p for p in (_columns_text(conditions), "=>", _columns_text(effects)) if p)


def _params(params: tuple[ast.Param, ...]) -> str:
    if not params:
        return ""
    inner = ", ".join(f"?{p.name}: {name_text(p.type.value)}" if p.type else f"?{p.name}" for p in params)
    return f" ({inner})"


def _where(constraints: tuple[ast.Constraint, ...]) -> str:
    if not constraints:
        return ""
    return " where " + ", ".join(f"?{c.variable} : {name_text(c.type.value)}" for c in constraints)


def _args(args: tuple[ast.Arg, ...]) -> str:
    if not args:
        return ""
    return "(" + ", ".join(f"{a.name} = {value_text(a.value)}" for a in args) + ")"


def _isa(isa: tuple[ast.Name, ...]) -> str:
    return " : " + ", ".join(name_text(n.value) for n in isa) if isa else ""


class _Printer:
    """Emits ``(depth, text, source line)``; the source lines place the comments afterwards."""

    def __init__(self) -> None:
        self.lines: list[tuple[int, str, int]] = []

    def emit(self, depth: int, text: str, source: int) -> None:
        self.lines.append((depth, text, source))

    def item(self, depth: int, node: ast.Node) -> None:
        if isinstance(node, ast.SignDecl):
            self.sign(depth, node)
        elif isinstance(node, ast.AgentDecl):
            self.agent(depth, node)
        elif isinstance(node, ast.MeaningDecl):
            self.meaning(depth, node)
        elif isinstance(node, ast.Workspace):
            self.emit(depth, "workspace {", node.line)
            for item in node.items:
                self.emit(depth + 1, _workspace_item_text(item), item.line)
            self.emit(depth, "}", node.end_line)
        elif isinstance(node, ast.SignificanceDecl):
            self.emit(depth, f"significance{_params(node.params)} {{", node.line)
            self.emit(depth + 1, _proc(node.conditions, node.effects), _first_line(node))
            self.emit(depth, "}", node.end_line)
        else:
            self.emit(depth, _one_line_text(node), node.line)

    def sign(self, depth: int, node: ast.SignDecl) -> None:
        head = f"sign {name_text(node.name.value)}{_isa(node.isa)}"
        if not node.items:
            self.emit(depth, head, node.line)
        elif len(node.items) == 1 and isinstance(node.items[0], ast.Image):
            self.emit(depth, f"{head} {{ {_one_line_text(node.items[0])} }}", node.line)
        else:
            self.emit(depth, head + " {", node.line)
            for item in node.items:
                self.item(depth + 1, item)
            self.emit(depth, "}", node.end_line)

    def agent(self, depth: int, node: ast.AgentDecl) -> None:
        self.emit(depth, f"agent {name_text(node.name.value)}{_isa(node.isa)} {{", node.line)
        for item in node.items:
            self.item(depth + 1, item)
        self.emit(depth, "}", node.end_line)

    def meaning(self, depth: int, node: ast.MeaningDecl) -> None:
        head = f"meaning {name_text(node.action.value)}{_params(node.params)}{_where(node.constraints)}"
        if len(node.items) == 1 and not isinstance(node.items[0], ast.DoStep):
            self.emit(depth, f"{head} {{ {_one_line_text(node.items[0])} }}", node.line)
            return
        self.emit(depth, head + " {", node.line)
        for item in node.items:
            self.emit(depth + 1, _one_line_text(item), item.line)
        self.emit(depth, "}", node.end_line)


def _first_line(node: ast.SignificanceDecl) -> int:
    """The source line where a significance's matrix starts (its own line when unknown)."""
    for columns in (node.conditions, node.effects):
        if columns and _column_line(columns[0]):
            return _column_line(columns[0])
    return node.arrow_line or node.line


def _workspace_item_text(item: ast.WorkspaceItem) -> str:
    if isinstance(item, ast.Bounds):
        return f"bounds {_pair(item.low)} {_pair(item.high)}"
    if isinstance(item, ast.Resolution):
        return f"resolution {number_text(item.value)}"
    if isinstance(item, ast.AgentRadius):
        return f"agent_radius {number_text(item.value)}"
    if isinstance(item, ast.Wall):
        return f"wall {_feature_text(item.polygon)}"
    return f"{item.role} {name_text(item.name.value)}"


def _one_line_text(node: ast.Node) -> str:
    """The text of a node that always fits on one line."""
    if isinstance(node, ast.Image):
        return f"image {{ {_columns_text(node.columns)} }}"
    if isinstance(node, ast.PathOp):
        return f"path {node.planner}{_args(node.args)}"
    if isinstance(node, ast.SkillOp):
        return f"skill {name_text(node.name.value)}{_args(node.args)}"
    if isinstance(node, ast.MessageOp):
        return f"message{_args(node.args)}"
    if isinstance(node, ast.DoStep):
        return f"do {name_text(node.action.value)}(" + ", ".join(_feature_text(f) for f in node.arguments) + ")"
    if isinstance(node, ast.MatrixOverride):
        return f"matrix {{ {_proc(node.conditions, node.effects)} }}"
    if isinstance(node, ast.At):
        place = node.place
        return "at " + (_feature_text(place) if isinstance(place, ast.PointG) else name_text(place.value))
    if isinstance(node, ast.Setting):
        return f"param {node.name} = {value_text(node.value)}"
    if isinstance(node, ast.Can):
        return f"can {name_text(node.action.value)}{_where(node.constraints)}"
    if isinstance(node, ast.Goal):
        return f"goal {{ {_columns_text(node.columns)} }}"
    if isinstance(node, ast.Fact):
        return f"fact {{ {_columns_text(node.columns)} }}"
    if isinstance(node, ast.Include):
        return f"include {quoted(node.path)}"
    raise TypeError(f"not a one-line node: {type(node).__name__}")


def _one_line(statement: ast.Statement) -> bool:
    if isinstance(statement, ast.SignDecl):
        return not statement.items or (len(statement.items) == 1 and isinstance(statement.items[0], ast.Image))
    return isinstance(statement, (ast.Goal, ast.Fact, ast.Include))


def _group(statement: ast.Statement) -> str:
    """One-line statements of a group stay together: signs, the task (goal and facts), includes."""
    return "task" if isinstance(statement, (ast.Goal, ast.Fact)) else type(statement).__name__


def _place_comments(
    lines: list[tuple[int, str, int]], comments: tuple[ast.Comment, ...], blank: frozenset[int]
) -> list[str]:
    """Put each comment back next to the emitted line that came from its source line."""
    before: dict[int, list[ast.Comment]] = {}
    after: dict[int, list[str]] = {}
    tail: list[str] = []
    indices = [index for index, (_, text, source) in enumerate(lines) if source and text]
    tags = [lines[index][2] for index in indices]
    if any(a > b for a, b in zip(tags, tags[1:])):
        # Source lines out of order (a hand-built AST): keep the comments at the end.
        indices, tags = [], []
    for comment in comments:
        index: int | None
        if comment.trailing:
            # The first emitted line from the comment's source line, else the last before it.
            at = bisect.bisect_left(tags, comment.line)
            if at < len(tags) and tags[at] == comment.line:
                index = indices[at]
            else:
                index = indices[at - 1] if at else None
            if index is not None:
                after.setdefault(index, []).append(comment.text)
                continue
        at = bisect.bisect_right(tags, comment.line)
        index = indices[at] if at < len(tags) else None
        if index is None:
            tail.append(comment.text)
        else:
            before.setdefault(index, []).append(comment)
    out: list[str] = []
    for index, (depth, text, _) in enumerate(lines):
        pad = INDENT * depth
        if index in before:
            # A comment before a closing brace belongs to the block's content.
            inner = pad + INDENT if text == "}" else pad
            for comment in before[index]:
                if comment.line - 1 in blank:
                    out.append("")
                out.append(inner + comment.text)
                if comment.line + 1 in blank:
                    out.append("")
        if not text:
            out.append("")
            continue
        line = pad + text
        trailing = after.get(index, [])
        if trailing:
            line += "  " + trailing[0]
        out.append(line)
        out.extend(pad + c for c in trailing[1:])
    if tail:
        out.append("")
        out.extend(tail)
    # Paragraphs: at most one blank line in a row, none at the start or the end.
    kept: list[str] = []
    for line in out:
        if line or (kept and kept[-1]):
            kept.append(line)
    while kept and not kept[-1]:
        kept.pop()
    return kept


def _blank_between(blank: frozenset[int], first: int, last: int, near_comment: set[int]) -> bool:
    """Whether the source had a blank line between two statements (not next to a comment, whose
    own paragraph rule applies)."""
    if not blank or last - first < 2:
        return False
    return any(line in blank and line not in near_comment for line in range(first + 1, last))


def _separated(
    previous: ast.Statement, statement: ast.Statement, blank: frozenset[int], near_comment: set[int]
) -> bool:
    """Whether a blank line stands between two statements of the output."""
    return not (
        _one_line(previous) and _one_line(statement) and _group(previous) == _group(statement)
    ) or _blank_between(blank, previous.end_line or previous.line, statement.line, near_comment)


def fmt(module: ast.Module) -> str:
    """The canonical text of ``module`` (ends with a newline).

    Examples
    --------
    >>> print(fmt(parse("goal{A1,A2,'x'}")), end="")
    goal { A1, A2, 'x' }
    """
    printer = _Printer()
    previous: ast.Statement | None = None
    blank = module.blank_lines
    near_comment = {c.line + d for c in module.comments if not c.trailing for d in (-1, 1)}
    for statement in module.statements:
        if previous is not None and _separated(previous, statement, blank, near_comment):
            printer.emit(0, "", 0)
        printer.item(0, statement)
        previous = statement
    lines = _place_comments(printer.lines, module.comments, blank)
    return "\n".join(lines) + "\n"


MODEL_CHANGED = "formatting would change the model; file left as is"


def _formatted(text: str, filename: str, verify: bool, size: int) -> str:
    """``fmt(parse(text, filename))``, made a few statements at a time (see :func:`fmt_verified`).

    The text is parsed in slices (:func:`signlang.parser.statement_chunks`) and each run of
    statements is printed as a module of its own, with the comments of its lines, so that only
    one run's syntax tree is alive at a time. Two runs print as the whole module would when no
    comment stands between them (a comment there is placed by the statement after it, which
    may be in the next slice: such slices are printed together); the blank line between them is
    the one :func:`fmt` would emit.
    """
    with collector_paused():  # many small acyclic objects (kb.gcpause): the slices' trees
        return _formatted_paused(text, filename, verify, size)


def _formatted_paused(text: str, filename: str, verify: bool, size: int) -> str:
    comments = _comments(text)
    comment_lines = [comment.line for comment in comments]
    blank = _blank_lines(text)
    pieces: list[str] = []
    taken: list[ast.Statement] = []
    begin, used, line = 0, 0, 1  # where the next piece's source starts, its first comment, the line at `end`
    previous: ast.Statement | None = None
    for start, end, statements in statement_chunks(text, filename, size=size):
        taken.extend(statements)
        line += text.count("\n", start, end)
        if end < len(text):
            upto = bisect.bisect_left(comment_lines, line, used)  # the comments before the next slice
            if not taken or (upto > used and comment_lines[upto - 1] > (taken[-1].end_line or taken[-1].line)):
                continue
        else:
            upto = len(comments)
        statements = tuple(taken)
        out = fmt(ast.Module(statements, filename=filename, comments=comments[used:upto], blank_lines=blank))
        piece = "\n" + out if previous is not None and _separated(previous, statements[0], blank, set()) else out
        # The same text parses to the same statements (the line breaks around it aside): only a
        # piece that changed is parsed again.
        if verify and text[begin:end].strip("\n") != out.strip("\n"):
            _verify(out, statements, upto - used, filename)
        pieces.append(piece)
        previous, taken, begin, used = statements[-1], [], end, upto
    return "".join(pieces)


def _verify(out: str, statements: tuple[ast.Statement, ...], comments: int, filename: str) -> None:
    """:class:`SignError` unless ``out`` parses back to ``statements`` with ``comments`` comments."""
    try:
        again = parse(out, filename)
    except SignError:
        again = None
    if again is None or again.statements != statements or len(again.comments) != comments:
        raise SignError([Diagnostic(filename, 0, 0, MODEL_CHANGED)])


def fmt_text(text: str, filename: str = "<string>") -> str:
    """Parse and pretty-print; raises :class:`~signlang.SignError` for text that does not parse.

    The same as ``fmt(parse(text, filename))``, made a few statements at a time, so that a
    large file never has its whole syntax tree in memory.

    Examples
    --------
    >>> fmt_text("sign   a :b   # the a")
    'sign a : b  # the a\\n'
    """
    return _formatted(text, filename, False, CHUNK_CHARS)


def fmt_verified(text: str, filename: str = "<string>") -> str:
    """The canonical text of ``text``, checked to say the same: :func:`fmt_text`, and every
    part of the output that differs from the input parses back to the same statements with as
    many comments (an unchanged part is the same text, so it parses the same).

    What ``signworld fmt`` writes. Raises :class:`~signlang.SignError` for text that does not
    parse, and with the diagnostic :data:`MODEL_CHANGED` when the check fails.

    Examples
    --------
    >>> fmt_verified("goal{A1,'x'}  # done", "w.sign")
    "goal { A1, 'x' }  # done\\n"
    """
    return _formatted(text, filename, True, CHUNK_CHARS)


__all__ = ["MODEL_CHANGED", "fmt", "fmt_text", "fmt_verified", "name_text", "number_text", "value_text"]
