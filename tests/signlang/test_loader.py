"""The loader's derivations: the kb conventions every other package relies on."""

from __future__ import annotations

from pathlib import Path

import pytest

import kb
from signlang import SignError, load, load_text

ROOT = Path(__file__).resolve().parents[2]
RELOCATION = ROOT / "examples" / "relocation.sign"


@pytest.fixture(scope="module")
def world() -> kb.World:
    return load([RELOCATION])


def test_agents_and_positions(world: kb.World) -> None:
    assert world.agent_names == ("A1", "A2")
    assert (world.agent("A1").start, world.agent("A1").position) == ("place X4", (5.0, 8.0))
    assert (world.agent("A2").start, world.agent("A2").position) == ("place X5", (5.0, 32.0))


def test_every_agent_is_a_common_sign_and_has_its_own_I(world: kb.World) -> None:
    for name in world.agent_names:
        assert world.sign(name).isa == ("agent",)
        kbase = world.knowledge_base(name)
        assert kbase.sign("I").isa == (name,)


def test_meanings_are_private_to_their_agent(world: kb.World) -> None:
    assert world.sign("destroy").meanings == ()
    a1, a2 = world.knowledge_base("A1"), world.knowledge_base("A2")
    assert a1.own_meanings("destroy") == ()
    (destroy,) = a2.own_meanings("destroy")
    assert destroy.operator == kb.Operator("skill", "destroy")
    assert destroy.constraints == (kb.Constraint("o", "ot1"),)
    assert destroy.parameters == (kb.Parameter("o", "obstacle"),)
    (move,) = a1.own_meanings("move")
    assert move.operator == kb.Operator("path", "lian", (("alpha", 30), ("delta", 4)))
    assert all(m.agent == "A2" for m in a2.sign("move").meanings)


def test_capabilities_are_derived_from_meanings(world: kb.World) -> None:
    assert [h.name for h in world.knowledge_base("A1").helpers_for("destroy")] == ["A2"]
    assert world.agent("A2").capabilities == (
        kb.Capability("move"),
        kb.Capability("destroy", (kb.Constraint("o", "ot1"),)),
    )


def test_goal_is_expanded_per_agent(world: kb.World) -> None:
    assert world.goal == (kb.event("A1", "place X1"), kb.event("A2", "place X1"))


def test_obstacles_follow_the_walls_with_name_and_type(world: kb.World) -> None:
    obstacles = world.workspace.obstacles
    assert [o.name for o in obstacles] == [None] * 5 + ["obstacle 1", "obstacle 2"]
    assert [o.type for o in obstacles[5:]] == ["ot1", "ot1"]
    assert obstacles[5].polygon == world.sign("place X6").geometry()
    assert world.workspace.bounds == (0.0, 0.0, 60.0, 40.0)
    assert (world.workspace.resolution, world.workspace.agent_radius) == (1.0, 0.4)


def test_significance_matrix(world: kb.World) -> None:
    (significance,) = world.sign("destroy").significance
    assert [p.name for p in significance.parameters] == ["a", "o", "p"]
    matrix = significance.matrix
    assert matrix.procedural
    assert matrix.effects == (
        (kb.Variable("a"), kb.Variable("p")),
        (kb.Variable("o"), kb.SignLink("empty")),
    )


PRELUDE = """workspace { bounds (0, 0) (10, 10) }
sign agent
sign place
sign thing
sign kind
sign k1 : kind
sign "place P" : place { image { polygon((1, 1), (3, 1), (3, 3), (1, 3)) } }
sign "place Q" : place { image { circle(8, 8, 1) } }
sign go { significance (?a: agent, ?to: place) { ?a => ?a, ?to } }
"""


def test_positions_of_circles_polygons_and_points() -> None:
    world = load_text(
        PRELUDE
        + """
agent A { at "place P" }
agent B { at "place Q" }
agent C : agent { at point(5, 6) }
"""
    )
    x, y = world.agent("A").position
    assert 1 < x < 3 and 1 < y < 3
    assert world.agent("B").position == (8.0, 8.0)
    assert (world.agent("C").start, world.agent("C").position) == ("C start", (5.0, 6.0))
    assert world.sign("C start").isa == ("place",)
    assert world.sign("A").isa == ("agent",)  # without ':' an agent gets the agent_sign


def test_roles_choose_obstacle_and_type_signs() -> None:
    text = PRELUDE.replace(
        "workspace { bounds (0, 0) (10, 10) }",
        "workspace {\n bounds (0, 0) (10, 10)\n obstacle_sign thing\n type_sign kind\n}",
    )
    world = load_text(text + 'sign rock : thing { image { "place P" | k1 } }\nsign loose : thing\n')
    (rock,) = world.workspace.obstacles
    assert (rock.name, rock.type) == ("rock", "k1")


def test_can_lines_restrict_what_others_know() -> None:
    world = load_text(
        PRELUDE
        + """
agent A {
  at "place Q"
  meaning go { path theta }
  can go where ?to : place
}
agent B { at "place Q" }
"""
    )
    assert world.agent("A").capabilities == (kb.Capability("go", (kb.Constraint("to", "place"),)),)
    assert world.agent("B").capabilities == ()


