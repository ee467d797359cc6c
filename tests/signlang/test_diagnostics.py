"""Table-driven test of every diagnostic: bad input -> exact line, column and message."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from signlang import Diagnostic, SignError, diagnostics, load, load_text, loader, parse
from signlang.diagnostics import lines_of

# A valid world; each case appends lines to it (so case lines start at line 11).
BASE = """workspace {
  bounds (0, 0) (20, 20)
}
sign agent
sign place
sign obstacle
sign obstacle_type
sign ot1 : obstacle_type
sign "place X1" : place { image { point(2, 2) } }
sign move { significance (?a: agent, ?from: place, ?to: place) { ?a, ?from => ?a, ?to } }
"""
AGENT = 'agent A1 : agent { at "place X1"\n'

CASES = [
    ("syntax: expected words", "sign a : { }", 11, 10, "expected a sign name, found '{'"),
    ("syntax: missing place", AGENT + "  at\n}", 13, 1, "expected a sign name or 'point', found '}'"),
    ("syntax: bad character", "sign a @", 11, 8, "unexpected character '@'"),
    ("syntax: unterminated string", 'sign "abc', 11, 6, "unterminated string"),
    (
        "syntax: missing brace at end",
        "sign a { image { a }",
        11,
        21,
        "expected 'image', 'significance' or '}', found end of file",
    ),
    ("undefined sign", "sign b : nowhere", 11, 10, 'undefined sign "nowhere"'),
    (
        "undefined sign, close match",
        'sign b { image { "place X2" } }',
        11,
        18,
        'undefined sign "place X2" (did you mean "place X1"?)',
    ),
    ("duplicate sign", "sign place", 11, 6, 'sign "place" defined twice (first at w.sign:5:6)'),
    ("duplicate agent sign", AGENT + "}\nsign A1", 13, 6, 'sign "A1" defined twice (first at w.sign:11:7)'),
    ("reserved I", "sign I", 11, 6, "sign I is reserved"),
    ("undeclared variable", "sign m2 { significance (?a: agent) { ?a, ?b => ?a } }", 11, 42, "undeclared variable ?b"),
    ("variable in an image", "sign m2 { image { ?a } }", 11, 19, "variable ?a outside a significance or meaning"),
    (
        "undeclared variable in a sub-action",
        AGENT + " meaning move { do move(?a, ?x, ?to) } }",
        12,
        29,
        "undeclared variable ?x",
    ),
    (
        "undeclared where variable",
        AGENT + " meaning move where ?o : ot1 { path theta } }",
        12,
        21,
        "undeclared variable ?o",
    ),
    (
        "meaning without significance",
        AGENT + " meaning place { path theta } }",
        12,
        10,
        'meaning for "place", which has no significance',
    ),
    ("meaning of an undefined action", AGENT + " meaning fly { path theta } }", 12, 10, 'undefined sign "fly"'),
    (
        "meaning without operator",
        AGENT + " meaning move { } }",
        12,
        2,
        "a meaning needs an operator (path, skill or message) or sub-actions (do ...)",
    ),
    (
        "meaning with two operators",
        AGENT + " meaning move { path theta; skill go } }",
        12,
        2,
        "a meaning has one operator (path, skill or message), found several",
    ),
    ("sub-action arity", AGENT + " meaning move { do move(?a, ?to) } }", 12, 17, '"move" takes 3 arguments, found 2'),
    (
        "unknown operator",
        AGENT + " meaning move { path dijkstra } }",
        12,
        17,
        "unknown operator path dijkstra (known: auto, lian, theta, astar)",
    ),
    (
        "unknown operator parameter",
        AGENT + " meaning move { path lian(beta = 3) } }",
        12,
        27,
        "unknown parameter 'beta' of path lian (known: alpha, delta, hweight, smoothing)",
    ),
    ("alpha 0", AGENT + " meaning move { path lian(alpha = 0) } }", 12, 27, "alpha must be in (0, 180] degrees, got 0"),
    (
        "alpha above 180",
        AGENT + " meaning move { path lian(alpha = 180.5) } }",
        12,
        27,
        "alpha must be in (0, 180] degrees, got 180.5",
    ),
    (
        "delta below 1",
        AGENT + " meaning move { path lian(alpha = 30, delta = 0) } }",
        12,
        39,
        "delta must be an integer >= 1, got 0",
    ),
    (
        "delta not an integer",
        AGENT + " meaning move { path lian(delta = 2.5) } }",
        12,
        27,
        "delta must be an integer >= 1, got 2.5",
    ),
    ("negative circle radius", 'sign "place X2" : place { image { circle(5, 5, -1) } }', 11, 35, "negative radius -1"),
    ("unknown cognitive parameter", AGENT + " param colour = 3 }", 12, 2, "unknown cognitive parameter 'colour'"),
    (
        "bad cognitive parameter",
        AGENT + " param max_depth = 0 }",
        12,
        2,
        "bad parameter max_depth: 0 is not a positive integer",
    ),
    (
        "bad angle ladder",
        AGENT + " param angle_ladder = (30, 200) }",
        12,
        2,
        "bad parameter angle_ladder: 200.0 is not an angle in (0, 180]",
    ),
    (
        "parameter set twice",
        AGENT + " param max_depth = 3\n param max_depth = 4 }",
        13,
        2,
        "parameter 'max_depth' set twice (first at w.sign:12:2)",
    ),
    (
        "self-intersecting polygon",
        "sign o : obstacle { image { polygon((0,0),(4,4),(4,0),(0,4)) | ot1 } }",
        11,
        29,
        "invalid polygon: self-intersection at (2, 2)",
    ),
    (
        "polygon with 2 vertices",
        "sign o : obstacle { image { polygon((0,0),(4,4)) | ot1 } }",
        11,
        29,
        "a polygon needs at least 3 vertices, found 2",
    ),
    (
        "geometry out of bounds",
        'sign "place X9" : place { image { point(30, 5) } }',
        11,
        35,
        "geometry outside the workspace bounds (0, 0)-(20, 20)",
    ),
    (
        "agent inside an obstacle sign",
        "sign o : obstacle { image { polygon((1,1),(3,1),(3,3),(1,3)) | ot1 } }\n" + AGENT + "}",
        12,
        20,
        'agent "A1" starts inside obstacle "o" at (2, 2)',
    ),
    (
        "agent without a start",
        "agent A1 : agent { }",
        11,
        7,
        'agent "A1" has no start: add `at PLACE` or `at point(x, y)`',
    ),
    (
        "agent at a place without geometry",
        "agent A1 : agent { at place }",
        11,
        23,
        'place "place" has no geometry (point, circle or polygon) to start at',
    ),
    (
        "goal names an unknown sign",
        AGENT + '}\ngoal { A1, "place X7" }',
        13,
        12,
        'the goal names an undefined sign "place X7" (did you mean "place X1"?)',
    ),
    ("goal with a variable", AGENT + "}\ngoal { A1, ?x }", 13, 12, "a goal names signs only"),
    (
        "goal names I",
        AGENT + "}\ngoal { I }",
        13,
        8,
        'the goal names an undefined sign "I" (I exists only inside an agent\'s block',
    ),
    ("workspace twice", "workspace { bounds (0, 0) (1, 1) }", 11, 1, "workspace defined twice (first at w.sign:1:1)"),
]


@pytest.mark.parametrize("text, line, column, message", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_diagnostic(text: str, line: int, column: int, message: str) -> None:
    with pytest.raises(SignError) as caught:
        load_text(BASE + text, "w.sign")
    diagnostics = caught.value.diagnostics
    assert diagnostics, "a bad input must give at least one diagnostic"
    first = diagnostics[0]
    assert (first.filename, first.line, first.column) == ("w.sign", line, column), first
    assert first.message.startswith(message), first.message
    assert "__ANON" not in first.message and "RPAR" not in first.message


def test_workspace_needs_bounds_and_valid_numbers() -> None:
    with pytest.raises(SignError) as caught:
        load_text("workspace {\n  resolution 0\n  agent_radius -1\n}\nsign a", "w.sign")
    got = [(d.line, d.column, d.message) for d in caught.value.diagnostics]
    assert got == [
        (1, 1, "workspace needs bounds: add `bounds (x0, y0) (x1, y1)`"),
        (2, 3, "resolution must be positive, got 0"),
        (3, 3, "negative radius -1"),
    ]


def test_rendering_is_header_source_line_and_caret() -> None:
    with pytest.raises(SignError) as caught:
        load_text(BASE + "sign b : nowhere", "w.sign")
    assert caught.value.render() == ('w.sign:11:10: error: undefined sign "nowhere"\nsign b : nowhere\n         ^')
    assert str(caught.value) == caught.value.render()


def test_every_error_of_a_run_is_reported() -> None:
    text = BASE + "sign b : nowhere\nsign place\n" + AGENT + " meaning move { path lian(alpha = 0) } }"
    with pytest.raises(SignError) as caught:
        load_text(text, "w.sign")
    assert [(d.line, d.column) for d in caught.value.diagnostics] == [(11, 10), (12, 6), (14, 27)]


def test_every_broken_statement_gets_a_syntax_error() -> None:
    text = "sign a : { }\nsign b\nsign c { image { point(1,) } }\nsign d\ngoal { }\n"
    with pytest.raises(SignError) as caught:
        parse(text, "w.sign")
    assert [(d.line, d.column) for d in caught.value.diagnostics] == [(1, 10), (3, 26), (5, 8)]


def test_syntax_errors_of_several_files_and_semantic_errors_are_reported(tmp_path: Path) -> None:
    (tmp_path / "a.sign").write_text("sign a : {\n", encoding="utf-8")
    (tmp_path / "b.sign").write_text("sign b\nsign b @\n", encoding="utf-8")
    (tmp_path / "c.sign").write_text("sign c\nsign c\nsign x : not_here\n", encoding="utf-8")
    paths = [tmp_path / name for name in ("a.sign", "b.sign", "c.sign")]
    with pytest.raises(SignError) as caught:
        load(paths)
    found = [(Path(d.filename).name, d.line, d.message.split(":")[0]) for d in caught.value.diagnostics]
    # The undefined name is not reported: it may be defined in the part that does not parse.
    assert found == [
        ("a.sign", 1, "expected a sign name, found '{'"),
        ("b.sign", 2, "unexpected character '@'"),
        ("c.sign", 2, 'sign "c" defined twice (first at ' + str(tmp_path / "c.sign")),
    ]


def test_include_of_a_missing_file(tmp_path: Path) -> None:
    main = tmp_path / "main.sign"
    main.write_text('sign a\ninclude "lib/none.sign"\n', encoding="utf-8")
    with pytest.raises(SignError) as caught:
        load([main])
    (d,) = caught.value.diagnostics
    assert (d.line, d.column) == (2, 1)
    assert d.message.startswith("cannot include") and d.message.endswith("no such file")


def test_include_cycle(tmp_path: Path) -> None:
    (tmp_path / "a.sign").write_text('sign a\ninclude "b.sign"\n', encoding="utf-8")
    (tmp_path / "b.sign").write_text('sign b\n\ninclude "a.sign"\n', encoding="utf-8")
    with pytest.raises(SignError) as caught:
        load([tmp_path / "a.sign"])
    (d,) = caught.value.diagnostics
    assert (Path(d.filename).name, d.line, d.column) == ("b.sign", 3, 1)
    assert d.message == "include cycle: a.sign -> b.sign -> a.sign"


def test_file_that_is_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "bad.sign"
    path.write_bytes(b'sign a\nsign "b\xff"\n')
    with pytest.raises(SignError) as caught:
        load([path])
    (d,) = caught.value.diagnostics
    assert (d.line, d.column, d.message) == (2, 8, "file is not UTF-8 text (byte 0xff)")


@pytest.mark.parametrize("text", ["", "   \n\n", "# only a comment\n"])
def test_empty_file(tmp_path: Path, text: str) -> None:
    path = tmp_path / "empty.sign"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SignError) as caught:
        load([path])
    (d,) = caught.value.diagnostics
    assert (d.line, d.column) == (1, 1)
    assert d.message == "empty file: a .sign file needs at least one statement"


def test_missing_top_level_file(tmp_path: Path) -> None:
    with pytest.raises(SignError) as caught:
        load([tmp_path / "nowhere.sign"])
    (d,) = caught.value.diagnostics
    assert d.line == 0 and d.message == "cannot read file: no such file"
    assert d.render() == f"{tmp_path / 'nowhere.sign'}: error: cannot read file: no such file"


def test_diagnostic_render_without_source() -> None:
    assert Diagnostic("f", 3, 4, "m").render() == "f:3:4: error: m"


@pytest.mark.parametrize(
    "text, message",
    [
        ('sign "place X2" : place { image { point(1e400, 5) } }', "a coordinate is too large"),
        ('sign "place X2" : place { image { point(' + "9" * 400 + ", 5) } }", "a coordinate is too large"),
        (AGENT + " param angle_ladder = (" + "9" * 400 + ") }", "bad parameter"),
        (AGENT + " meaning move { path lian(alpha = 1e400) } }", "alpha must be in (0, 180] degrees, got 1e999"),
        ("workspace { bounds (0, 0) (1, 1) agent_radius 1e999 }", "workspace defined twice"),
    ],
)
def test_huge_numbers_are_diagnostics_not_tracebacks(text: str, message: str) -> None:
    with pytest.raises(SignError) as caught:
        load_text(BASE + text, "w.sign")
    assert any(d.message.startswith(message) for d in caught.value.diagnostics), caught.value.render()


def test_form_feed_and_unicode_separators_do_not_shift_source_lines() -> None:
    with pytest.raises(SignError) as caught:
        load_text('sign "a\u2028b"\f\nsign c : nowhere', "w.sign")
    assert caught.value.render().splitlines()[1] == "sign c : nowhere"


# ---- warnings: what the language allows but is almost never meant (issue 9) ----------------

TRAPS = (
    BASE
    + """sign empty
