"""The grammar and the parser: LALR without conflicts, positions, tokens in words."""

from __future__ import annotations

import logging

import pytest
from hypothesis import given
from hypothesis import strategies as st
from lark import Lark, logger

from signlang import SignError, ast, parse
from signlang.parser import GRAMMAR_PATH


def test_grammar_is_lalr_without_conflicts(caplog: pytest.LogCaptureFixture) -> None:
    # lark resolves shift/reduce conflicts silently and reports them on its debug log.
    previous = logger.level
    logger.setLevel(logging.DEBUG)
    try:
        with caplog.at_level(logging.DEBUG, logger="lark"):
            Lark(GRAMMAR_PATH.read_text(encoding="utf-8"), parser="lalr", debug=True)
    finally:
        logger.setLevel(previous)
    assert not [r for r in caplog.records if "conflict" in r.getMessage().lower()]


def test_positions_are_kept_but_not_compared() -> None:
    module = parse('sign a\n  sign "b c" : a { image { point(1, 2) } }')
    second = module.statements[1]
    assert (second.line, second.column) == (2, 3)
    assert (second.name.line, second.name.column) == (2, 8)
    image = second.items[0]
    assert (image.line, image.end_line) == (2, 2)
    assert module == ast.Module(
        (
            ast.SignDecl(ast.Name("a")),
            ast.SignDecl(ast.Name("b c"), (ast.Name("a"),), (ast.Image(((ast.PointG(1, 2),),)),)),
        )
    )


def test_keywords_double_as_sign_names() -> None:
    module = parse("sign agent\nagent A1 : agent { at place; meaning move (?a: agent) { path theta } }")
    agent = module.statements[1]
    assert agent.isa == (ast.Name("agent"),)
    assert agent.items[0] == ast.At(ast.Name("place"))


def test_values_and_numbers() -> None:
    module = parse(
        'agent A { param a = (30, 45.5); param b = true; param c = greedy; param d = "x y"; '
        "param e = -2.5e-3; param f = () }"
    )
    values = [item.value for item in module.statements[0].items]
    assert values == [(30, 45.5), True, "greedy", "x y", -2.5e-3, ()]
    assert isinstance(values[0][0], int) and isinstance(values[0][1], float)


def test_escapes_in_names() -> None:
    (sign,) = parse(r'sign "say \"hi\" \\ there"').statements
    assert sign.name.value == 'say "hi" \\ there'


def test_expected_tokens_are_words() -> None:
    with pytest.raises(SignError) as caught:
        parse("sign a {\n  significance (?a: ) { }\n}")
    (d,) = caught.value.diagnostics
    assert (d.line, d.column) == (2, 21)
    assert d.message == "expected a sign name, found ')'"


def test_statement_keywords_listed_at_top_level() -> None:
    with pytest.raises(SignError) as caught:
        parse("sign a\n42\n")
    (d,) = caught.value.diagnostics
    assert d.message == (
        "expected ':', 'agent', 'fact', 'goal', 'include', 'sign', 'workspace', '{' or end of file, found number 42"
    )


def test_maker_makes_the_same_frozen_node() -> None:
    import dataclasses

    made = ast.maker(ast.Num)(2.5, 4, 9, 4)
    assert made == ast.Num(2.5) and hash(made) == hash(ast.Num(2.5))
    assert (made.line, made.column, made.end_line) == (4, 9, 4)
    significance = ast.maker(ast.SignificanceDecl)((), ((ast.Var("a"),),), (), 7, 1, 2, 8)
    assert significance == ast.SignificanceDecl((), ((ast.Var("a"),),), ())
    assert (significance.arrow_line, significance.line, significance.column, significance.end_line) == (7, 1, 2, 8)
    with pytest.raises(dataclasses.FrozenInstanceError):
        made.value = 3  # type: ignore[misc]


def test_ordered_events_negations_and_equalities() -> None:
    module = parse(
        "sign s { significance (?x, ?y) {\n"
        "  on(?x, ?y) | not clear(?y) | not ?x, b | ?x != ?y | ?x = c => handempty() } }"
    )
    matrix = module.statements[0].items[0]
    x, y = ast.Var("x"), ast.Var("y")
    assert matrix.conditions == (
        ast.Ordered(ast.Name("on"), (x, y)),
        ast.Negated(ast.Ordered(ast.Name("clear"), (y,))),
        ast.Negated((x, ast.Name("b"))),
        ast.Equality(x, y, negated=True),
        ast.Equality(x, ast.Name("c")),
    )
    assert matrix.effects == (ast.Ordered(ast.Name("handempty"), ()),)
    assert (matrix.conditions[1].line, matrix.conditions[1].column) == (2, 16)
    assert ast.Ordered(ast.Name("on"), (x, y)) != ast.Ordered(ast.Name("on"), (y, x))


def test_not_is_a_keyword_only_where_a_column_starts() -> None:
    module = parse('sign "not"\nsign x : "not" { image { a, not } }')
    assert module.statements[1].isa == (ast.Name("not"),)
    with pytest.raises(SignError):
        parse("sign x { image { not } }")


# ---- layout: comments and blank lines (what the pretty-printer keeps) ----------------------------


def _comments_by_whole_scan(text: str) -> tuple[ast.Comment, ...]:
    """The comments as a scan of the whole text finds them: the oracle of the line-wise search."""
    import re

    found = []
    for match in re.finditer(r"\"(?:[^\"\\\n]|\\.)*\"|'(?:[^'\\\n]|\\.)*'|#[^\n]*", text):
        if match.group().startswith("#"):
            start = match.start()
            line_start = text.rfind("\n", 0, start) + 1
            found.append(
                ast.Comment(
                    text.count("\n", 0, start) + 1,
                    start - line_start + 1,
                    match.group().rstrip(),
                    bool(text[line_start:start].strip()),
                )
            )
    return tuple(found)


LAYOUT_TEXT = st.text(alphabet=st.sampled_from(list("a #\"'\\\n\t\r\u2028\u00a0x")), max_size=60)


@given(LAYOUT_TEXT)
def test_comments_are_found_line_by_line_as_by_a_whole_scan(text: str) -> None:
    from signlang.parser import _comments

    assert _comments(text) == _comments_by_whole_scan(text)


@given(LAYOUT_TEXT)
def test_blank_lines_are_the_lines_of_white_space(text: str) -> None:
    from signlang.parser import _blank_lines

    expected = {number for number, line in enumerate(text.split("\n"), 1) if not line.strip()}
    assert _blank_lines(text) == expected


def test_comments_inside_strings_are_not_comments() -> None:
    module = parse("sign \"a # b\"  # real\n# own line\nfact { '#' }\n", "f")
    assert [(c.line, c.column, c.text, c.trailing) for c in module.comments] == [
        (1, 15, "# real", True),
        (2, 1, "# own line", False),
    ]
