"""JSON round trip of a :class:`~kb.model.World`: ``world_from_json(world_to_json(w)) == w``.

The JSON form mirrors the dataclasses of :mod:`kb.model` field by field (object keys are the field
names). Sequences become arrays and come back as tuples; numbers keep their Python type (``1``
stays an int, ``1.0`` a float); events are sorted arrays of sign names. A feature is an object
with exactly one key naming its kind::

    {"sign": "place X6"}   {"var": "a"}   {"literal": 30}
    {"point": [5, 8]}      {"circle": [52, 20, 3]}   {"polygon": [[16, 5], [17, 5], [17, 11]]}

Ordered events keep their argument positions: an atom ``on(a, b)`` is ``{"atom": ["on", "a",
"b"]}`` (predicate first), and an ordered column ``on(?x, table)`` is ``{"pattern": ["on", {"var":
"x"}, {"sign": "table"}]}`` (the predicate, then one feature per argument). A matrix's explicit
``absent`` and ``deletes`` columns and its ``equalities`` (``{"left": feature, "right": feature,
"negated": true}``) are written only when it has some, so set-style worlds read as before.

The top-level object carries ``"format": "signworld-world"`` and ``"version": 1``. Reading is
strict: an unknown or missing key, or a value of the wrong type, raises :class:`ValueError` naming
the JSON path (``signs[3].image[0]: missing 'conditions'``). Fields that have a default in the
model may be left out.

Why one module of this size: the writer and the reader of each model type stand side by side,
so that the JSON format cannot drift between them.

Examples
--------
>>> from kb.model import Sign, World
>>> world = World(signs=(Sign("place"), Sign("place X4", isa=("place",))))
>>> loads(dumps(world)) == world
True
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any, TypeVar

from kb.model import (
    ActionCall,
    AgentSpec,
    Capability,
    CausalMatrix,
    Circle,
    Column,
    Constraint,
    Equality,
    Feature,
    Literal,
    Meaning,
    Operator,
    Parameter,
    Pattern,
    Point,
    Polygon,
    Sign,
    Significance,
    SignLink,
    Value,
    Variable,
    WorkspaceObstacle,
    WorkspaceSpec,
    World,
)
from kb.situations import Atom, Event

FORMAT = "signworld-world"
VERSION = 1

Json = Any
T = TypeVar("T")


# ---- writing -------------------------------------------------------------------------------


def world_to_json(world: World) -> dict[str, Json]:
    """The world as JSON-ready data (dicts, lists, strings, numbers, booleans, None).

    Parameters
    ----------
    world : World
        The model.

    Returns
    -------
    dict
        The ``signworld-world`` object; :func:`world_from_json` reads it back.

    Examples
    --------
    >>> from kb.model import Sign, World
    >>> world_to_json(World(signs=(Sign("agent"),)))["signs"][0]["name"]
    'agent'
    """
    return {
        "format": FORMAT,
        "version": VERSION,
        "signs": [_sign_out(sign) for sign in world.signs],
        "agents": [_agent_out(agent) for agent in world.agents],
        "specific": [{"agent": agent, "signs": [_sign_out(sign) for sign in signs]} for agent, signs in world.specific],
        "workspace": None if world.workspace is None else _workspace_out(world.workspace),
        "goal": [_event_out(fact) for fact in world.goal],
        "facts": [_event_out(fact) for fact in world.facts],
    }


def dumps(world: World, *, indent: int | None = None) -> str:
    """The world as JSON text: sorted keys, so the same world always gives the same text.

    Parameters
    ----------
    world : World
        The model.
    indent : int, optional
        Pretty-print with this indentation; compact when None.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        A number is NaN or infinite (JSON has no such values).

    Examples
    --------
    >>> from kb.model import Literal, Sign, CausalMatrix, World
    >>> text = dumps(World(signs=(Sign("d", image=(CausalMatrix(((Literal(1.0),),)),)),)))
    >>> '{"literal": 1.0}' in text
    True
    """
    separators = (",", ": ") if indent is not None else (", ", ": ")
    return json.dumps(
        world_to_json(world), sort_keys=True, indent=indent, separators=separators, allow_nan=False, ensure_ascii=False
    )


def _sign_out(sign: Sign) -> dict[str, Json]:
    return {
        "name": sign.name,
        "isa": list(sign.isa),
        "image": [_matrix_out(matrix) for matrix in sign.image],
        "significance": [
            {
                "action": s.action,
                "parameters": [_parameter_out(p) for p in s.parameters],
                "matrix": _matrix_out(s.matrix),
            }
            for s in sign.significance
        ],
        "meanings": [_meaning_out(meaning) for meaning in sign.meanings],
    }


def _matrix_out(matrix: CausalMatrix) -> dict[str, Json]:
    data: dict[str, Json] = {
        "conditions": [_column_out(column) for column in matrix.conditions],
        "effects": [_column_out(column) for column in matrix.effects],
        "procedural": matrix.procedural,
    }
    # the STRIPS-like parts only when present: set-style worlds keep their JSON
    if matrix.absent:
        data["absent"] = [_column_out(column) for column in matrix.absent]
    if matrix.deletes:
        data["deletes"] = [_column_out(column) for column in matrix.deletes]
    if matrix.equalities:
        data["equalities"] = [
            {"left": _feature_out(e.left), "right": _feature_out(e.right), "negated": e.negated}
            for e in matrix.equalities
        ]
    return data


def _column_out(column: Column) -> Json:
    if isinstance(column, Pattern):
        return {"pattern": [column.predicate, *(_feature_out(f) for f in column.arguments)]}
    return [_feature_out(f) for f in column]


def _feature_out(feature: Feature) -> dict[str, Json]:
    if isinstance(feature, SignLink):
        return {"sign": feature.name}
    if isinstance(feature, Variable):
        return {"var": feature.name}
    if isinstance(feature, Literal):
        return {"literal": feature.value}
    if isinstance(feature, Point):
        return {"point": [feature.x, feature.y]}
    if isinstance(feature, Circle):
        return {"circle": [feature.x, feature.y, feature.radius]}
    if isinstance(feature, Polygon):
        return {"polygon": _vertices_out(feature)}
    raise TypeError(f"not a feature: {feature!r}")


def _vertices_out(polygon: Polygon) -> list[list[float]]:
    return [list(vertex) for vertex in polygon.vertices]


def _parameter_out(parameter: Parameter) -> dict[str, Json]:
    return {"name": parameter.name, "type": parameter.type}


def _constraint_out(constraint: Constraint) -> dict[str, Json]:
    return {"variable": constraint.variable, "type": constraint.type}


def _value_out(value: Value) -> Json:
    return list(value) if isinstance(value, tuple) else value


def _pairs_out(pairs: Sequence[tuple[str, Value]]) -> list[list[Json]]:
    return [[key, _value_out(value)] for key, value in pairs]


def _meaning_out(meaning: Meaning) -> dict[str, Json]:
    operator = meaning.operator
    return {
        "agent": meaning.agent,
        "action": meaning.action,
        "parameters": [_parameter_out(p) for p in meaning.parameters],
        "constraints": [_constraint_out(c) for c in meaning.constraints],
        "operator": None
        if operator is None
        else {"kind": operator.kind, "name": operator.name, "arguments": _pairs_out(operator.arguments)},
        "steps": [
            {"action": call.action, "arguments": [_feature_out(f) for f in call.arguments]} for call in meaning.steps
        ],
        "matrix": None if meaning.matrix is None else _matrix_out(meaning.matrix),
    }


def _agent_out(agent: AgentSpec) -> dict[str, Json]:
    return {
        "name": agent.name,
        "start": agent.start,
        "position": list(agent.position),
        "capabilities": [
            {"action": c.action, "constraints": [_constraint_out(k) for k in c.constraints]} for c in agent.capabilities
        ],
        "parameters": _pairs_out(agent.parameters),
    }


def _workspace_out(workspace: WorkspaceSpec) -> dict[str, Json]:
    return {
        "bounds": list(workspace.bounds),
        "resolution": workspace.resolution,
        "agent_radius": workspace.agent_radius,
        "obstacles": [
            {"polygon": _vertices_out(o.polygon), "type": o.type, "name": o.name} for o in workspace.obstacles
        ],
    }


def _event_out(fact: Event) -> Json:
    if type(fact) is Atom:
        return {"atom": list(fact.names())}
    return sorted(fact)


# ---- reading -------------------------------------------------------------------------------


# A JSON path is a chain ``(parent, key)`` (key a field name or an array index), None at the top:
# cheap to extend for every value read, and only formatted when there is an error to report.
Path = tuple[Any, str | int] | None


def _format_path(path: Path) -> str:
    parts: list[str] = []
    while path is not None:
        path, key = path
        parts.append(f"[{key}]" if isinstance(key, int) else f".{key}")
    text = "".join(reversed(parts)).lstrip(".")
    return text or "top level"


def _fail(path: Path, message: str) -> ValueError:
    """The error for a bad value: the message starts with its JSON path."""
    return ValueError(f"{_format_path(path)}: {message}")


def _describe(value: Json) -> str:
    kind = {
        dict: "an object",
        list: "an array",
        str: "a string",
        bool: "a boolean",
        type(None): "null",
        int: "an integer",
        float: "a number",
    }.get(type(value), "a value")
    text = json.dumps(value, ensure_ascii=False, default=repr)
    return f"{kind} {text if len(text) <= 40 else text[:37] + '...'}"


def _object(data: Json, path: Path, required: Sequence[str], allowed: Sequence[str]) -> dict[str, Json]:
    if not isinstance(data, dict):
        raise _fail(path, f"expected an object, got {_describe(data)}")
    for key in required:
        if key not in data:
            raise _fail(path, f"missing {key!r}")
    for key in data:
        if key not in allowed:
            raise _fail(path, f"unknown key {key!r} (expected {', '.join(map(repr, allowed))})")
    return data


Reader = Callable[[Json, Path], Any]


def _object_reader(
    factory: Callable[..., T], required: Mapping[str, Reader], optional: Mapping[str, Reader] | None = None
) -> Callable[[Json, Path], T]:
    """A reader of a JSON object into ``factory(**fields)``; absent optional keys get the
    model's defaults, because only the keys present are passed."""
    readers = {**required, **(optional or {})}
    required_keys = tuple(required)
    allowed = tuple(readers)

    def read(data: Json, path: Path) -> T:
        obj = _object(data, path, required_keys, allowed)
        fields = {key: readers[key](value, (path, key)) for key, value in obj.items()}
        try:
            return factory(**fields)
        except ValueError as error:  # the model's own checks: a meaning needs an operator or steps
            raise _fail(path, str(error)) from None

    return read


