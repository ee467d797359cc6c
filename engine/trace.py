"""The trace: every PMA step, operator call, activation and message of one run, as a tree.

A :class:`Trace` belongs to one run (never global): the coalition creates it and passes it down.
Record ids are stable: sequential in creation order, and a run is deterministic, so the same
input gives the same ids. Records form a tree through ``parent``.

The trace is a typed contract: each kind of record has one :class:`~typing.TypedDict` below for
the keys of its ``data`` (all JSON-ready values), listed by kind in :data:`RECORD_TYPES`, and
every record is checked against it when it enters a trace (:func:`check_data`): an unknown kind,
a missing or extra key or a value of the wrong type raises at once, where the record is made.
The table in ``docs/engine.md`` ("Trace records") is generated from these types by
:func:`schema_markdown`, and a test keeps the two equal.

Examples
--------
>>> trace = Trace()
>>> run = trace.add("run", "plan the coalition", agents=["A1"])
>>> step = trace.add("round", "round 1: every member plans", parent=run, number=1)
>>> [r.kind for r in trace.children(run)]
['round']
>>> trace.add("round", "round 2", parent=run, number="2")
Traceback (most recent call last):
    ...
engine.trace.TraceRecordError: 'number' of a record of kind 'round' must be int, got '2'
"""

import json
import types
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import (
    IO,
    Annotated,
    Any,
    Literal,
    NotRequired,
    TypedDict,
    Union,
    get_args,
    get_origin,
    get_type_hints,
    is_typeddict,
)

# This module does without ``from __future__ import annotations``: the record types are read at
# run time, and the documentation of each key is its ``Annotated`` text.

# ---- the parts records are made of -------------------------------------------------------------


class NonEmpty:
    """``Annotated`` metadata of a key: its list has at least one item."""


class OrderedEvent(TypedDict):
    """An event whose signs keep their order (a PDDL atom)."""

    atom: Annotated[list[str], "the predicate, then its arguments", NonEmpty]


Event = list[str] | OrderedEvent
Situation = list[Event]
Bindings = dict[str, str]
Cell = list[int]


class Candidate(TypedDict):
    """An action an M-step considered."""

    action: Annotated[str, "the action's name"]
    args: Annotated[Bindings, "its bindings"]
    coverage: Annotated[int, "the goal events it achieves"]
    mode: Annotated[Literal["own", "message"], "performed with the agent's own meaning or asked for"]


class Actualised(TypedDict):
    """A sign a recognition actualised."""

    sign: Annotated[str, "the sign's name"]
    value: Annotated[float, "its activation"]


# Names the schema table uses for the aliases above, with what they stand for.
ALIASES: Mapping[Any, tuple[str, str]] = {
    Event: ("Event", "a sorted list of sign names, or an `OrderedEvent`"),
    Situation: ("Situation", "a list of events, sorted"),
    Bindings: ("Bindings", "variable → sign name"),
    Cell: ("Cell", "`[x, y]` of a grid cell"),
}

# ---- one type per record kind ------------------------------------------------------------------


class RunData(TypedDict):
    agents: Annotated[list[str], "the coalition's members, in declaration order"]


class RoundData(TypedDict):
    number: Annotated[int, "the coalition's planning round, from 1"]


class AgentData(TypedDict):
    start: Annotated[Situation, "what the agent believes when it starts planning"]
    goal: Annotated[Situation, "its own goal"]


class PMAData(TypedDict):
    iteration: Annotated[int, "the agent's PMA run, from 1"]
    start: Annotated[Situation, "the run's start situation"]
    goal: Annotated[Situation, "the run's goal situation"]


class MStepData(TypedDict):
    iteration: Annotated[int, "the regression within the PMA run, from 1 (goal side first)"]
    candidates: Annotated[list[Candidate], "the best-ranked candidates; the chosen one always among them"]
    chosen: Annotated[int, "the chosen candidate's index in `candidates`"]
    more: Annotated[int, "how many more candidates there were"]