sign destroy { significance (?a: agent, ?o: obstacle, ?p: place) { ?a, ?p | ?o, ?p => ?a, ?p | ?o, empty } }
sign "place D" : place { image { polygon((5, 5), (6, 5), (6, 6), (5, 6)) } }
sign "place G" : place { image { circle(15, 15, 2) } }
"""
)
TRAP_AGENT = (
    'agent A1 : agent { at "place X1" meaning move { path theta } '
    "meaning destroy (?o: obstacle) where ?o : ot1 { skill destroy } }\n"
)
GOAL = 'goal { A1, "place G" }\n'


def _warnings(text: str) -> list[Diagnostic]:
    found: list[Diagnostic] = []
    load_text(text, "w.sign", warnings=found)
    return found


def test_a_sound_world_has_no_warning() -> None:
    assert _warnings(TRAPS + 'sign "door" : obstacle { image { "place D" | ot1 } }\n' + TRAP_AGENT + GOAL) == []


@pytest.mark.parametrize(
    ("extra", "line", "column", "message"),
    [
        (
            'sign "door" { image { "place D" | ot1 } }\n',
            15,
            6,
            'sign "door" has an obstacle\'s image (a place and the type "ot1") but is not an obstacle',
        ),
        (
            'sign "door" : obstacle { image { polygon((5, 5), (6, 5), (6, 6), (5, 6)) | ot1 } }\n',
            15,
            6,
            'obstacle "door" can never be removed: "destroy" needs its "place", but its image names none',
        ),
    ],
    ids=["obstacle image, no obstacle role", "destroy can never apply"],
)
def test_sign_traps(extra: str, line: int, column: int, message: str) -> None:
    (warning,) = _warnings(TRAPS + extra + TRAP_AGENT + GOAL)
    assert (warning.severity, warning.line, warning.column) == ("warning", line, column)
    assert warning.message.startswith(message)
    assert warning.render().startswith(f"w.sign:{line}:{column}: warning: ")
    assert warning.source is not None  # rendered with its source line after the load


@pytest.mark.parametrize(
    ("extra", "named"),
    [
        ('sign "door" { image { "place D" | ot1 } }\n', ["door"]),
        ('sign ot2 : ot1\nsign "door" { image { "place D" | ot2 } }\n', ["door"]),
        ('sign "door" { image { polygon((5, 5), (6, 5), (6, 6), (5, 6)) | ot1 } }\n', ["door"]),
        ('sign "door" : ot1 { image { "place D" } }\n', []),
        ('sign "door" { image { "place G" | ot1 } }\n', []),
        ('sign "door" { image { "place D" | ot1 } }\nsign "gate" { image { ot1 | "place D" } }\n', ["door", "gate"]),
        (
            'sign "door" : obstacle { image { "place D" | ot1 } }\nsign "gate" : "door" { image { "place D" | ot1 } }\n',
            [],
        ),
    ],
    ids=[
        "place and type",
        "subtype",
        "polygon and type",
        "type by ':' only",
        "place without polygon",
        "two",
        "obstacles",
    ],
)
def test_obstacle_like_signs(extra: str, named: list[str]) -> None:
    """Only the signs whose image names a type are looked at (the table of links finds them):
    the same warnings as a look at every sign, and none for what is no obstacle's image."""
    found = [w.message for w in _warnings(TRAPS + extra + TRAP_AGENT + GOAL) if "obstacle's image" in w.message]
    assert [message.split('"')[1] for message in found] == named


