"""The trace keeps a tree of typed records with stable ids and survives a JSON-lines round trip."""

import doctest
import io
from pathlib import Path

import pytest

import engine.trace
from engine.trace import (
    RECORD_KINDS,
    RECORD_TYPES,
    Trace,
    TraceRecord,
    TraceRecordError,
    check_data,
    keys_of,
    schema_markdown,
    type_text,
)

MOVE = {"a": "A1", "from": "place X4", "to": "place X1"}


def build() -> Trace:
    trace = Trace()
    run = trace.add("run", "plan the coalition", agents=["A1", "A2"])
    agent = trace.add(
        "agent", "A1 plans", parent=run, agent="A1", start=[["A1", "place X4"]], goal=[["A1", "place X1"]]
    )
    trace.add(
        "m_step",
        "move covers 1 goal event",
        parent=agent,
        agent="A1",
        iteration=1,
        candidates=[{"action": "move", "args": MOVE, "coverage": 1, "mode": "own"}],
        chosen=0,
        more=0,
    )
    trace.add(
        "message",
        "A1 asks A2",
        parent=agent,
        agent="A1",
        id=1,
        **{"from": "A1", "to": "A2"},
        action="destroy",
        args={"o": "obstacle 1"},
        reason="blocked",
        accepted=None,
    )
    return trace


def test_tree_queries() -> None:
    trace = build()
    assert [r.kind for r in trace.roots()] == ["run"]
    assert [r.kind for r in trace.children(1)] == ["m_step", "message"]
    assert [r.id for r in trace.ancestors(3)] == [1, 0]
    assert [r.id for r in trace.of_kind("message")] == [3]


def test_jsonl_round_trip_is_byte_stable() -> None:
    trace = build()
    first = io.StringIO()
    trace.write_jsonl(first)
    again = Trace.read_jsonl(io.StringIO(first.getvalue()))
    second = io.StringIO()
    again.write_jsonl(second)
    assert first.getvalue() == second.getvalue()
    assert list(again) == list(trace)


def test_unknown_kind_and_bad_parent_are_refused() -> None:
    trace = Trace()
    with pytest.raises(ValueError, match="unknown trace record kind"):
        trace.add("thinking", "no such kind")
    with pytest.raises(ValueError, match="unknown parent"):
        Trace([TraceRecord(0, "run", "x", parent=5)])


def test_wait_is_no_record_kind() -> None:
    # documented and rendered once, never recorded: a wait is a plan step, not a trace record
    assert "wait" not in RECORD_KINDS
    with pytest.raises(ValueError, match="unknown trace record kind 'wait'"):
        check_data("wait", {"event": ["empty", "obstacle 1"], "message": 1})


ACTIVATION = {"source": "ot1", "target": "obstacle 1", "value": 0.5}


def test_a_record_that_fits_its_type_passes() -> None:
    check_data("activation", ACTIVATION)
    check_data("activation", {**ACTIVATION, "value": 1})  # an integral float, as JSON reads it back
    check_data("failure", {"reason": "no plan"})
    check_data("failure", {"reason": "no plan", "expansions": 3, "generated": 9})
    check_data("agent", {"start": [{"atom": ["on", "a", "b"]}, ["A1", "place X4"]], "goal": []})


@pytest.mark.parametrize(
    ("kind", "data", "message"),
    [
        ("activation", {"source": "ot1", "target": "obstacle 1"}, "lacks 'value'"),
        ("activation", {**ACTIVATION, "weight": 2}, "has no key 'weight'"),
        ("activation", {**ACTIVATION, "value": "0.5"}, "'value' of a record of kind 'activation' must be float"),
        ("activation", {**ACTIVATION, "value": True}, "must be float"),
        ("round", {"number": 1.0}, "'number' of a record of kind 'round' must be int, got 1.0"),
        ("run", {"agents": ("A1", "A2")}, "must be list\\[str\\]"),  # a tuple would read back as a list
        ("run", {"agents": ["A1", 2]}, "must be list\\[str\\]"),
        ("a_step", {"meaning": "borrowed", "reason": "x"}, 'must be "own" or "message"'),
        (
            "message",
            {"id": 1, "from": "A1", "to": "A2", "action": "destroy", "args": {"o": 1}, "reason": "r", "accepted": None},
            "'args' .* must be Bindings",
        ),
        ("agent", {"start": [{"atom": []}], "goal": []}, "'start' .* must be Situation"),  # an atom names its predicate
        ("recognition", {"features": [], "actualised": [{"sign": "ot1"}]}, "must be list\\[Actualised\\]"),
        (
            "recognition",
            {"features": [], "actualised": [{"sign": "ot1", "value": 1.0, "x": 0}]},
            "must be list\\[Actualised\\]",
        ),
    ],
)
def test_a_record_that_does_not_fit_its_type_is_refused(kind: str, data: dict, message: str) -> None:
    with pytest.raises(TraceRecordError, match=message):
        check_data(kind, data)


def test_every_record_type_reads_as_keys_with_a_meaning_and_a_type_text() -> None:
    for kind, typed in RECORD_TYPES.items():
        keys = keys_of(typed)
        assert keys, kind
        for key in keys:
            assert key.doc, (kind, key.name)
            assert "typing" not in type_text(key.type), (kind, key.name)


def test_optional_keys_are_told_from_required_ones() -> None:
    optional = {k.name for k in keys_of(RECORD_TYPES["message"]) if not k.required}
    assert optional == {"answer"}
    required = {k.name for k in keys_of(RECORD_TYPES["message"]) if k.required}
    assert required == {"id", "from", "to", "action", "args", "reason", "accepted"}


def test_docstring_examples() -> None:
    assert doctest.testmod(engine.trace).failed == 0


DOCS = Path(__file__).parents[2] / "docs" / "engine.md"
TABLE_START = "<!-- the trace schema: generated by engine.trace.schema_markdown() -->"
TABLE_END = "<!-- end of the trace schema -->"


def test_the_documented_schema_is_the_record_types() -> None:
    text = DOCS.read_text(encoding="utf-8")
    start, end = text.index(TABLE_START) + len(TABLE_START), text.index(TABLE_END)
    assert text[start:end].strip("\n") == schema_markdown().strip("\n"), (
        "docs/engine.md's trace schema differs from engine.trace.RECORD_TYPES: paste "
        "python -c 'from engine.trace import schema_markdown; print(schema_markdown())' between its markers"
    )


def test_the_schema_table_lists_every_kind_and_key() -> None:
    cells = [line.split(" | ") for line in schema_markdown().splitlines() if line.startswith("| ")]
    rows = [row for row in cells if row[1].startswith("`")]  # not the header
    listed: dict[str, set[str]] = {}
    kind = ""
    for row in rows:
        kind = row[0].strip("| `") or kind
        listed.setdefault(kind, set()).add(row[1].split("`")[1])
    for name, typed in RECORD_TYPES.items():
        assert listed[name] == {k.name for k in keys_of(typed)}