class AStepData(TypedDict):
    action: NotRequired[Annotated[str, "the action (absent when asking is faster, see `reason`)"]]
    args: NotRequired[Annotated[Bindings, "its bindings (absent with `action`)"]]
    helper: NotRequired[Annotated[str | None, "the member asked to perform it (absent with `action`)"]]
    meaning: Annotated[Literal["own", "message"], "the agent's own meaning, or a communication meaning"]
    reason: Annotated[str, "why, in words"]


class PStepData(TypedDict):
    action: Annotated[str, "the action regressed over"]
    args: Annotated[Bindings, "its bindings"]
    goal: Annotated[Situation, "the regressed goal situation"]
    iteration: NotRequired[Annotated[int, "the regression's number (the regression planner's runs only)"]]


class SStepData(TypedDict):
    action: Annotated[str, "the action executed"]
    args: Annotated[Bindings, "its bindings"]
    activation_path: Annotated[list[str], "top-down, e.g. `I move`, `path lian(alpha=30, delta=4)`"]


class OperatorData(TypedDict):
    operator: Annotated[str, "the path operator, e.g. `path lian(alpha=30, delta=4)`"]
    status: Annotated[str, "`ok` or the planner's failure: `blocked`, `angle`, `unreachable`, …"]
    length: Annotated[float, "the path's length (0 without a path)"]
    max_turn_deg: Annotated[float, "its sharpest turn in degrees"]
    expansions: Annotated[int, "the search's expansions"]
    blocking: Annotated[list[str], "the obstacles in the way (sign names, `#id` for unnamed ones)"]
    cells: Annotated[list[list[Cell]], "the cells of each obstacle in `blocking`"]
    reason: Annotated[str, "why the planner found no path (empty for a path)"]
    alphas: Annotated[list[float], "every angle limit tried, in order"]


class ActivationData(TypedDict):
    source: Annotated[str, "what activates"]
    target: Annotated[str, "the sign it activates"]
    value: Annotated[float, "how much"]


class RecognitionData(TypedDict):
    features: Annotated[list[str], "the input features, in words"]
    actualised: Annotated[list[Actualised], "the signs recognised"]


MessageData = TypedDict(
    "MessageData",
    {
        "id": Annotated[int, "the message's number in the run"],
        "from": Annotated[str, "the sender"],
        "to": Annotated[str, "the receiver"],
        "action": Annotated[str, "the action asked for"],
        "args": Annotated[Bindings, "its bindings"],
        "reason": Annotated[str, "why the sender asks"],
        "accepted": Annotated[bool | None, "the answer; null while unanswered"],
        "answer": NotRequired[Annotated[str, "the receiver's reply (absent on the request itself)"]],
    },
)


class BeliefData(TypedDict):
    events: Annotated[Situation, "what an agent learns from a message"]
    source: Annotated[str, "the sender"]


class FailureData(TypedDict):
    reason: Annotated[str, "why, in words"]
    expansions: NotRequired[Annotated[int, "a failed PMA run's expansions"]]
    generated: NotRequired[Annotated[int, "the nodes it generated (with `expansions`)"]]


class SimulationData(TypedDict):
    ok: Annotated[bool, "whether the plan passes"]
    problems: Annotated[list[str], "what went wrong, in words"]
    makespan: Annotated[float, "when the last step ends"]


RECORD_TYPES: Mapping[str, Any] = {
    "run": RunData,
    "round": RoundData,
    "agent": AgentData,
    "pma": PMAData,
    "m_step": MStepData,
    "a_step": AStepData,
    "p_step": PStepData,
    "s_step": SStepData,
    "operator": OperatorData,
    "activation": ActivationData,
    "recognition": RecognitionData,
    "message": MessageData,
    "belief": BeliefData,
    "failure": FailureData,
    "simulation": SimulationData,
}
RECORD_KINDS = frozenset(RECORD_TYPES)

# The parts that records hold, listed under the record types in the schema table.
PART_TYPES: tuple[Any, ...] = (Candidate, Actualised, OrderedEvent)

# ---- reading the types -------------------------------------------------------------------------