def _string(data: Json, path: Path) -> str:
    if not isinstance(data, str):
        raise _fail(path, f"expected a string, got {_describe(data)}")
    return data


def _optional_string(data: Json, path: Path) -> str | None:
    return None if data is None else _string(data, path)


def _number(data: Json, path: Path) -> int | float:
    if isinstance(data, bool) or not isinstance(data, (int, float)):
        raise _fail(path, f"expected a number, got {_describe(data)}")
    if isinstance(data, float) and not math.isfinite(data):
        raise _fail(path, f"expected a finite number, got {data}")
    return data


def _boolean(data: Json, path: Path) -> bool:
    if not isinstance(data, bool):
        raise _fail(path, f"expected true or false, got {_describe(data)}")
    return data


def _array(data: Json, path: Path, item: Callable[[Json, Path], T], length: int | None = None) -> tuple[T, ...]:
    if not isinstance(data, list):
        raise _fail(path, f"expected an array, got {_describe(data)}")
    if length is not None and len(data) != length:
        raise _fail(path, f"expected {length} items, got {len(data)}")
    return tuple(item(value, (path, index)) for index, value in enumerate(data))


def _array_of(item: Callable[[Json, Path], T], length: int | None = None) -> Callable[[Json, Path], tuple[T, ...]]:
    return lambda data, path: _array(data, path, item, length)


