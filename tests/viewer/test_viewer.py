"""The trace tree, the plan report and the sign view, rendered to text and read back.

The ``trace`` fixture is the trace of a real run (``tests/viewer/data/relocation.trace.jsonl``,
recorded with ``signworld plan examples/relocation.sign --trace-json`` that file). The golden
renders in ``tests/viewer/golden/`` are whole renders at a fixed width; after a change meant to
change them, rewrite them with ``SIGNWORLD_REGENERATE_GOLDEN=1 python -m pytest
tests/viewer/test_viewer.py`` and read ``git diff tests/viewer/golden`` before committing.
"""

from __future__ import annotations

import doctest
import os
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import engine.ui.text
import engine.ui.trace_tree
import engine.ui.viewer
from engine.result import CoalitionResult
from engine.trace import (
    RECORD_KINDS,
    RECORD_TYPES,
    Trace,
    TraceRecord,
    TraceRecordError,
    check_data,
)
from engine.ui.text import cells_by_obstacle, format_call, format_cells, format_situation_data, render_text
from engine.ui.trace_tree import KIND_VIEWS
from engine.ui.viewer import PlanReport, SignView, TraceTree

GOLDEN = Path(__file__).parent / "golden"
REGENERATE = os.environ.get("SIGNWORLD_REGENERATE_GOLDEN") == "1"


def text_of(renderable: object) -> str:
    return render_text(renderable, width=100)


def unwrapped(renderable: object) -> str:
    return render_text(renderable, width=300)


def test_tree_shows_the_activation_path_of_the_operator_call(trace: Trace) -> None:
    assert "activation: I move → path lian(alpha=30, delta=4)" in text_of(TraceTree(trace))
    assert "activation: I destroy → skill destroy" in text_of(TraceTree(trace))


def test_tree_shows_which_obstacles_blocked_the_path_and_their_cells(trace: Trace) -> None:
    text = text_of(TraceTree(trace))
    assert 'blocked by "obstacle 1" at cells (15,4)–(17,11) (24 cells)' in text
    assert 'blocked by "obstacle 2" at cells (29,15)–(32,24) (40 cells)' in text
    assert "path lian(alpha=30, delta=4), status blocked, 0 expansions" in text
    assert "path lian(alpha=45, delta=4), status ok, length 24.04, max turn 0.0°, 6" in text


def test_an_operator_record_counts_one_expansion_and_one_cell_in_the_singular() -> None:
    # it read "1 expansions" and "(1 cells)", and a trace of one record "trace: 1 records"
    trace = Trace()
    trace.add(
        "operator",
        "path lian to X1: blocked",
        operator="path lian",
        status="blocked",
        length=0.0,
        max_turn_deg=0.0,
        expansions=1,
        blocking=["rock"],
        cells=[[[3, 4]]],
        reason="no path",
        alphas=[30.0],
    )
    text = text_of(TraceTree(trace))
    assert text.startswith("trace: 1 record\n")
    assert "status blocked, 1 expansion\n" in text and "blocked by rock at cells (3,4) (1 cell)" in text


def test_tree_shows_bottom_up_recognition_as_activation_chains(trace: Trace) -> None:
    text = unwrapped(TraceTree(trace))
    assert '6 points (16.5,5.5)–(16.5,10.5) → "place X6" (1.00) → "obstacle 1" (1.00)' in text
    assert 'input → ot1 (1.00) → "obstacle 2" (0.50)' in text
    assert 'actualised: "obstacle 1" 1.00, "place X6" 1.00, ot1 1.00' in text


def test_tree_shows_candidates_choice_and_the_message(trace: Trace) -> None:
    text = unwrapped(TraceTree(trace))
    assert '✔ destroy(A2, "obstacle 1", "place X6")  covers 1' in text
    assert '· move(A1, "place X1", "place X1")  covers 1' in text
    assert "… 3 more candidates" in text
    assert 'message 1: A1 → A2: destroy(A2, "obstacle 1", "place X6")' in text
    assert 'A2 answers message 0: merged: A2 already plans {empty, "obstacle 2"}' in text


