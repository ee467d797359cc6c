"""The trace tree, the plan report and the sign view, rendered to text and read back."""

from __future__ import annotations

import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from engine.trace import Trace
from engine.ui.viewer import (
    PlanReport,
    SignView,
    TraceTree,
    cells_by_obstacle,
    format_call,
    format_cells,
    format_situation_data,
    render_text,
)


def text_of(renderable: object) -> str:
    return render_text(renderable, width=100)


def test_tree_shows_the_activation_path_of_the_operator_call(trace: Trace) -> None:
    text = text_of(TraceTree(trace))
    assert "activation: I move → path lian(alpha=30, delta=4)" in text


def test_tree_shows_which_obstacles_blocked_the_path_and_their_cells(trace: Trace) -> None:
    text = text_of(TraceTree(trace))
    assert 'blocked by "obstacle 1" at cells (16,5)–(16,10) (3 cells)' in text
    assert 'blocked by "obstacle 2" at cells (30,16)–(31,23) (2 cells)' in text
    assert "status blocked, 812 expansions" in text


def test_tree_shows_bottom_up_recognition_as_activation_chains(trace: Trace) -> None:
    text = text_of(TraceTree(trace))
    assert 'cells (16,5)–(16,10) → "place X6" (1.00) → "obstacle 1" (0.50)' in text
    assert 'ot1 → "obstacle 1" (1.00)' in text
    assert 'actualised: "place X6" 1.00, "obstacle 1" 1.00' in text


def test_tree_shows_candidates_choice_and_the_message(trace: Trace) -> None:
    text = text_of(TraceTree(trace))
    assert '✔ destroy(A2, "obstacle 1", "place X6")  covers 1' in text
    assert "no own meaning, ask A2" in text
    assert 'message 1: A1 → A2: destroy(A2, "obstacle 1", "place X6")' in text
    assert 'awaits "obstacle 1", empty (message 1)' in text or "awaits empty, \"obstacle 1\" (message 1)" in text


def test_tree_nests_records_under_their_parents(trace: Trace) -> None:
    lines = text_of(TraceTree(trace)).splitlines()
    operator = next(i for i, line in enumerate(lines) if "#8" in line)
    recognition = next(i for i, line in enumerate(lines) if "#9" in line)
    indent = lambda line: len(line) - len(line.lstrip(" │├└─"))  # noqa: E731
    assert recognition > operator
    assert indent(lines[recognition]) > indent(lines[operator])


def test_long_runs_of_similar_records_are_collapsed(trace: Trace) -> None:
    text = text_of(TraceTree(trace))
    assert "… 7 similar M-step records (#16–#22)" in text
    assert "candidate list 0" in text and "candidate list 1" in text
    assert not any(f"candidate list {n}" in text for n in range(2, 9))
    # The last record of the run stays visible.
    assert "destroy covers obstacle 1, empty" in text


def test_collapsing_can_be_turned_off(trace: Trace) -> None:
    text = text_of(TraceTree(trace, collapse=100))
    assert "similar" not in text
    assert all(f"candidate list {n}" in text for n in range(9))


def test_depth_cuts_the_tree_and_says_how_much_is_hidden(trace: Trace) -> None:
    text = text_of(TraceTree(trace, depth=3))
    assert "A1 plans" in text
    assert "PMA iteration" not in text
    assert "… 25 records below (raise the depth to see them)" in text


def test_agent_filter_keeps_that_agents_records_and_structure(trace: Trace) -> None:
    text = text_of(TraceTree(trace, agent="A2"))
    assert "A2: PMA iteration 1" in text
    assert "skill destroy" in text
    assert "planning round 1" in text  # the neutral records above it
    a1_lines = [line for line in text.splitlines() if "[A1]" in line]
    assert len(a1_lines) == 1 and "message [A1] A1 asks A2" in a1_lines[0]  # the request it got
    assert "A3 is unknown" not in text