def _optional(read: Callable[[Json, Path], T]) -> Callable[[Json, Path], T | None]:
    return lambda data, path: None if data is None else read(data, path)


def _feature_in(data: Json, path: Path) -> Feature:
    if not isinstance(data, dict) or len(data) != 1:
        raise _fail(
            path,
            f"expected a feature: an object with one key of {', '.join(map(repr, _FEATURES))}, got {_describe(data)}",
        )
    ((kind, value),) = data.items()
    read = _FEATURES.get(kind)
    if read is None:
        raise _fail(path, f"unknown feature kind {kind!r} (expected one of {', '.join(map(repr, _FEATURES))})")
    feature: Feature = read(value, (path, kind))
    return feature


def _literal_in(data: Json, path: Path) -> Literal:
    return Literal(data if isinstance(data, (str, bool)) else _number(data, path))


def _point_in(data: Json, path: Path) -> Point:
    return Point(*_array(data, path, _number, 2))


def _circle_in(data: Json, path: Path) -> Circle:
    return Circle(*_array(data, path, _number, 3))


_vertex_in = _array_of(_number, 2)


def _polygon_in(data: Json, path: Path) -> Polygon:
    return Polygon(tuple((x, y) for x, y in _array(data, path, _vertex_in)))  # each of length 2


