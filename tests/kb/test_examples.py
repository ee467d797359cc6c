"""The repository's example worlds (loaded by signlang) through the graph queries and JSON."""

from __future__ import annotations

from pathlib import Path

import pytest

from kb.graph import SignGraph
from kb.serialize import dumps, loads
from signlang import load

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.sign"))


def test_there_are_examples() -> None:
    assert len(EXAMPLES) >= 3


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_round_trips_and_its_views_agree(path: Path) -> None:
    world = load([path])
    assert loads(dumps(world)) == world
    graph = SignGraph.of_world(world)
    for agent in world.agent_names:
        kb = world.knowledge_base(agent)
        alone = SignGraph.of_kb(kb)
        assert alone.performable(agent) == {a for a in (s.name for s in kb.signs) if kb.own_meanings(a)}
        for action, helpers in alone.askable(agent).items():
            assert helpers == tuple(m.name for m in kb.helpers_for(action))
        for sign in kb.signs:
            assert graph.image_ancestors(sign.name, agent=agent) == alone.image_ancestors(sign.name)
        for action in alone.performable(agent):
            tree = alone.action_hierarchy(agent, action)
            assert any(node[0] == "operator" for node in tree), (agent, action)


def test_relocation_example_answers_the_papers_questions() -> None:
    world = load([EXAMPLES[0].parent / "relocation.sign"])
    a1 = SignGraph.of_kb(world.knowledge_base("A1"))
    assert a1.has_type("obstacle 1", "obstacle") and a1.has_type("obstacle 1", "ot1")
    assert a1.mentioned_by("ot1") == (("obstacle 1", 0, 1), ("obstacle 2", 0, 1))
    assert "destroy" not in a1.performable("A1")
    assert a1.askable("A1")["destroy"] == ("A2",)
