"""The rules that make a :class:`kb.World` out of what an author declares (``docs/signlang.md``).

The ``.sign`` loader (:mod:`signlang.check`) applies them after its checks; a world built by hand
(a test, a generator) applies the same functions and so gets the same world:

* every agent has a specific sign ``I`` whose image links to the agent (:func:`i_sign`);
* an agent's personal meanings live on its own copy of the action sign, so no agent sees
  another's meanings; the common action sign keeps only the significance (:func:`agent_signs`);
* an agent's capabilities are its ``can`` lines, or else one per meaning (:func:`capabilities`);
* a sign is a workspace obstacle iff its image hierarchy reaches the obstacle role sign and it has
  a polygon in its own image or in the image of a sign its image links to (its place); its type
  is the first image link whose hierarchy reaches the type role sign, none meaning a wall
  (:func:`workspace_obstacles`);
* an agent starts at its place's point, circle centre or polygon representative point
  (:func:`start_position`); ``at point(x, y)`` makes a place sign ``"A1 start"`` (:func:`start_place`);
* a goal (or fact) column naming several agents is one event per agent with the column's other
  signs (:func:`expand_goal_column`).

Examples
--------
>>> [sorted(e) for e in expand_goal_column(("A1", "A2", "place X1"), ("A1", "A2"))]
[['A1', 'place X1'], ['A2', 'place X1']]
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence

from kb.model import (
    Capability,
    CausalMatrix,
    Circle,
    Geometry,
    Meaning,
    Point,
    Polygon,
    Sign,
    WorkspaceObstacle,
)
from kb.situations import Event, event

I_SIGN = "I"


def i_sign(agent: str) -> Sign:
    """The agent's own ``I`` sign (specific to it): ``I`` is ``agent``.

    Examples
    --------
    >>> i_sign("A1")
    Sign(name='I', isa=('A1',), image=(), significance=(), meanings=())
    """
    return Sign(I_SIGN, (agent,))


def with_meanings(own: dict[str, Sign], common: Mapping[str, Sign], meanings: Iterable[Meaning]) -> None:
    """Put each meaning on the agent's own copy of its action sign (made from the agent's
    specific sign of that name, else the common one) in ``own``; a meaning of an action with no
    sign is left out (the checker reports it)."""
    for meaning in meanings:
        base = own.get(meaning.action) or common.get(meaning.action)
        if base is not None:
            own[meaning.action] = Sign(base.name, base.isa, base.image, base.significance, base.meanings + (meaning,))


def capabilities(declared: Sequence[Capability], meanings: Iterable[Meaning]) -> tuple[Capability, ...]:
    """What an agent can do: its ``can`` lines, or else one per meaning (action and ``where``).

    Examples
    --------
    >>> from kb.model import Operator
    >>> capabilities((), [Meaning("A1", "move", operator=Operator("path", "theta"))])
    (Capability(action='move', constraints=()),)
    """
    found = declared or [Capability(m.action, m.constraints) for m in meanings]
    return tuple(dict.fromkeys(found))


def agent_signs(
    agent: str,
    meanings: Sequence[Meaning],
    common: Mapping[str, Sign],
    specific: Sequence[Sign] = (),
) -> tuple[tuple[Sign, ...], tuple[Capability, ...]]:
    """An agent's specific signs (``I``, its own signs, its copies of the action signs carrying its
    meanings) and its capabilities when it has no ``can`` lines.

    Examples
    --------
    >>> from kb.model import Operator
    >>> move = Meaning("A1", "move", operator=Operator("path", "theta"))
    >>> signs, can = agent_signs("A1", (move,), {"move": Sign("move")})
    >>> [(s.name, len(s.meanings)) for s in signs], [c.action for c in can]
    ([('I', 0), ('move', 1)], ['move'])
    """
    own = {I_SIGN: i_sign(agent)}
    for sign in specific:
        own.setdefault(sign.name, sign)
    with_meanings(own, common, meanings)
    return tuple(own.values()), capabilities((), meanings)


def start_position(geometry: Geometry) -> tuple[float, float]:
    """Where an agent whose start is a place with ``geometry`` stands.

    Examples
    --------
    >>> start_position(Circle(52, 20, 3)), start_position(Polygon(((0, 0), (2, 0), (2, 2), (0, 2))))
    ((52.0, 20.0), (1.0, 1.0))
    """
    if isinstance(geometry, (Point, Circle)):
        return (float(geometry.x), float(geometry.y))
    import shapely  # only polygons need it (a point inside, computed by GEOS)

    point = shapely.Polygon(geometry.vertices).representative_point()
    return (float(point.x), float(point.y))


def start_place(agent: str, xy: tuple[float, float], isa: tuple[str, ...]) -> Sign:
    """The place sign ``at point(x, y)`` makes for ``agent``: ``"A1 start"``, its image the point.

    Examples
    --------
    >>> start_place("A1", (1.0, 2.0), ("place",)).name
    'A1 start'
    """
    return Sign(f"{agent} start", isa, (CausalMatrix(((Point(*xy),),)),))


def expand_goal_column(names: Sequence[str], agents: Iterable[str]) -> tuple[Event, ...]:
    """The events of one goal or fact column: one per agent it names (with the column's other
    signs) when it names several, else the column itself; nothing for an empty column."""
    members = set(agents)
    named = [n for n in names if n in members]
    others = [n for n in names if n not in members]
    if len(named) > 1:
        return tuple(event(a, *others) for a in named)
    return (event(*names),) if names else ()


def reaching(signs: Iterable[Sign], target: str) -> set[str]:
    """The names of the signs whose image links reach ``target``, in one step or more.

    Examples
    --------
    >>> sorted(reaching([Sign("ot1", ("obstacle_type",)), Sign("o1", ("obstacle",), ())], "obstacle_type"))
    ['ot1']
    """
    linked_from: dict[str, list[str]] = {}
    for sign in signs:
        for link in sign.image_links():
            linked_from.setdefault(link, []).append(sign.name)
    found: set[str] = set()
    stack = [target]
    while stack:
        for name in linked_from.get(stack.pop(), ()):
            if name not in found:
                found.add(name)
                stack.append(name)
    return found


def own_polygon(sign: Sign) -> Polygon | None:
    """The first polygon in the sign's own image."""
    for matrix in sign.image:
        for feature in matrix.features():
            if isinstance(feature, Polygon):
                return feature
    return None


