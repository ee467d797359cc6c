"""The trace: every PMA step, operator call, activation and message of one run, as a tree.

A :class:`Trace` belongs to one run (never global): the coalition creates it and passes it down.
Record ids are stable: sequential in creation order, and a run is deterministic, so the same
input gives the same ids. Records form a tree through ``parent``.

Record kinds and the keys of their ``data`` (all JSON-ready values; events are sorted lists of
sign names, situations lists of events):

==============  ===============================================================================
kind            data
==============  ===============================================================================
``run``         ``agents``: list of names
``round``       ``number``: planning round of the coalition
``agent``       ``agent``; ``start``, ``goal``: situations
``pma``         ``iteration``; ``start``, ``goal``: situations
``m_step``      ``candidates``: list of {``action``, ``args`` (var -> sign), ``coverage``};
                ``chosen``: index or None
``a_step``      ``action``, ``args``; ``meaning``: ``"own"`` | ``"message"``; ``helper``; ``reason``
``p_step``      ``action``, ``args``; ``goal``: the regressed goal situation
``s_step``      ``action``, ``args``; ``activation_path``: list of str, top-down
                (``["I move", "path lian(alpha=30, delta=4)"]``)
``operator``    ``operator`` (str), ``status``, ``length``, ``max_turn_deg``, ``expansions``,
                ``blocking``: list of obstacle sign names, ``cells``: cells of those obstacles
``activation``  ``source``, ``target``, ``value``
``recognition`` ``features``: list of str; ``actualised``: list of {``sign``, ``value``}
``message``     ``id``, ``from``, ``to``, ``action``, ``args``, ``reason``, ``accepted``
``wait``        ``event``: the awaited event; ``message``: message id
``belief``      ``events``: the events an agent learns from a message; ``source``: the sender
``failure``     ``reason``
``simulation``  ``ok``, ``problems``: list of str, ``makespan``
==============  ===============================================================================

Examples
--------
>>> trace = Trace()
>>> run = trace.add("run", "plan the coalition", agents=["A1"])
>>> step = trace.add("m_step", "move covers 1 goal event", parent=run, agent="A1", chosen=0)
>>> [r.kind for r in trace.children(run)]
['m_step']
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import IO, Any

RECORD_KINDS = frozenset(
    {
        "run",
        "round",
        "agent",
        "pma",
        "m_step",
        "a_step",
        "p_step",
        "s_step",
        "operator",
        "activation",
        "recognition",
        "message",
        "wait",
        "belief",
        "failure",
        "simulation",
    }
)


@dataclass(frozen=True)
class TraceRecord:
    """One thing that happened; ``summary`` is a one-line sentence for people."""

    id: int
    kind: str
    summary: str
    parent: int | None = None
    agent: str | None = None
    data: Mapping[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "parent": self.parent,
            "kind": self.kind,
            "agent": self.agent,
            "summary": self.summary,
            "data": dict(self.data),
        }

    @classmethod
    def from_dict(cls, raw: Mapping[str, Any]) -> TraceRecord:
        return cls(
            id=int(raw["id"]),
            kind=str(raw["kind"]),
            summary=str(raw["summary"]),
            parent=None if raw.get("parent") is None else int(raw["parent"]),
            agent=raw.get("agent"),
            data=dict(raw.get("data", {})),
        )


class Trace:
    """An append-only list of records of one run."""

    def __init__(self, records: Iterable[TraceRecord] = ()) -> None:
        self._records: list[TraceRecord] = []
        self._children: dict[int | None, list[int]] = {}
        for record in records:
            self._append(record)

    def _append(self, record: TraceRecord) -> None:
        if record.id != len(self._records):
            raise ValueError(f"trace record ids must be sequential: got {record.id}")
        if record.parent is not None and not 0 <= record.parent < record.id:
            raise ValueError(f"record {record.id} has an unknown parent {record.parent}")
        self._records.append(record)
        self._children.setdefault(record.parent, []).append(record.id)

    def add(
        self,
        kind: str,
        summary: str,
        *,
        parent: int | None = None,
        agent: str | None = None,
        **data: Any,
    ) -> int:
        """Append a record and return its id."""
        if kind not in RECORD_KINDS:
            raise ValueError(f"unknown trace record kind {kind!r}")
        record = TraceRecord(len(self._records), kind, summary, parent, agent, data)
        self._append(record)
        return record.id

    def __len__(self) -> int:
        return len(self._records)

    def __iter__(self) -> Iterator[TraceRecord]:
        return iter(self._records)

    def __getitem__(self, record_id: int) -> TraceRecord:
        return self._records[record_id]

    def roots(self) -> list[TraceRecord]:
        return [self._records[i] for i in self._children.get(None, [])]

    def children(self, record_id: int) -> list[TraceRecord]:
        return [self._records[i] for i in self._children.get(record_id, [])]

    def ancestors(self, record_id: int) -> list[TraceRecord]:
        """The chain from the record's parent up to its root."""
        chain = []
        parent = self._records[record_id].parent
        while parent is not None:
            chain.append(self._records[parent])
            parent = self._records[parent].parent
        return chain

    def of_kind(self, kind: str) -> list[TraceRecord]:
        return [r for r in self._records if r.kind == kind]

    def write_jsonl(self, stream: IO[str]) -> None:
        """One JSON object per line, keys sorted, so the output is byte-stable."""
        for record in self._records:
            stream.write(json.dumps(record.to_dict(), sort_keys=True, ensure_ascii=False))
            stream.write("\n")

    @classmethod
    def read_jsonl(cls, stream: IO[str]) -> Trace:
        return cls(TraceRecord.from_dict(json.loads(line)) for line in stream if line.strip())
