"""Recognition: activation spreading from cells, poses and types up to obstacle and place signs."""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from engine.ground import type_queries
from engine.recognition import (
    Recognition,
    Recognizer,
    recognize,
    recognize_obstacle,
    recognize_place,
    record_recognition,
)
from engine.trace import Trace
from kb import CausalMatrix, KnowledgeBase, Literal, Point, Polygon, Sign, SignLink, World

# centres of the cells of the door (x 16..17, y 5..11) and of the gap (x 30..32, y 16..24)
DOOR_CELLS = [(16.5, y + 0.5) for y in range(5, 11)]
GAP_CELLS = [(x + 0.5, y + 0.5) for x in (30, 31) for y in range(16, 24)]


def test_the_door_cells_and_type_are_obstacle_1(kb_a1: KnowledgeBase) -> None:
    recognition = recognize_obstacle(kb_a1, DOOR_CELLS, "ot1")
    assert recognition.best() == "obstacle 1"
    assert recognition.best("obstacle") == "obstacle 1"
    assert recognition.best("place") == "obstacle 1"  # its image links to a place, too
    assert recognition.best("obstacle_type") == "obstacle 1"
    assert dict(recognition.actualised) == {"obstacle 1": 1.0, "place X6": 1.0, "ot1": 1.0}
    assert recognition.value("obstacle 2") == 0.5  # right type, wrong place


def test_the_gap_cells_are_obstacle_2(kb_a1: KnowledgeBase) -> None:
    assert recognize_obstacle(kb_a1, GAP_CELLS, "ot1").best() == "obstacle 2"


def test_the_activation_chain_is_recorded(kb_a1: KnowledgeBase) -> None:
    recognition = recognize_obstacle(kb_a1, DOOR_CELLS, "ot1")
    edges = {(a.source, a.target): a.value for a in recognition.activations}
    assert edges["6 points (16.5,5.5)–(16.5,10.5)", "place X6"] == 1.0
    assert edges["place X6", "obstacle 1"] == 1.0
    assert edges["input", "ot1"] == 1.0
    assert edges["ot1", "obstacle 2"] == 0.5
    assert recognition.features == ("6 points (16.5,5.5)–(16.5,10.5)", "sign ot1")
    trace = Trace()
    root = record_recognition(trace, recognition, agent="A1")
    assert trace[root].kind == "recognition" and "obstacle 1" in trace[root].summary
    assert trace[root].data["actualised"][0] == {"sign": "obstacle 1", "value": 1.0}
    children = trace.children(root)
    assert len(children) == len(recognition.activations)
    assert all(c.kind == "activation" and set(c.data) == {"source", "target", "value"} for c in children)


def test_recognition_records_quote_names_as_the_rest_of_the_trace(kb_a1: KnowledgeBase) -> None:
    # they used Python's repr ('obstacle 1', sign 'ot1') where every other record writes names as
    # .sign text does: bare identifiers, other names in double quotes
    trace = Trace()
    root = record_recognition(trace, recognize_obstacle(kb_a1, DOOR_CELLS, "ot1"), agent="A1")
    assert trace[root].summary == 'recognised "obstacle 1" from 6 points (16.5,5.5)–(16.5,10.5), sign ot1'
    texts = [c.summary for c in trace.children(root)]
    assert '6 points (16.5,5.5)–(16.5,10.5) → "place X6" (1.00)' in texts
    assert '"place X6" → "obstacle 1" (1.00)' in texts
    assert "input → ot1 (1.00)" in texts
    assert "'" not in trace[root].summary + "".join(texts)


def test_without_the_type_only_half_of_the_obstacle_is_seen(kb_a1: KnowledgeBase) -> None:
    recognition = recognize_obstacle(kb_a1, DOOR_CELLS, None)
    assert recognition.best() == "place X6"
    assert recognition.best("obstacle") is None
    assert recognition.value("obstacle 1") == 0.5
    lowered = recognize_obstacle(kb_a1, DOOR_CELLS, None, threshold=0.5)
    assert lowered.best("obstacle") == "obstacle 1"


def test_a_lower_threshold_actualises_partial_matches_ranked_below(kb_a1: KnowledgeBase) -> None:
    recognition = recognize_obstacle(kb_a1, DOOR_CELLS, "ot1", threshold=0.5)
    names = recognition.names()
    assert names.index("obstacle 1") < names.index("obstacle 2")
    assert recognition.best() == "obstacle 1"


def test_where_am_i(kb_a1: KnowledgeBase) -> None:
    assert recognize_place(kb_a1, (5.0, 8.0)).best() == "place X4"
    assert recognize_place(kb_a1, (5.6, 8.4), tolerance=1.0).best() == "place X4"
    assert recognize_place(kb_a1, (7.0, 8.0), tolerance=1.0).best() is None
    assert recognize_place(kb_a1, (52.0, 22.9)).best() == "place X1"
    assert recognize_place(kb_a1, (52.0, 23.5), tolerance=0.0).best() is None
    assert recognize_place(kb_a1, (16.2, 7.0), tolerance=0.0).best("place") == "place X6"
    assert recognize_place(kb_a1, Point(40.0, 5.0)).best() is None