def test_tree_nests_records_under_their_parents(trace: Trace) -> None:
    lines = text_of(TraceTree(trace)).splitlines()
    operator = next(i for i, line in enumerate(lines) if "#8" in line)
    recognition = next(i for i, line in enumerate(lines) if "#9" in line)
    indent = lambda line: len(line) - len(line.lstrip(" │├└─"))
    assert recognition > operator
    assert indent(lines[recognition]) > indent(lines[operator])


def _pma_with_m_steps(count: int) -> Trace:
    trace = Trace()
    pma = trace.add("pma", "A1 plans", agent="A1", iteration=1, start=[], goal=[["A1", "place X1"]])
    for n in range(count):
        trace.add(
            "m_step",
            f"candidate list {n}",
            parent=pma,
            agent="A1",
            iteration=n + 1,
            candidates=[{"action": "move", "args": {"a": "A1"}, "coverage": 0, "mode": "own"}],
            chosen=0,
            more=0,
        )
    return trace


def test_long_runs_of_similar_records_are_collapsed() -> None:
    text = text_of(TraceTree(_pma_with_m_steps(9)))
    assert "… 6 similar M-step records (#3–#8)" in text
    assert "candidate list 0" in text and "candidate list 1" in text
    assert not any(f"candidate list {n}" in text for n in range(2, 8))
    assert "candidate list 8" in text  # the last record of the run stays visible


def test_collapsing_can_be_turned_off() -> None:
    text = text_of(TraceTree(_pma_with_m_steps(9), collapse=100))
    assert "similar" not in text
    assert all(f"candidate list {n}" in text for n in range(9))


def test_depth_cuts_the_tree_and_says_how_much_is_hidden(trace: Trace) -> None:
    text = text_of(TraceTree(trace, depth=3))
    assert 'agent A1 plans for {A1, "place X1"}  #2' in text
    assert "PMA" not in text
    assert "… 32 records below (raise the depth to see them)" in text
    assert "… 1 record below (raise the depth to see them)" in text


def test_agent_filter_keeps_that_agents_records_and_structure(trace: Trace) -> None:
    text = text_of(TraceTree(trace, agent="A2"))
    assert "A2 plans (PMA run 4, complete search)" in text
    assert "I destroy → skill destroy" in text
    assert "round 1: every member plans" in text  # the neutral records above it
    a1_lines = [line for line in text.splitlines() if "[A1]" in line]
    assert len(a1_lines) == 2 and all("message [A1] A1 asks A2" in line for line in a1_lines)
    assert "A1 plans" not in text


def test_agent_filter_keeps_messages_the_agent_received() -> None:
    trace = Trace()
    run = trace.add("run", "run", agents=["A1", "A2"])
    a1 = trace.add("agent", "A1 plans", parent=run, agent="A1", start=[], goal=[])
    trace.add(
        "message",
        "A1 asks A2",
        parent=a1,
        agent="A1",
        id=3,
        **{"from": "A1", "to": "A2"},
        action="destroy",
        args={"o": "obstacle 1"},
        reason="blocked",
        accepted=True,
    )
    trace.add("failure", "A1 searches", parent=a1, agent="A1", reason="no plan")
    text = text_of(TraceTree(trace, agent="A2"))
    assert "message 3: A1 → A2" in text
    assert "A1 searches" not in text and "A1 plans" not in text


def test_root_shows_one_subtree(trace: Trace) -> None:
    text = text_of(TraceTree(trace, root=9))
    assert text.splitlines()[0].startswith('recognition [A1] recognised "obstacle 1" from 24 points')
    assert "PMA" not in text and "#8" not in text


