"""The packages import only downwards: ``grid`` and ``kb`` nothing of ours, ``signlang`` only ``kb``.

``engine`` is the only place where the layers meet (docs: design/architecture.md). Every import
statement counts, also one inside a function and ``importlib.import_module("...")`` with a literal
name: a lazy import is still a dependency.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
OURS = ("engine", "grid", "kb", "signlang")
# What each package may import besides itself.
ALLOWED: dict[str, frozenset[str]] = {
    "grid": frozenset(),
    "kb": frozenset(),
    "signlang": frozenset({"kb"}),
    "engine": frozenset({"grid", "kb", "signlang"}),
}


def _imported(tree: ast.AST, module_path: Path) -> list[tuple[int, str]]:
    """``(line, dotted name)`` of every import in ``tree``, relative ones resolved."""
    found: list[tuple[int, str]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.extend((node.lineno, alias.name) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = module_path.relative_to(ROOT).with_suffix("").parts
                base = ".".join(parts[: len(parts) - node.level])
                found.append((node.lineno, ".".join(p for p in (base, node.module) if p)))
            elif node.module is not None:
                found.append((node.lineno, node.module))
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr == "import_module"
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
        ):
            found.append((node.lineno, node.args[0].value))
    return found


def upward_imports(package: str) -> list[str]:
    """``file:line: package imports name`` for every import ``package`` must not make."""
    allowed = ALLOWED[package] | {package}
    problems = []
    for path in sorted((ROOT / package).rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        for line, name in _imported(tree, path):
            top = name.split(".")[0]
            if top in OURS and top not in allowed:
                problems.append(f"{path.relative_to(ROOT)}:{line}: {package} imports {name}")
    return problems


@pytest.mark.parametrize("package", OURS)
def test_no_package_imports_a_higher_layer(package: str) -> None:
    problems = upward_imports(package)
    assert not problems, "upward imports:\n" + "\n".join(problems)


def test_the_check_sees_an_upward_import_inside_a_function() -> None:
    tree = ast.parse("def f():\n    from engine.pma import pma\n    import grid\n")
    names = _imported(tree, ROOT / "kb" / "model.py")
    assert names == [(2, "engine.pma"), (3, "grid")]


def test_relative_imports_are_resolved_to_their_package() -> None:
    tree = ast.parse("from ..engine import pma\nfrom . import model\n")
    names = _imported(tree, ROOT / "kb" / "model.py")
    assert names == [(1, "engine"), (2, "kb")]
