"""The abstract syntax of ``.sign`` files: frozen dataclasses that carry source positions.

Nodes have slots (a parse makes about ten nodes per line of input: slots keep them small and
quick to make). Positions (``line``, ``column``, ``end_line``; 1-based, 0 when unknown) are
excluded from ``==``, so two modules are equal when they say the same thing however they are
laid out; that is what ``parse(fmt(module)) == module`` means. Comments are kept on the
:class:`Module` (also outside equality) for the pretty-printer.

Examples
--------
>>> Name("x", line=3, column=7) == Name("x")
True
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import TypeVar, Union

from kb.model import maker as model_maker

Number = Union[int, float]
Value = Union[bool, int, float, str, tuple[Union[int, float], ...]]


@dataclass(frozen=True, slots=True)
class Node:
    """Base of every node: where it starts (and, for blocks, the line of its closing brace)."""

    line: int = field(default=0, compare=False, kw_only=True, repr=False)
    column: int = field(default=0, compare=False, kw_only=True, repr=False)
    end_line: int = field(default=0, compare=False, kw_only=True, repr=False)


# ---- features ----------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Name(Node):
    """A sign name, written bare (``place``) or quoted (``"place X1"``)."""

    value: str


@dataclass(frozen=True, slots=True)
class Var(Node):
    """A variable ``?name`` (stored without the ``?``)."""

    name: str


@dataclass(frozen=True, slots=True)
class Num(Node):
    value: Number


@dataclass(frozen=True, slots=True)
class Text(Node):
    """A string literal feature, written in single quotes (double quotes are sign names)."""

    value: str


@dataclass(frozen=True, slots=True)
class PointG(Node):
    x: Number
    y: Number


@dataclass(frozen=True, slots=True)
class CircleG(Node):
    x: Number
    y: Number
    radius: Number


@dataclass(frozen=True, slots=True)
class PolygonG(Node):
    vertices: tuple[tuple[Number, Number], ...]


Feature = Union[Name, Var, Num, Text, PointG, CircleG, PolygonG]


@dataclass(frozen=True, slots=True)
class Ordered(Node):
    """An ordered event ``predicate(arguments…)``: ``on(?x, ?y)`` is not ``on(?y, ?x)``."""

    predicate: Name
    arguments: tuple[Feature, ...] = ()


@dataclass(frozen=True, slots=True)
class Negated(Node):
    """``not COLUMN``: a condition that must not hold, or an effect that deletes the event."""

    inner: tuple[Feature, ...] | Ordered


@dataclass(frozen=True, slots=True)
class Equality(Node):
    """``?x = FEATURE`` or, ``negated``, ``?x != FEATURE``: a condition on the bindings."""

    left: Var
    right: Feature
    negated: bool = False


Column = Union[tuple[Feature, ...], Ordered, Negated, Equality]
Columns = tuple[Column, ...]


# ---- signs ---------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Param(Node):
    """A declared variable ``?name`` or ``?name: type``."""

    name: str
    type: Name | None = None


@dataclass(frozen=True, slots=True)
class Constraint(Node):
    """``?variable : type`` in a ``where`` clause."""

    variable: str
    type: Name


@dataclass(frozen=True, slots=True)
class Image(Node):
    columns: Columns


@dataclass(frozen=True, slots=True)
class SignificanceDecl(Node):
    params: tuple[Param, ...]
    conditions: Columns
    effects: Columns
    # where the ``=>`` stands: the pretty-printer places comments around an empty matrix by it
    arrow_line: int = field(default=0, compare=False, kw_only=True, repr=False)


SignItem = Union[Image, SignificanceDecl]


@dataclass(frozen=True, slots=True)
class SignDecl(Node):
    name: Name
    isa: tuple[Name, ...] = ()
    items: tuple[SignItem, ...] = ()


# ---- workspace -----------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Bounds(Node):
    low: tuple[Number, Number]
    high: tuple[Number, Number]


@dataclass(frozen=True, slots=True)
class Resolution(Node):
    value: Number


@dataclass(frozen=True, slots=True)
class AgentRadius(Node):
    value: Number


@dataclass(frozen=True, slots=True)
class Wall(Node):
    polygon: PolygonG


@dataclass(frozen=True, slots=True)
class Role(Node):
    """``obstacle_sign NAME`` and friends: which signs play the roles the loader derives from."""

    role: str
    name: Name


WorkspaceItem = Union[Bounds, Resolution, AgentRadius, Wall, Role]


@dataclass(frozen=True, slots=True)
class Workspace(Node):
    items: tuple[WorkspaceItem, ...] = ()


# ---- agents and meanings -------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Arg(Node):
    name: str
    value: Value


@dataclass(frozen=True, slots=True)
class PathOp(Node):
    planner: str
    args: tuple[Arg, ...] = ()


@dataclass(frozen=True, slots=True)
class SkillOp(Node):
    name: Name
    args: tuple[Arg, ...] = ()


@dataclass(frozen=True, slots=True)
class MessageOp(Node):
    args: tuple[Arg, ...] = ()


@dataclass(frozen=True, slots=True)
class DoStep(Node):
    """One sub-action of a decomposed meaning: ``do "move 3"(?a, ?from, ?mid)``."""

    action: Name
    arguments: tuple[Feature, ...] = ()


@dataclass(frozen=True, slots=True)
class MatrixOverride(Node):
    """``matrix { conditions => effects }``: the agent's own version of the causal matrix."""

    conditions: Columns
    effects: Columns