@pytest.mark.parametrize("kwargs", [{"depth": -1}, {"root": 999}, {"root": -1}])
def test_bad_arguments_are_refused(trace: Trace, kwargs: dict) -> None:
    with pytest.raises(ValueError):
        TraceTree(trace, **kwargs)


def test_an_empty_trace_renders() -> None:
    assert "no records" in text_of(TraceTree(Trace()))
    assert "no records of A1" in text_of(TraceTree(Trace(), agent="A1"))


def test_an_a_step_that_asks_shows_whom_unless_its_summary_says_so() -> None:
    trace = Trace()
    args = {"a": "A2", "o": "obstacle 1"}
    trace.add(
        "a_step",
        "A1 needs obstacle 1 gone",
        agent="A1",
        action="destroy",
        args=args,
        meaning="message",
        helper="A2",
        reason="A2 can destroy",
    )
    trace.add(
        "a_step",
        'A2 is the one to perform destroy(A2, "obstacle 1"): A1 asks it',
        agent="A1",
        action="destroy",
        args=args,
        meaning="message",
        helper="A2",
        reason="A2 can destroy",
    )
    lines = text_of(TraceTree(trace)).splitlines()
    assert [line.strip(" │") for line in lines if "no own meaning" in line] == [
        'destroy(A2, "obstacle 1"): no own meaning, ask A2'
    ]


def test_an_a_step_without_an_action_shows_no_empty_call() -> None:
    # the coalition's record of a member taking the plan with requests because asking is faster
    trace = Trace()
    reason = "asking is faster: about 40.0 s with help against 90.0 s alone"
    trace.add("a_step", f"A1: {reason}", agent="A1", meaning="message", reason=reason)
    assert text_of(TraceTree(trace)) == f"trace: 1 record\n└── A-step [A1] A1: {reason}  #0\n"


def test_every_record_kind_has_a_view() -> None:
    assert KIND_VIEWS.keys() == RECORD_KINDS


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(sorted(RECORD_KINDS)).flatmap(lambda k: st.tuples(st.just(k), st.from_type(RECORD_TYPES[k]))))
def test_every_record_that_fits_its_kind_renders(record: tuple[str, Any]) -> None:
    kind, data = record
    try:  # the types cannot tell hypothesis that an ordered event's atom is never empty
        check_data(kind, data)
    except TraceRecordError:
        assume(False)
    trace = Trace()
    trace.add(kind, "the record", agent="A1", **data)
    view = KIND_VIEWS[kind]
    headline = f"{view.tag}{' [A1]' if view.shows_agent else ''} the record  #0"
    if kind == "activation":  # a run of activations without records below is shown as a spreading
        headline = "activation spreading, 1 link  #0"
    assert headline in unwrapped(TraceTree(trace))


# One record of each kind as a run records it, for the structure tests below; activations are
# left out, as a run of them is joined into one line (see the recognition test above).
SAMPLES: dict[str, dict[str, Any]] = {
    "run": {"agents": ["A1", "A2"]},
    "round": {"number": 1},
    "agent": {"start": [["A1", "place X4"]], "goal": [["A1", "place X1"]]},
    "pma": {"iteration": 1, "start": [["A1", "place X4"]], "goal": [["A1", "place X1"]]},
    "m_step": {
        "iteration": 1,
        "chosen": 0,
        "more": 0,
        "candidates": [{"action": "move", "args": {"a": "A1"}, "coverage": 1, "mode": "own"}],
    },
    "a_step": {"action": "move", "args": {"a": "A1"}, "meaning": "own", "helper": None, "reason": "own"},
    "p_step": {"action": "move", "args": {"a": "A1"}, "goal": [["A1", "place X4"]]},
    "s_step": {"action": "move", "args": {"a": "A1"}, "activation_path": ["I move", "path lian"]},
    "operator": {
        "operator": "path lian",
        "status": "blocked",
        "length": 0.0,
        "max_turn_deg": 0.0,
        "expansions": 3,
        "blocking": ["obstacle 1"],
        "cells": [[[1, 2]]],
        "reason": "",
        "alphas": [],
    },
    "recognition": {"features": ["ot1"], "actualised": [{"sign": "obstacle 1", "value": 1.0}]},
    "message": {
        "id": 0,
        "from": "A1",
        "to": "A2",
        "action": "destroy",
        "args": {"o": "obstacle 1"},
        "reason": "blocked",
        "accepted": None,
    },
    "belief": {"events": [["empty", "obstacle 1"]], "source": "A1"},
    "failure": {"reason": "no plan"},
    "simulation": {"ok": True, "problems": [], "makespan": 1.5},
}