_FEATURES: dict[str, Reader] = {
    "sign": lambda v, p: SignLink(_string(v, p)),
    "var": lambda v, p: Variable(_string(v, p)),
    "literal": _literal_in,
    "point": _point_in,
    "circle": _circle_in,
    "polygon": _polygon_in,
}

_features_in = _array_of(_feature_in)


def _column_in(data: Json, path: Path) -> Column:
    """A set-style column (an array of features) or an ordered one (``{"pattern": [...]}``)."""
    if isinstance(data, dict):
        (predicate, *arguments) = _ordered(data, "pattern", path)
        return Pattern(
            _string(predicate, (path, "pattern")),
            tuple(_feature_in(a, ((path, "pattern"), i + 1)) for i, a in enumerate(arguments)),
        )
    return _features_in(data, path)


def _ordered(data: dict[str, Json], key: str, path: Path) -> list[Json]:
    """The non-empty array under the one key ``key`` of an ordered column or atom."""
    obj = _object(data, path, (key,), (key,))
    items = obj[key]
    if not isinstance(items, list) or not items:
        raise _fail((path, key), f"expected [predicate, arguments...], got {_describe(items)}")
    return items


def _value_in(data: Json, path: Path) -> Value:
    if isinstance(data, (str, bool)):
        return data
    if isinstance(data, list):
        return _array(data, path, _number)
    if isinstance(data, (int, float)):
        return _number(data, path)
    raise _fail(path, f"expected a number, string, boolean or array of numbers, got {_describe(data)}")


def _pair_in(data: Json, path: Path) -> tuple[str, Value]:
    if not isinstance(data, list) or len(data) != 2:
        raise _fail(path, f"expected a [key, value] pair, got {_describe(data)}")
    return (_string(data[0], (path, 0)), _value_in(data[1], (path, 1)))


_pairs_in = _array_of(_pair_in)


_equality_in = _object_reader(Equality, {"left": _feature_in, "right": _feature_in}, {"negated": _boolean})
_matrix_in = _object_reader(
    CausalMatrix,
    {"conditions": _array_of(_column_in)},
    {
        "effects": _array_of(_column_in),
        "procedural": _boolean,
        "absent": _array_of(_column_in),
        "deletes": _array_of(_column_in),
        "equalities": _array_of(_equality_in),
    },
)
_parameter_in = _object_reader(Parameter, {"name": _string}, {"type": _optional_string})
_constraint_in = _object_reader(Constraint, {"variable": _string, "type": _string})
_significance_in = _object_reader(
    Significance, {"action": _string, "matrix": _matrix_in}, {"parameters": _array_of(_parameter_in)}
)
_operator_in = _object_reader(Operator, {"kind": _string, "name": _string}, {"arguments": _pairs_in})
_call_in = _object_reader(ActionCall, {"action": _string}, {"arguments": _features_in})
_meaning_in = _object_reader(
    Meaning,
    {"agent": _string, "action": _string},
    {
        "parameters": _array_of(_parameter_in),
        "constraints": _array_of(_constraint_in),
        "operator": _optional(_operator_in),
        "steps": _array_of(_call_in),
        "matrix": _optional(_matrix_in),
    },
)
_sign_in = _object_reader(
    Sign,
    {"name": _string},
    {
        "isa": _array_of(_string),
        "image": _array_of(_matrix_in),
        "significance": _array_of(_significance_in),
        "meanings": _array_of(_meaning_in),
    },
)
_capability_in = _object_reader(Capability, {"action": _string}, {"constraints": _array_of(_constraint_in)})
_agent_in = _object_reader(
    AgentSpec,
    {"name": _string, "start": _string, "position": _vertex_in},
    {"capabilities": _array_of(_capability_in), "parameters": _pairs_in},
)
_specific_in = _object_reader(lambda agent, signs: (agent, signs), {"agent": _string, "signs": _array_of(_sign_in)})
_obstacle_in = _object_reader(
    WorkspaceObstacle, {"polygon": _polygon_in}, {"type": _optional_string, "name": _optional_string}
)
_workspace_in = _object_reader(
    WorkspaceSpec,
    {"bounds": _array_of(_number, 4)},
    {"resolution": _number, "agent_radius": _number, "obstacles": _array_of(_obstacle_in)},
)