@pytest.mark.parametrize(
    ("extra", "removable"),
    [
        ('sign "door" : obstacle { image { "place D" | ot1 } }\n', True),
        (
            'sign "room" : place\nsign "hall" : "room" { image { polygon((8, 8), (9, 8), (9, 9), (8, 9)) } }\nsign "door" : obstacle { image { "hall" | ot1 } }\n',
            True,
        ),
        (
            'sign "hall" { image { polygon((8, 8), (9, 8), (9, 9), (8, 9)) } }\nsign "door" : obstacle { image { "hall" | ot1 } }\n',
            False,
        ),
        ('sign "door" : obstacle { image { polygon((5, 5), (6, 5), (6, 6), (5, 6)) | ot1 } }\n', False),
    ],
    ids=["place", "place two links away", "no place", "a polygon alone"],
)
def test_removable_obstacles(extra: str, removable: bool) -> None:
    """An obstacle whose image names a place, in one step or more, can be removed; one that
    names none cannot (the place variable of the removing action has nothing to bind)."""
    found = [w for w in _warnings(TRAPS + extra + TRAP_AGENT + GOAL) if "can never be removed" in w.message]
    assert not found if removable else len(found) == 1


def test_unknown_skill_name() -> None:
    agent = TRAP_AGENT.replace("skill destroy", "skill destory")
    (warning,) = _warnings(TRAPS + agent + GOAL)
    assert (warning.line, warning.column) == (15, 116)
    assert warning.message.startswith('skill "destory" names no action or sign of the world (did you mean "destroy"?)')


