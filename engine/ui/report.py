"""The plan report as data (lines and tables of styled text), and that data written as plain text.

:func:`plan_report_blocks` says what the report shows; :class:`engine.ui.viewer.PlanReport` draws
the blocks with rich, on a terminal or at a given width. Piped output needs none of rich's
layout (nothing wraps at :data:`~engine.ui.text.PIPE_WIDTH` columns), and rich takes a good
part of a ``plan``'s start-up to import: :func:`plain_report` writes the same bytes rich would
on such an output, or answers None when it cannot be sure to (a cell rich would read as markup
or an emoji code, a character whose width it measures otherwise, a line that would wrap), and
the caller draws with rich. Nothing here imports rich or prints.

Examples
--------
>>> table = ReportTable("A1: 1 step", (ReportColumn("step"), ReportColumn("time", justify="right")),
...                     ((Styled((("A1.1", ""),)), "0.0"),))
>>> text = plain_report([Styled((("✔ plan found", "bold green"),)), table])
>>> print(text.replace(" \\n", "·\\n"), end="")  # the title is padded to the table's width
✔ plan found
A1: 1 step    ·
┏━━━━━━┳━━━━━━┓
┃ step ┃ time ┃
┡━━━━━━╇━━━━━━┩
│ A1.1 │  0.0 │
└──────┴──────┘
"""

from __future__ import annotations

import builtins
import os
import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from engine.ui.text import PIPE_WIDTH, format_call, format_event_data, measure
from kb.situations import counted, quote_name

if TYPE_CHECKING:
    from engine.result import CoalitionResult


@dataclass(frozen=True)
class Styled:
    """Text shown as it is (never read as markup), in pieces each with a rich style ('' none),
    under ``style``, the style of the whole."""

    spans: tuple[tuple[str, str], ...]
    style: str = ""

    @property
    def plain(self) -> str:
        return "".join(text for text, _ in self.spans)


# A cell is Styled text, or a str that rich reads as console markup (with emoji codes)
Cell = Styled | str


@dataclass(frozen=True)
class ReportColumn:
    """A table column, with rich's ``Table.add_column`` options of the same names."""

    header: str
    justify: str = "left"
    no_wrap: bool = False
    overflow: str = "ellipsis"
    ratio: int | None = None


@dataclass(frozen=True)
class ReportTable:
    """A table with its title above it, left-justified."""

    title: str
    columns: tuple[ReportColumn, ...]
    rows: tuple[tuple[Cell, ...], ...]


Block = Styled | ReportTable


def _agent_table(result: CoalitionResult, agent: str, steps: Sequence[Any]) -> ReportTable:
    # Four columns so the table stays readable in an 80-column terminal: the operator and the
    # path figures go under the action, the goal events it serves are in the "why" sentence.
    columns = (
        ReportColumn("step", no_wrap=True),
        ReportColumn("time", justify="right", no_wrap=True),
        ReportColumn("action", overflow="fold", ratio=3),
        ReportColumn("why", overflow="fold", ratio=2),
    )
    messages = {m.id: m for m in result.messages}
    agents = set(result.world.agent_names)
    rows = []
    for step in steps:
        operator = step.operator
        call = format_call(step.action, step.args)
        message = messages.get(step.message_id) if step.message_id is not None else None
        if step.kind in ("message", "wait") and message is not None:
            # "ask A2: destroy(obstacle 2, place Y3)" / "wait for m0": who does what, then how
            helper = message.receiver
            request = format_call(message.action, [(k, v) for k, v in message.args if v not in agents])
            if step.kind == "message":
                call, operator = f"ask {helper}: {request}", f"message m{step.message_id}"
            else:
                call, operator = f"wait for m{step.message_id}", f"until {helper}: {request}"
        elif step.message_id is not None:
            operator += f" (asked in m{step.message_id})"
        if step.kind == "move" and step.path:
            operator += f" · {measure(step.length, 'length')}"
            if step.max_turn_deg:
                operator += f" ∠{measure(step.max_turn_deg, 'mark')}°"
            if step.detour is not None:
                operator += f"\n{step.detour.text()}"
        action = Styled(((call, ""), (f"\n{operator}", "dim")))
        start, end = measure(step.start, "clock"), measure(step.end, "clock")
        when = start if step.end == step.start else f"{start}–{end}"
        rows.append((step.id, when, action, step.reason))
    return ReportTable(f"{agent}: {counted(len(steps), 'step')}", columns, tuple(rows))


