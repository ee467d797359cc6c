"""The sign world model (paper, sections 4-5) as immutable data.

A :class:`Sign` has a name and three components, each a tuple of causal matrices:

* **image** - how the entity is recognised (``"obstacle 1"``: ``"place X6" | ot1``);
* **significance** - the generalised actions it takes part in, shared by the coalition
  (procedural matrices: conditions ``=>`` effects over typed variables);
* **personal meaning** - how one agent performs such an action: an :class:`Operator`
  (path planner, skill, message) or a decomposition into sub-actions.

A causal matrix is a sequence of columns; a column is a tuple of features; a feature is a link to
another sign, a variable, a literal value or a piece of geometry. The ``:`` of the language is an
image link to a more general sign and is kept in :attr:`Sign.isa`.

The classes have slots (a large world holds hundreds of thousands of signs, matrices, columns
and features: an instance without a ``__dict__`` is about half the size), except
:class:`KnowledgeBase` and :class:`World`, few per run, whose ``by_name`` is a cached property.

Examples
--------
>>> place = Sign("place")
>>> x4 = Sign("place X4", isa=("place",), image=(CausalMatrix(((Point(5.0, 8.0),),)),))
>>> x4.geometry()
Point(x=5.0, y=8.0)
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, fields
from functools import cached_property
from itertools import chain
from typing import Any, TypeVar, Union

from kb.situations import Atom, Event

Value = Union[bool, int, float, str, tuple[Union[int, float], ...]]


_T = TypeVar("_T")


def maker(cls: type[_T], order: Sequence[str] | None = None) -> Callable[..., _T]:
    """A fast positional constructor of a frozen dataclass with slots: every field given, in
    ``order`` (default: the fields' order). ``maker(Point)(5.0, 8.0) == Point(5.0, 8.0)``.

    A loader makes a few objects per line of input; a frozen dataclass's ``__init__`` sets each
    field through ``object.__setattr__``, this sets the slots directly. The object is the same:
    equal, hashed and frozen alike. Not for a class with a ``__post_init__`` (it would not run).

    Examples
    --------
    >>> maker(Point)(5.0, 8.0) == Point(5.0, 8.0), maker(Point, ("y", "x"))(8.0, 5.0)
    (True, Point(x=5.0, y=8.0))
    """
    if hasattr(cls, "__post_init__") or not hasattr(cls, "__slots__"):
        raise TypeError(f"{cls.__name__} has a __post_init__ or no slots: use its own constructor")
    names = list(order) if order is not None else [f.name for f in fields(cls)]  # type: ignore[arg-type]
    if sorted(names) != sorted(f.name for f in fields(cls)):  # type: ignore[arg-type]
        raise TypeError(f"{cls.__name__}: the order {names} does not name every field once")
    namespace: dict[str, Any] = {"new": object.__new__, "cls": cls}
    for name in names:
        namespace[f"set_{name}"] = getattr(cls, name).__set__  # the slot's descriptor
    body = "".join(f"    set_{name}(made, {name})\n" for name in names)
    exec(f"def make({', '.join(names)}):\n    made = new(cls)\n{body}    return made\n", namespace)
    make: Callable[..., _T] = namespace["make"]
    make.__name__ = make.__qualname__ = f"make_{cls.__name__}"
    return make


# ---- features ------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class SignLink:
    """A feature that links to another sign by name."""

    name: str


@dataclass(frozen=True, slots=True)
class Variable:
    """A variable of a significance or meaning, written ``?name`` (stored without the ``?``)."""

    name: str


@dataclass(frozen=True, slots=True)
class Literal:
    """A low-level value: a number or a string."""

    value: int | float | str


@dataclass(frozen=True, slots=True)
class Point:
    x: float
    y: float


@dataclass(frozen=True, slots=True)
class Circle:
    x: float
    y: float
    radius: float


@dataclass(frozen=True, slots=True)
class Polygon:
    """A simple polygon; vertices in order, not repeating the first one."""

    vertices: tuple[tuple[float, float], ...]


Geometry = Union[Point, Circle, Polygon]
Feature = Union[SignLink, Variable, Literal, Point, Circle, Polygon]
GEOMETRY_TYPES = (Point, Circle, Polygon)


@dataclass(frozen=True, slots=True)
class Pattern:
    """An ordered column ``predicate(arguments...)``: it grounds to a :class:`kb.Atom`.

    Iterating it yields its features (the predicate as a :class:`SignLink`, then the arguments),
    so code that walks the features of a column sees it as one.

    Examples
    --------
    >>> on = Pattern("on", (Variable("x"), SignLink("table")))
    >>> [type(f).__name__ for f in on], on.ground({"x": "A"})
    (['SignLink', 'Variable', 'SignLink'], Atom('on', 'A', 'table'))
    """

    predicate: str
    arguments: tuple[Feature, ...] = ()

    def __iter__(self) -> Iterator[Feature]:
        yield SignLink(self.predicate)
        yield from self.arguments

    def __len__(self) -> int:
        return 1 + len(self.arguments)

    def ground(self, binding: Mapping[str, str]) -> Atom:
        """The atom with the variables replaced by their bound signs (KeyError if one is free)."""
        names = []
        for feature in self.arguments:
            if isinstance(feature, Variable):
                names.append(binding[feature.name])
            elif isinstance(feature, SignLink):
                names.append(feature.name)
            elif isinstance(feature, Literal):
                names.append(str(feature.value))
            else:
                raise ValueError(f"{self.predicate}(...): geometry cannot be an argument")
        return Atom(self.predicate, *names)


Column = Union[tuple[Feature, ...], Pattern]


@dataclass(frozen=True, slots=True)
class Equality:
    """``?x = ?y`` (or ``?x != ?y`` when ``negated``): a constraint on a procedural matrix."""

    left: Feature
    right: Feature
    negated: bool = False


# ---- causal matrices -----------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class CausalMatrix:
    """Columns of features; a procedural matrix splits them into conditions and effects.

    For an image or a situation, all columns are in ``conditions`` and ``procedural`` is False.

    Deletes: a set-style condition column that the effects do not restate is consumed (the
    case study's reading, ``del = pre - add``); an ordered column (:class:`Pattern`) is deleted only
    when it is listed in ``deletes`` (the STRIPS reading). ``absent`` are conditions that must not
    hold, ``equalities`` constrain the variables (``?x != ?y``).
    """

    conditions: tuple[Column, ...]
    effects: tuple[Column, ...] = ()
    procedural: bool = False
    absent: tuple[Column, ...] = ()
    deletes: tuple[Column, ...] = ()
    equalities: tuple[Equality, ...] = ()

    @property
    def columns(self) -> tuple[Column, ...]:
        return self.conditions + self.effects + self.absent + self.deletes

    @property
    def ordered(self) -> bool:
        """Whether any column is ordered, or deletes or absences are explicit (STRIPS-like)."""
        return bool(self.absent or self.deletes or self.equalities) or any(
            isinstance(column, Pattern) for column in self.columns
        )

    def features(self) -> Iterator[Feature]:
        # (not a generator: a large world's checks walk the features of every matrix)
        return chain.from_iterable(self.columns)

    def sign_names(self) -> frozenset[str]:
        """Names of every sign this matrix links to."""
        return frozenset(f.name for f in self.features() if isinstance(f, SignLink))

    def variable_names(self) -> frozenset[str]:
        named = [f for f in self.features() if isinstance(f, Variable)]
        for equality in self.equalities:
            named.extend(f for f in (equality.left, equality.right) if isinstance(f, Variable))
        return frozenset(f.name for f in named)


@dataclass(frozen=True, slots=True)
class Parameter:
    """A declared variable ``?name: type`` (``type`` is a sign name, or None for untyped)."""

    name: str
    type: str | None = None


@dataclass(frozen=True, slots=True)
class Constraint:
    """``where ?variable : type`` - the bound sign's image hierarchy must reach ``type``."""

    variable: str
    type: str


@dataclass(frozen=True, slots=True)
class Significance:
    """A procedural feature of a sign's significance: a generalised action with typed variables."""

    action: str
    parameters: tuple[Parameter, ...]
    matrix: CausalMatrix

    def parameter(self, name: str) -> Parameter:
        for parameter in self.parameters:
            if parameter.name == name:
                return parameter
        raise KeyError(f"action {self.action!r} has no parameter ?{name}")


@dataclass(frozen=True, slots=True)
class Operator:
    """The lowest level of a personal meaning: something that really acts.

    ``kind`` is ``"path"`` (``name`` a planner: ``astar``, ``theta``, ``lian``, ``auto``),
    ``"skill"`` (``name`` a skill such as ``destroy``) or ``"message"``.
    """

    kind: str
    name: str
    arguments: tuple[tuple[str, Value], ...] = ()

    def argument(self, name: str, default: Value | None = None) -> Value | None:
        for key, value in self.arguments:
            if key == name:
                return value
        return default


@dataclass(frozen=True, slots=True)
class ActionCall:
    """One sub-action of a decomposed meaning: an action sign applied to arguments."""

    action: str
    arguments: tuple[Feature, ...] = ()


@dataclass(frozen=True, slots=True)
class Meaning:
    """A personal meaning of ``agent`` for the significance of ``action`` (linked by Xi).

    Exactly one of ``operator`` and ``steps`` is given. ``parameters`` refine the types of the
    significance's variables, ``constraints`` are the ``where`` clauses; ``matrix`` overrides the
    significance's conditions and effects when the agent's own version differs.
    """

    agent: str
    action: str
    parameters: tuple[Parameter, ...] = ()
    constraints: tuple[Constraint, ...] = ()
    operator: Operator | None = None
    steps: tuple[ActionCall, ...] = ()
    matrix: CausalMatrix | None = None

    def __post_init__(self) -> None:
        if (self.operator is None) == (not self.steps):
            raise ValueError(
                f"meaning of {self.action!r} for {self.agent!r} needs exactly one of an operator "
                "and a list of sub-actions"
            )


@dataclass(frozen=True, slots=True)
class Sign:
    """A sign: name, image links ``isa``, and the image, significance and meaning components."""

    name: str
    isa: tuple[str, ...] = ()
    image: tuple[CausalMatrix, ...] = ()
    significance: tuple[Significance, ...] = ()
    meanings: tuple[Meaning, ...] = ()

    def geometry(self) -> Geometry | None:
        """The first literal geometry in the image, if any (places and obstacles have one)."""
        for matrix in self.image:
            for feature in matrix.features():
                if isinstance(feature, GEOMETRY_TYPES):
                    return feature
        return None

    def image_links(self) -> tuple[str, ...]:
        """Every sign this sign's image links to: the ``isa`` links first, then image features."""
        linked = [*self.isa]
        for matrix in self.image:
            linked += [f.name for f in matrix.features() if isinstance(f, SignLink)]
        return tuple(dict.fromkeys(linked))

    def meanings_of(self, agent: str) -> tuple[Meaning, ...]:
        return tuple(m for m in self.meanings if m.agent == agent)


# ---- workspace, agents, world --------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class WorkspaceObstacle:
    """A polygon of the workspace; ``type`` None is a wall (indestructible).

    ``name`` is the obstacle sign's name for obstacles known as signs, None for walls.
    """

    polygon: Polygon
    type: str | None = None
    name: str | None = None


@dataclass(frozen=True, slots=True)
class WorkspaceSpec:
    """The lowest level of images: what the grid is built from and recognition starts from."""

    bounds: tuple[float, float, float, float]
    resolution: float = 1.0
    agent_radius: float = 0.0
    obstacles: tuple[WorkspaceObstacle, ...] = ()


@dataclass(frozen=True, slots=True)
class Capability:
    """What the coalition knows a member can do: an action, restricted by ``where`` clauses."""

    action: str
    constraints: tuple[Constraint, ...] = ()


@dataclass(frozen=True, slots=True)
class AgentSpec:
    """A coalition member: where it starts, what others know it can do, its cognitive parameters.

    ``start`` is the name of the place sign it starts in; ``position`` its exact start point
    (the place's point, or the centre of its area). ``parameters`` are raw ``param`` settings;
    the engine interprets them and documents their defaults.
    """

    name: str
    start: str
    position: tuple[float, float]
    capabilities: tuple[Capability, ...] = ()
    parameters: tuple[tuple[str, Value], ...] = ()

    def parameter(self, name: str, default: Value | None = None) -> Value | None:
        for key, value in self.parameters:
            if key == name:
                return value
        return default

    def can(self, action: str) -> bool:
        return any(c.action == action for c in self.capabilities)


def _index(signs: tuple[Sign, ...]) -> dict[str, Sign]:
    return {sign.name: sign for sign in signs}


@dataclass(frozen=True)
class KnowledgeBase:
    """One agent's view: common signs, its specific signs, the signs of the other members.

    Meanings of other agents are not visible here: only this agent's own personal meanings are.
    What the other members can do is in :attr:`members` (their capabilities).
    """

    agent: str
    signs: tuple[Sign, ...]
    members: tuple[AgentSpec, ...]

    @cached_property
    def by_name(self) -> Mapping[str, Sign]:
        return _index(self.signs)

    def sign(self, name: str) -> Sign:
        try:
            return self.by_name[name]
        except KeyError:
            raise KeyError(f"{self.agent} knows no sign {name!r}") from None

    def __contains__(self, name: object) -> bool:
        return name in self.by_name

    def own_meanings(self, action: str) -> tuple[Meaning, ...]:
        """The agent's personal meanings for ``action`` (empty when it cannot do it itself)."""
        if action not in self.by_name:
            return ()
        return self.by_name[action].meanings_of(self.agent)

    def helpers_for(self, action: str) -> tuple[AgentSpec, ...]:
        """Other members whose significance includes ``action``, in declaration order."""
        return tuple(m for m in self.members if m.name != self.agent and m.can(action))


@dataclass(frozen=True)
class World:
    """Everything a ``.sign`` model describes.

    ``signs`` are the common signs; ``specific`` maps an agent's name to the signs only it has;
    ``goal`` is the coalition's goal situation, already expanded into atomic events;
    ``facts`` are extra events of the start situation stated by the author.
    """

    signs: tuple[Sign, ...]
    agents: tuple[AgentSpec, ...] = ()
    specific: tuple[tuple[str, tuple[Sign, ...]], ...] = ()
    workspace: WorkspaceSpec | None = None
    goal: tuple[Event, ...] = ()
    facts: tuple[Event, ...] = ()

    @cached_property
    def by_name(self) -> Mapping[str, Sign]:
        return _index(self.signs)

    def sign(self, name: str) -> Sign:
        try:
            return self.by_name[name]
        except KeyError:
            raise KeyError(f"no common sign {name!r}") from None

    def agent(self, name: str) -> AgentSpec:
        for spec in self.agents:
            if spec.name == name:
                return spec
        raise KeyError(f"no agent {name!r}")

    @property
    def agent_names(self) -> tuple[str, ...]:
        return tuple(spec.name for spec in self.agents)

    def specific_signs(self, agent: str) -> tuple[Sign, ...]:
        for name, signs in self.specific:
            if name == agent:
                return signs
        return ()

    def start_situation(self) -> frozenset[Event]:
        """What every agent believes at the start: each member at its start place, plus the facts.

        An agent of a world without workspace starts nowhere (an empty start place): its facts say
        where things are.

        Examples
        --------
        >>> world = World((), agents=(AgentSpec("A1", "place X4", (5.0, 8.0)),), facts=(frozenset({"o1", "ot1"}),))
        >>> sorted(sorted(event) for event in world.start_situation())
        [['A1', 'place X4'], ['o1', 'ot1']]
        """
        events: set[Event] = {frozenset((spec.name, spec.start)) for spec in self.agents if spec.start}
        events.update(self.facts)
        return frozenset(events)

    def own_goal(self, agent: str) -> frozenset[Event]:
        """The goal events ``agent`` answers for: the agents' own goals partition the goal.

        An event belongs to the first member it names, in declaration order; an event naming no
        member (``"obstacle 1", empty``) to the first agent. So every goal event is planned by
        exactly one member, also one naming two of them.

        Examples
        --------
        >>> agents = tuple(AgentSpec(name, "p", (0.0, 0.0)) for name in ("A1", "A2"))
        >>> world = World((), agents=agents, goal=(frozenset({"A2", "X1"}), frozenset({"o1", "empty"})))
        >>> [sorted(sorted(event) for event in world.own_goal(name)) for name in ("A1", "A2")]
        [[['empty', 'o1']], [['A2', 'X1']]]
        """
        names = self.agent_names
        first = names[0] if names else None
        mine = set()
        for fact in self.goal:
            members = [name for name in names if name in fact]
            if (members[0] if members else first) == agent:
                mine.add(fact)
        return frozenset(mine)

    def knowledge_base(self, agent: str) -> KnowledgeBase:
        """The knowledge base of one agent: common signs overridden by its specific ones."""
        self.agent(agent)  # raises KeyError for an unknown agent
        merged = dict(self.by_name)
        merged.update(_index(self.specific_signs(agent)))
        members = tuple(spec for spec in self.agents if spec.name != agent)
        return KnowledgeBase(agent=agent, signs=tuple(merged.values()), members=members)


__all__ = [
    "ActionCall",
    "AgentSpec",
    "Capability",
    "CausalMatrix",
    "Circle",
    "Column",
    "Constraint",
    "Equality",
    "Feature",
    "GEOMETRY_TYPES",
    "Geometry",
    "KnowledgeBase",
    "Literal",
    "Meaning",
    "Operator",
    "Parameter",
    "Pattern",
    "Point",
    "Polygon",
    "Sign",
    "SignLink",
    "Significance",
    "Value",
    "Variable",
    "World",
    "WorkspaceObstacle",
    "WorkspaceSpec",
    "maker",
]