def test_the_samples_cover_every_kind_but_activation() -> None:
    assert SAMPLES.keys() == RECORD_KINDS - {"activation"}


@st.composite
def traces(draw: st.DrawFn) -> Trace:
    trace = Trace()
    for index in range(draw(st.integers(1, 40))):
        parent = draw(st.none() | st.integers(0, index - 1)) if index else None
        kind = draw(st.sampled_from(sorted(SAMPLES)))
        trace.add(
            kind, f"record {index}", parent=parent, agent=draw(st.sampled_from([None, "A1", "A2"])), **SAMPLES[kind]
        )
    return trace


def shown_ids(text: str) -> list[int]:
    return [int(i) for i in re.findall(r"  #(\d+)\b", text)]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(traces())
def test_uncollapsed_tree_shows_every_record_once(trace: Trace) -> None:
    text = text_of(TraceTree(trace, collapse=10_000))
    assert sorted(shown_ids(text)) == list(range(len(trace)))


def involves(record: TraceRecord, agent: str) -> bool:
    """The agent's own record, or a message it sent or received."""
    return record.agent == agent or record.kind == "message" and agent in (record.data["from"], record.data["to"])


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(traces(), st.sampled_from(["A1", "A2"]))
def test_agent_filter_never_shows_another_agents_record(trace: Trace, agent: str) -> None:
    shown = set(shown_ids(text_of(TraceTree(trace, agent=agent, collapse=10_000))))
    other = {r.id for r in trace if r.agent not in (None, agent) and not involves(r, agent)}
    own = {r.id for r in trace if involves(r, agent)}
    assert not shown & other
    assert own <= shown  # the agent's records inside another agent's subtree are lifted up


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(traces(), st.integers(1, 4))
def test_depth_never_shows_deeper_records(trace: Trace, depth: int) -> None:
    shown = set(shown_ids(text_of(TraceTree(trace, depth=depth, collapse=10_000))))
    assert shown == {r.id for r in trace if len(trace.ancestors(r.id)) < depth}


# ---- golden renders --------------------------------------------------------------------------

GOLDENS: dict[str, tuple[Callable[[Trace, CoalitionResult], object], int]] = {
    "relocation_tree_100.txt": (lambda trace, result: TraceTree(trace), 100),
    "relocation_tree_A2_depth4_80.txt": (lambda trace, result: TraceTree(trace, agent="A2", depth=4), 80),
    "plan_report_80.txt": (lambda trace, result: PlanReport(result), 80),
}


@pytest.mark.parametrize("name", sorted(GOLDENS))
def test_render_matches_its_golden_file(name: str, trace: Trace, result: CoalitionResult) -> None:
    make, width = GOLDENS[name]
    text = render_text(make(trace, result), width=width)
    path = GOLDEN / name
    if REGENERATE:
        path.write_text(text, encoding="utf-8")
    assert path.exists(), f"no golden render {path.name}: run with SIGNWORLD_REGENERATE_GOLDEN=1"
    assert text == path.read_text(encoding="utf-8")


# ---- the plan report and the sign view -------------------------------------------------------


def test_plan_report_lists_steps_messages_and_outcome(result) -> None:
    text = text_of(PlanReport(result))
    assert text.startswith("✔ plan found")
    assert "A1: 3 steps" in text and "A2: 3 steps" in text
    assert "skill destroy" in text
    assert "A1 → A2" in text and "accepted" in text
    assert 'destroyed: "obstacle 1"' in text
    assert "simulation: ok, makespan 86.90, in the goal area: A1, A2" in text