def _message_table(result: CoalitionResult) -> ReportTable:
    headers = ("id", "from → to", "request", "effect", "why", "answer")
    rows = tuple(
        (
            f"m{message.id}",
            f"{message.sender} → {message.receiver}",
            format_call(message.action, message.args),
            " | ".join(format_event_data(e) for e in message.effect),
            message.reason,
            ("accepted" if message.accepted else "refused") + (f": {message.answer}" if message.answer else ""),
        )
        for message in result.messages
    )
    return ReportTable("messages", tuple(ReportColumn(h, overflow="fold") for h in headers), rows)


def plan_report_blocks(result: CoalitionResult) -> list[Block]:
    """What the plan report shows, top to bottom: outcome, each agent's steps, messages,
    destroyed obstacles, simulation.

    Examples
    --------
    ``plain_report(plan_report_blocks(plan_coalition(world)))``
    """
    blocks: list[Block] = []
    outcome = ("✔ plan found", "bold green") if result.success else ("✘ no plan", "bold red")
    blocks.append(Styled((outcome, (f": {result.reason}", ""))) if result.reason else Styled((outcome,)))
    for agent, steps in result.steps.items():
        blocks.append(_agent_table(result, agent, steps))
    if result.messages:
        blocks.append(_message_table(result))
    if result.destroyed:
        blocks.append(Styled((("destroyed: " + ", ".join(quote_name(n) for n in result.destroyed), ""),)))
    simulation = result.simulation
    if simulation is not None:
        verdict = ("ok", "green") if simulation.ok else ("FAILED", "bold red")
        spans = [("simulation: ", ""), verdict, (f", makespan {measure(simulation.makespan, 'duration')}", "")]
        arrived = [a for a, inside in simulation.in_goal.items() if inside]
        if simulation.in_goal:
            spans.append((f", in the goal area: {', '.join(arrived) or 'nobody'}", ""))
        blocks.append(Styled(tuple(spans)))
        for problem in simulation.problems:
            blocks.append(Styled(((f"  problem: {problem}", ""),), style="red"))
    return blocks


# ---- plain text, as rich writes it on a non-terminal output -------------------------------------

# Characters rich measures one column wide, besides printable ASCII: the report's own symbols.
# Text with any other character (a sign name in another script, a combining accent, a control
# character rich would strip) is left to rich, which measures it with its own table.
_ONE_COLUMN = frozenset(" ✔✘→·∠°–")
# What rich would read in a str cell or title as markup (``[bold]``) or an emoji code (``:smile:``)
_MARKUP_OR_EMOJI = re.compile(r"\[|:\S*?:")
# rich's HEAVY_HEAD box: its borders (left, line, between columns, right) and column separators
_TOP, _BELOW_HEAD, _BOTTOM = ("┏", "━", "┳", "┓"), ("┡", "━", "╇", "┩"), ("└", "─", "┴", "┘")
_HEAD_VERTICAL, _BODY_VERTICAL = "┃", "│"
# a line of text longer than this might come near the width and wrap: left to rich
_LONGEST_LINE = PIPE_WIDTH // 2


def _measurable(text: str) -> bool:
    return all(" " <= c <= "~" or c in _ONE_COLUMN for c in text.replace("\n", ""))


def _literal(cell: Cell) -> str | None:
    """The text rich shows for ``cell``, or None when rich would read it otherwise than as is."""
    text = cell.plain if isinstance(cell, Styled) else cell
    if not isinstance(cell, Styled) and _MARKUP_OR_EMOJI.search(text):
        return None
    if not _measurable(text) or any(len(line) > _LONGEST_LINE for line in text.split("\n")):
        return None
    return text


def _literals(cells: Sequence[Cell]) -> list[str] | None:
    """The text rich shows for each cell, or None when it would read one of them otherwise."""
    texts = [_literal(cell) for cell in cells]
    return None if None in texts else [text for text in texts if text is not None]


