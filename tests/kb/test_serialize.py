"""JSON round trip of a World: generated worlds, exact number types, strict errors with paths."""

from __future__ import annotations

import copy
import dataclasses
import json
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kb.model import (
    ActionCall,
    AgentSpec,
    Capability,
    CausalMatrix,
    Circle,
    Constraint,
    Literal,
    Meaning,
    Operator,
    Parameter,
    Point,
    Polygon,
    Sign,
    Significance,
    SignLink,
    Variable,
    WorkspaceObstacle,
    WorkspaceSpec,
    World,
)
from kb.serialize import dumps, loads, world_from_json, world_to_json

# ---- a strategy for every dataclass of kb.model ---------------------------------------------

names = st.text(st.characters(codec="utf-8", exclude_categories=("Cs",)), max_size=6)
numbers = st.one_of(st.integers(-(10**12), 10**12), st.floats(allow_nan=False, allow_infinity=False))
pair = st.tuples(numbers, numbers)
values = st.one_of(st.booleans(), numbers, names, st.lists(numbers, max_size=3).map(tuple))


def small_tuples(element: st.SearchStrategy[Any], max_size: int = 3) -> st.SearchStrategy[tuple[Any, ...]]:
    return st.lists(element, max_size=max_size).map(tuple)


features = st.one_of(
    st.builds(SignLink, names),
    st.builds(Variable, names),
    st.builds(Literal, st.one_of(numbers, names, st.booleans())),
    st.builds(Point, numbers, numbers),
    st.builds(Circle, numbers, numbers, numbers),
    st.builds(Polygon, small_tuples(pair, 5)),
)
columns = small_tuples(features)
matrices = st.builds(CausalMatrix, small_tuples(columns), small_tuples(columns), st.booleans())
parameters = st.builds(Parameter, names, st.none() | names)
constraints = st.builds(Constraint, names, names)
operators = st.builds(Operator, names, names, small_tuples(st.tuples(names, values)))
calls = st.builds(ActionCall, names, small_tuples(features))


@st.composite
def meanings(draw: st.DrawFn) -> Meaning:
    with_operator = draw(st.booleans())
    return Meaning(
        agent=draw(names),
        action=draw(names),
        parameters=draw(small_tuples(parameters)),
        constraints=draw(small_tuples(constraints)),
        operator=draw(operators) if with_operator else None,
        steps=() if with_operator else draw(st.lists(calls, min_size=1, max_size=3).map(tuple)),
        matrix=draw(st.none() | matrices),
    )


signs = st.builds(
    Sign,
    names,
    small_tuples(names),
    small_tuples(matrices, 2),
    small_tuples(st.builds(Significance, names, small_tuples(parameters), matrices), 2),
    small_tuples(meanings(), 2),
)
agents = st.builds(
    AgentSpec,
    names,
    names,
    pair,
    small_tuples(st.builds(Capability, names, small_tuples(constraints))),
    small_tuples(st.tuples(names, values)),
)
workspaces = st.builds(
    WorkspaceSpec,
    st.tuples(numbers, numbers, numbers, numbers),
    numbers,
    numbers,
    small_tuples(
        st.builds(WorkspaceObstacle, st.builds(Polygon, small_tuples(pair, 5)), st.none() | names, st.none() | names)
    ),
)
events = st.frozensets(names, max_size=3)
worlds = st.builds(
    World,
    small_tuples(signs, 4),
    small_tuples(agents),
    small_tuples(st.tuples(names, small_tuples(signs, 2)), 2),
    st.none() | workspaces,
    small_tuples(events),
    small_tuples(events),
)


def strict(value: Any) -> Any:
    """A structure that tells ints, floats, booleans, tuples and lists apart (== alone does not)."""
    if dataclasses.is_dataclass(value):
        return (type(value).__name__, tuple(strict(getattr(value, f.name)) for f in dataclasses.fields(value)))
    if isinstance(value, (tuple, list)):
        return (type(value).__name__, tuple(strict(v) for v in value))
    if isinstance(value, frozenset):
        return ("frozenset", tuple(sorted(value)))
    return (type(value).__name__, value)


# ---- round trip ----------------------------------------------------------------------------


@settings(max_examples=100, deadline=None, database=None)
@given(worlds)
def test_round_trip_through_data_and_text_is_exact(world: World) -> None:
    data = world_to_json(world)
    assert world_from_json(data) == world
    text = dumps(world)
    back = loads(text)
    assert back == world
    assert strict(back) == strict(world)
    assert dumps(back) == text
    assert json.loads(text) == data


def test_case_study_round_trips(world: World) -> None:
    back = loads(dumps(world, indent=2))
    assert strict(back) == strict(world)
    assert back.knowledge_base("A2").own_meanings("destroy") == world.knowledge_base("A2").own_meanings("destroy")