@dataclass(frozen=True)
class Key:
    """One key of a record type: its type, whether it must be present, what it means."""

    name: str
    type: Any
    required: bool
    doc: str
    non_empty: bool = False

    def type_text(self) -> str:
        return type_text(self.type) + (" (not empty)" if self.non_empty else "")


def keys_of(typed: Any) -> tuple[Key, ...]:
    """The keys of a TypedDict in declaration order.

    Examples
    --------
    >>> [(k.name, k.required) for k in keys_of(FailureData)]
    [('reason', True), ('expansions', False), ('generated', False)]
    """
    keys = []
    for name, hint in get_type_hints(typed, include_extras=True).items():
        required = get_origin(hint) is not NotRequired
        if not required:
            (hint,) = get_args(hint)
        doc, extras = "", []
        if get_origin(hint) is Annotated:
            hint, doc, *extras = get_args(hint)
        keys.append(Key(name, hint, required, doc, NonEmpty in extras))
    return tuple(keys)


def type_text(hint: Any) -> str:
    """A type as the schema table writes it.

    Examples
    --------
    >>> type_text(list[Candidate]), type_text(bool | None), type_text(Situation)
    ('list[Candidate]', 'bool or null', 'Situation')
    """
    if hint in ALIASES:
        return ALIASES[hint][0]
    if hint is type(None):
        return "null"
    if is_typeddict(hint) or isinstance(hint, type):
        return str(hint.__name__)
    origin, args = get_origin(hint), get_args(hint)
    if origin in (Union, types.UnionType):
        return " or ".join(type_text(a) for a in args)
    if origin is Literal:
        return " or ".join(json.dumps(a) for a in args)
    return f"{origin.__name__}[{', '.join(type_text(a) for a in args)}]"


# ---- checking records --------------------------------------------------------------------------


class TraceRecordError(TypeError):
    """A record whose data does not fit its kind's type."""


Check = Callable[[Any], bool]


def _compile(hint: Any) -> Check:
    """A predicate for the JSON values of one type (a tuple is not a list: it would not read back)."""
    if hint is Any:
        return lambda value: True
    if hint is type(None):
        return lambda value: value is None
    if hint is bool:
        return lambda value: isinstance(value, bool)
    if hint is int:
        return lambda value: isinstance(value, int) and not isinstance(value, bool)
    if hint is float:  # an integral float may be given as an int, as in JSON
        return lambda value: isinstance(value, (int, float)) and not isinstance(value, bool)
    if hint is str:
        return lambda value: isinstance(value, str)
    if is_typeddict(hint):
        return _compile_typed(hint)[0]
    origin, args = get_origin(hint), get_args(hint)
    if origin in (Union, types.UnionType):
        options = tuple(_compile(a) for a in args)
        return lambda value: any(check(value) for check in options)
    if origin is Literal:
        allowed = frozenset(args)
        return lambda value: isinstance(value, str) and value in allowed
    if origin is list:
        item = _compile(args[0])
        return lambda value: isinstance(value, list) and all(item(v) for v in value)
    if origin is dict:
        key, item = _compile(args[0]), _compile(args[1])
        return lambda value: isinstance(value, dict) and all(key(k) and item(v) for k, v in value.items())
    raise TypeError(f"no check for the annotation {hint!r}")


@dataclass(frozen=True)
class _Schema:
    required: frozenset[str]
    allowed: frozenset[str]
    checks: Mapping[str, Check]
    types: Mapping[str, str]  # as type_text writes them


def _compile_key(key: Key) -> Check:
    check = _compile(key.type)
    if key.non_empty:
        return lambda value: check(value) and len(value) > 0
    return check


def _schema(typed: Any) -> _Schema:
    keys = keys_of(typed)
    return _Schema(
        frozenset(k.name for k in keys if k.required),
        frozenset(k.name for k in keys),
        {k.name: _compile_key(k) for k in keys},
        {k.name: k.type_text() for k in keys},
    )


def _compile_typed(typed: Any) -> tuple[Check, _Schema]:
    schema = _schema(typed)

    def check(value: Any) -> bool:
        return (
            isinstance(value, dict)
            and schema.required <= value.keys() <= schema.allowed
            and all(schema.checks[k](v) for k, v in value.items())
        )

    return check, schema


