"""The header format of expected outcomes (tests/support/expectations.py)."""

from __future__ import annotations

import doctest

import expectations
import pytest
from expectations import Expectation, HeaderError, parse_header


def test_a_plan_header_with_destroyers_and_a_message_multiset() -> None:
    text = (
        "# worlds/x.sign - a title\n"
        "# Some prose: with a colon, which is not a key.\n"
        "# expect: plan\n"
        '# destroyed: "door, 1" by A2, gate\n'
        "# messages: A3 -> A2, A1 -> A2, A3 -> A2\n"
        "\n"
        "# expect: no plan exists (exit 2)   (below the leading block: not read)\n"
        "sign agent\n"
    )
    expectation = parse_header(text)
    assert expectation == Expectation(
        True,
        ((("door, 1", "A2"),), (("gate", None),)),
        ((("A3", "A2"),), (("A1", "A2"),), (("A3", "A2"),)),
    )
    assert expectation.destroyed_matches({"gate": "A1", "door, 1": "A2"})
    assert not expectation.destroyed_matches({"gate": "A1", "door, 1": "A3"})
    assert not expectation.destroyed_matches({"door, 1": "A2"})
    assert expectation.messages_match([("A3", "A2"), ("A3", "A2"), ("A1", "A2")])
    assert not expectation.messages_match([("A3", "A2"), ("A1", "A2")])


def test_alternatives_choose_exactly_one() -> None:
    expectation = parse_header(
        "# expect: plan\n# destroyed: gate by A3, rubble by A1 | boulder by A3\n# messages: A4 -> A3, A1 -> A2 | A2 -> A1\n"
    )
    assert expectation.destroyed_matches({"gate": "A3", "rubble": "A1"})
    assert not expectation.destroyed_matches({"gate": "A3", "rubble": "A3"})
    assert not expectation.destroyed_matches({"gate": "A3", "rubble": "A1", "boulder": "A3"})
    assert expectation.messages_match([("A2", "A1"), ("A4", "A3")])
    assert not expectation.messages_match([("A4", "A3")])


def test_a_no_plan_header() -> None:
    expectation = parse_header('# expect: no plan exists (exit 2)\n# reason: A1, "door \\"2\\"", cycle | cyclic\n')
    assert not expectation.solvable and expectation.exit_code == 2
    assert expectation.reason == (("A1",), ('door "2"',), ("cycle", "cyclic"))


def test_refused_is_checked_only_when_given() -> None:
    silent = parse_header("# expect: plan\n# destroyed: none\n# messages: none\n")
    assert silent.refused is None and silent.refused_match([("A1", "A2")])
    strict = parse_header("# expect: plan\n# destroyed: none\n# messages: none\n# refused: A1 -> A2\n")
    assert strict.refused_match([("A1", "A2")]) and not strict.refused_match([])


def test_none_means_nothing_destroyed_and_no_message() -> None:
    expectation = parse_header("# expect: plan\n# destroyed: none\n# messages: none\n")
    assert expectation.destroyed == () and expectation.messages == () and expectation.exit_code == 0
    assert expectation.destroyed_matches({}) and expectation.messages_match([])
    assert not expectation.destroyed_matches({"gate": "A1"}) and not expectation.messages_match([("A1", "A2")])


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("# title only\nsign agent\n", "w.sign:1: error: expect: missing"),
        ("# expect: plan\n# messages: none\n", "destroyed: missing"),
        ("# expect: plan\n# destroyed: none\n# messages: none\n# reason: x\n", "w.sign:4: error: reason: not allowed"),
        ("# expect: no plan exists (exit 2)\n", "reason: missing"),
        ("# expect: no plan exists (exit 2)\n# reason: x\n# destroyed: none\n", "destroyed: not allowed"),
        ("# expect: no plan exists (exit 2)\n# reason: x\n# refused: none\n", "refused: not allowed"),
        ("# expect: plan\n# destroyed: none\n# messages: none\n# refused: A1\n", "refused: cannot read 'A1'"),
        ("# expect: no plan exists (exit 2)\n# reason: a, | b\n", "reason: needs"),
        ("# expect: plan\n# expect: plan\n", "w.sign:2: error: expect: given twice (first on line 1)"),
        ("# expect: plan\n# destroyed: a b\n# messages: none\n", "cannot read 'a b'"),
        ("# expect: plan\n# destroyed: a, a\n# messages: none\n", "'a' listed twice"),
        ("# expect: plan\n# destroyed: none\n# messages: A1 to A2\n", "expected 'SENDER -> RECEIVER'"),
        ("# expect: plan\n# destroyed: a | a\n# messages: none\n", "'a' listed twice"),
        ("# expect: plan\n# destroyed: a |\n# messages: none\n", "cannot read ''"),
    ],
)
def test_malformed_headers_are_one_line_errors(text: str, fragment: str) -> None:
    with pytest.raises(HeaderError) as caught:
        parse_header(text, "w.sign")
    assert fragment in str(caught.value) and "\n" not in str(caught.value)


def test_doctests() -> None:
    assert doctest.testmod(expectations).failed == 0