def test_goal_circle_of_radius_zero() -> None:
    (warning,) = _warnings(TRAPS.replace("circle(15, 15, 2)", "circle(15, 15, 0)") + TRAP_AGENT + GOAL)
    assert (warning.line, warning.column) == (16, 12)
    assert "is a circle of radius 0" in warning.message


def test_world_without_a_goal() -> None:
    (warning,) = _warnings(TRAPS + TRAP_AGENT)
    assert (warning.line, warning.message) == (
        0,
        "the world has no goal: there is nothing to plan (add `goal { ... }`)",
    )
    assert warning.render() == "w.sign: warning: the world has no goal: there is nothing to plan (add `goal { ... }`)"


def test_warnings_do_not_stop_the_load_and_errors_come_alone() -> None:
    world = load_text(TRAPS + TRAP_AGENT)  # no list given: warnings are simply not collected
    assert world.agent_names == ("A1",)
    found: list[Diagnostic] = []
    with pytest.raises(SignError):
        load_text(TRAPS + TRAP_AGENT + "sign x : nowhere\n", "w.sign", warnings=found)
    assert found == []


def test_check_prints_warnings_and_exits_0(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from engine.cli.program import main

    path = tmp_path / "w.sign"
    path.write_text(TRAPS + TRAP_AGENT)
    assert main(["check", str(path)]) == 0
    out, err = capsys.readouterr()
    assert out == f"{path}: 15 signs, 1 agent, 0 obstacles\n"
    assert (
        err
        == f"{path}: warning: the world has no goal: there is nothing to plan (add `goal {{ ... }}`)\nsignworld check: 1 warning\n"
    )


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet="ab\n", max_size=60), st.lists(st.integers(-1, 30), max_size=6))
def test_lines_of_gives_the_lines_that_splitting_gives(text: str, numbers: list[int]) -> None:
    rows = text.split("\n")
    expected = {n: rows[n - 1] for n in numbers if 1 <= n <= len(rows)}
    saved = diagnostics._BLOCK
    try:
        for block in (1, 3, saved):  # blocks of lines skipped by counting, of several sizes
            diagnostics._BLOCK = block
            assert lines_of(text, numbers) == expected
    finally:
        diagnostics._BLOCK = saved


