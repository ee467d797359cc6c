"""Every module, class and function the documentation names in code spans exists (stale references,
such as a function that moved, fail here)."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = sorted((ROOT / "docs").glob("*.md")) + [ROOT / "README.md"]
DOTTED = re.compile(r"`((?:engine|grid|kb|signlang)(?:\.[A-Za-z_]\w*)+)")


def resolves(name: str) -> bool:
    parts = name.split(".")
    for known in range(len(parts), 0, -1):  # the longest prefix that is a module, then attributes
        try:
            target: object = importlib.import_module(".".join(parts[:known]))
        except ImportError:
            continue
        for attribute in parts[known:]:
            if not hasattr(target, attribute):
                return False
            target = getattr(target, attribute)
        return True
    return False


@pytest.mark.parametrize("page", PAGES, ids=lambda page: page.name)
def test_the_names_in_code_spans_exist(page: Path) -> None:
    names = sorted(set(DOTTED.findall(page.read_text(encoding="utf-8"))))
    assert [name for name in names if not resolves(name)] == []


def test_a_moved_name_is_caught() -> None:
    assert resolves("grid.liansearch.lian_kernel") and resolves("engine.ui.text.measure")
    assert not resolves("grid.search.run_cell_search") and not resolves("grid.nowhere.lian")
