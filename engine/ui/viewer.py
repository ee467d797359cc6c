"""Rich renderables for people: the trace as a tree, the plan report, a sign's components.

Every object renders itself (``console.print(TraceTree(trace))``); nothing here prints on its own
or reads files. The trace tree follows the record tree of :mod:`engine.trace` (agent -> PMA
iteration -> M/A/P/S steps -> operator calls -> activations and recognition -> messages) and keeps
long traces readable: runs of similar records without anything notable below them are collapsed,
``depth`` cuts the tree, ``agent`` keeps one agent's records (and the messages it sent or got).

Examples
--------
>>> from engine.trace import Trace
>>> trace = Trace()
>>> run = trace.add("run", "plan the coalition", agents=["A1"])
>>> _ = trace.add("failure", "no plan", parent=run, agent="A1", reason="goal unreachable")
>>> "goal unreachable" in render_text(TraceTree(trace))
True
"""

from __future__ import annotations

import io
import sys
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from rich.console import Console, ConsoleOptions, Group, RenderResult
from rich.table import Table
from rich.text import Text
from rich.tree import Tree

from engine.trace import Trace, TraceRecord
from kb.model import (
    CausalMatrix,
    Circle,
    Column,
    Feature,
    Literal,
    Meaning,
    Operator,
    Pattern,
    Point,
    Polygon,
    Sign,
    Significance,
    SignLink,
    Variable,
)
from kb.situations import Atom, format_event, quote_name

if TYPE_CHECKING:
    from engine.result import CoalitionResult

# ---- plain-text formatting shared with explain and the REPL ------------------------------------


def _plural(count: int, word: str, plural: str | None = None) -> str:
    """``1 record``, ``2 records``, ``0 records``.

    Examples
    --------
    >>> _plural(1, "record"), _plural(3, "match", "matches")
    ('1 record', '3 matches')
    """
    return f"{count} {word if count == 1 else plural or word + 's'}"


def _number(value: float) -> str:
    """Integers without a trailing ``.0``, other numbers with at most three decimals."""
    as_float = float(value)
    if as_float.is_integer():
        return str(int(as_float))
    return f"{as_float:.3f}".rstrip("0")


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
        return f'"{value}"' if isinstance(value, str) else _number(value)
    if isinstance(feature, Point):
        return f"point({_number(feature.x)}, {_number(feature.y)})"
    if isinstance(feature, Circle):
        return f"circle({_number(feature.x)}, {_number(feature.y)}, {_number(feature.radius)})"
    if isinstance(feature, Polygon):
        corners = ", ".join(f"({_number(x)},{_number(y)})" for x, y in feature.vertices)
        return f"polygon({corners})"
    return str(feature)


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


def format_operator(operator: Operator) -> str:
    """``path lian(alpha=30, delta=4)``, ``skill destroy``, ``message``.

    Examples
    --------
    >>> format_operator(Operator("path", "lian", (("alpha", 30), ("delta", 4))))
    'path lian(alpha=30, delta=4)'
    """
    head = "message" if operator.kind == "message" else f"{operator.kind} {operator.name}"
    if not operator.arguments:
        return head
    arguments = ", ".join(
        f"{key}={_number(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else value}"
        for key, value in operator.arguments
    )
    return f"{head}({arguments})"


def _pairs(args: Any) -> list[tuple[str, str]]:
    """Bindings as (variable, sign) pairs from a mapping or a sequence of pairs."""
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
    return f"{action}({', '.join(quote_name(sign) for _, sign in _pairs(args))})"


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


def _value(value: Any) -> str:
    try:
        return f"{float(value):.2f}"
    except (TypeError, ValueError):
        return str(value)


# ---- the trace tree ----------------------------------------------------------------------------

# Candidates listed per M-step record (the chosen one is always among them).
CANDIDATES_SHOWN = 4

# The lines under a record's headline from its data (typed by its kind, see engine.trace), with
# at most ``limit`` items of a list.
Details = Callable[[TraceRecord, int], list[str]]


def _no_details(record: TraceRecord, limit: int) -> list[str]:
    return []


def _run_details(record: TraceRecord, limit: int) -> list[str]:
    agents = record.data["agents"]
    return ["agents: " + ", ".join(agents)] if agents else []


def _situation_details(record: TraceRecord, limit: int) -> list[str]:
    return [
        "start: " + format_situation_data(record.data["start"], limit),
        "goal:  " + format_situation_data(record.data["goal"], limit),
    ]


