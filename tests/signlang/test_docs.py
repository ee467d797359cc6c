"""docs/signlang.md stays true to the grammar: every ```sign block parses and is documented."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from signlang import parse
from signlang.parser import GRAMMAR_PATH

DOC = Path(__file__).resolve().parents[2] / "docs" / "signlang.md"
BLOCKS = re.findall(r"```sign\n(.*?)```", DOC.read_text(encoding="utf-8"), re.S)


def test_the_reference_has_examples() -> None:
    assert len(BLOCKS) >= 8


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_example_block_parses(index: int) -> None:
    assert parse(BLOCKS[index], f"docs block {index}").statements


def test_every_keyword_of_the_grammar_is_documented() -> None:
    grammar = GRAMMAR_PATH.read_text(encoding="utf-8")
    keywords = re.findall(r'^[A-Z_]+: "([a-z_]+)"$', grammar, re.M)
    doc = DOC.read_text(encoding="utf-8")
    assert keywords
    missing = [k for k in keywords if f"`{k}" not in doc and not re.search(rf"\b{k}\b", "".join(BLOCKS))]
    assert missing == []