@pytest.mark.parametrize(
    ("value", "kind"),
    [(1, int), (1.0, float), (-0.0, float), (True, bool), ("1", str), (10**15, int), (1e300, float)],
)
def test_literal_number_types_are_kept(value: Any, kind: type) -> None:
    world = World(signs=(Sign("s", image=(CausalMatrix(((Literal(value),),)),)),))
    (literal,) = loads(dumps(world)).signs[0].image[0].conditions[0]
    assert type(literal.value) is kind and literal.value == value


def test_sequences_come_back_as_tuples(world: World) -> None:
    back = loads(dumps(world))
    assert isinstance(back.workspace.bounds, tuple)
    assert isinstance(back.agents[1].position, tuple)
    assert back.agents[1].parameters == (("max_depth", 10), ("angle_ladder", (45.0, 60.0)))
    assert isinstance(back.agents[1].parameters[1][1], tuple)
    assert isinstance(back.workspace.obstacles[0].polygon.vertices[0], tuple)


def test_output_is_stable_and_sorted(world: World) -> None:
    text = dumps(world)
    assert text == dumps(loads(text))
    top = json.loads(text)
    assert list(top) == sorted(top)
    assert top["format"] == "signworld-world" and top["version"] == 1
    assert top["goal"] == [["A1", "place X1"], ["A2", "place X1"]]


def test_fields_with_model_defaults_may_be_left_out() -> None:
    data = {
        "format": "signworld-world",
        "version": 1,
        "signs": [{"name": "x", "image": [{"conditions": [[{"point": [1, 2]}]]}]}],
        "agents": [{"name": "A1", "start": "x", "position": [1, 2]}],
        "workspace": {"bounds": [0, 0, 10, 10]},
    }
    world = world_from_json(data)
    assert world.signs[0].image[0] == CausalMatrix(((Point(1, 2),),))
    assert world.workspace == WorkspaceSpec((0, 0, 10, 10))
    assert world.agents == (AgentSpec("A1", "x", (1, 2)),)


def test_non_finite_numbers_are_refused_on_writing() -> None:
    world = World(signs=(Sign("s", image=(CausalMatrix(((Point(float("nan"), 0.0),),)),)),))
    with pytest.raises(ValueError):
        dumps(world)


# ---- errors --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def base(world: World) -> dict[str, Any]:
    return world_to_json(world)


