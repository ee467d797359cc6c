"""The plan report written without rich (engine.ui.report): the bytes rich writes when piped.

``signworld plan`` prints its report as plain text when rich would print plain text anyway (the
output is not a terminal and no --width is given); what users read in a pipe or a file must not
change with it, so every test compares with rich's own output.
"""

from __future__ import annotations

import doctest
import io
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rich.console import Group

import engine.ui.report
from engine.cli.program import main
from engine.pipeline import load_world, plan_world
from engine.ui.report import ReportColumn, ReportTable, Styled, plain_report, plan_report_blocks, prints_plain
from engine.ui.text import report_console
from engine.ui.viewer import PlanReport, rich_table, rich_text

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "relocation.sign"


def rich_piped(blocks: list[Styled | ReportTable]) -> str:
    """What rich prints for ``blocks`` on a piped output (not a terminal, no --width)."""
    out = io.StringIO()
    renderables = [rich_table(b) if isinstance(b, ReportTable) else rich_text(b) for b in blocks]
    report_console(None, file=out).print(Group(*renderables))
    return out.getvalue()


def test_docstring_examples() -> None:
    assert doctest.testmod(engine.ui.report).failed == 0


def test_the_case_study_piped_is_what_rich_printed(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", str(EXAMPLE)]) == 0
    out = capsys.readouterr().out
    result = plan_world(load_world([str(EXAMPLE)]).world, [str(EXAMPLE)])
    expected = io.StringIO()
    report_console(None, file=expected).print(PlanReport(result))
    assert out == expected.getvalue()
    assert out.startswith("✔ plan found\nA1: 5 steps")


# ordinary report text, and what rich reads otherwise: markup, emoji codes, wide and combining
# characters, control characters, line breaks
ORDINARY = st.text(alphabet='abcXY 0123.,()"=→·∠°–', max_size=12)
# a title no wider than the narrowest table (one column of one character: 5 wide); a wider one
# would wrap, which is left to rich
ORDINARY_TITLE = st.text(alphabet="abc XY0", max_size=5)
ANY = st.text(alphabet='aZ 1:-_[]/\\"→✔é漢\u0301\t\r\x07\n', max_size=12)


def tables(text: st.SearchStrategy[str], title: st.SearchStrategy[str]) -> st.SearchStrategy[ReportTable]:
    def table(columns: int) -> st.SearchStrategy[ReportTable]:
        column = st.builds(
            ReportColumn,
            header=text.filter(lambda h: h.strip() != ""),
            justify=st.sampled_from(["left", "right"]),
            no_wrap=st.booleans(),
            overflow=st.sampled_from(["fold", "ellipsis"]),
        )
        cell = st.one_of(text, st.builds(lambda a, b: Styled(((a, ""), (b, "dim"))), text, text))
        return st.builds(
            ReportTable,
            title=title,
            columns=st.lists(column, min_size=columns, max_size=columns).map(tuple),
            rows=st.lists(st.lists(cell, min_size=columns, max_size=columns).map(tuple), max_size=4).map(tuple),
        )

    return st.integers(1, 4).flatmap(table)


def blocks(
    text: st.SearchStrategy[str], title: st.SearchStrategy[str]
) -> st.SearchStrategy[list[Styled | ReportTable]]:
    line = st.builds(lambda a, b: Styled(((a, "bold"), (b, ""))), text, text)
    return st.lists(st.one_of(line, tables(text, title)), min_size=1, max_size=4)


@settings(max_examples=100, deadline=None)
@given(blocks(ORDINARY, ORDINARY_TITLE))
def test_ordinary_text_is_written_as_rich_writes_it(report: list[Styled | ReportTable]) -> None:
    plain = plain_report(report)
    assert plain is not None  # such text is never left to rich
    assert plain == rich_piped(report)


@settings(max_examples=200, deadline=None)
@given(blocks(ANY, ANY))
def test_other_text_is_written_as_rich_writes_it_or_left_to_rich(report: list[Styled | ReportTable]) -> None:
    plain = plain_report(report)
    assert plain is None or plain == rich_piped(report)


def test_a_header_of_two_lines_is_written_as_rich_writes_it() -> None:
    # found by hypothesis: the header row was written as one line, its newline inside the box
    table = ReportTable("", (ReportColumn("1\n"),), ())
    assert plain_report([table]) == rich_piped([table]) == "┏━━━┓\n┃ 1 ┃\n┃   ┃\n┡━━━┩\n└───┘\n"


def test_markup_in_a_reason_is_left_to_rich() -> None:
    # rich reads a str cell as console markup: "[bold]" vanishes, ":thumbs_up:" becomes an emoji
    for reason in ("[bold]x[/bold]", "ok :thumbs_up: ok"):
        table = ReportTable("A1: 1 step", (ReportColumn("why"),), ((reason,),))
        assert plain_report([table]) is None
        assert reason not in rich_piped([table])


@pytest.mark.parametrize(
    ("environment", "plain"),
    [
        ({}, True),
        ({"FORCE_COLOR": "1"}, False),
        ({"TTY_COMPATIBLE": "1"}, False),
        ({"TTY_COMPATIBLE": "0", "FORCE_COLOR": "1"}, True),
    ],
)
def test_an_output_rich_treats_as_a_terminal_is_left_to_rich(
    monkeypatch: pytest.MonkeyPatch, environment: dict[str, str], plain: bool
) -> None:
    for name in ("FORCE_COLOR", "TTY_COMPATIBLE"):
        monkeypatch.delenv(name, raising=False)
    for name, value in environment.items():
        monkeypatch.setenv(name, value)
    assert prints_plain(io.StringIO(), None) is plain
    assert report_console(None, file=io.StringIO()).is_terminal is not plain


def test_an_output_in_another_encoding_is_left_to_rich() -> None:
    latin = io.TextIOWrapper(io.BytesIO(), encoding="latin-1")
    assert not prints_plain(latin, None)


def test_every_example_report_is_written_as_rich_writes_it() -> None:
    # a few worlds with messages, removals and waits besides the case study
    for name in ("relocation.sign", "four_agents.sign"):
        path = ROOT / "examples" / name
        if not path.exists():
            continue
        result = plan_world(load_world([str(path)]).world, [str(path)])
        report = plan_report_blocks(result)
        assert plain_report(report) == rich_piped(report)