FILLER = "".join(f'sign "filler {i}" : place {{ image {{ point(1, 1) }} }}\n' for i in range(3000))


# A check lets the text of a large file go a piece at a time (signlang.loader.PIECE_CHARS):
# with small pieces, the rest of these files is read as a text of its own several times over.
PIECES = pytest.mark.parametrize("piece", [1000, loader.PIECE_CHARS], ids=["small pieces", "one piece"])


@PIECES
def test_a_warning_of_a_large_file_shows_its_own_source_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, piece: int
) -> None:
    # the checked file's text is kept packed, and the line is found without splitting it
    monkeypatch.setattr(loader, "PIECE_CHARS", piece)
    trap = 'sign "door" : place { image { "place D" | ot1 } }'
    path = tmp_path / "w.sign"
    path.write_text(TRAPS + FILLER + trap + "\n" + TRAP_AGENT + GOAL, encoding="utf-8")
    found: list[Diagnostic] = []
    load([path], warnings=found)
    (warning,) = found
    assert (warning.line, warning.source) == (TRAPS.count("\n") + 3001, trap)


@PIECES
@pytest.mark.parametrize(
    ("last", "line", "column"),
    [("sign z : nowhere", "sign z : nowhere", 10), ("sign z : place {{ }}", "sign z : place {{ }}", 17)],
    ids=["undefined name", "syntax error"],
)
def test_an_error_of_a_large_file_shows_its_own_source_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, piece: int, last: str, line: str, column: int
) -> None:
    monkeypatch.setattr(loader, "PIECE_CHARS", piece)
    path = tmp_path / "w.sign"
    path.write_text(BASE + FILLER + last + "\n", encoding="utf-8")
    with pytest.raises(SignError) as caught:
        load([path])
    (diagnostic,) = caught.value.diagnostics
    assert (diagnostic.line, diagnostic.column) == (BASE.count("\n") + 3001, column)
    assert caught.value.render().splitlines()[1:] == [line, " " * (column - 1) + "^"]