def _set(data: dict[str, Any], path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    data = copy.deepcopy(data)
    target = data
    for key in path[:-1]:
        target = target[key]
    if value is _DELETE:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return data


_DELETE = object()

ERRORS = [
    (("signs", 11, "image", 0, "conditions"), _DELETE, "signs[11].image[0]: missing 'conditions'"),
    (
        ("signs", 0, "colour"),
        "red",
        "signs[0]: unknown key 'colour' (expected 'name', 'isa', 'image', 'significance', 'meanings')",
    ),
    (("signs", 3, "name"), 3, "signs[3].name: expected a string, got an integer 3"),
    (
        ("signs", 6, "image", 0, "conditions", 0, 0),
        {"circle": [52, 20]},
        "signs[6].image[0].conditions[0][0].circle: expected 3 items, got 2",
    ),
    (
        ("signs", 6, "image", 0, "conditions", 0, 0),
        {"sphere": [1]},
        "signs[6].image[0].conditions[0][0]: unknown feature kind 'sphere' (expected one of 'sign', "
        "'var', 'literal', 'point', 'circle', 'polygon')",
    ),
    (
        ("signs", 6, "image", 0, "conditions", 0, 0),
        {"point": [1, 2], "sign": "x"},
        "signs[6].image[0].conditions[0][0]: expected a feature: an object with one key of 'sign', "
        "'var', 'literal', 'point', 'circle', 'polygon', got an object",
    ),
    (
        ("signs", 7, "image", 0, "conditions", 0, 0, "point", 1),
        "8",
        'signs[7].image[0].conditions[0][0].point[1]: expected a number, got a string "8"',
    ),
    (
        ("signs", 7, "image", 0, "conditions", 0, 0, "point", 1),
        True,
        "signs[7].image[0].conditions[0][0].point[1]: expected a number, got a boolean true",
    ),
    (
        ("signs", 13, "significance", 0, "matrix", "procedural"),
        "yes",
        'signs[13].significance[0].matrix.procedural: expected true or false, got a string "yes"',
    ),
    (
        ("specific", 1, "signs", 2, "meanings", 0, "operator"),
        None,
        "specific[1].signs[2].meanings[0]: meaning of 'destroy' for 'A2' needs exactly one of an "
        "operator and a list of sub-actions",
    ),
    (
        ("specific", 0, "signs", 2, "meanings", 0, "steps", 1, "arguments"),
        {"sign": "x"},
        "specific[0].signs[2].meanings[0].steps[1].arguments: expected an array, got an object",
    ),
    (
        ("agents", 1, "parameters", 0),
        ["max_depth"],
        'agents[1].parameters[0]: expected a [key, value] pair, got an array ["max_depth"]',
    ),
    (
        ("agents", 1, "parameters", 0, 1),
        {"x": 1},
        "agents[1].parameters[0][1]: expected a number, string, boolean or array of numbers, got an object",
    ),
    (("agents", 0, "position"), [5.0], "agents[0].position: expected 2 items, got 1"),
    (("workspace", "bounds"), [0, 0, 60], "workspace.bounds: expected 4 items, got 3"),
    (("workspace", "obstacles", 5, "type"), 1, "workspace.obstacles[5].type: expected a string, got an integer 1"),
    (("goal", 0), "A1", 'goal[0]: expected an array, got a string "A1"'),
    (("goal", 0, 1), None, "goal[0][1]: expected a string, got null"),
    (("format",), "other", "format: expected 'signworld-world', got a string \"other\""),
    (("version",), 2, "version: unsupported version an integer 2 (this reader knows 1)"),
    (("version",), _DELETE, "top level: missing 'version'"),
    (("extra",), 1, "top level: unknown key 'extra'"),
]


@pytest.mark.parametrize(("path", "value", "message"), ERRORS, ids=[m.split(":")[0] for _, _, m in ERRORS])
def test_bad_data_is_reported_with_its_json_path(
    base: dict[str, Any], path: tuple[Any, ...], value: Any, message: str
) -> None:
    with pytest.raises(ValueError) as error:
        world_from_json(_set(base, path, value))
    assert str(error.value).startswith(message)


def test_the_error_paths_point_at_the_signs_the_table_expects(world: World) -> None:
    # The table above indexes the fixture's signs; this keeps it honest if the fixture changes.
    assert world.signs[11].name == "obstacle 1" and world.signs[6].name == "place X1"
    assert world.signs[13].name == "move" and world.specific_signs("A2")[2].name == "destroy"
    assert world.workspace.obstacles[5].name == "obstacle 1"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('{"format": "signworld-world", "version": 1,\n "signs": [}', "line 2 column 12: invalid JSON"),
        (
            '{"format": "signworld-world", "version": 1, "signs": [], "signs": []}',
            "invalid JSON: duplicate key 'signs' in an object",
        ),
        (
            '{"format": "signworld-world", "version": 1, "signs": [{"name": "s", "image": '
            '[{"conditions": [[{"literal": NaN}]]}]}]}',
            "invalid JSON: NaN is not a number",
        ),
        ("[]", "top level: expected an object, got an array []"),
        ("", "line 1 column 1: invalid JSON"),
    ],
)
def test_bad_text_is_reported(text: str, message: str) -> None:
    with pytest.raises(ValueError) as error:
        loads(text)
    assert str(error.value).startswith(message)


def test_ordered_columns_and_atoms_round_trip_with_their_positions() -> None:
    # ordered events serialised as sorted names made on(a, b) and on(b, a) one event
    from kb import Atom, Equality, Pattern

    x, y = Variable("x"), Variable("y")
    stack = Significance(
        "stack",
        (Parameter("x", "block"), Parameter("y", "block")),
        CausalMatrix(
            (Pattern("holding", (x,)), Pattern("clear", (y,))),
            (Pattern("on", (x, y)), Pattern("clear", (x,))),
            procedural=True,
            absent=(Pattern("on", (y, x)),),
            deletes=(Pattern("holding", (x,)), Pattern("clear", (y,))),
            equalities=(Equality(x, y, negated=True),),
        ),
    )
    world = World(
        signs=(
            Sign("block"),
            Sign("a", isa=("block",)),
            Sign("b", isa=("block",)),
            Sign("stack", significance=(stack,)),
        ),
        facts=(Atom("on", "a", "b"), Atom("clear", "a"), frozenset({"a", "b"})),
        goal=(Atom("on", "b", "a"),),
    )
    again = loads(dumps(world))
    assert again == world
    assert again.goal == (Atom("on", "b", "a"),) and again.goal[0] != Atom("on", "a", "b")
    assert again.signs[3].significance[0].matrix.ordered
    set_style = world_to_json(World(signs=(Sign("door", image=(CausalMatrix(((SignLink("open"),),)),)),)))
    assert set(set_style["signs"][0]["image"][0]) == {"conditions", "effects", "procedural"}
