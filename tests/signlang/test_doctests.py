"""The examples in the docstrings of the signlang modules and commands are true."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = [
    "signlang",
    "signlang.ast",
    "signlang.check",
    "signlang.diagnostics",
    "signlang.fmt",
    "signlang.leaves",
    "signlang.loader",
    "signlang.parser",
    "engine.cli.check",
    "engine.cli.fmt",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name: str) -> None:
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
