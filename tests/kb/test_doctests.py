"""The examples in the kb docstrings run and give what they show."""

from __future__ import annotations

import doctest
import importlib

import pytest


@pytest.mark.parametrize(
    "module",
    [
        "kb.graph",
        "kb.hierarchy",
        "kb.pathvocab",
        "kb.params",
        "kb.samples",
        "kb.serialize",
        "kb.model",
        "kb.situations",
        "kb.gcpause",
        "kb.userdirs",
    ],
)
def test_docstring_examples(module: str) -> None:
    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
    assert result.attempted > 0
