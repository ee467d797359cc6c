"""The fast parser (signlang.fastparse) against stock lark: same trees and positions, or the same
diagnostics."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from signlang import SignError, ast, parse
from signlang.parser import PARSER_VARIABLE

ROOT = Path(__file__).resolve().parents[2]


def _with_positions(node: object) -> object:
    """A node as nested tuples *with* its positions (``==`` on nodes leaves them out)."""
    if dataclasses.is_dataclass(node):
        return (
            type(node).__name__,
            *((f.name, _with_positions(getattr(node, f.name))) for f in dataclasses.fields(node)),
        )
    if isinstance(node, frozenset):
        return tuple(sorted(node))
    if isinstance(node, tuple):
        return tuple(_with_positions(item) for item in node)
    return node


def _outcome(text: str, fast: bool) -> tuple[str, object]:
    """("tree", the module with positions) or ("error", the diagnostics)."""
    try:
        return "tree", _with_positions(parse(text, fast=fast))
    except SignError as error:
        return "error", error.diagnostics


FAST_PATH_TEXTS = [
    "sign agent\nagent A1 : agent { at place; meaning move (?a: agent) { path theta } }",
    'agent A { param a = (30, 45.5); param b = true; param c = greedy; param d = "x y"; '
    "param e = -2.5e-3; param f = () ; param g = false }",
    "sign m { significance () { => } }\nsign n { significance { ?a => } significance (?a, ?b: x) { => ?b | ?a, 1 } }",
    "sign p { image { polygon() } image { polygon((1,2)) | 't\\'x' , 3.5e2 } }",
    "agent B { meaning x () where ?a : b, ?c : d { do y(); do z(?a, b, 1, point(1,2)); "
    'matrix { => } message(a = 1) ; skill s() } can x where ?a: b can y\n sign "q" : a, b, c {} }',
    'include "x.sign"\r\nworkspace { bounds (0,0) (1,1) resolution 2 agent_radius 0.1 '
    "wall polygon((0,0),(1,0),(1,1)) obstacle_sign o type_sign t place_sign p agent_sign a }\n"
    "# c\ngoal { a, b | c } fact { d }\n",
    "sign # comment\n\n  x  # more\n : y",
    "workspace { }  sign a {  }  agent B {} goal { a }",
    r'sign "a\\b" sign "a \" c" sign "#" sign x { image { circle(1, 2, 3) | -4 } }',
    "agent C : x, y { at point(1, 2) meaning m { path lian(alpha = 30, delta = 4, hweight = 1.5) } "
    "meaning n (?z) { message } }",
    "sign s { significance (?x, ?y) { on(?x, ?y) | not clear(?y) | not ?x, b | ?x != ?y | ?x = c => h() } }",
    "sign a # a comment at the very end",
    "\n\n  sign a\n\n   # trailing\n\n  \t",
    # one-line signs, which the fast parser reads whole (signlang.leaves.SignLines), and near misses
    'sign "place P0" : place { image { point(20, 20) } }\nsign "area C0" : place { image { circle(22, 29, 1.5) } }\n'
    'sign "door D0" : place { image { polygon((28, 20), (29, 20), (29, 24), (28, 24)) } }\n'
    'sign "obstacle O0" : obstacle { image { "door D0" | ot0 } }\n'
    'sign\t"a \\" b":x,"y z" ,w{image{point(-1.5e3,+.5)|a,"b",circle(1.,2,3e-1) | polygon( (1,2) ,(3, 4))}}\n'
    "sign point : circle { image { polygon((1, 2), (3, 4), (5, 6)) } }  sign q { image { 'text', 3 } }\n"
    "agent A { sign x : y { image { a | b } } sign z { image { x } image { y } } }",
    'sign "act 0" {\n  significance (?a: agent, ?p: place) {\n    ?a, ?p => ?a, "place P0"\n  }\n}\n'
    "sign destroy {\n  significance (?a: agent, ?o: obstacle, ?p: place) {\n    ?a, ?p | ?o, ?p => ?a, ?p | ?o, empty\n"
    "  }\n}\nsign m { significance () { => } }\nsign n { significance { ?x => not ?x } }",
]


@pytest.mark.parametrize("text", FAST_PATH_TEXTS)
def test_fast_parser_builds_what_lark_builds(text: str) -> None:
    fast = _outcome(text, fast=True)
    assert fast[0] == "tree"
    assert fast == _outcome(text, fast=False)


@pytest.mark.parametrize(
    "text",
    [
        "sign a @",
        'sign "open',
        "sign a {",
        "agent A { at }",
        "sign a : ",
        "sign a  \n @",
        "sign a #\n'x",
        "sign a\n42\n",
        "sign a\nsign b @\nagent A { & }\n",
    ],
)
def test_both_parsers_give_the_same_diagnostics(text: str) -> None:
    fast = _outcome(text, fast=True)
    assert fast[0] == "error"
    assert fast == _outcome(text, fast=False)


@pytest.mark.parametrize(
    ("line", "whole"),
    [
        ('sign "place P0" : place { image { point(20, 20) } }', True),
        ('sign "door D0" : place, "b c", d { image { polygon((28, 20), (29.5, 20), (2e1, -24)) } }', True),
        ("sign o\t:\tobstacle{image{door | ot0, ot1 | circle(1, 2, 0.5), point(3, 4)}}", True),
        ('sign "act 0" {\n  significance (?a: agent, ?p: place) {\n    ?a, ?p => ?a, "place P0"\n  }\n}', True),
        ('sign d : a,\n"b" {\n\tsignificance(?o, ?p:"t t"){?a,?p|?o, p\n\n=>\n?o, empty}\n}', True),
        ("sign m { significance () { => } }", True),
        # left to the parser: `point` is a name after `sign`, not alone where a feature stands
        ("sign point { image { a } }", False),
        ("sign a { image { point } }", False),
        ("sign a { image { a }\n}", False),
        ("sign a { image { ?x } }", False),
        ("sign a { image { on(a) } }", False),
        ("sign s { significance (?a) { not ?a => } }", False),
        ("sign s { significance (?a) { ?a = b => ?a } }", False),
        ("sign s { significance (?a: agent) { ?a => true } }", False),
        ("sign s { significance (?a) { ?a => ?a }\n# c\n}", False),
        ("sign s { significance (?a) { ?a => ?a } significance { => } }", False),
    ],
)
def test_one_line_signs_are_read_whole_as_lark_reads_them(line: str, whole: bool) -> None:
    # The fast parser builds these straight from one match (signlang.leaves.SignLines): the
    # same nodes and positions as stock lark, at the top level and in an agent's block; the
    # others go through its LALR loop token by token.
    from signlang.parser import _fast_parser

    assert (_fast_parser().signs.read(line, 4, len(line), 1, 0, 1) is not None) == whole
    for text in (line, f"sign x\n  {line}  sign y # c", f"agent A {{\n {line}\n}}"):
        assert _outcome(text, fast=True) == _outcome(text, fast=False)


def test_fast_parser_gives_up_at_the_first_syntax_problem() -> None:
    from signlang.parser import _fast_parser

    assert _fast_parser().parse("sign a @") is None
    assert _fast_parser().parse("sign a") == (ast.SignDecl(ast.Name("a")),)


# ---- the keyword rule: a word is read whole ---------------------------------------------------


@pytest.mark.parametrize("fast", [True, False])
def test_a_keyword_glued_to_a_word_is_not_a_keyword(fast: bool) -> None:
    # `signb` is one word, never the keyword `sign` then the name `b` (which lark's contextual
    # lexer alone would read where a name cannot stand).
    with pytest.raises(SignError) as caught:
        parse("sign a signb", fast=fast)
    (diagnostic,) = caught.value.diagnostics
    assert (diagnostic.line, diagnostic.column) == (1, 8)
    assert diagnostic.message.endswith("found name 'signb'")
    assert len(parse("sign a sign b", fast=fast).statements) == 2


@pytest.mark.parametrize("fast", [True, False])
def test_a_keyword_is_a_name_where_no_keyword_can_stand(fast: bool) -> None:
    module = parse("sign agent\nsign x : sign { image { signs, agent } }", fast=fast)
    assert module.statements[1] == ast.SignDecl(
        ast.Name("x"), (ast.Name("sign"),), (ast.Image(((ast.Name("signs"), ast.Name("agent")),)),)
    )


# ---- the switch --------------------------------------------------------------------------------


def test_the_environment_selects_stock_lark(monkeypatch: pytest.MonkeyPatch) -> None:
    import signlang.parser as parser

    calls: list[bool] = []
    original = parser._parse_statements

    def spy(text: str, fast: bool, *rest: object) -> object:
        calls.append(fast)
        return original(text, fast, *rest)

    monkeypatch.setattr(parser, "_parse_statements", spy)
    monkeypatch.setenv(PARSER_VARIABLE, "lark")
    parse("sign a")
    monkeypatch.setenv(PARSER_VARIABLE, "fast")
    parse("sign a")
    monkeypatch.delenv(PARSER_VARIABLE)
    parse("sign a")
    assert calls == [False, True, True]


def test_a_bad_parser_choice_is_a_diagnostic(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(PARSER_VARIABLE, "earley")
    with pytest.raises(SignError) as caught:
        parse("sign a")
    assert caught.value.diagnostics[0].message == "must be 'fast' or 'lark', not 'earley'"


def test_only_the_fast_parser_reads_lark_internals() -> None:
    # Everything but signlang/fastparse.py imports lark's public names only.
    public = {"import lark", "from lark import", "from lark.exceptions import"}
    for path in sorted((ROOT / "signlang").glob("*.py")):
        if path.name == "fastparse.py":
            continue
        for line in path.read_text(encoding="utf-8").splitlines():
            stripped = line.strip()
            if stripped.startswith(("import lark", "from lark")):
                assert any(stripped.startswith(p + " ") or stripped == p for p in public), (path.name, stripped)


# ---- the differential property -------------------------------------------------------------------

SEEDS = [*FAST_PATH_TEXTS, (ROOT / "examples" / "relocation.sign").read_text(encoding="utf-8")]
# Fragments that mangle a text into near misses: keywords glued to words, punctuation that is a
# prefix of other punctuation, half tokens, comments and line breaks in odd places.
PIECES = [
    "sign",
    "signb",
    "agent",
    "at",
    "image",
    "significance",
    "meaning",
    "where",
    "not",
    "point",
    "{",
    "}",
    "(",
    ")",
    ",",
    "|",
    ";",
    ":",
    "=",
    "=>",
    "!=",
    "=>>",
    "!",
    "?",
    "?a",
    "?1",
    "1abc",
    "-2.5e3",
    "+.5",
    "1e",
    "'t'",
    "'",
    '"q r"',
    '"',
    "#c\n",
    "\n",
    " ",
    "\r",
    "@",
    "\\",
]


@st.composite
def mangled(draw: st.DrawFn) -> str:
    text = draw(st.sampled_from(SEEDS))
    for _ in range(draw(st.integers(1, 3))):
        at = draw(st.integers(0, len(text)))
        until = draw(st.integers(at, min(len(text), at + 12)))
        operation = draw(st.sampled_from(["insert", "delete", "repeat"]))
        if operation == "insert":
            text = text[:at] + draw(st.sampled_from(PIECES)) + text[at:]
        elif operation == "delete":
            text = text[:at] + text[until:]
        else:
            text = text[:until] + text[at:until] + text[until:]
    return text


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mangled())
@example("sign a =>b")
@example("agent A { param x =>1 }")
def test_fast_parser_agrees_with_stock_lark_on_mangled_inputs(text: str) -> None:
    # About a quarter of the mangled texts still parse: their trees and positions must agree;
    # the others must fail with the same diagnostics.
    assert _outcome(text, fast=True) == _outcome(text, fast=False)


def test_compiled_steps_do_not_grow_with_the_input() -> None:
    # The fast parser compiles one step per stack configuration it meets; lists are
    # left-recursive, so a long list reuses the configurations of a short one.
    from signlang.parser import _fast_parser

    def world(n: int) -> str:
        vertices = ", ".join(f"({i}, {i % 7})" for i in range(n))
        columns = " | ".join(f"a{i}, ?v, 'x', {i}" for i in range(n))
        return (
            f"sign p {{ image {{ polygon({vertices}) }} }}\n"
            f"sign s {{ significance (?v) {{ {columns} => {columns} }} }}\ngoal {{ {columns} }}\n"
        )

    parser = _fast_parser()
    assert parser.parse(world(3)) is not None
    known = len(parser.configs)
    assert parser.parse(world(300)) is not None
    assert len(parser.configs) == known


def _chunked_outcome(text: str, fast: bool, size: int) -> tuple[str, object]:
    """:func:`_outcome` of the statements of ``statement_chunks``, slices checked to tile the text."""
    from signlang.parser import statement_chunks

    try:
        slices = list(statement_chunks(text, fast=fast, size=size))
    except SignError as error:
        return "error", error.diagnostics
    assert [start for start, _, _ in slices] == [0] + [end for _, end, _ in slices[:-1]]
    assert slices[-1][1] == len(text)
    statements = tuple(s for _, _, found in slices for s in found)
    return "tree", _with_positions(ast.Module(statements, filename="<string>", line=1, column=1))


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mangled(), st.sampled_from([1, 6, 30]), st.booleans())
@example("agent A {\nsign x\n}\nsign y\n", 1, True)
def test_a_file_read_a_slice_at_a_time_is_the_file(text: str, size: int, fast: bool) -> None:
    # The same statements and positions as one parse, or the same diagnostics (the comments
    # and blank lines of a whole parse are left out: the slices give statements only).
    whole = _outcome(text.replace("\r", "\n"), fast)
    if whole[0] == "tree":
        module = parse(text.replace("\r", "\n"), fast=fast)
        whole = "tree", _with_positions(ast.Module(module.statements, filename="<string>", line=1, column=1))
    assert _chunked_outcome(text.replace("\r", "\n"), fast, size) == whole