def test_decomposition_binds_through_declared_locals() -> None:
    world = load([ROOT / "examples" / "decomposition.sign"])
    (meaning,) = world.knowledge_base("A1").own_meanings("move 1")
    assert meaning.operator is None
    assert meaning.parameters == (kb.Parameter("mid", "near"),)
    assert meaning.steps == (
        kb.ActionCall("move 3", (kb.Variable("a"), kb.Variable("from"), kb.Variable("mid"))),
        kb.ActionCall("move 3", (kb.Variable("a"), kb.Variable("mid"), kb.Variable("to"))),
    )
    assert world.facts == (kb.event("place X3", "empty"), kb.event("place X1", "empty"))
    assert world.agent("A1").parameters == (("max_depth", 6),)


def test_specific_signs_and_literals() -> None:
    world = load_text(
        PRELUDE
        + """
agent A {
  at "place Q"
  sign secret : thing { image { 'a text' | 3.5 } }
}
"""
    )
    (secret,) = [s for s in world.specific_signs("A") if s.name == "secret"]
    assert secret.image[0].columns == ((kb.Literal("a text"),), (kb.Literal(3.5),))
    with pytest.raises(KeyError):
        world.sign("secret")


def test_includes_diamond_is_read_once_and_keeps_order(tmp_path: Path) -> None:
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "base.sign").write_text("sign base\n", encoding="utf-8")
    (tmp_path / "lib" / "x.sign").write_text('include "base.sign"\nsign x : base\n', encoding="utf-8")
    (tmp_path / "main.sign").write_text(
        'sign first\ninclude "lib/x.sign"\ninclude "lib/base.sign"\nsign last : x\n', encoding="utf-8"
    )
    world = load([tmp_path / "main.sign"])
    assert [s.name for s in world.signs] == ["first", "base", "x", "last"]


def test_several_paths_make_one_world(tmp_path: Path) -> None:
    (tmp_path / "a.sign").write_text("sign a\n", encoding="utf-8")
    (tmp_path / "b.sign").write_text("sign b : a\n", encoding="utf-8")
    world = load([tmp_path / "a.sign", tmp_path / "b.sign"])
    assert world.sign("b").isa == ("a",)
    with pytest.raises(SignError):
        load([tmp_path / "b.sign"])


def test_default_links_only_to_declared_role_signs() -> None:
    world = load_text("agent A1 { at point(1, 1) }")
    assert world.sign("A1").isa == ()
    assert world.sign("A1 start").isa == ()
    world = load_text("sign agent\nsign place\nagent A1 { at point(1, 1) }")
    assert world.sign("A1").isa == ("agent",)
    assert world.sign("A1 start").isa == ("place",)


# ---- statements are checked as they are parsed (signlang.check.Analyzer.add) -------------------


def test_geometry_before_the_workspace_is_checked_against_its_bounds() -> None:
    text = 'sign place\nsign "p" : place { image { point(100, 2) } }\nworkspace { bounds (0, 0) (10, 10) }\n'
    with pytest.raises(SignError) as raised:
        load_text(text, "w.sign")
    assert [(d.line, d.column, d.message) for d in raised.value.diagnostics] == [
        (2, 28, "geometry outside the workspace bounds (0, 0)-(10, 10)")
    ]


def test_a_name_used_before_it_is_declared_resolves() -> None:
    world = load_text('sign "p" : place { image { point(1, 2) } }\nagent A1 : agent { at "p" }\nsign agent\nsign place')
    assert world.sign("p").isa == ("place",)
    assert world.agent("A1").start == "p"


def test_a_syntax_error_late_in_a_large_file_leaves_out_all_of_that_file(tmp_path: Path) -> None:
    # The statements before the error were checked already when the error is read (a large
    # file is read a slice at a time): none of them may count, as none would had the file been
    # parsed first. Here, the bad radius of the first line is not reported.
    from signlang.parser import CHUNK_CHARS

    fillers = "".join(f"sign filler{i}\n" for i in range(CHUNK_CHARS // 10))
    broken = tmp_path / "broken.sign"
    broken.write_text("sign c { image { circle(1, 2, -1) } }\n" + fillers + "sign b {\n", encoding="utf-8")
    main = tmp_path / "main.sign"
    main.write_text('include "broken.sign"\nsign d { image { circle(1, 2, -2) } }\n', encoding="utf-8")
    with pytest.raises(SignError) as raised:
        load([main])
    assert [(Path(d.filename).name, d.message) for d in raised.value.diagnostics] == [
        ("main.sign", "negative radius -2"),
        ("broken.sign", "expected 'image', 'significance' or '}', found end of file"),
    ]


def test_one_path_given_as_a_string_is_one_file(tmp_path: Path) -> None:
    # load("world.sign") read each character of the name as a file name
    world_file = tmp_path / "world.sign"
    world_file.write_text("sign agent\nagent A1 { at point(1, 2) }\n", encoding="utf-8")
    for given in (str(world_file), world_file):
        assert load(given) == load([world_file])