def _m_step_details(record: TraceRecord, limit: int) -> list[str]:
    candidates, chosen = record.data["candidates"], record.data["chosen"]
    # The chosen candidate always shows; the others up to a few, ranked as recorded.
    shown = list(range(min(len(candidates), CANDIDATES_SHOWN)))
    if 0 <= chosen < len(candidates) and chosen not in shown:
        shown = shown[:-1] + [chosen]
    lines = []
    for index in sorted(shown):
        candidate = candidates[index]
        mark = "✔" if index == chosen else "·"
        lines.append(f"{mark} {format_call(candidate['action'], candidate['args'])}  covers {candidate['coverage']}")
    if len(candidates) > len(shown):
        lines.append(f"… {_plural(len(candidates) - len(shown), 'more candidate')}")
    if not candidates:
        lines.append("no candidates")
    return lines


def _a_step_details(record: TraceRecord, limit: int) -> list[str]:
    data = record.data
    lines = []
    if "action" in data:  # absent when a member takes a plan with requests because asking is faster
        call = format_call(data["action"], data.get("args", {}))
        known = call in record.summary
        helper = data.get("helper")
        if data["meaning"] == "message":
            if not (known and helper and helper in record.summary):
                lines.append(f"{call}: no own meaning, ask {helper}")
        elif not known:
            lines.append(f"{call}: own meaning")
    if data["reason"]:
        lines.append(f"why: {data['reason']}")
    return lines


def _p_step_details(record: TraceRecord, limit: int) -> list[str]:
    call = format_call(record.data["action"], record.data["args"])
    lines = [] if call in record.summary else ["regress " + call]
    lines.append("new goal: " + format_situation_data(record.data["goal"], limit))
    return lines


def _s_step_details(record: TraceRecord, limit: int) -> list[str]:
    path = record.data["activation_path"]
    return ["activation: " + " → ".join(path)] if path else []


def _operator_details(record: TraceRecord, limit: int) -> list[str]:
    data = record.data
    parts = [data["operator"], f"status {data['status']}"]
    if data["length"]:
        parts.append(f"length {data['length']:.2f}")
        if data["status"] == "ok":
            parts.append(f"max turn {data['max_turn_deg']:.1f}°")
    parts.append(f"{data['expansions']} expansions")
    lines = [", ".join(parts)]
    if data["blocking"]:
        per_obstacle = cells_by_obstacle(data["blocking"], data["cells"])
        for name in data["blocking"]:
            cells = per_obstacle.get(name)
            where = f" at cells {format_cells(cells)} ({len(cells)} cells)" if cells else ""
            lines.append(f"blocked by {quote_name(name)}{where}")
    if data["message"] and data["status"] != "ok":
        lines.append(data["message"])
    return lines


def _activation_details(record: TraceRecord, limit: int) -> list[str]:
    data = record.data
    return [f"{data['source']} → {quote_name(data['target'])} ({_value(data['value'])})"]


def _recognition_details(record: TraceRecord, limit: int) -> list[str]:
    features, actualised = record.data["features"], record.data["actualised"]
    lines = []
    if features:
        more = f", … {len(features) - limit} more" if len(features) > limit else ""
        lines.append(f"features: {', '.join(features[:limit])}{more}")
    signs = ", ".join(f"{quote_name(a['sign'])} {_value(a['value'])}" for a in actualised)
    lines.append("actualised: " + (signs or "nothing"))
    return lines


def _message_details(record: TraceRecord, limit: int) -> list[str]:
    data = record.data
    lines = [f"message {data['id']}: {data['from']} → {data['to']}: {format_call(data['action'], data['args'])}"]
    if data["reason"]:
        lines.append(f"why: {data['reason']}")
    if data["accepted"] is not None:
        lines.append("accepted" if data["accepted"] else "refused")
    return lines


def _failure_details(record: TraceRecord, limit: int) -> list[str]:
    return [record.data["reason"]] if record.data["reason"] else []


def _simulation_details(record: TraceRecord, limit: int) -> list[str]:
    data = record.data
    lines = [("ok" if data["ok"] else "FAILED") + f", makespan {_value(data['makespan'])}"]
    lines.extend(f"problem: {problem}" for problem in data["problems"][:limit])
    return lines


@dataclass(frozen=True)
class KindView:
    """How the tree shows one kind of record.

    ``tag`` and ``style`` start its headline; ``details`` gives the lines under it (in
    ``detail_style``); a ``notable`` record is never hidden in a collapsed run of similar
    siblings; ``shows_agent`` tags the headline with the record's agent.
    """

    tag: str
    style: str
    details: Details
    notable: bool = False
    detail_style: str = ""
    shows_agent: bool = True


