"""Worlds a newcomer writes from the shipped ones still plan (issue 9): one obstacle fewer, or a
member able to destroy what another can.

Both changes keep a plan: a world's plan with that obstacle's removal (and the waits for it) left
out is a plan of the world without it, and a member that can do more can still ask as before. The
case study with one obstacle fewer, or with A1 able to destroy, failed where the case study passed;
here every world of the suite that plans is varied both ways, and each variant must plan, pass the
simulator (``plan_coalition`` checks the conflict-free schedule with it).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from expectations import read_expectation

import signlang
from engine.coalition import plan_coalition

ROOT = Path(__file__).resolve().parents[2]
WORLDS = [
    path
    for path in sorted((ROOT / "examples").glob("*.sign")) + sorted((Path(__file__).parent / "worlds").glob("*.sign"))
    if read_expectation(path).solvable and path.stem != "large_world"  # the large one: test_worlds plans it
]
OBSTACLE = re.compile(r'^sign ("[^"]+"|\w+) : obstacle \{')
DESTROY = re.compile(r"^\s*meaning destroy\b.*\}\s*$")


def _agent_blocks(lines: list[str]) -> list[tuple[str, int, int]]:
    """(name, first line, closing line) of every agent block."""
    blocks = []
    for first, line in enumerate(lines):
        match = re.match(r"agent (\w+)", line)
        if match:
            last = next(i for i in range(first, len(lines)) if lines[i].startswith("}"))
            blocks.append((match.group(1), first, last))
    return blocks


def _variants(path: Path) -> list[tuple[str, str, str | None]]:
    """(label, text, the obstacle removed or None) for each variant of a world's text."""
    lines = path.read_text(encoding="utf-8").split("\n")
    found: list[tuple[str, str, str | None]] = []
    for index, line in enumerate(lines):
        match = OBSTACLE.match(line)
        name = match.group(1).strip('"') if match else None
        if name is not None and not any(line.startswith("fact") and match.group(1) in line for line in lines):
            found.append((f"without {name}", "\n".join(lines[:index] + lines[index + 1 :]), name))
    blocks = _agent_blocks(lines)
    meanings = sorted({line.strip() for _, first, last in blocks for line in lines[first:last] if DESTROY.match(line)})
    for agent, first, last in blocks:
        own = {line.strip() for line in lines[first:last]}
        for meaning in meanings:
            if meaning not in own:
                text = "\n".join(lines[:last] + [f"  {meaning}"] + lines[last:])
                found.append((f"{agent} gets '{meaning}'", text, None))
    return found


CASES = [(path, *variant) for path in WORLDS for variant in _variants(path)]


def test_every_world_has_variants() -> None:
    assert len(WORLDS) >= 20
    assert len(CASES) >= 2 * len(WORLDS)
    assert any(removed is None for _, _, _, removed in CASES) and any(removed for _, _, _, removed in CASES)


@pytest.mark.parametrize(
    ("path", "label", "text", "removed"), CASES, ids=[f"{p.relative_to(ROOT)}: {label}" for p, label, _, _ in CASES]
)
def test_a_newcomers_variant_of_a_world_still_plans(
    tmp_path: Path, path: Path, label: str, text: str, removed: str | None
) -> None:
    # the include paths are relative to the world's folder: write the variant next to a copy of it
    variant = tmp_path / path.relative_to(ROOT)
    variant.parent.mkdir(parents=True, exist_ok=True)
    for library in (ROOT / "examples" / "lib").glob("*.sign"):
        target = tmp_path / "examples" / "lib" / library.name
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(library.read_text(encoding="utf-8"), encoding="utf-8")
    variant.write_text(text, encoding="utf-8")
    result = plan_coalition(signlang.load([str(variant)]))
    assert result.success, f"{label}: {result.reason}"
    assert removed is None or removed not in {o.name for o in result.world.workspace.obstacles}
