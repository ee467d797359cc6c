"""Rich renderables for people: the trace as a tree, the plan report, a sign's components.

Every object renders itself (``console.print(TraceTree(trace))``); nothing here prints on its own
or reads files. A command that prints a report imports what it prints from here: the renderables
(:class:`PlanReport`, :class:`SignView`, and :class:`~engine.ui.trace_tree.TraceTree`, which
lives in :mod:`engine.ui.trace_tree`) and the console to print them on
(:func:`~engine.ui.text.report_console`, :func:`~engine.ui.text.render_text`). The text
formatters the renderables share are :mod:`engine.ui.text`'s, imported from there.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

from rich.console import Console, ConsoleOptions, Group, RenderResult
from rich.table import Table
from rich.text import Text
from rich.tree import Tree

from engine.ui.text import (
    format_call,
    format_column,
    format_event_data,
    format_feature,
    format_matrix,
    measure,
    render_text,
    report_console,
)
from engine.ui.trace_tree import TraceTree
from kb.hierarchy import operator_label
from kb.model import Meaning, Parameter, Sign, Significance
from kb.situations import counted, quote_name

if TYPE_CHECKING:
    from engine.result import CoalitionResult


# ---- the plan report --------------------------------------------------------------------------


class PlanReport:
    """The coalition's plan for people: outcome, each agent's steps, messages, simulation.

    Examples
    --------
    ``console.print(PlanReport(plan_coalition(world)))``
    """

    def __init__(self, result: CoalitionResult) -> None:
        self.result = result

    def _agent_table(self, agent: str, steps: Sequence[Any]) -> Table:
        # Four columns so the table stays readable in an 80-column terminal: the operator and the
        # path figures go under the action, the goal events it serves are in the "why" sentence.
        table = Table(title=f"{agent}: {counted(len(steps), 'step')}", title_justify="left", expand=False)
        table.add_column("step", no_wrap=True)
        table.add_column("time", justify="right", no_wrap=True)
        table.add_column("action", overflow="fold", ratio=3)
        table.add_column("why", overflow="fold", ratio=2)
        messages = {m.id: m for m in self.result.messages}
        agents = set(self.result.world.agent_names)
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
            action = Text(call)
            action.append(f"\n{operator}", style="dim")
            start, end = measure(step.start, "clock"), measure(step.end, "clock")
            when = start if step.end == step.start else f"{start}–{end}"
            table.add_row(step.id, when, action, step.reason)
        return table

    def _message_table(self) -> Table:
        table = Table(title="messages", title_justify="left")
        for column in ("id", "from → to", "request", "effect", "why", "answer"):
            table.add_column(column, overflow="fold")
        for message in self.result.messages:
            table.add_row(
                f"m{message.id}",
                f"{message.sender} → {message.receiver}",
                format_call(message.action, message.args),
                " | ".join(format_event_data(e) for e in message.effect),
                message.reason,
                ("accepted" if message.accepted else "refused") + (f": {message.answer}" if message.answer else ""),
            )
        return table

    def renderables(self) -> list[Any]:
        result = self.result
        parts: list[Any] = []
        headline = Text()
        if result.success:
            headline.append("✔ plan found", style="bold green")
        else:
            headline.append("✘ no plan", style="bold red")
        if result.reason:
            headline.append(f": {result.reason}")
        parts.append(headline)
        for agent, steps in result.steps.items():
            parts.append(self._agent_table(agent, steps))
        if result.messages:
            parts.append(self._message_table())
        if result.destroyed:
            parts.append(Text("destroyed: " + ", ".join(quote_name(n) for n in result.destroyed)))
        simulation = result.simulation
        if simulation is not None:
            line = Text("simulation: ")
            if simulation.ok:
                line.append("ok", style="green")
            else:
                line.append("FAILED", style="bold red")
            line.append(f", makespan {measure(simulation.makespan, 'duration')}")
            arrived = [a for a, inside in simulation.in_goal.items() if inside]
            if simulation.in_goal:
                line.append(f", in the goal area: {', '.join(arrived) or 'nobody'}")
            parts.append(line)
            for problem in simulation.problems:
                parts.append(Text(f"  problem: {problem}", style="red"))
        return parts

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
    "report_console",
]