KIND_VIEWS: Mapping[str, KindView] = {
    "run": KindView("run", "bold", _run_details),
    "round": KindView("round", "bold blue", _no_details),
    "agent": KindView("agent", "bold magenta", _situation_details, shows_agent=False),
    "pma": KindView("PMA", "bold cyan", _situation_details),
    "m_step": KindView("M-step", "cyan", _m_step_details),
    "a_step": KindView("A-step", "cyan", _a_step_details),
    "p_step": KindView("P-step", "cyan", _p_step_details),
    "s_step": KindView("S-step", "cyan", _s_step_details),
    "operator": KindView("operator", "yellow", _operator_details, notable=True),
    "activation": KindView("activation", "green", _activation_details),
    "recognition": KindView("recognition", "bold green", _recognition_details, notable=True),
    "message": KindView("message", "bold magenta", _message_details, notable=True),
    "belief": KindView("belief", "bold", _no_details),
    "failure": KindView("failure", "bold red", _failure_details, notable=True, detail_style="red"),
    "simulation": KindView("simulation", "bold blue", _simulation_details, notable=True),
}


def _details(record: TraceRecord, limit: int) -> list[str]:
    """The lines under a record's headline that add something to it."""
    lines = KIND_VIEWS[record.kind].details(record, limit)
    # A line that only repeats (part of) the headline's summary adds nothing.
    summary = record.summary.strip()
    return [line for line in lines if line and line.removeprefix("why: ").strip() not in summary]


def _chains(edges: Sequence[tuple[str, str, Any]], limit: int) -> list[str]:
    """Maximal source -> target chains through the given activation edges, in record order."""
    outgoing: dict[str, list[tuple[str, Any]]] = {}
    targets = set()
    for source, target, value in edges:
        outgoing.setdefault(source, []).append((target, value))
        targets.add(target)
    starts = list(dict.fromkeys(s for s, _, _ in edges if s not in targets)) or [edges[0][0]]
    chains: list[str] = []

    def walk(node: str, text: str, seen: frozenset[str]) -> None:
        if len(chains) >= limit:
            return
        following = [(t, v) for t, v in outgoing.get(node, ()) if t not in seen]
        if not following:
            chains.append(text)
            return
        for target, value in following:
            walk(target, f"{text} → {quote_name(target)} ({_value(value)})", seen | {target})

    for start in starts:
        walk(start, start, frozenset((start,)))
    return chains


