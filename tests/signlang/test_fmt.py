"""The pretty-printer: round trip over generated ASTs, idempotence, comments kept."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kb.hierarchy import operator_label, value_text
from kb.model import Operator
from signlang import SignError, ast, fmt, fmt_text, parse

# ---- strategies generating ASTs (positions left at 0) ----
KEYWORDS = (
    "sign",
    "agent",
    "workspace",
    "goal",
    "fact",
    "include",
    "image",
    "significance",
    "meaning",
    "at",
    "param",
    "can",
    "where",
    "path",
    "skill",
    "message",
    "do",
    "matrix",
    "point",
    "circle",
    "polygon",
    "true",
    "false",
    "bounds",
    "wall",
    "resolution",
    "agent_radius",
    "obstacle_sign",
    "not",
)
identifiers = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,6}", fullmatch=True)
free_text = st.text(alphabet=st.characters(blacklist_categories=("Cc", "Cs", "Zl", "Zp")), max_size=8)
sign_names = st.one_of(identifiers, st.sampled_from(KEYWORDS), free_text)
numbers = st.one_of(
    st.integers(-10_000, 10_000),
    st.floats(allow_nan=False, width=64),  # infinities too: written 1e999, which reads as one
)
names = st.builds(ast.Name, sign_names)
pairs = st.tuples(numbers, numbers)
polygons = st.builds(ast.PolygonG, st.lists(pairs, max_size=4).map(tuple))
points = st.builds(ast.PointG, numbers, numbers)
features = st.one_of(
    names,
    st.builds(ast.Var, identifiers),
    st.builds(ast.Num, numbers),
    st.builds(ast.Text, free_text),
    points,
    st.builds(ast.CircleG, numbers, numbers, numbers),
    polygons,
)
plain_columns = st.lists(features, min_size=1, max_size=3).map(tuple)
ordered_columns = st.builds(ast.Ordered, names, st.lists(features, max_size=3).map(tuple))
one_column = st.one_of(
    plain_columns,
    ordered_columns,
    st.builds(ast.Negated, st.one_of(plain_columns, ordered_columns)),
    st.builds(ast.Equality, st.builds(ast.Var, identifiers), features, st.booleans()),
)
columns = st.lists(one_column, min_size=1, max_size=3).map(tuple)
maybe_columns = st.one_of(st.just(()), columns)
params = st.lists(st.builds(ast.Param, identifiers, st.one_of(st.none(), names)), max_size=3).map(tuple)
constraints = st.lists(st.builds(ast.Constraint, identifiers, names), max_size=2).map(tuple)
values = st.one_of(st.booleans(), numbers, free_text, st.lists(numbers, max_size=3).map(tuple))
args = st.lists(st.builds(ast.Arg, identifiers, values), max_size=3).map(tuple)
sign_items = st.one_of(
    st.builds(ast.Image, columns),
    st.builds(ast.SignificanceDecl, params, maybe_columns, maybe_columns),
)
signs = st.builds(
    ast.SignDecl, names, st.lists(names, max_size=2).map(tuple), st.lists(sign_items, max_size=3).map(tuple)
)
meaning_items = st.one_of(
    st.builds(ast.PathOp, identifiers, args),
    st.builds(ast.SkillOp, names, args),
    st.builds(ast.MessageOp, args),
    st.builds(ast.DoStep, names, st.lists(features, max_size=3).map(tuple)),
    st.builds(ast.MatrixOverride, maybe_columns, maybe_columns),
)
meanings = st.builds(ast.MeaningDecl, names, params, constraints, st.lists(meaning_items, max_size=3).map(tuple))
agent_items = st.one_of(
    st.builds(ast.At, st.one_of(names, points)),
    meanings,
    st.builds(ast.Setting, identifiers, values),
    st.builds(ast.Can, names, constraints),
    signs,
)
agents = st.builds(
    ast.AgentDecl, names, st.lists(names, max_size=2).map(tuple), st.lists(agent_items, max_size=4).map(tuple)
)
workspace_items = st.one_of(
    st.builds(ast.Bounds, pairs, pairs),
    st.builds(ast.Resolution, numbers),
    st.builds(ast.AgentRadius, numbers),
    st.builds(ast.Wall, polygons),
    st.builds(ast.Role, st.sampled_from(("obstacle_sign", "type_sign", "place_sign", "agent_sign")), names),
)
statements = st.one_of(
    signs,
    agents,
    st.builds(ast.Workspace, st.lists(workspace_items, max_size=4).map(tuple)),
    st.builds(ast.Goal, columns),
    st.builds(ast.Fact, columns),
    st.builds(ast.Include, free_text),
)
modules = st.builds(ast.Module, st.lists(statements, min_size=1, max_size=5).map(tuple))

any_numbers = st.one_of(st.integers(), st.floats(allow_nan=False, width=64))
one_line_text = st.text(alphabet=st.characters(blacklist_characters="\n\r", blacklist_categories=("Cs",)), max_size=8)
any_values = st.one_of(st.booleans(), any_numbers, one_line_text, st.lists(any_numbers, max_size=3).map(tuple))


def _same(a: object, b: object) -> bool:
    """Equal and of the same type, floats to the bit (``-0.0`` is not ``0.0``, ``30.0`` not ``30``)."""
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return type(a) is type(b) and (repr(a) == repr(b) if isinstance(a, float) else a == b)


@settings(max_examples=500, deadline=None)
@given(any_values)
def test_a_value_reads_back_as_itself_from_the_text_every_writer_gives(value: ast.Value) -> None:
    # fmt and the operator labels of reports (and the checker's diagnostics) write values one way
    text = value_text(value)
    (statement,) = parse(f"agent A1 {{ param p = {text} }}").statements
    (setting,) = statement.items
    assert _same(setting.value, value), (text, setting.value)
    assert fmt_text(f"agent A1 {{ param p = {text} }}") == f"agent A1 {{\n  param p = {text}\n}}\n"
    # a label writes a whole float without its point: the same number, read back as an int
    label = operator_label(Operator("skill", "s", (("p", value),))).removeprefix("skill s(p=").removesuffix(")")
    (statement,) = parse(f"agent A1 {{ param p = {label} }}").statements
    assert statement.items[0].value == value


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (float("inf"), "1e999"),
        (float("-inf"), "-1e999"),
        (1e300, "1e+300"),
        (5e-324, "5e-324"),
        (-0.0, "-0.0"),
        (30.0, "30.0"),
        (10**20, "100000000000000000000"),
    ],
)
def test_numbers_that_need_care_are_written_to_read_back(value: float, text: str) -> None:
    assert value_text(value) == text


@pytest.mark.parametrize("value", [float("nan"), "two\nlines"])
def test_a_value_no_text_reads_back_as_is_refused(value: ast.Value) -> None:
    with pytest.raises(ValueError, match="has no .sign text"):
        value_text(value)


EXAMPLES = sorted(Path(__file__).resolve().parents[2].joinpath("examples").rglob("*.sign"))


@settings(max_examples=300, deadline=None)
@given(modules)
def test_parse_of_fmt_is_the_module(module) -> None:
    text = fmt(module)
    again = parse(text)
    assert again == module
    assert fmt(again) == text


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_examples_are_canonical(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    assert fmt_text(text, str(path)) == text


def test_layout_is_canonical() -> None:
    messy = (
        "sign   a:b,c\nsign move{significance(?a:agent,?b){?a=>?a,?b}}"
        "agent A1:agent{at point(1,2);param angle_ladder=(30,45.5)"
        " meaning move(?b:place)where ?b:c{path lian(alpha=30,delta=4)}"
        " meaning m{do move(?a,x);do move(?a,'y')}can move where ?b : c}"
        'goal{A1,A2,"place X1"|x}fact{x}'
    )
    assert fmt_text(messy) == (
        "sign a : b, c\n"
        "\n"
        "sign move {\n"
        "  significance (?a: agent, ?b) {\n"
        "    ?a => ?a, ?b\n"
        "  }\n"
        "}\n"
        "\n"
        "agent A1 : agent {\n"
        "  at point(1, 2)\n"
        "  param angle_ladder = (30, 45.5)\n"
        "  meaning move (?b: place) where ?b : c { path lian(alpha = 30, delta = 4) }\n"
        "  meaning m {\n"
        "    do move(?a, x)\n"
        "    do move(?a, 'y')\n"
        "  }\n"
        "  can move where ?b : c\n"
        "}\n"
        "\n"
        'goal { A1, A2, "place X1" | x }\n'
        "fact { x }\n"
    )


COMMENTED = """# header comment