def _border(corners: tuple[str, str, str, str], widths: list[int]) -> str:
    left, line, between, right = corners
    return left + between.join(line * width for width in widths) + right + "\n"


def _plain_table(table: ReportTable) -> str | None:
    header = _literals([column.header for column in table.columns])
    rows = [_literals(row) for row in table.rows]
    title = _literal(table.title)
    if title is None or header is None:
        return None
    lines_of = []
    for row in rows:
        if row is None:
            return None
        lines_of.append([text.split("\n") for text in row])
    header_lines = [name.split("\n") for name in header]
    widths = []  # as rich measures them: the longest line of the column, and a space on each side
    for index, names in enumerate(header_lines):
        widths.append(max(len(line) for cells in [names, *(row[index] for row in lines_of)] for line in cells) + 2)
    table_width = sum(widths) + len(widths) + 1
    if table_width > PIPE_WIDTH or len(title) > table_width or "\n" in title:
        return None

    def row_lines(texts: list[list[str]], vertical: str) -> list[str]:
        height = max(len(lines) for lines in texts)
        out = []
        for number in range(height):
            parts = []
            for lines, width, column in zip(texts, widths, table.columns):
                line = lines[number] if number < len(lines) else ""
                if column.justify == "right":  # rich drops a right-justified line's trailing spaces
                    parts.append(f" {line.rstrip().rjust(width - 2)} ")
                else:
                    parts.append(f" {line.ljust(width - 2)} ")
            out.append(vertical + vertical.join(parts) + vertical + "\n")
        return out

    text = [title.ljust(table_width) + "\n"] if title else []  # rich shows no empty title
    text.append(_border(_TOP, widths))
    text += row_lines(header_lines, _HEAD_VERTICAL)
    text.append(_border(_BELOW_HEAD, widths))
    for cells in lines_of:
        text += row_lines(cells, _BODY_VERTICAL)
    text.append(_border(_BOTTOM, widths))
    return "".join(text)


def plain_report(blocks: Sequence[Block]) -> str | None:
    """The blocks as rich prints them on a non-terminal output :data:`PIPE_WIDTH` columns wide
    (no colours, every table as wide as its content), or None when rich might print them
    otherwise (see the module documentation): then print them with rich.

    Examples
    --------
    >>> plain_report([Styled((("simulation: ", ""), ("ok", "green")))])
    'simulation: ok\\n'
    >>> plain_report([ReportTable("t", (ReportColumn("a"),), (("[bold]x[/bold]",),))]) is None
    True
    """
    parts = []
    for block in blocks:
        if isinstance(block, ReportTable):
            table = _plain_table(block)
            if table is None:
                return None
            parts.append(table)
        else:
            line = _literal(block)
            if line is None:
                return None
            parts.append(line + "\n")
    return "".join(parts)


def prints_plain(stream: Any, width: int | None) -> bool:
    """Whether rich would print a report on ``stream`` as plain text :data:`PIPE_WIDTH` wide
    (``width`` None, as :func:`engine.ui.text.report_console` makes it): not a terminal, and
    nothing in the environment that makes rich treat it as one or write otherwise.

    rich treats an output as a terminal when ``TTY_COMPATIBLE=1`` or ``FORCE_COLOR`` is set to
    something (unless ``TTY_COMPATIBLE=0``), writes ASCII boxes to an encoding other than UTF,
    and renders for a notebook inside IPython; Windows consoles have their own rules.

    Examples
    --------
    >>> import io
    >>> prints_plain(io.StringIO(), None), prints_plain(io.StringIO(), 80)
    (True, False)
    """
    if width is not None or sys.platform == "win32" or hasattr(builtins, "get_ipython"):
        return False
    try:
        if stream.isatty():
            return False
    except (AttributeError, ValueError):
        return False
    compatible = os.environ.get("TTY_COMPATIBLE", "")
    if compatible == "1" or (compatible != "0" and os.environ.get("FORCE_COLOR")):
        return False
    encoding = (getattr(stream, "encoding", None) or "utf-8").lower()
    return encoding.startswith("utf")


__all__ = [
    "Block",
    "Cell",
    "ReportColumn",
    "ReportTable",
    "Styled",
    "plain_report",
    "plan_report_blocks",
    "prints_plain",
]