def test_literals_and_areas_activate_signs() -> None:
    zone = Polygon(((0, 0), (4, 0), (4, 4), (0, 4)))
    kb = KnowledgeBase(
        "A1",
        (
            Sign("red", image=(CausalMatrix(((Literal("red"),),)),)),
            Sign("zone", image=(CausalMatrix(((zone,),)),)),
            Sign("red zone", image=(CausalMatrix(((SignLink("zone"),), (SignLink("red"),))),)),
        ),
        (),
    )
    assert recognize(kb, [Literal("red")]).names() == ("red",)
    touching = Polygon(((3, 3), (6, 3), (6, 6)))
    assert recognize(kb, [touching, Literal("red")]).best() == "red zone"
    apart = Polygon(((5, 5), (6, 5), (6, 6)))
    assert recognize(kb, [apart]).best() is None
    assert recognize(kb, [apart], tolerance=2.0).best() == "zone"


def test_a_column_needs_only_one_of_its_features() -> None:
    kb = KnowledgeBase(
        "A1",
        (
            Sign("a"),
            Sign("b"),
            Sign("either", image=(CausalMatrix(((SignLink("a"), SignLink("b")),)),)),
            Sign("both", image=(CausalMatrix(((SignLink("a"),), (SignLink("b"),))),)),
        ),
        (),
    )
    seen = recognize(kb, [SignLink("b")])
    assert seen.value("either") == 1.0 and seen.value("both") == 0.5
    assert "either" in seen.names() and "both" not in seen.names()


def test_activation_spreads_through_several_levels_and_cycles_end() -> None:
    kb = KnowledgeBase(
        "A1",
        (
            Sign("low"),
            Sign("mid", image=(CausalMatrix(((SignLink("low"),),)),)),
            Sign("high", image=(CausalMatrix(((SignLink("mid"),),)),)),
            Sign("loop1", image=(CausalMatrix(((SignLink("loop2"),), (SignLink("high"),))),)),
            Sign("loop2", image=(CausalMatrix(((SignLink("loop1"),), (SignLink("high"),))),)),
        ),
        (),
    )
    seen = recognize(kb, [SignLink("low")])
    assert seen.names()[:2] == ("high", "mid")  # higher in the hierarchy first
    assert dict(seen.levels)["high"] == 2
    assert seen.value("loop1") == 0.5 and seen.value("loop2") == 0.5


def test_bad_arguments_are_rejected(kb_a1: KnowledgeBase) -> None:
    with pytest.raises(ValueError, match="threshold"):
        recognize(kb_a1, [Point(0, 0)], threshold=0.0)
    with pytest.raises(ValueError, match="tolerance"):
        recognize(kb_a1, [Point(0, 0)], tolerance=-1.0)


def test_best_can_use_a_graph_for_types(kb_a1: KnowledgeBase) -> None:
    recognition = recognize_obstacle(kb_a1, GAP_CELLS, "ot1")
    assert recognition.best("obstacle", graph=type_queries(kb_a1)) == "obstacle 2"
    assert Recognition((), ()).best() is None


def test_a_world_can_be_recognised_from_too(relocation: World) -> None:
    assert recognize_obstacle(relocation, DOOR_CELLS, "ot1").best() == "obstacle 1"
    recognizer = Recognizer(relocation)
    assert recognizer.mentioned_by("place X6") == (("obstacle 1", 0, 0),)
    assert recognize_obstacle(recognizer, GAP_CELLS, "ot1").best() == "obstacle 2"


@settings(
    max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)  # the kb is read-only
@given(
    st.floats(min_value=0, max_value=2 * math.pi),
    st.floats(min_value=0, max_value=2.95),
    st.floats(min_value=3.05, max_value=10),
)
def test_points_inside_the_goal_circle_are_place_x1_and_outside_not(
    kb_a1: KnowledgeBase, angle: float, inside: float, outside: float
) -> None:
    def at(distance: float) -> tuple[float, float]:
        return (52 + distance * math.cos(angle), 20 + distance * math.sin(angle))

    assert recognize_place(kb_a1, at(inside), tolerance=0.0).best() == "place X1"
    assert recognize_place(kb_a1, at(outside), tolerance=0.0).best() is None
    assert recognize_place(kb_a1, at(inside)).best() == "place X1"  # also with the default tolerance


def test_spreading_follows_the_same_up_links_as_the_sign_graph(kb_a1: KnowledgeBase) -> None:
    from kb.graph import SignGraph

    graph = SignGraph.of_kb(kb_a1)
    recognizer = Recognizer(kb_a1, types=graph)
    for sign in kb_a1.signs:
        assert recognizer.mentioned_by(sign.name) == graph.mentioned_by(sign.name)
    features = [SignLink("ot1"), *(Point(x, y) for x, y in DOOR_CELLS)]
    assert recognizer.recognize(features).best() == "obstacle 1"