def test_agent_filter_keeps_messages_the_agent_received() -> None:
    trace = Trace()
    run = trace.add("run", "run", agents=["A1", "A2"])
    a1 = trace.add("agent", "A1 plans", parent=run, agent="A1")
    trace.add("message", "A1 asks A2", parent=a1, agent="A1", id=3, **{"from": "A1", "to": "A2"},
              action="destroy", args={"o": "obstacle 1"}, reason="blocked", accepted=True)
    trace.add("m_step", "A1 searches", parent=a1, agent="A1", candidates=[], chosen=None)
    text = text_of(TraceTree(trace, agent="A2"))
    assert "message 3: A1 → A2" in text
    assert "A1 searches" not in text and "A1 plans" not in text


def test_root_shows_one_subtree(trace: Trace) -> None:
    text = text_of(TraceTree(trace, root=9))
    assert text.splitlines()[0].startswith("recognition [A1] blocked cells recognised  #9")
    assert "PMA" not in text


@pytest.mark.parametrize("kwargs", [{"depth": -1}, {"root": 999}, {"root": -1}])
def test_bad_arguments_are_refused(trace: Trace, kwargs: dict) -> None:
    with pytest.raises(ValueError):
        TraceTree(trace, **kwargs)


def test_an_empty_trace_renders() -> None:
    assert "no records" in text_of(TraceTree(Trace()))
    assert "no records of A1" in text_of(TraceTree(Trace(), agent="A1"))


KINDS = ["round", "agent", "pma", "m_step", "a_step", "p_step", "s_step", "operator", "failure", "wait"]


@st.composite
def traces(draw: st.DrawFn) -> Trace:
    trace = Trace()
    for index in range(draw(st.integers(1, 40))):
        parent = draw(st.none() | st.integers(0, index - 1)) if index else None
        trace.add(draw(st.sampled_from(KINDS)), f"record {index}", parent=parent,
                  agent=draw(st.sampled_from([None, "A1", "A2"])))
    return trace


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(traces())
def test_uncollapsed_tree_shows_every_record_once(trace: Trace) -> None:
    text = text_of(TraceTree(trace, collapse=10_000))
    shown = re.findall(r"  #(\d+)\b", text)
    assert sorted(map(int, shown)) == list(range(len(trace)))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(traces(), st.sampled_from(["A1", "A2"]))
def test_agent_filter_never_shows_another_agents_record(trace: Trace, agent: str) -> None:
    text = text_of(TraceTree(trace, agent=agent, collapse=10_000))
    shown = {int(i) for i in re.findall(r"  #(\d+)\b", text)}
    other = {r.id for r in trace if r.agent not in (None, agent)}
    own = {r.id for r in trace if r.agent == agent}
    assert not shown & other
    assert own <= shown  # the agent's records inside another agent's subtree are lifted up


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(traces(), st.integers(1, 4))
def test_depth_never_shows_deeper_records(trace: Trace, depth: int) -> None:
    text = text_of(TraceTree(trace, depth=depth, collapse=10_000))
    shown = {int(i) for i in re.findall(r"  #(\d+)\b", text)}
    assert all(len(trace.ancestors(i)) < depth for i in shown)
    assert {r.id for r in trace if len(trace.ancestors(r.id)) < depth} == shown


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
    assert "A1: 3 steps" in text or "A1: 2 steps" in text or "A1: 1 step\n" in text


def test_a_kind_that_starts_the_summary_is_not_repeated() -> None:
    trace = Trace()
    trace.add("round", "round 1: every member plans", number=1)
    text = render_text(TraceTree(trace))
    assert "round 1: every member plans" in text and "round round" not in text


def test_one_more_candidate_is_singular() -> None:
    from engine.ui.viewer import _plural

    assert _plural(1, "more candidate") == "1 more candidate"
    assert _plural(2, "more candidate") == "2 more candidates"


def test_piped_reports_are_not_wrapped_at_80_columns() -> None:
    import io

    from engine.ui.viewer import PIPE_WIDTH, report_console

    assert report_console(file=io.StringIO()).width == PIPE_WIDTH
    assert report_console(120, file=io.StringIO()).width == 120
