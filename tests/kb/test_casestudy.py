"""The shared case-study world of the tests is the world the loader builds from the example."""

from __future__ import annotations

from pathlib import Path

from casestudy import relocation_start, relocation_world, with_move_1

import signlang

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "relocation.sign"


def test_the_hand_built_case_study_is_the_loaded_example() -> None:
    assert relocation_world() == signlang.load([str(EXAMPLE)])


def test_the_start_situation_is_the_members_places_and_the_obstacles_places() -> None:
    world = relocation_world()
    obstacles = {
        frozenset((o.name, link))
        for o in world.workspace.obstacles
        if o.name
        for link in world.sign(o.name).image_links()
        if world.sign(link).geometry() is not None
    }
    assert relocation_start() == world.start_situation() | obstacles


def test_the_own_goals_of_the_case_study_are_each_agent_at_the_goal_area() -> None:
    world = relocation_world()
    assert [sorted(map(sorted, world.own_goal(a))) for a in world.agent_names] == [
        [["A1", "place X1"]],
        [["A2", "place X1"]],
    ]


def test_the_decomposed_variant_gives_a1_the_paper_s_move_1() -> None:
    world = with_move_1(relocation_world())
    kb = world.knowledge_base("A1")
    assert [call.action for call in kb.own_meanings("move 1")[0].steps] == ["move 3", "move 3"]
    assert [c.action for c in world.agent("A1").capabilities] == ["move", "move 1", "move 3"]
    assert world.knowledge_base("A2").own_meanings("move 1") == ()
