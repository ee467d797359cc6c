"""Path operators: settings, targets, caching, the angle ladder, blocking feedback to signs."""

from __future__ import annotations

from pathlib import Path

import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import signlang
from engine.pathops import (
    PathOperators,
    PlannerSettings,
    Target,
    target_of,
)
from engine.removal import destroyable_types, gone_event, obstacle_facts, removal_for
from engine.worldgrid import workspace_of
from grid.workspace import Obstacle, Workspace
from kb import Circle, Operator, Point, Polygon
from kb.graph import SignGraph

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "relocation.sign"


@pytest.fixture(scope="module")
def world():  # type: ignore[no-untyped-def]
    return signlang.load([EXAMPLE])


def test_settings_from_operators() -> None:
    lian = PlannerSettings.from_operator(Operator("path", "lian", (("alpha", 30), ("delta", 4))))
    assert (lian.algorithm, lian.alpha, lian.delta, lian.hweight) == ("lian", 30.0, 4, 2.0)
    assert lian.label() == "path lian(alpha=30, delta=4)"
    assert lian.options()["algorithm"] == "auto"  # the protocol, so failures are classified
    assert PlannerSettings.from_operator(Operator("path", "theta")).options()["algorithm"] == "theta"
    assert lian.with_alpha(45).label() == "path lian(alpha=45, delta=4)"
    with pytest.raises(ValueError, match="planner"):
        PlannerSettings("dijkstra")
    with pytest.raises(ValueError, match="not a path operator"):
        PlannerSettings.from_operator(Operator("skill", "destroy"))


def test_targets_of_places(world) -> None:  # type: ignore[no-untyped-def]
    kb = world.knowledge_base("A1")
    assert target_of(kb, "place X1") == Target("place X1", "circle", 52.0, 20.0, 3.0)
    assert target_of(kb, "place X4").kind == "point"
    x6 = target_of(kb, "place X6")
    assert x6.kind == "region" and x6.contains((17.9, 8.0), 1.0) and not x6.contains((25.0, 8.0), 1.0)
    with pytest.raises(ValueError, match="no point, circle or polygon"):
        target_of(kb, "agent")


def test_blocked_paths_report_obstacles_and_feedback_derives_the_gone_event(world) -> None:  # type: ignore[no-untyped-def]
    kb = world.knowledge_base("A1")
    graph = SignGraph.of_kb(kb)
    ops = PathOperators(workspace_of(world))
    settings_ = PlannerSettings("lian", 30.0, 4, given=("alpha", "delta"))
    out = ops.plan((5.0, 8.0), target_of(kb, "place X1"), settings_, destroyable_types=frozenset({"ot1"}))
    assert out.status == "blocked"
    assert sorted(b.name for b in out.blocking) == ["obstacle 1", "obstacle 2"]
    removal = removal_for(kb, graph, "obstacle 1")
    assert removal is not None and removal.action == "destroy" and removal.gone == ("empty",)
    assert gone_event(removal, "obstacle 1") == frozenset({"obstacle 1", "empty"})
    assert obstacle_facts(kb, graph, removal, "obstacle 1") == {frozenset({"obstacle 1", "place X6"})}
    assert destroyable_types(kb, graph, ops.workspace) == frozenset({"ot1"})
    # with both obstacles gone the same query succeeds, on an incrementally updated grid
    cleared = ops.plan(
        (5.0, 8.0), target_of(kb, "place X1"), settings_, removed=ops.ids_of(["obstacle 1", "obstacle 2"])
    )
    assert cleared.ok and cleared.points[0] == (5.5, 8.5)
    assert Target("X1", "circle", 52.0, 20.0, 3.0).contains(cleared.points[-1], 1e-9)


def test_unreachable_when_the_blocking_type_is_not_destroyable(world) -> None:  # type: ignore[no-untyped-def]
    kb = world.knowledge_base("A1")
    ops = PathOperators(workspace_of(world))
    out = ops.plan((5.0, 8.0), target_of(kb, "place X1"), PlannerSettings("theta"), destroyable_types=frozenset())
    assert out.status == "unreachable" and not out.blocking


def test_queries_are_cached_per_grid_state() -> None:
    ws = Workspace((0, 0, 20, 10), 1.0, 0.0, (Obstacle(0, shapely.box(9, 0, 10, 10), "ot1", "rock"),))
    ops = PathOperators(ws)
    target = Target.of_geometry("goal", Point(18.5, 5.5))
    first = ops.plan((1.5, 5.5), target, PlannerSettings("theta"))
    again = ops.plan((1.5, 5.5), target, PlannerSettings("theta"))
    assert first is again and (ops.calls, ops.cache_hits) == (1, 1)
    opened = ops.plan((1.5, 5.5), target, PlannerSettings("theta"), removed=[0])
    assert opened.ok and ops.calls == 2 and first.status == "blocked"


def test_the_angle_ladder_relaxes_a_too_strict_limit() -> None:
    # a wall with a gap at the top: the path must turn sharply through it
    ws = Workspace((0, 0, 12, 12), 1.0, 0.0, (Obstacle(0, shapely.box(5, 0, 6, 10)),))
    ops = PathOperators(ws)
    target = Target.of_geometry("goal", Point(7.5, 0.5))
    strict = PlannerSettings("lian", alpha=5.0, delta=2, given=("alpha", "delta"))
    out = ops.plan((4.5, 0.5), target, strict)
    assert out.status == "angle" and out.tried_alphas == (5.0,)
    relaxed = ops.plan((4.5, 0.5), target, strict, ladder=(3.0, 180.0))
    assert relaxed.ok and relaxed.settings.alpha == 180.0 and relaxed.tried_alphas == (5.0, 180.0)


