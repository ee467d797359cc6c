"""Bad ``.sign`` input: syntax, names, geometry, includes, encodings, resource limits.

Each case is answered by one located diagnostic (``FILE:LINE:COL: error: ...``) and exit 1,
from ``check`` and from ``plan`` alike, before any planning work starts.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from signlang.loader import MAX_ERRORS

# (name, edit of the case study: (old, new), text on the line the error names, message fragment)
EDITS = [
    ("syntax", ("sign empty", "sign empty {"), None, "error: "),
    ("undefined name", ('at "place X4"', 'at "place X44"'), '"place X44"', 'undefined sign "place X44"'),
    (
        "two vertices",
        ("polygon((30, 0), (32, 0), (32, 16), (30, 16))", "polygon((30, 0), (32, 0))"),
        "polygon((30, 0), (32",
        "at least 3 vertices",
    ),
    (
        "self-intersection",
        ("polygon((30, 0), (32, 0), (32, 16), (30, 16))", "polygon((30, 0), (32, 16), (32, 0), (30, 16))"),
        "polygon((30, 0), (32",
        "self-intersection",
    ),
    ("outside the bounds", ("point(5, 32)", "point(5, 320)"), "point(5, 320)", "outside the workspace bounds"),
    ("negative radius", ("circle(52, 20, 3)", "circle(52, 20, -3)"), "circle(52, 20, -3)", "negative radius"),
    ("too fine a grid", ("resolution 1.0", "resolution 0.0001"), "resolution ", "more than the limit of 16,777,216"),
    (
        "too large bounds",
        ("bounds (0, 0) (60, 40)", "bounds (0, 0) (1e9, 1e9)"),
        "resolution ",
        "workspace grid would have",
    ),
    (
        "delta over the diagonal",
        ("alpha = 30, delta = 4", "alpha = 30, delta = 400"),
        "delta = 400",
        "longer than the workspace grid's diagonal (72.1 cells)",
    ),
    (
        "hweight below 1",
        ("alpha = 30, delta = 4", "alpha = 30, delta = 4, hweight = 0.5"),
        "hweight = 0.5",
        "hweight must be a number >= 1, got 0.5",
    ),
    (
        "start inside an obstacle",
        ('at "place X4"', "at point(16.5, 8)"),
        "at point(16.5, 8)",
        'starts inside obstacle "obstacle 1"',
    ),
    (
        "goal inside an obstacle",
        ("circle(52, 20, 3)", "point(31, 20)"),
        "goal {",
        'the goal place "place X1" lies inside obstacle "obstacle 2"',
    ),
    ("goal inside a wall", ("circle(52, 20, 3)", "circle(31, 5, 0.5)"), "goal {", "lies inside a wall"),
]


@pytest.mark.parametrize(("name", "edit", "where", "fragment"), EDITS, ids=[e[0] for e in EDITS])
def test_check_reports_one_located_error(
    tmp_path: Path, relocation: str, run, expect, name: str, edit: tuple[str, str], where: str | None, fragment: str
) -> None:
    old, new = edit
    assert old in relocation
    text = relocation.replace(old, new, 1)
    path = tmp_path / "w.sign"
    path.write_text(text, encoding="utf-8")
    code, out, err = run(["check", str(path)])
    expect(code, err, 1, fragment)
    if where is not None:
        line = text[: text.index(where)].count("\n") + 1
        assert re.search(rf"^{re.escape(str(path))}:{line}:\d+: error: .*{re.escape(fragment)}", err, re.M), err
    assert out == ""


@pytest.mark.parametrize(
    "edit", [("resolution 1.0", "resolution 0.0001"), ("alpha = 30, delta = 4", "alpha = 30, delta = 400")]
)
def test_plan_refuses_before_work_starts(tmp_path: Path, relocation: str, run, expect, edit: tuple[str, str]) -> None:
    path = tmp_path / "w.sign"
    path.write_text(relocation.replace(*edit, 1), encoding="utf-8")
    code, out, err = run(["plan", str(path)])
    expect(code, err, 1, f"{path}:")
    assert out == ""


@pytest.mark.parametrize("target", ["/dev/zero", "folder", "pipe"])
def test_include_of_anything_but_a_regular_file(tmp_path: Path, run, expect, target: str) -> None:
    if target == "folder":
        (tmp_path / "folder").mkdir()
    elif target == "pipe":
        os.mkfifo(tmp_path / "pipe")  # opening it for reading would wait for a writer forever
    path = tmp_path / "w.sign"
    path.write_text(f'sign a\ninclude "{target}"\n', encoding="utf-8")
    code, _, err = run(["check", str(path)])
    expect(code, err, 1, f"{path}:2:1: error: cannot include")
    assert "not a regular file" in err or "is a directory" in err


def test_a_device_on_the_command_line(run, expect) -> None:
    code, _, err = run(["check", "/dev/zero"])
    expect(code, err, 1, "/dev/zero: error: cannot read file: not a regular file")


def test_missing_include_and_cycle(tmp_path: Path, run, expect) -> None:
    (tmp_path / "a.sign").write_text('include "b.sign"\nsign a\n')
    (tmp_path / "b.sign").write_text('include "a.sign"\ninclude "none.sign"\nsign b\n')
    code, _, err = run(["check", str(tmp_path / "a.sign")])
    expect(code, err, 1, "include cycle: a.sign -> b.sign -> a.sign")
    assert "cannot include" in err and "no such file" in err


@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"])
def test_every_line_ending_is_a_line_ending(tmp_path: Path, relocation: str, run, newline: str) -> None:
    path = tmp_path / "w.sign"
    path.write_bytes(relocation.replace("\n", newline).encode("utf-8"))
    code, out, err = run(["check", str(path)])
    assert (code, err) == (0, "")
    assert out == f"{path}: 22 signs, 2 agents, 7 obstacles\n"


def test_cr_only_diagnostics_have_the_right_line(tmp_path: Path, run, expect) -> None:
    path = tmp_path / "w.sign"
    path.write_bytes(b"sign a\rsign b : a\rsign c : nope\r")
    code, _, err = run(["check", str(path)])
    expect(code, err, 1, f'{path}:3:10: error: undefined sign "nope"')


def test_bad_encoding_is_located(tmp_path: Path, run, expect) -> None:
    path = tmp_path / "w.sign"
    path.write_bytes('sign a\nsign "caf\xe9"\n'.encode("latin-1"))
    code, _, err = run(["check", str(path)])
    expect(code, err, 1, f"{path}:2:10: error: file is not UTF-8 text (byte 0xe9)")


def test_a_byte_order_mark_is_fine(tmp_path: Path, run) -> None:
    path = tmp_path / "w.sign"
    path.write_bytes(b"\xef\xbb\xbfsign a\n")
    assert run(["check", str(path)])[0] == 0


def test_errors_of_every_kind_are_capped_alike(tmp_path: Path, run, expect) -> None:
    path = tmp_path / "w.sign"
    path.write_text("sign a\n" + "".join(f"sign s{i} : nope{i}\n" for i in range(20_000)))
    code, _, err = run(["check", str(path)])
    expect(code, err, 1, f"too many errors; stopped after {MAX_ERRORS} (19,950 more not shown)")
    headers = [line for line in err.splitlines() if ": error: " in line]
    assert len(headers) == MAX_ERRORS + 1
    assert err.rstrip().endswith("signworld check: 20000 errors")
