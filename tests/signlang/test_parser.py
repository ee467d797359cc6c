"""The grammar and the parser: LALR without conflicts, positions, tokens in words."""

from __future__ import annotations

import logging

import pytest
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
    assert module == ast.Module((ast.SignDecl(ast.Name("a")), ast.SignDecl(
        ast.Name("b c"), (ast.Name("a"),), (ast.Image(((ast.PointG(1, 2),),)),))))


def test_keywords_double_as_sign_names() -> None:
    module = parse("sign agent\nagent A1 : agent { at place; meaning move (?a: agent) { path theta } }")
    agent = module.statements[1]
    assert agent.isa == (ast.Name("agent"),)
    assert agent.items[0] == ast.At(ast.Name("place"))


def test_values_and_numbers() -> None:
    module = parse(
        "agent A { param a = (30, 45.5); param b = true; param c = greedy; param d = \"x y\"; "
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
        "expected ':', 'agent', 'fact', 'goal', 'include', 'sign', 'workspace', '{' or end of file, "
        "found number 42"
    )
