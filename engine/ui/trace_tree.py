"""The trace as a rich tree: each record kind shown by its entry of :data:`KIND_VIEWS`.

The tree follows the record tree of :mod:`engine.trace` (agent -> PMA iteration -> M/A/P/S steps
-> operator calls -> activations and recognition -> messages) and keeps long traces readable:
runs of similar records without anything notable below them are collapsed, ``depth`` cuts the
tree, ``agent`` keeps one agent's records (and the messages it sent or got).

Examples
--------
>>> from engine.trace import Trace
>>> from engine.ui.text import render_text
>>> trace = Trace()
>>> run = trace.add("run", "plan the coalition", agents=["A1"])
>>> _ = trace.add("failure", "no plan", parent=run, agent="A1", reason="goal unreachable")
>>> "goal unreachable" in render_text(TraceTree(trace))
True
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from rich.console import Console, ConsoleOptions, RenderResult
from rich.text import Text
from rich.tree import Tree

from engine.trace import Trace, TraceRecord
from engine.ui.text import (
    cells_by_obstacle,
    format_call,
    format_cells,
    format_situation_data,
    measure,
)
from kb.situations import counted, quote_name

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
        lines.append(f"… {counted(len(candidates) - len(shown), 'more candidate')}")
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
        parts.append(f"length {measure(data['length'], 'length')}")
        if data["status"] == "ok":
            parts.append(f"max turn {measure(data['max_turn_deg'], 'angle')}°")
    parts.append(counted(data["expansions"], "expansion"))
    lines = [", ".join(parts)]
    if data["blocking"]:
        per_obstacle = cells_by_obstacle(data["blocking"], data["cells"])
        for name in data["blocking"]:
            cells = per_obstacle.get(name)
            where = f" at cells {format_cells(cells)} ({counted(len(cells), 'cell')})" if cells else ""
            lines.append(f"blocked by {quote_name(name)}{where}")
    if data["reason"] and data["status"] != "ok":
        lines.append(data["reason"])
    return lines


def _activation_details(record: TraceRecord, limit: int) -> list[str]:
    data = record.data
    return [f"{data['source']} → {quote_name(data['target'])} ({measure(data['value'], 'activation')})"]


def _recognition_details(record: TraceRecord, limit: int) -> list[str]:
    features, actualised = record.data["features"], record.data["actualised"]
    lines = []
    if features:
        more = f", … {len(features) - limit} more" if len(features) > limit else ""
        lines.append(f"features: {', '.join(features[:limit])}{more}")
    signs = ", ".join(f"{quote_name(a['sign'])} {measure(a['value'], 'activation')}" for a in actualised)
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
    lines = [("ok" if data["ok"] else "FAILED") + f", makespan {measure(data['makespan'], 'duration')}"]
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
            walk(target, f"{text} → {quote_name(target)} ({measure(value, 'activation')})", seen | {target})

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
    >>> from engine.ui.text import render_text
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
            own_context[record.id] = involves[record.id] is True or (parent is not None and own_context[parent])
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
                node.add(Text(f"… {counted(hidden, 'record')} below (raise the depth to see them)", style="dim"))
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
        edges = [(str(r.data.get("source")), str(r.data.get("target")), r.data.get("value")) for r in records]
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
        title = f"trace: {counted(len(self.trace), 'record')}"
        if self.agent is not None:
            title += f", agent {self.agent}"
        top = Tree(Text(title, style="bold"))
        self._add_children(top, None, 1)
        if not self._children(None):
            top.add(Text("no records" if self.agent is None else f"no records of {self.agent}", style="dim"))
        return top

    def __rich_console__(self, console: Console, options: ConsoleOptions) -> RenderResult:
        yield self.tree()


__all__ = ["CANDIDATES_SHOWN", "KIND_VIEWS", "KindView", "TraceTree"]
