"""The viewer, explanations and pictures on the real run of the paper's case study."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from fresh import fresh_outputs

from engine.ui.explain import explain_step, valid_ids
from engine.ui.picture import save_plan_picture
from engine.ui.viewer import PlanReport, TraceTree, render_text

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "relocation.sign"


@pytest.fixture(scope="module")
def relocation():
    from engine.coalition import plan_coalition
    from signlang.loader import load

    return plan_coalition(load([EXAMPLE]))


def test_trace_tree_of_the_case_study(relocation) -> None:
    text = render_text(TraceTree(relocation.trace), width=160)
    assert "activation: I move → path lian(alpha=30, delta=4)" in text
    assert re.search(r'blocked by "obstacle 1" at cells \(\d+,\d+\)–\(\d+,\d+\)', text)
    assert re.search(r'→ "place X6" \(1\.00\) → "obstacle 1" \(1\.00\)', text)  # bottom-up recognition
    assert "activation: I destroy → skill destroy" in text
    assert re.search(r"message \d+: A1 → A2: destroy\(A2, \"obstacle 1\", \"place X6\"\)", text)
    assert len(relocation.trace) > 50


def test_agent_filter_and_depth_on_the_case_study(relocation) -> None:
    a2 = render_text(TraceTree(relocation.trace, agent="A2"), width=160)
    assert "[A2]" in a2
    assert all("[A1]" not in line or "message" in line for line in a2.splitlines())
    shallow = render_text(TraceTree(relocation.trace, depth=2), width=160)
    assert "records below (raise the depth to see them)" in shallow
    assert "M-step" not in shallow


def test_report_and_explanations_of_the_case_study(relocation) -> None:
    report = render_text(PlanReport(relocation), width=160)
    assert report.startswith("✔ plan found")
    destroyer = next(s.id for s in relocation.steps["A2"] if s.action == "destroy" and ("o", "obstacle 1") in s.args)
    text = explain_step(relocation, destroyer)
    assert text.startswith(f"{destroyer}: A2 destroys obstacle 1 at place X6 (skill destroy) because A1 asked (message")
    assert "A1's path to place X1 is blocked by obstacle 1, recognised from cells (" in text
    for step_id in valid_ids(relocation):  # every step and message can be explained
        assert explain_step(relocation, step_id)


def test_picture_of_the_case_study_is_the_same_in_fresh_processes(relocation, tmp_path: Path) -> None:
    first, second = tmp_path / "a.svg", tmp_path / "b.svg"
    save_plan_picture(relocation, first)
    code = (
        "import sys, signlang; from engine.coalition import plan_coalition\n"
        "from engine.ui.picture import save_plan_picture\n"
        "save_plan_picture(plan_coalition(signlang.load([sys.argv[1]])), sys.argv[2])"
    )
    fresh_outputs(code, str(EXAMPLE), str(second), seeds=("2",))
    assert first.read_bytes() == second.read_bytes()
    svg = first.read_text()
    assert "obstacle 1 (destroyed)" in svg and "obstacle 2 (destroyed)" in svg
