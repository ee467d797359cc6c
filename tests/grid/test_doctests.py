"""The examples in the grid docstrings run and give what they show (every module of the package)."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import grid

MODULES = ["grid", *sorted(f"grid.{info.name}" for info in pkgutil.iter_modules(grid.__path__))]


@pytest.mark.parametrize("module", MODULES)
def test_docstring_examples(module: str) -> None:
    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
