"""The trace keeps a tree of records with stable ids and survives a JSON-lines round trip."""

import io

import pytest

from engine.trace import Trace, TraceRecord


def build() -> Trace:
    trace = Trace()
    run = trace.add("run", "plan the coalition", agents=["A1", "A2"])
    agent = trace.add("agent", "A1 plans", parent=run, agent="A1", goal=[["A1", "place X1"]])
    trace.add("m_step", "move covers 1 goal event", parent=agent, agent="A1", chosen=0)
    trace.add("message", "A1 asks A2", parent=agent, agent="A1", id=1, accepted=True)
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