def _event_in(data: Json, path: Path) -> Event:
    if isinstance(data, dict):
        names = _ordered(data, "atom", path)
        return Atom(*(_string(name, ((path, "atom"), i)) for i, name in enumerate(names)))
    return frozenset(_array(data, path, _string))


def _format_in(data: Json, path: Path) -> str:
    if data != FORMAT:
        raise _fail(path, f"expected {FORMAT!r}, got {_describe(data)}")
    return FORMAT


def _version_in(data: Json, path: Path) -> int:
    if isinstance(data, bool) or data != VERSION:
        raise _fail(path, f"unsupported version {_describe(data)} (this reader knows {VERSION})")
    return VERSION


def _world(format: str, version: int, **fields: Any) -> World:  # noqa: A002 (the JSON key)
    return World(**fields)


_world_in = _object_reader(
    _world,
    {"format": _format_in, "version": _version_in, "signs": _array_of(_sign_in)},
    {
        "agents": _array_of(_agent_in),
        "specific": _array_of(_specific_in),
        "workspace": _optional(_workspace_in),
        "goal": _array_of(_event_in),
        "facts": _array_of(_event_in),
    },
)


def world_from_json(data: Json) -> World:
    """The world described by JSON data written by :func:`world_to_json`.

    Parameters
    ----------
    data : object
        Parsed JSON (a dict).

    Returns
    -------
    World

    Raises
    ------
    ValueError
        The data is not a ``signworld-world`` object; the message starts with the JSON path.

    Examples
    --------
    >>> world_from_json({"format": "signworld-world", "version": 1, "signs": [{"name": "agent"}]}).signs
    (Sign(name='agent', isa=(), image=(), significance=(), meanings=()),)
    >>> world_from_json({"format": "signworld-world", "version": 1, "signs": [{"isa": []}]})
    Traceback (most recent call last):
    ...
    ValueError: signs[0]: missing 'name'
    """
    return _world_in(data, None)


def loads(text: str) -> World:
    """The world in JSON text written by :func:`dumps`.

    Parameters
    ----------
    text : str
        JSON text.

    Returns
    -------
    World

    Raises
    ------
    ValueError
        Invalid JSON (with line and column), a duplicate key, or a wrong ``signworld-world``.

    Examples
    --------
    >>> world = loads('{"format": "signworld-world", "version": 1, "signs": [], "goal": [["A1", "X1"]]}')
    >>> [sorted(fact) for fact in world.goal]
    [['A1', 'X1']]
    """
    try:
        data = json.loads(text, object_pairs_hook=_no_duplicates, parse_constant=_no_constant)
    except json.JSONDecodeError as error:
        raise ValueError(f"line {error.lineno} column {error.colno}: invalid JSON: {error.msg}") from None
    return world_from_json(data)


def _no_duplicates(pairs: list[tuple[str, Json]]) -> dict[str, Json]:
    result: dict[str, Json] = {}
    for key, value in pairs:
        if key in result:
            raise ValueError(f"invalid JSON: duplicate key {key!r} in an object")
        result[key] = value
    return result


def _no_constant(name: str) -> Json:
    raise ValueError(f"invalid JSON: {name} is not a number")


__all__ = ["FORMAT", "VERSION", "dumps", "loads", "world_from_json", "world_to_json"]
