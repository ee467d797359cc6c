"""The geometric claims written in the examples, checked on the rasterised workspace.

Reachability is tested on the free cells (4-connected for "reaches", 8-connected for "does not
reach", so that neither claim depends on corner cutting), with the agent-radius inflation and
also with the paper's double outlining.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

import kb
from engine.worldgrid import workspace_of
from grid.raster import Grid, rasterize
from signlang import load

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _cell(grid: Grid, xy: tuple[float, float]) -> tuple[int, int]:
    x, y = grid.workspace.cell_of(*xy)
    return int(x), int(y)


def reaches(grid: Grid, start: tuple[float, float], goal: tuple[float, float], *, strict: bool) -> bool:
    structure = ndimage.generate_binary_structure(2, 1 if strict else 2)
    labels, _ = ndimage.label(~np.asarray(grid.blocked), structure=structure)
    (sx, sy), (gx, gy) = _cell(grid, start), _cell(grid, goal)
    return bool(labels[sy, sx]) and bool(labels[sy, sx] == labels[gy, gx])


def _grids(world: kb.World, double: bool, removed: tuple[str, ...]) -> Grid:
    workspace = workspace_of(world)
    ids = [o.id for o in workspace.obstacles if o.name in removed]
    grid = rasterize(workspace, inflate=True, double_outline=double)
    return grid.without(ids) if ids else grid


def _point(world: kb.World, target: str | tuple[float, float]) -> tuple[float, float]:
    if isinstance(target, tuple):
        return target
    geometry = world.sign(target).geometry()
    return (geometry.x, geometry.y)


# (example, agent, target, removed obstacles, reachable?)
CLAIMS = [
    ("relocation", "A1", "place X1", (), False),
    ("relocation", "A1", "place X1", ("obstacle 1",), False),
    ("relocation", "A1", "place X1", ("obstacle 2",), False),
    ("relocation", "A1", "place X1", ("obstacle 1", "obstacle 2"), True),
    ("relocation", "A2", "place X1", (), False),
    ("relocation", "A2", "place X1", ("obstacle 2",), True),
    ("relocation", "A2", (27.0, 20.0), (), True),  # outside obstacle 2
    ("relocation", "A2", (20.0, 8.0), (), True),  # outside obstacle 1
    ("chain_of_help", "A1", "place X1", (), False),
    ("chain_of_help", "A1", "place X1", ("door 1",), True),
    ("chain_of_help", "A2", "place X1", (), False),
    ("chain_of_help", "A2", "place X1", ("door 2",), True),
    ("chain_of_help", "A2", (19.0, 7.5), ("door 2",), True),  # outside door 1
    ("chain_of_help", "A3", (19.0, 32.5), (), True),  # outside door 2
    ("chain_of_help", "A3", "place X1", (), True),
    ("four_agents", "A1", "place X1", (), False),
    ("four_agents", "A1", "place X1", ("rubble",), True),
    ("four_agents", "A2", "place X1", ("barricade",), True),
    ("four_agents", "A3", "place X1", ("boulder",), True),
    ("four_agents", "A4", "place X1", ("rubble", "barricade", "boulder"), False),
    ("four_agents", "A4", "place X1", ("gate", "rubble"), True),
    ("four_agents", "A3", (14.0, 32.5), (), True),  # outside the gate
    ("four_agents", "A1", (37.0, 8.0), (), True),  # next to rubble
    ("four_agents", "A2", (37.0, 23.0), (), True),  # next to the barricade
    ("four_agents", "A3", (37.0, 41.0), (), True),  # next to the boulder
    ("decomposition", "A1", "place X3", (), True),
    ("decomposition", "A1", "place X1", (), True),
]


@pytest.fixture(scope="module")
def worlds() -> dict[str, kb.World]:
    return {name: load([EXAMPLES / f"{name}.sign"]) for name in {c[0] for c in CLAIMS}}


@pytest.mark.parametrize("double", [False, True], ids=["inflated", "double-outlined"])
@pytest.mark.parametrize("example, agent, target, removed, expected", CLAIMS)
def test_claim(worlds, double, example, agent, target, removed, expected) -> None:
    world = worlds[example]
    grid = _grids(world, double, removed)
    start, goal = world.agent(agent).position, _point(world, target)
    assert reaches(grid, start, goal, strict=expected) is expected