def workspace_obstacles(
    common: Mapping[str, Sign],
    obstacle_sign: str,
    type_sign: str,
    reaches: Callable[[str], set[str]] | None = None,
) -> tuple[WorkspaceObstacle, ...]:
    """The workspace obstacles the obstacle signs among ``common`` make, in declaration order.

    ``reaches(target)`` gives the names whose image hierarchy reaches ``target``
    (:func:`reaching` over ``common`` by default; the loader passes the one it has computed).

    Examples
    --------
    >>> from kb.model import SignLink
    >>> door = Polygon(((16, 5), (17, 5), (17, 11), (16, 11)))
    >>> signs = [Sign("obstacle"), Sign("obstacle_type"), Sign("ot1", ("obstacle_type",)),
    ...          Sign("place X6", image=(CausalMatrix(((door,),)),)),
    ...          Sign("obstacle 1", ("obstacle",), (CausalMatrix(((SignLink("place X6"),), (SignLink("ot1"),))),))]
    >>> [(o.name, o.type, o.polygon == door) for o in workspace_obstacles({s.name: s for s in signs}, "obstacle", "obstacle_type")]
    [('obstacle 1', 'ot1', True)]
    """
    if reaches is None:

        def reaches(target: str) -> set[str]:
            return reaching(common.values(), target)

    obstacles, types = reaches(obstacle_sign), reaches(type_sign)
    found = []
    for name, sign in common.items():
        if name == obstacle_sign or name not in obstacles:
            continue
        polygon = own_polygon(sign)
        links = sign.image_links()
        if polygon is None:
            polygon = next(
                (p for link in links if link in common for p in [own_polygon(common[link])] if p),
                None,
            )
        if polygon is None:
            continue
        kind = next((link for link in links if link != type_sign and link in types), None)
        found.append(WorkspaceObstacle(polygon, kind, name))
    return tuple(found)


__all__ = [
    "I_SIGN",
    "agent_signs",
    "capabilities",
    "expand_goal_column",
    "i_sign",
    "own_polygon",
    "reaching",
    "start_place",
    "start_position",
    "with_meanings",
    "workspace_obstacles",
]