# second paragraph of the header
sign a   # about a
sign b

# a section
sign move {  # opening
  # inside, before the significance
  significance (?x) {
    ?x => ?x  # effects
  }
  # before the closing brace
}
agent A1 {
  at p  # where it starts
  # a note on the meaning
  meaning move { path theta }
}
# the end
"""


def test_comments_are_kept_in_place() -> None:
    out = fmt_text(COMMENTED)
    assert out == (
        "# header comment\n"
        "\n"
        "# second paragraph of the header\n"
        "sign a  # about a\n"
        "sign b\n"
        "\n"
        "# a section\n"
        "sign move {  # opening\n"
        "  # inside, before the significance\n"
        "  significance (?x) {\n"
        "    ?x => ?x  # effects\n"
        "  }\n"
        "  # before the closing brace\n"
        "}\n"
        "\n"
        "agent A1 {\n"
        "  at p  # where it starts\n"
        "  # a note on the meaning\n"
        "  meaning move { path theta }\n"
        "}\n"
        "\n"
        "# the end\n"
    )
    assert fmt_text(out) == out


def test_hash_inside_a_name_is_not_a_comment() -> None:
    text = 'sign "a # b"  # real\n'
    module = parse(text)
    assert [c.text for c in module.comments] == ["# real"]
    assert fmt(module) == text


@st.composite
def commented(draw: st.DrawFn) -> tuple[ast.Module, str]:
    """A generated module's canonical text with comments added at line ends and on own lines."""
    module = draw(modules)
    lines = fmt(module).splitlines()
    out = []
    for index, line in enumerate(lines):
        if draw(st.booleans()) and draw(st.booleans()):
            out.append(f"# own {index}")
        if draw(st.booleans()) and draw(st.booleans()):
            line += f"  # end {index}"
        out.append(line)
    return module, "\n".join(out) + "\n"