@settings(max_examples=25, deadline=None)
@given(st.floats(0, 10), st.floats(0, 10), st.floats(0.1, 5), st.floats(0, 20), st.floats(0, 20))
def test_target_containment_matches_geometry(x: float, y: float, r: float, px: float, py: float) -> None:
    circle = Target.of_geometry("c", Circle(x, y, r))
    distance = ((px - x) ** 2 + (py - y) ** 2) ** 0.5
    # on the rim itself, two roundings of the same distance may disagree: not a containment question
    if abs(distance - r) > 1e-9:
        assert circle.contains((px, py), 0.0) == (distance <= r)
    square = Target.of_geometry("s", Polygon(((x, y), (x + r, y), (x + r, y + r), (x, y + r))))
    inside = shapely.box(x, y, x + r, y + r).distance(shapely.Point(px, py)) <= 0.5
    assert square.contains((px, py), 0.5) == inside


def test_pockets_are_regions_with_one_typed_way_out() -> None:
    # a room in the south-west corner: walls east and north, a door in the north wall; the room
    # next to it (east) has two doors, so it is no pocket
    ws = Workspace(
        (0, 0, 20, 12),
        1.0,
        0.0,
        (
            Obstacle(0, shapely.box(6, 0, 7, 6)),  # wall east of room 1
            Obstacle(1, shapely.box(0, 6, 3, 7)),  # wall north of room 1, west part
            Obstacle(2, shapely.box(3, 6, 5, 7), "ot1", "door"),
            Obstacle(3, shapely.box(5, 6, 7, 7)),  # wall north, east part
            Obstacle(4, shapely.box(12, 0, 13, 3), "ot1", "door a"),
            Obstacle(5, shapely.box(12, 3, 13, 6)),
            Obstacle(6, shapely.box(7, 6, 12, 7), "ot2", "door b"),
            Obstacle(7, shapely.box(12, 6, 13, 7)),
        ),
    )
    ops = PathOperators(ws)
    labels, single = ops.pockets()
    room = int(labels[2, 2])
    assert single == {room: 2}
    assert ops.touched_labels(labels, Target("in", "point", 2.5, 2.5)) == {room}
    outside = ops.touched_labels(labels, Target("out", "point", 15.5, 10.5))
    assert room not in outside and len(outside) == 1
    # a door's place borders both sides
    door = ops.touched_labels(labels, Target.of_geometry("d", Polygon(((3, 6), (5, 6), (5, 7), (3, 7)))))
    assert room in door and outside <= door


def test_the_operator_vocabulary_defaults_are_the_grid_planners_defaults() -> None:
    # kb and grid import nothing of each other, so each states LIAN's defaults: they must agree,
    # or a path operator without arguments would plan differently from `signworld path`
    from grid.planners import DEFAULT_ALPHA, DEFAULT_DELTA, DEFAULT_HWEIGHT
    from kb.pathvocab import PLANNER_ARGUMENTS

    defaults = {name: argument.default for name, argument in PLANNER_ARGUMENTS.items()}
    # smoothing differs on purpose: grid's functions default to LIAN's search alone, as the
    # reference does, and the operators and the command smooth unless told not to
    assert defaults == {"alpha": DEFAULT_ALPHA, "delta": DEFAULT_DELTA, "hweight": DEFAULT_HWEIGHT, "smoothing": True}


SMOOTHING_WORLD = """workspace {{ bounds (0, 0) (10, 10) }}
sign agent
sign place
sign move {{ significance (?a: agent, ?to: place) {{ ?a => ?a, ?to }} }}
agent A1 {{ at point(1, 1) meaning move {{ path lian({argument}) }} }}
"""


def test_smoothing_is_on_unless_the_operator_turns_it_off(tmp_path: Path) -> None:
    assert PlannerSettings("lian").options()["smoothing"] is True
    path = tmp_path / "w.sign"
    path.write_text(SMOOTHING_WORLD.format(argument="alpha = 45, smoothing = false"))
    world = signlang.load([str(path)])
    (meaning,) = world.knowledge_base("A1").sign("move").meanings
    settings_ = PlannerSettings.from_operator(meaning.operator)
    assert settings_.smoothing is False and settings_.options()["smoothing"] is False
    assert settings_.label() == "path lian(alpha=45, smoothing=false)"


@pytest.mark.parametrize(
    ("argument", "message"),
    [
        ("smoothing = 1", "smoothing must be true or false, got 1"),
        ("smoothing = yes", "smoothing must be true or false, got 'yes'"),
    ],
)
def test_smoothing_takes_true_or_false(tmp_path: Path, argument: str, message: str) -> None:
    path = tmp_path / "w.sign"
    path.write_text(SMOOTHING_WORLD.format(argument=argument))
    with pytest.raises(signlang.SignError) as raised:
        signlang.load([str(path)])
    assert [d.message for d in raised.value.diagnostics] == [message]


def test_smoothing_shortens_a_move_and_keeps_its_turn_limit() -> None:
    # a wall to go round: LIAN's sections of 3 cells zig-zag, the smoothed path cuts the corners
    wall = Obstacle(0, shapely.box(9, 0, 11, 14), "wall")
    ops = PathOperators(Workspace((0, 0, 20, 20), obstacles=(wall,)))
    target = Target("p", "point", 18.5, 1.5)
    raw = ops.plan((1.5, 1.5), target, PlannerSettings("lian", 30.0, 3, smoothing=False))
    smooth = ops.plan((1.5, 1.5), target, PlannerSettings("lian", 30.0, 3))
    assert raw.ok and smooth.ok
    assert smooth.length < raw.length and len(smooth.cells) < len(raw.cells)
    assert smooth.max_turn_deg <= 30 + 1e-9