def test_plan_report_of_a_failure_gives_the_reason(result) -> None:
    from dataclasses import replace

    failed = replace(result, success=False, reason="A1 cannot reach place X1", simulation=None)
    assert text_of(PlanReport(failed)).startswith("✘ no plan: A1 cannot reach place X1")


def test_sign_view_shows_image_columns_significance_and_meanings(world) -> None:
    obstacle = text_of(SignView(world.sign("obstacle 1")))
    assert '"obstacle 1" : obstacle' in obstacle
    assert 'matrix 1: "place X6" | ot1' in obstacle
    assert "column 2: ot1" in obstacle
    destroy = text_of(SignView(world.sign("destroy")))
    assert "destroy(?a: agent, ?o: obstacle, ?p: place): ?a, ?p | ?o, ?p => ?a, ?p | ?o, empty" in destroy
    assert "A2:" not in destroy  # a personal meaning is on the agent's own copy of the sign only
    own = text_of(SignView(world.knowledge_base("A2").sign("destroy")))
    assert "A2: destroy(?o: obstacle) where ?o : ot1 → skill destroy" in own
    move = text_of(SignView(world.knowledge_base("A1").sign("move")))
    assert "A1: move → path lian(alpha=30, delta=4)" in move


def test_formatting_helpers() -> None:
    assert format_call("move", [("a", "A1"), ("to", "place X1")]) == 'move(A1, "place X1")'
    assert format_situation_data([]) == "∅"
    assert format_situation_data([["b"], ["a"], ["c"]], limit=2) == "a | b | … 1 more"
    assert format_cells([[3, 4]]) == "(3,4)"
    assert format_cells([]) == ""
    assert cells_by_obstacle(["o"], [[1, 2], [3, 4]]) == {"o": [(1, 2), (3, 4)]}
    assert cells_by_obstacle(["o", "p"], [[1, 2], [3, 4]]) == {}
    assert cells_by_obstacle(["o"], {"o": [[1, 2]]}) == {"o": [(1, 2)]}


def test_message_and_wait_steps_read_as_requests(result) -> None:
    text = text_of(PlanReport(result))
    assert 'ask A2: destroy("obstacle 1"' in text and "message m1" in text
    assert "wait for m1" in text and "until A2: destroy(" in text


def test_a_kind_that_starts_the_summary_is_not_repeated() -> None:
    trace = Trace()
    trace.add("round", "round 1: every member plans", number=1)
    text = render_text(TraceTree(trace))
    assert "round 1: every member plans" in text and "round round" not in text


def test_one_more_candidate_is_singular() -> None:
    from kb.situations import counted

    assert counted(1, "more candidate") == "1 more candidate"
    assert counted(2, "more candidate") == "2 more candidates"


def test_piped_reports_are_not_wrapped_at_80_columns() -> None:
    import io

    from engine.ui.text import PIPE_WIDTH, report_console

    assert report_console(file=io.StringIO()).width == PIPE_WIDTH
    assert report_console(120, file=io.StringIO()).width == 120


@pytest.mark.parametrize("module", [engine.ui.text, engine.ui.trace_tree, engine.ui.viewer])
def test_docstring_examples(module: object) -> None:
    assert doctest.testmod(module).failed == 0


def test_features_print_numbers_as_the_file_wrote_them_regression() -> None:
    # the viewer rounded to three decimals: 33.3333 read 33.333 and 1e-7 read "0." while the trace
    # and the sign graph showed the file's numbers
    from engine.ui.text import format_feature
    from kb import Point

    assert format_feature(Point(33.3333, 1e-7)) == "point(33.3333, 1e-07)"
    assert format_feature(Point(16.5, 7.0)) == "point(16.5, 7)"
