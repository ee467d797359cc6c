"""The progress helper yields every item, drawing a bar only when asked to."""

from __future__ import annotations

import io

from rich.console import Console

from engine.ui.progress import track


def test_disabled_track_yields_every_item_and_draws_nothing(capsys) -> None:
    assert list(track(range(5), "counting", enabled=False)) == [0, 1, 2, 3, 4]
    captured = capsys.readouterr()
    assert captured.out == captured.err == ""


def test_default_is_off_when_stderr_is_not_a_terminal(capsys) -> None:
    assert list(track(iter("abc"), "letters")) == ["a", "b", "c"]
    assert capsys.readouterr().err == ""


def test_forced_track_draws_the_description_and_count() -> None:
    sink = io.StringIO()
    console = Console(file=sink, force_terminal=True, width=100, color_system=None)
    assert list(track(["x", "y", "z"], "planning tasks", enabled=True, console=console)) == ["x", "y", "z"]
    drawn = sink.getvalue()
    assert "planning tasks" in drawn
    assert "3/3" in drawn


def test_generators_with_a_total() -> None:
    sink = io.StringIO()
    console = Console(file=sink, force_terminal=True, width=100, color_system=None)
    items = list(track((n * n for n in range(4)), "squares", enabled=True, total=4, console=console))
    assert items == [0, 1, 4, 9]
    assert "4/4" in sink.getvalue()
