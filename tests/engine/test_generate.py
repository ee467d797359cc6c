"""The task generator: valid, canonical, deterministic .sign text with the promised structure."""

from __future__ import annotations

import math
import re

import pytest

import signlang
from engine.generate import TaskSpec, check_spec, generate_task


@pytest.mark.parametrize(
    "spec",
    [
        TaskSpec(1, 0, 1, (30, 30), 0),
        TaskSpec(2, 3, 2, (40, 40), 1),
        TaskSpec(5, 10, 3, (100, 100), 2),
        TaskSpec(3, 4, 2, (40, 40), 3, unsolvable=True),
    ],
)
def test_generated_text_loads_and_is_canonical(spec: TaskSpec) -> None:
    text = generate_task(spec)
    world = signlang.load_text(text, "generated.sign")
    assert world.agent_names == tuple(f"A{i + 1}" for i in range(spec.agents))
    typed = [o for o in world.workspace.obstacles if o.type is not None]
    assert len(typed) == spec.obstacles
    assert {e for fact in world.goal for e in fact} >= {"place goal"}
    assert signlang.fmt_text(text, "generated.sign") == text


def test_same_seed_same_text_other_seed_other_text() -> None:
    spec = TaskSpec(3, 8, 2, (60, 60), 7)
    assert generate_task(spec) == generate_task(spec)
    assert generate_task(spec) != generate_task(TaskSpec(3, 8, 2, (60, 60), 8))


def test_unsolvable_tasks_have_a_type_nobody_can_destroy() -> None:
    world = signlang.load_text(generate_task(TaskSpec(3, 4, 2, (40, 40), 3, unsolvable=True)))
    usable = {
        c.type for a in world.agents for cap in a.capabilities if cap.action == "destroy" for c in cap.constraints
    }
    assert "ot2" not in usable
    door = next(o for o in world.workspace.obstacles if o.name == "obstacle 1")
    assert door.type == "ot2"


def test_solvable_tasks_give_every_blocking_type_to_someone() -> None:
    world = signlang.load_text(generate_task(TaskSpec(4, 6, 3, (60, 60), 5)))
    usable = {
        c.type for a in world.agents for cap in a.capabilities if cap.action == "destroy" for c in cap.constraints
    }
    doors_and_gaps = [
        o for o in world.workspace.obstacles if o.name and o.type and any(p in o.name for p in ("obstacle",))
    ][:4]
    assert all(o.type in usable for o in doors_and_gaps[:3])
    assert not any(c.action == "destroy" for c in world.agent("A1").capabilities)


@pytest.mark.parametrize(
    ("spec", "option"),
    [
        (TaskSpec(0, 1, 1, (40, 40), 0), "--agents"),
        (TaskSpec(1, -1, 1, (40, 40), 0), "--obstacles"),
        (TaskSpec(1, 1, 0, (40, 40), 0), "--types"),
        (TaskSpec(1, 1, 1, (10, 40), 0), "--size"),
        (TaskSpec(1, 0, 1, (40, 40), 0, unsolvable=True), "--unsolvable"),
        (TaskSpec(2, 500, 1, (30, 30), 0), "--obstacles"),
        (TaskSpec(500, 1, 1, (30, 30), 0), "--agents"),
    ],
)
def test_impossible_specs_name_the_option(spec: TaskSpec, option: str) -> None:
    with pytest.raises(ValueError, match=option):
        if spec.obstacles > 100 or spec.agents > 100:
            generate_task(spec)
        else:
            check_spec(spec)


def test_the_goal_area_of_a_large_coalition_has_a_spot_for_every_robot() -> None:
    # 50 robots used to share a goal circle of radius 3 (about 29 spots): no conflict-free plan
    # could exist. The circle now grows with the coalition, and small coalitions keep radius 3.
    for agents, least in ((5, 3.0), (18, 3.0), (50, math.sqrt(1.5 * 50 / math.pi))):
        text = generate_task(TaskSpec(agents, 5, 2, (128, 128), 1))
        radius = float(re.search(r'"place goal" : place \{ image \{ circle\([^,]+, [^,]+, ([0-9.]+)\)', text).group(1))
        assert radius >= least and (agents > 18 or radius == 3.0), (agents, radius)
