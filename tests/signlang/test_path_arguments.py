"""Path-operator arguments in ``.sign`` text are checked against kb.pathvocab's table."""

from __future__ import annotations

from pathlib import Path

import pytest

import signlang

WORLD = """workspace {{ bounds (0, 0) (10, 10) }}
sign agent
sign place
sign move {{ significance (?a: agent, ?to: place) {{ ?a => ?a, ?to }} }}
agent A1 {{ at point(1, 1) meaning move {{ path lian({argument}) }} }}
"""


def _errors(tmp_path: Path, argument: str) -> list[str]:
    path = tmp_path / "w.sign"
    path.write_text(WORLD.format(argument=argument))
    with pytest.raises(signlang.SignError) as raised:
        signlang.load([str(path)])
    return [d.message for d in raised.value.diagnostics]


def test_delta_too_large_for_a_float_is_a_diagnostic_not_a_traceback(tmp_path: Path) -> None:
    # float(10**400) overflowed inside the range check
    big = "1" + "0" * 400
    assert _errors(tmp_path, f"delta = {big}") == [
        f"delta {big} is longer than the workspace grid's diagonal (14.1 cells)"
    ]


@pytest.mark.parametrize(
    ("argument", "message"),
    [
        ("alpha = 0", "alpha must be in (0, 180] degrees, got 0"),
        ("delta = 2.5", "delta must be an integer >= 1, got 2.5"),
        ("hweight = 0.5", "hweight must be a number >= 1, got 0.5"),
    ],
)
def test_an_out_of_range_argument_names_its_range(tmp_path: Path, argument: str, message: str) -> None:
    assert _errors(tmp_path, argument) == [message]