class TraceTree:
    """The trace as a rich tree.

    Parameters
    ----------
    trace
        The run's trace.
    depth
        Number of levels shown (1: the top records only, 0: only how many there are); None
        shows everything.
    agent
        Keep only this agent's records, the messages it sent or received, and the records above
        them.
    root
        Show only the subtree of this record id.
    collapse
        Runs of more than this many similar sibling records (same kind, nothing notable below)
        are shown as their first two, a ``… n similar`` line and their last one.
    limit
        At most this many items of a list (candidates, events, features) per record.

    Examples
    --------
    >>> trace = Trace()
    >>> _ = trace.add("s_step", "A1 moves", agent="A1", action="move", args={"a": "A1"},
    ...               activation_path=["I move", "path lian"])
    >>> "I move → path lian" in render_text(TraceTree(trace))
    True
    """

    def __init__(
        self,
        trace: Trace,
        *,
        depth: int | None = None,
        agent: str | None = None,
        root: int | None = None,
        collapse: int = 4,
        limit: int = 8,
    ) -> None:
        if depth is not None and depth < 0:
            raise ValueError(f"depth must be at least 0, got {depth}")
        if root is not None and not 0 <= root < len(trace):
            raise ValueError(f"the trace has no record {root} (ids 0–{len(trace) - 1})")
        self.trace = trace
        self.depth = depth
        self.agent = agent
        self.root = root
        self.collapse = max(collapse, 3)
        self.limit = limit
        self._visible, self._own_below = self._visibility()
        self._notable = self._notability()

    # -- which records are shown

    def _involves(self, record: TraceRecord) -> bool | None:
        """True: the agent's own record; False: another agent's; None: neutral."""
        if record.kind == "message" and self.agent in (record.data.get("from"), record.data.get("to")):
            return True
        if record.agent is None:
            return None
        return record.agent == self.agent

    def _visibility(self) -> tuple[list[bool], list[bool]]:
        """Which records are shown, and which have one of the agent's own records below them.

        Another agent's records are hidden with their subtrees, except the agent's own records
        inside them (a message it received), which are lifted up to the nearest shown record.
        """
        records = list(self.trace)
        if self.agent is None:
            return [True] * len(records), [True] * len(records)
        involves = [self._involves(r) for r in records]
        # Children always have larger ids than their parent: one pass up, one pass down.
        own_below = [flag is True for flag in involves]
        for record in reversed(records):
            if own_below[record.id] and record.parent is not None:
                own_below[record.parent] = True
        own_context = [False] * len(records)
        visible = [False] * len(records)
        for record in records:
            if involves[record.id] is False:
                continue
            parent = record.parent
            own_context[record.id] = involves[record.id] is True or (
                parent is not None and own_context[parent]
            )
            visible[record.id] = own_context[record.id] or own_below[record.id]
        return visible, own_below

    def _notability(self) -> list[bool]:
        notable = [False] * len(self.trace)
        for record in reversed(list(self.trace)):
            if KIND_VIEWS[record.kind].notable:
                notable[record.id] = True
            if notable[record.id] and record.parent is not None:
                notable[record.parent] = True
        return notable

    def _children(self, record_id: int | None) -> list[TraceRecord]:
        candidates = self.trace.roots() if record_id is None else self.trace.children(record_id)
        shown: list[TraceRecord] = []
        for record in candidates:
            if self._visible[record.id]:
                shown.append(record)
            elif self._own_below[record.id]:
                shown.extend(self._children(record.id))
        return shown

    # -- rendering

    def _label(self, record: TraceRecord) -> Text:
        view = KIND_VIEWS[record.kind]
        tag, style = view.tag, view.style
        text = Text()
        summary = record.summary
        first, _, rest = summary.partition(" ")
        if first.lower().rstrip(":") == tag.lower():
            # "round 1: ..." needs no "round" tag before it: its first word is styled instead
            tag, summary = first, rest
        text.append(tag, style=style)
        if record.agent and view.shows_agent:
            text.append(f" [{record.agent}]", style="magenta")
        text.append(" ")
        text.append(summary)
        text.append(f"  #{record.id}", style="dim")
        for line in _details(record, self.limit):
            text.append("\n  ")
            text.append(line, style=view.detail_style)
        return text

    def _count_below(self, record_id: int | None) -> int:
        total = 0
        stack = [record_id]
        while stack:
            children = self._children(stack.pop())
            total += len(children)
            stack.extend(c.id for c in children)
        return total

    def _add_children(self, node: Tree, record_id: int | None, level: int) -> None:
        children = self._children(record_id)
        if self.depth is not None and level > self.depth:
            if children:
                hidden = self._count_below(record_id)
                node.add(Text(f"… {_plural(hidden, 'record')} below (raise the depth to see them)", style="dim"))
            return
        for group in self._groups(children):
            if isinstance(group, Text):
                node.add(group)
                continue
            record = group
            child = node.add(self._label(record))
            self._add_children(child, record.id, level + 1)

    def _groups(self, children: list[TraceRecord]) -> list[TraceRecord | Text]:
        """The children to show: activation runs joined into chains, similar runs collapsed."""
        out: list[TraceRecord | Text] = []
        index = 0
        while index < len(children):
            record = children[index]
            end = index + 1
            if record.kind == "activation" and not self.trace.children(record.id):
                while (
                    end < len(children)
                    and children[end].kind == "activation"
                    and not self.trace.children(children[end].id)
                ):
                    end += 1
                out.append(self._activation_group(children[index:end]))
            else:
                while (
                    end < len(children)
                    and children[end].kind == record.kind
                    and not self._notable[children[end].id]
                    and not self._notable[record.id]
                ):
                    end += 1
                run = children[index:end]
                if len(run) > self.collapse:
                    hidden = run[2:-1]
                    out.extend(run[:2])
                    out.append(
                        Text(
                            f"… {len(hidden)} similar {KIND_VIEWS[record.kind].tag}"
                            f" records (#{hidden[0].id}–#{hidden[-1].id})",
                            style="dim",
                        )
                    )
                    out.append(run[-1])
                else:
                    out.extend(run)
            index = end
        return out

    def _activation_group(self, records: list[TraceRecord]) -> Text:
        edges = [
            (str(r.data.get("source")), str(r.data.get("target")), r.data.get("value"))
            for r in records
        ]
        text = Text()
        text.append("activation", style="green")
        ids = f"#{records[0].id}" + (f"–#{records[-1].id}" if len(records) > 1 else "")
        links = f"{len(records)} link" + ("s" if len(records) > 1 else "")
        text.append(f" spreading, {links}  {ids}", style="dim")
        chains = _chains(edges, self.limit)
        for chain in chains:
            text.append("\n  " + chain)
        total = len(_chains(edges, self.limit + 1))
        if total > len(chains):
            text.append("\n  … more chains", style="dim")
        return text

    def tree(self) -> Tree:
        """The rich :class:`~rich.tree.Tree` (what the console prints)."""
        if self.root is not None:
            top = Tree(self._label(self.trace[self.root]))
            self._add_children(top, self.root, 2)
            return top
        title = f"trace: {len(self.trace)} records"
        if self.agent is not None:
            title += f", agent {self.agent}"
        top = Tree(Text(title, style="bold"))
        self._add_children(top, None, 1)
        if not self._children(None):
            top.add(Text("no records" if self.agent is None else f"no records of {self.agent}", style="dim"))
        return top

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        yield self.tree()