MeaningItem = Union[PathOp, SkillOp, MessageOp, DoStep, MatrixOverride]
Operator = Union[PathOp, SkillOp, MessageOp]


@dataclass(frozen=True, slots=True)
class MeaningDecl(Node):
    action: Name
    params: tuple[Param, ...] = ()
    constraints: tuple[Constraint, ...] = ()
    items: tuple[MeaningItem, ...] = ()


@dataclass(frozen=True, slots=True)
class At(Node):
    place: Name | PointG


@dataclass(frozen=True, slots=True)
class Setting(Node):
    """``param NAME = VALUE``: a cognitive parameter of the agent."""

    name: str
    value: Value


@dataclass(frozen=True, slots=True)
class Can(Node):
    """``can ACTION [where ...]``: what the other members know this agent can do."""

    action: Name
    constraints: tuple[Constraint, ...] = ()


AgentItem = Union[At, MeaningDecl, Setting, Can, SignDecl]


@dataclass(frozen=True, slots=True)
class AgentDecl(Node):
    name: Name
    isa: tuple[Name, ...] = ()
    items: tuple[AgentItem, ...] = ()


# ---- task and files ------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Goal(Node):
    columns: Columns


@dataclass(frozen=True, slots=True)
class Fact(Node):
    columns: Columns


@dataclass(frozen=True, slots=True)
class Include(Node):
    path: str


Statement = Union[Include, Workspace, SignDecl, AgentDecl, Goal, Fact]


@dataclass(frozen=True, slots=True)
class Comment:
    """A ``#`` comment; ``trailing`` when code precedes it on its line."""

    line: int
    column: int
    text: str
    trailing: bool


@dataclass(frozen=True, slots=True)
class Module(Node):
    statements: tuple[Statement, ...] = ()
    filename: str = field(default="<string>", compare=False)
    comments: tuple[Comment, ...] = field(default=(), compare=False, repr=False)
    blank_lines: frozenset[int] = field(default=frozenset(), compare=False, repr=False)


_N = TypeVar("_N", bound=Node)


def maker(cls: type[_N]) -> Callable[..., _N]:
    """A fast positional constructor of a node class: its fields in order, then ``line``,
    ``column`` and ``end_line``; ``maker(Name)("x", 3, 7, 3) == Name("x", line=3, column=7,
    end_line=3)`` (:func:`kb.model.maker`, which sets the slots directly: the parser makes about
    ten nodes per line of input).

    Examples
    --------
    >>> node = maker(Name)("x", 3, 7, 3)
    >>> node == Name("x"), (node.line, node.column, node.end_line)
    (True, (3, 7, 3))
    >>> maker(PointG)(1, 2, 4, 5, 4) == PointG(1, 2)
    True
    """
    positions = ("line", "column", "end_line")
    return model_maker(cls, [f.name for f in fields(cls) if f.name not in positions] + list(positions))


__all__ = [
    "AgentDecl",
    "AgentItem",
    "AgentRadius",
    "Arg",
    "At",
    "Bounds",
    "Can",
    "CircleG",
    "Column",
    "Columns",
    "Comment",
    "Constraint",
    "DoStep",
    "Equality",
    "Fact",
    "Feature",
    "Goal",
    "Image",
    "Include",
    "Negated",
    "Ordered",
    "MatrixOverride",
    "MeaningDecl",
    "MeaningItem",
    "MessageOp",
    "Module",
    "Name",
    "Node",
    "Num",
    "Number",
    "Operator",
    "Param",
    "PathOp",
    "PointG",
    "PolygonG",
    "Resolution",
    "Role",
    "SignDecl",
    "SignItem",
    "SignificanceDecl",
    "Setting",
    "SkillOp",
    "Statement",
    "Text",
    "Value",
    "Var",
    "Wall",
    "Workspace",
    "WorkspaceItem",
    "maker",
]
