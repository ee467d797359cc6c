"""The examples in the docstrings of the planning core run and give what they show."""

from __future__ import annotations

import doctest
import importlib

import pytest


@pytest.mark.parametrize(
    "module",
    [
        "engine.pma",
        "engine.ground",
        "engine.activation",
        "engine.coalition",
        "engine.conflicts",
        "engine.dependency_graph",
        "engine.feedback",
        "engine.members",
        "engine.removal",
        "engine.result",
        "engine.schedule",
        "engine.simulate",
    ],
)
def test_docstring_examples(module: str) -> None:
    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
    assert result.attempted > 0