# ---- the plan report --------------------------------------------------------------------------


def format_args(args: Iterable[tuple[str, str]]) -> str:
    return ", ".join(quote_name(sign) for _, sign in args)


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
        table = Table(title=f"{agent}: {_plural(len(steps), 'step')}", title_justify="left", expand=False)
        table.add_column("step", no_wrap=True)
        table.add_column("time", justify="right", no_wrap=True)
        table.add_column("action", overflow="fold", ratio=3)
        table.add_column("why", overflow="fold", ratio=2)
        messages = {m.id: m for m in self.result.messages}
        agents = set(self.result.world.agent_names)
        for step in steps:
            operator = step.operator
            call = f"{step.action}({format_args(step.args)})"
            message = messages.get(step.message_id) if step.message_id is not None else None
            if step.kind in ("message", "wait") and message is not None:
                # "ask A2: destroy(obstacle 2, place Y3)" / "wait for m0": who does what, then how
                helper = message.receiver
                request = f"{message.action}({format_args((k, v) for k, v in message.args if v not in agents)})"
                if step.kind == "message":
                    call, operator = f"ask {helper}: {request}", f"message m{step.message_id}"
                else:
                    call, operator = f"wait for m{step.message_id}", f"until {helper}: {request}"
            elif step.message_id is not None:
                operator += f" (asked in m{step.message_id})"
            if step.kind == "move" and step.path:
                operator += f" · {step.length:.2f}"
                if step.max_turn_deg:
                    operator += f" ∠{step.max_turn_deg:.0f}°"
            action = Text(call)
            action.append(f"\n{operator}", style="dim")
            when = f"{step.start:.1f}" if step.end == step.start else f"{step.start:.1f}–{step.end:.1f}"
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
                f"{message.action}({format_args(message.args)})",
                " | ".join(format_event_data(e) for e in message.effect),
                message.reason,
                ("accepted" if message.accepted else "refused")
                + (f": {message.answer}" if message.answer else ""),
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
            line.append(f", makespan {simulation.makespan:.2f}")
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


def format_significance(significance: Significance) -> str:
    """``move(?a: agent, ?from: place, ?to: place): ?a, ?from => ?a, ?to``."""
    parameters = ", ".join(
        f"?{p.name}" + (f": {quote_name(p.type)}" if p.type else "") for p in significance.parameters
    )
    return f"{significance.action}({parameters}): {format_matrix(significance.matrix)}"


def format_meaning(meaning: Meaning) -> str:
    """``A2: destroy(?o: obstacle) where ?o : ot1 -> skill destroy``."""
    text = f"{meaning.agent}: {meaning.action}"
    if meaning.parameters:
        text += "(" + ", ".join(
            f"?{p.name}" + (f": {quote_name(p.type)}" if p.type else "") for p in meaning.parameters
        ) + ")"
    for constraint in meaning.constraints:
        text += f" where ?{constraint.variable} : {quote_name(constraint.type)}"
    if meaning.operator is not None:
        text += " → " + format_operator(meaning.operator)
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
    stream = file if file is not None else sys.stdout
    if width is None and not (hasattr(stream, "isatty") and stream.isatty()):
        width = PIPE_WIDTH
    return Console(highlight=False, width=width, file=file)


def render_text(renderable: Any, width: int = 100) -> str:
    """A renderable as plain text (for tests, explanations and non-terminal output).

    Examples
    --------
    >>> render_text(Text("hello"))
    'hello\\n'
    """
    console = Console(record=True, width=width, file=io.StringIO(), color_system=None)
    console.print(renderable)
    return console.export_text()


__all__ = [
    "KIND_VIEWS",
    "KindView",
    "PlanReport",
    "SignView",
    "TraceTree",
    "cells_by_obstacle",
    "format_call",
    "format_cells",
    "format_column",
    "format_event_data",
    "format_feature",
    "format_matrix",
    "format_meaning",
    "format_operator",
    "format_significance",
    "format_situation_data",
    "render_text",
]