@settings(max_examples=150, deadline=None)
@given(commented())
def test_comments_never_change_the_model_and_are_all_kept(case: tuple[ast.Module, str]) -> None:
    module, text = case
    parsed = parse(text)
    assert parsed == module
    out = fmt(parsed)
    assert [c.text for c in parse(out).comments] == [c.text for c in parsed.comments]
    assert fmt_text(out) == out


def test_a_literal_too_large_for_a_float_survives_the_round_trip() -> None:
    text = "sign a { image { 1e999 | -1e999 } }\n"
    once = fmt_text(text, "big.sign")
    assert "1e999 | -1e999" in once
    assert fmt_text(once, "big.sign") == once


@st.composite
def laid_out(draw: st.DrawFn) -> str:
    """A commented text, its lines unindented at random (so that a `sign` inside an agent block
    may stand at the start of a line, like a top-level statement), blank lines added."""
    _, text = draw(commented())
    out = []
    for line in text.splitlines():
        if draw(st.booleans()) and draw(st.booleans()):
            out.append("")
        out.append(line.lstrip() if draw(st.booleans()) else line)
    return "\n".join(out) + "\n"


@settings(max_examples=150, deadline=None)
@given(laid_out(), st.sampled_from([1, 9, 40]))
def test_fmt_made_a_few_statements_at_a_time_is_fmt_of_the_whole_module(text: str, size: int) -> None:
    formatter = sys.modules["signlang.fmt"]
    whole = fmt(parse(text))
    assert formatter._formatted(text, "t.sign", True, size) == whole
    assert formatter.fmt_verified(text) == whole


def test_fmt_verified_refuses_output_that_reads_as_another_model(monkeypatch: pytest.MonkeyPatch) -> None:
    formatter = sys.modules["signlang.fmt"]
    monkeypatch.setattr(formatter, "fmt", lambda module: "sign other\n")
    with pytest.raises(SignError) as raised:
        formatter.fmt_verified("sign a\n", "w.sign")
    assert [d.message for d in raised.value.diagnostics] == [formatter.MODEL_CHANGED]
    assert formatter.fmt_text("sign a\n") == "sign other\n"  # unchecked: what fmt printed
