"""Mangled input never gives a traceback: a world or a SignError, nothing else."""

from __future__ import annotations

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from signlang import SignError, fmt_text, load_text

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SOURCES = [
    (EXAMPLES / name).read_text(encoding="utf-8")
    for name in ("relocation.sign", "chain_of_help.sign", "decomposition.sign")
]
PIECES = st.sampled_from(
    [
        "",
        " ",
        "\n",
        "{",
        "}",
        "(",
        ")",
        ",",
        "|",
        "=>",
        ":",
        ";",
        "?x",
        '"',
        "'",
        "#",
        "sign ",
        "agent ",
        "meaning ",
        "do ",
        "-1",
        "0",
        "1e400",
        "point(1, 2)",
        "polygon((0,0),(1,1))",
        "place",
        "A1",
        "I",
        "where ?o : ot1",
        "path lian(alpha = 0)",
        'include "x.sign"',
        "goal { A1 }",
        "\u2028",
        "\t",
        "é",
    ]
)


@st.composite
def mangled(draw: st.DrawFn) -> str:
    text = draw(st.sampled_from(SOURCES))
    for _ in range(draw(st.integers(1, 4))):
        start = draw(st.integers(0, len(text)))
        end = draw(st.integers(start, min(len(text), start + 40)))
        text = text[:start] + draw(PIECES) + text[end:]
    return text


@settings(max_examples=200, deadline=None)
@given(mangled())
def test_load_never_raises_anything_but_sign_error(text: str) -> None:
    try:
        load_text(text, "fuzz.sign")
    except SignError as error:
        rendered = error.render()
        assert rendered.startswith("fuzz.sign")
        assert all(d.line >= 0 and d.column >= 0 for d in error.diagnostics)
        assert "__ANON" not in rendered and "Token(" not in rendered


@settings(max_examples=100, deadline=None)
@given(mangled())
def test_fmt_of_mangled_text_is_idempotent_when_it_parses(text: str) -> None:
    try:
        once = fmt_text(text, "fuzz.sign")
    except SignError:
        return
    assert fmt_text(once, "fuzz.sign") == once
