"""Rich renderables for people: the trace as a tree, the plan report, a sign's components.

Every object renders itself (``console.print(TraceTree(trace))``); nothing here prints on its own
or reads files. A command that prints a report imports what it prints from here: the renderables
(:class:`PlanReport`, :class:`SignView`, and :class:`~engine.ui.trace_tree.TraceTree`, which
lives in :mod:`engine.ui.trace_tree`) and the console to print them on
(:func:`~engine.ui.text.report_console`, :func:`~engine.ui.text.render_text`). The text
formatters the renderables share are :mod:`engine.ui.text`'s, imported from there.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

from rich.console import Console, ConsoleOptions, Group, RenderResult
from rich.table import Table
from rich.text import Text
from rich.tree import Tree

from engine.ui.report import ReportTable, Styled, plan_report_blocks
from engine.ui.text import (
    format_column,
    format_feature,
    format_matrix,
    render_text,
    report_console,
)
from engine.ui.trace_tree import TraceTree
from kb.hierarchy import operator_label
from kb.model import Meaning, Parameter, Sign, Significance
from kb.situations import quote_name

if TYPE_CHECKING:
    from engine.result import CoalitionResult


# ---- the plan report --------------------------------------------------------------------------


def rich_text(styled: Styled) -> Text:
    """A report's styled text as a rich Text (its pieces never read as markup)."""
    text = Text(style=styled.style)
    for part, style in styled.spans:
        text.append(part, style=style or None)
    return text


def rich_table(table: ReportTable) -> Table:
    """A report's table drawn by rich, its title above it on the left."""
    drawn = Table(title=table.title, title_justify="left", expand=False)
    for column in table.columns:
        drawn.add_column(
            column.header,
            justify=column.justify,  # type: ignore[arg-type]
            no_wrap=column.no_wrap,
            overflow=column.overflow,  # type: ignore[arg-type]
            ratio=column.ratio,
        )
    for row in table.rows:
        drawn.add_row(*(rich_text(cell) if isinstance(cell, Styled) else cell for cell in row))
    return drawn


class PlanReport:
    """The coalition's plan for people: outcome, each agent's steps, messages, simulation
    (what :func:`engine.ui.report.plan_report_blocks` says, drawn with rich).

    Examples
    --------
    ``console.print(PlanReport(plan_coalition(world)))``
    """

    def __init__(self, result: CoalitionResult) -> None:
        self.result = result

    def renderables(self) -> list[Any]:
        return [
            rich_table(block) if isinstance(block, ReportTable) else rich_text(block)
            for block in plan_report_blocks(self.result)
        ]

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        yield Group(*self.renderables())


# ---- a sign ------------------------------------------------------------------------------------


def _parameters(parameters: Iterable[Parameter]) -> str:
    return ", ".join(f"?{p.name}" + (f": {quote_name(p.type)}" if p.type else "") for p in parameters)


def format_significance(significance: Significance) -> str:
    """``move(?a: agent, ?from: place, ?to: place): ?a, ?from => ?a, ?to``."""
    return f"{significance.action}({_parameters(significance.parameters)}): {format_matrix(significance.matrix)}"


def format_meaning(meaning: Meaning) -> str:
    """``A2: destroy(?o: obstacle) where ?o : ot1 -> skill destroy``."""
    text = f"{meaning.agent}: {meaning.action}"
    if meaning.parameters:
        text += f"({_parameters(meaning.parameters)})"
    for constraint in meaning.constraints:
        text += f" where ?{constraint.variable} : {quote_name(constraint.type)}"
    if meaning.operator is not None:
        text += " → " + operator_label(meaning.operator)
    else:
        text += " → " + "; ".join(
            f"{quote_name(call.action)}({', '.join(format_feature(f) for f in call.arguments)})"
            for call in meaning.steps
        )
    if meaning.matrix is not None:
        text += f"  [{format_matrix(meaning.matrix)}]"
    return text


class SignView:
    """A sign's components as a tree: image matrices with their columns, significance, meanings.

    Examples
    --------
    >>> from kb.model import CausalMatrix, SignLink
    >>> sign = Sign("obstacle 1", isa=("obstacle",),
    ...             image=(CausalMatrix(((SignLink("place X6"),), (SignLink("ot1"),))),))
    >>> '"place X6" | ot1' in render_text(SignView(sign))
    True
    """

    def __init__(self, sign: Sign) -> None:
        self.sign = sign

    def tree(self) -> Tree:
        sign = self.sign
        title = Text(quote_name(sign.name), style="bold")
        if sign.isa:
            title.append(" : " + ", ".join(quote_name(n) for n in sign.isa), style="cyan")
        top = Tree(title)
        if sign.image:
            image = top.add(Text("image", style="green"))
            for index, matrix in enumerate(sign.image, 1):
                node = image.add(f"matrix {index}: {format_matrix(matrix)}")
                for number, column in enumerate(matrix.columns, 1):
                    node.add(Text(f"column {number}: {format_column(column)}", style="dim"))
        if sign.significance:
            branch = top.add(Text("significance", style="yellow"))
            for significance in sign.significance:
                branch.add(format_significance(significance))
        if sign.meanings:
            branch = top.add(Text("personal meanings", style="magenta"))
            for meaning in sign.meanings:
                branch.add(format_meaning(meaning))
        if not (sign.image or sign.significance or sign.meanings):
            top.add(Text("no image, significance or meaning", style="dim"))
        return top

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        yield self.tree()


# TraceTree, report_console and render_text are imported from here by the commands that print
# reports (see the module's docstring); their homes are engine.ui.trace_tree and engine.ui.text.
__all__ = [
    "PlanReport",
    "SignView",
    "TraceTree",
    "format_meaning",
    "format_significance",
    "render_text",
    "rich_table",
    "rich_text",
    "report_console",
]