_SCHEMAS: Mapping[str, _Schema] = {kind: _schema(typed) for kind, typed in RECORD_TYPES.items()}


def _names(keys: Iterable[str]) -> str:
    return ", ".join(repr(k) for k in sorted(keys))


def check_data(kind: str, data: Mapping[str, Any]) -> None:
    """Raise unless ``data`` fits the record type of ``kind``.

    Raises
    ------
    ValueError
        The kind is unknown.
    TraceRecordError
        A key is missing, not of the kind, or its value has the wrong type.

    Examples
    --------
    >>> check_data("activation", {"source": "ot1", "target": "obstacle 1", "value": 0.5})
    >>> check_data("activation", {"source": "ot1", "target": "obstacle 1"})
    Traceback (most recent call last):
        ...
    engine.trace.TraceRecordError: a record of kind 'activation' lacks 'value'
    """
    schema = _SCHEMAS.get(kind)
    if schema is None:
        raise ValueError(f"unknown trace record kind {kind!r}")
    present = data.keys()
    if missing := schema.required - present:
        raise TraceRecordError(f"a record of kind {kind!r} lacks {_names(missing)}")
    if extra := present - schema.allowed:
        raise TraceRecordError(f"a record of kind {kind!r} has no key {_names(extra)}")
    for key, value in data.items():
        if not schema.checks[key](value):
            shown = repr(value)
            shown = shown if len(shown) <= 80 else shown[:77] + "..."
            raise TraceRecordError(f"{key!r} of a record of kind {kind!r} must be {schema.types[key]}, got {shown}")


# ---- the schema table for the docs -------------------------------------------------------------


def _key_rows(label: str, typed: Any) -> list[str]:
    rows = []
    for key in keys_of(typed):
        name = f"`{key.name}`" + ("" if key.required else " (optional)")
        rows.append(f"| {label} | {name} | {key.type_text()} | {key.doc} |")
        label = ""
    return rows


def schema_markdown() -> str:
    """The documented schema of trace records, as the Markdown of ``docs/engine.md``.

    Examples
    --------
    >>> print(schema_markdown().splitlines()[2])
    | `run` | `agents` | list[str] | the coalition's members, in declaration order |
    """
    lines = ["| kind | key | type | what |", "|---|---|---|---|"]
    for kind, typed in RECORD_TYPES.items():
        lines.extend(_key_rows(f"`{kind}`", typed))
    lines += ["", "| part | key | type | what |", "|---|---|---|---|"]
    for typed in PART_TYPES:
        lines.extend(_key_rows(f"`{typed.__name__}`", typed))
    lines.append("")
    lines.extend(f"* `{name}`: {meaning}" for name, meaning in ALIASES.values())
    return "\n".join(lines) + "\n"


# ---- the trace ---------------------------------------------------------------------------------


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
    def from_dict(cls, raw: Mapping[str, Any]) -> "TraceRecord":
        return cls(
            id=int(raw["id"]),
            kind=str(raw["kind"]),
            summary=str(raw["summary"]),
            parent=None if raw.get("parent") is None else int(raw["parent"]),
            agent=raw.get("agent"),
            data=dict(raw.get("data", {})),
        )


class Trace:
    """An append-only list of records of one run, each checked against its kind's type."""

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
        check_data(record.kind, record.data)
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
        """Append a record and return its id (see :data:`RECORD_TYPES` for ``data``)."""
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
    def read_jsonl(cls, stream: IO[str]) -> "Trace":
        """Records from JSON lines, checked like recorded ones."""
        return cls(TraceRecord.from_dict(json.loads(line)) for line in stream if line.strip())


__all__ = [
    "ALIASES",
    "PART_TYPES",
    "RECORD_KINDS",
    "RECORD_TYPES",
    "Key",
    "NonEmpty",
    "Trace",
    "TraceRecord",
    "TraceRecordError",
    "check_data",
    "keys_of",
    "schema_markdown",
    "type_text",
]
