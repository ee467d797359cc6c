"""Recognition: bottom-up activation spreading in the image hierarchy (paper, section 4).

Input are low-level features: points (an agent's pose, the centres of an obstacle's cells),
polygons and circles, literals, and links to signs already known to be there (an obstacle's type).

* A sign is **directly activated** through a column of one of its image matrices that holds a
  matching low-level feature: geometry that contains the point (within ``tolerance``; for a point
  image, the point within ``tolerance`` of it), geometry that intersects an input polygon or
  circle, an equal literal. An input sign link activates that sign itself fully.
* A **column is activated** when any of its features is: a matching low-level feature, or a link
  to a sign that is actualised.
* A sign's **activation** is the best, over its image matrices, fraction of activated columns.
* Activation **spreads upward** (to the signs whose image columns link to an actualised sign)
  until nothing changes; signs whose activation reaches the threshold are **actualised**.

Every activation is recorded as ``source -> target (value)``, so the trace can show how
``cells (16.5,5.5)–(16.5,10.5)`` led to ``"place X6"`` and on to ``"obstacle 1"``.

Actualised signs are ranked best first: higher activation, then higher in the hierarchy (more
levels of evidence below it), then more supporting input features, then closer, then by name.

Examples
--------
>>> from kb import CausalMatrix, KnowledgeBase, Point, Polygon, Sign, SignLink
>>> square = Polygon(((0, 0), (2, 0), (2, 2), (0, 2)))
>>> kb = KnowledgeBase("A1", (
...     Sign("ot1"),
...     Sign("X6", image=(CausalMatrix(((square,),)),)),
...     Sign("obstacle 1", image=(CausalMatrix(((SignLink("X6"),), (SignLink("ot1"),))),)),
... ), ())
>>> recognize(kb, [Point(1, 1), SignLink("ot1")]).best()
'obstacle 1'
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from engine.ground import TypeQueries, type_queries
from engine.trace import Trace
from kb import (
    Circle,
    KnowledgeBase,
    Literal,
    Point,
    Polygon,
    SignLink,
    World,
)
from kb.situations import quote_name

InputFeature = Point | SignLink | Literal | Polygon | Circle
ColumnRef = tuple[str, int, int]  # (sign, image matrix index, column index)


@dataclass(frozen=True)
class Activation:
    """``source`` (an input feature summary or a sign) activated ``target`` to ``value``."""

    source: str
    target: str
    value: float


@dataclass(frozen=True)
class Recognition:
    """The outcome of one recognition: actualised signs (best first) and every activation.

    ``levels`` is the hierarchy level of each actualised sign (0: activated by input features);
    ``types`` the image ancestors of each actualised sign, so :meth:`best` can filter by type.
    """

    actualised: tuple[tuple[str, float], ...]
    activations: tuple[Activation, ...]
    features: tuple[str, ...] = ()
    levels: tuple[tuple[str, int], ...] = ()
    types: tuple[tuple[str, frozenset[str]], ...] = ()

    def value(self, name: str) -> float:
        """The activation of ``name`` at the end (0.0 when it was never activated)."""
        best = 0.0
        for activation in self.activations:
            if activation.target == name:
                best = max(best, activation.value)
        return best

    def best(self, of_type: str | None = None, graph: TypeQueries | None = None) -> str | None:
        """The best actualised sign, of type ``of_type`` if given (None when there is none).

        Types are checked with ``graph`` when given, else with the ancestors recorded here.

        Examples
        --------
        >>> Recognition((("X1", 1.0),), ()).best()
        'X1'
        """
        ancestors = dict(self.types)
        for name, _ in self.actualised:
            if of_type is None:
                return name
            if graph is not None:
                if graph.has_type(name, of_type):
                    return name
            elif name == of_type or of_type in ancestors.get(name, frozenset()):
                return name
        return None

    def names(self) -> tuple[str, ...]:
        """The actualised signs, best first."""
        return tuple(name for name, _ in self.actualised)


def _fmt(value: float) -> str:
    return f"{value:g}"


def describe_feature(feature: InputFeature) -> str:
    """A short text for an input feature (used in the trace).

    Examples
    --------
    >>> describe_feature(Point(1.5, 2.0))
    'point(1.5, 2)'
    >>> describe_feature(SignLink("place X1")), describe_feature(Literal("north"))
    ('sign "place X1"', 'literal "north"')
    """
    if isinstance(feature, Point):
        return f"point({_fmt(feature.x)}, {_fmt(feature.y)})"
    if isinstance(feature, Circle):
        return f"circle({_fmt(feature.x)}, {_fmt(feature.y)}, {_fmt(feature.radius)})"
    if isinstance(feature, Polygon):
        return "polygon(" + ", ".join(f"({_fmt(x)},{_fmt(y)})" for x, y in feature.vertices) + ")"
    if isinstance(feature, Literal):
        value = feature.value
        if isinstance(value, str):  # a string in double quotes, as .sign text and the trace write it
            return 'literal "' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
        return f"literal {_fmt(value)}"
    return f"sign {quote_name(feature.name)}"


def _points_text(xs: np.ndarray, ys: np.ndarray) -> str:
    if len(xs) == 1:
        return f"point({_fmt(float(xs[0]))}, {_fmt(float(ys[0]))})"
    return (
        f"{len(xs)} points ({_fmt(float(xs.min()))},{_fmt(float(ys.min()))})–"
        f"({_fmt(float(xs.max()))},{_fmt(float(ys.max()))})"
    )


class Recognizer:
    """The image hierarchy of a knowledge base or world, indexed for recognition.

    Build it once and call :meth:`recognize` many times (the coalition recognises every
    blocking obstacle and every pose with the same agent's recognizer).

    Examples
    --------
    >>> from kb import CausalMatrix, KnowledgeBase, Point, Sign
    >>> kb = KnowledgeBase("A1", (Sign("X4", image=(CausalMatrix(((Point(5, 8),),)),)),), ())
    >>> Recognizer(kb).recognize([Point(5.2, 8)], tolerance=0.5).best()
    'X4'
    """

    def __init__(self, source: KnowledgeBase | World, *, types: TypeQueries | None = None) -> None:
        self.types: TypeQueries = types if types is not None else type_queries(source)
        self.signs = {sign.name: sign for sign in source.signs}
        self._columns: dict[tuple[str, int], int] = {}
        self._mentioned_by: dict[str, list[ColumnRef]] = {}
        self._literals: dict[object, list[ColumnRef]] = {}
        polygons: list[shapely.Geometry] = []
        self._polygon_refs: list[ColumnRef] = []
        points: list[tuple[float, float, float]] = []  # x, y, radius (0 for a point)
        self._round_refs: list[ColumnRef] = []
        for name in sorted(self.signs):
            for m, matrix in enumerate(self.signs[name].image):
                self._columns[(name, m)] = len(matrix.columns)
                for c, column in enumerate(matrix.columns):
                    ref = (name, m, c)
                    for feature in column:
                        if isinstance(feature, SignLink):
                            self._mentioned_by.setdefault(feature.name, []).append(ref)
                        elif isinstance(feature, Literal):
                            self._literals.setdefault(feature.value, []).append(ref)
                        elif isinstance(feature, Polygon):
                            polygons.append(shapely.Polygon(feature.vertices))
                            self._polygon_refs.append(ref)
                        elif isinstance(feature, Point):
                            points.append((float(feature.x), float(feature.y), 0.0))
                            self._round_refs.append(ref)
                        elif isinstance(feature, Circle):
                            points.append((float(feature.x), float(feature.y), float(feature.radius)))
                            self._round_refs.append(ref)
        self._polygons = np.array(polygons, dtype=object)
        self._tree = shapely.STRtree(polygons) if polygons else None
        self._round = np.array(points, dtype=float).reshape(-1, 3)

    def mentioned_by(self, name: str) -> tuple[ColumnRef, ...]:
        """Image columns that link to ``name``: where its activation spreads to."""
        return tuple(self._mentioned_by.get(name, ()))

    # -- direct activation by low-level features ---------------------------------------------

    def _hit_points(
        self, xs: np.ndarray, ys: np.ndarray, tolerance: float
    ) -> dict[ColumnRef, tuple[np.ndarray, float]]:
        """Image columns whose geometry holds some of the points: ref -> (mask, distance)."""
        hits: dict[ColumnRef, tuple[np.ndarray, float]] = {}
        if len(xs) == 0:
            return hits
        if self._tree is not None:
            # one point per cell (an array: shapely's stubs type a single point too)
            geometries: np.ndarray = np.asarray(shapely.points(xs, ys))
            if tolerance > 0:
                pairs = self._tree.query(geometries, predicate="dwithin", distance=tolerance)
            else:
                pairs = self._tree.query(geometries, predicate="intersects")
            for tree_index in np.unique(pairs[1]):
                mask = np.zeros(len(xs), dtype=bool)
                mask[pairs[0][pairs[1] == tree_index]] = True
                polygon = self._polygons[tree_index]
                distance = float(shapely.distance(polygon, geometries[mask]).min())
                hits[self._polygon_refs[int(tree_index)]] = (mask, distance)
        for index, (cx, cy, radius) in enumerate(self._round):
            distances = np.hypot(xs - cx, ys - cy) - radius
            mask = distances <= tolerance + 1e-9
            if mask.any():
                hits[self._round_refs[index]] = (mask, max(0.0, float(distances[mask].min())))
        return hits

    def _hit_area(self, area: shapely.Geometry, tolerance: float) -> list[tuple[ColumnRef, float]]:
        """Image columns whose geometry meets an input polygon or circle."""
        found = []
        if self._tree is not None:
            indices = (
                self._tree.query(area, predicate="dwithin", distance=tolerance)
                if tolerance > 0
                else self._tree.query(area, predicate="intersects")
            )
            for tree_index in sorted(int(i) for i in indices):
                distance = float(shapely.distance(self._polygons[tree_index], area))
                found.append((self._polygon_refs[tree_index], distance))
        for index, (cx, cy, radius) in enumerate(self._round):
            distance = float(shapely.distance(area, shapely.Point(cx, cy))) - radius
            if distance <= tolerance + 1e-9:
                found.append((self._round_refs[index], max(0.0, distance)))
        return found

    # -- spreading ------------------------------------------------------------------------

    def recognize(
        self,
        features: Iterable[InputFeature],
        *,
        threshold: float = 1.0,
        tolerance: float = 0.0,
    ) -> Recognition:
        """Spread activation from ``features`` up the image hierarchy (see the module text).

        Parameters
        ----------
        features
            Points, polygons, circles, literals and sign links.
        threshold
            Activation in (0, 1] at which a sign is actualised.
        tolerance
            How far (world units) a point may be from a geometry and still match it.

        Raises
        ------
        ValueError
            When the threshold is not in (0, 1] or the tolerance is negative.
        """
        if not 0.0 < threshold <= 1.0:
            raise ValueError(f"recognition threshold {threshold!r} is not in (0, 1]")
        if tolerance < 0 or not math.isfinite(tolerance):
            raise ValueError(f"recognition tolerance {tolerance!r} is not a distance")
        features = list(features)
        xs = np.array([float(f.x) for f in features if isinstance(f, Point)], dtype=float)
        ys = np.array([float(f.y) for f in features if isinstance(f, Point)], dtype=float)
        described = []
        if len(xs):
            described.append(_points_text(xs, ys))
        described.extend(describe_feature(f) for f in features if not isinstance(f, Point))

        # column -> (support, level, source text) of its best activating feature
        active: dict[ColumnRef, tuple[int, int, str]] = {}
        closeness: dict[str, float] = {}
        direct: dict[str, float] = {}  # signs activated fully by an input sign link
        for ref, (mask, distance) in sorted(self._hit_points(xs, ys, tolerance).items()):
            active[ref] = (int(mask.sum()), 0, _points_text(xs[mask], ys[mask]))
            closeness[ref[0]] = min(closeness.get(ref[0], math.inf), distance)
        for feature in features:
            text = describe_feature(feature)
            if isinstance(feature, (Polygon, Circle)):
                area = (
                    shapely.Polygon(feature.vertices)
                    if isinstance(feature, Polygon)
                    else shapely.Point(feature.x, feature.y).buffer(feature.radius)
                )
                for ref, distance in self._hit_area(area, tolerance):
                    _keep_best(active, ref, (1, 0, text))
                    closeness[ref[0]] = min(closeness.get(ref[0], math.inf), distance)
            elif isinstance(feature, Literal):
                for ref in self._literals.get(feature.value, ()):
                    _keep_best(active, ref, (1, 0, text))
            elif isinstance(feature, SignLink):
                direct[feature.name] = 1.0

        values: dict[str, float] = {}
        levels: dict[str, int] = {}
        support: dict[str, int] = {}
        activations: list[Activation] = []
        actualised: set[str] = set()
        queue: deque[str] = deque()

        def update(name: str) -> None:
            """Recompute ``name`` from its active columns; queue it when it becomes actualised."""
            if name in direct:
                value, level, count = 1.0, 0, 1
            else:
                value, level, count = 0.0, 0, 0
                for m, _ in enumerate(self.signs[name].image) if name in self.signs else ():
                    total = self._columns[(name, m)]
                    refs = [(name, m, c) for c in range(total) if (name, m, c) in active]
                    if not refs or total == 0:
                        continue
                    fraction = len(refs) / total
                    score = (
                        fraction,
                        max(active[r][1] for r in refs),
                        sum(active[r][0] for r in refs),
                    )
                    if score > (value, level, count):
                        value, level, count = score
            values[name], levels[name], support[name] = value, level, count
            if value >= threshold - 1e-12 and name not in actualised:
                actualised.add(name)
                queue.append(name)

        for name in sorted(direct):
            activations.append(Activation("input", name, 1.0))
            update(name)
        touched = sorted({ref[0] for ref in active})
        for name in touched:
            update(name)
            sources = sorted({active[ref][2] for ref in active if ref[0] == name})
            for source in sources:
                activations.append(Activation(source, name, values[name]))
        while queue:
            child = queue.popleft()
            parents: list[str] = []
            for ref in self._mentioned_by.get(child, ()):
                candidate = (support[child], levels[child] + 1, child)
                if _keep_best(active, ref, candidate) and ref[0] not in parents:
                    parents.append(ref[0])
            for parent in parents:
                update(parent)
                activations.append(Activation(child, parent, values[parent]))

        def rank(name: str) -> tuple[float, float, float, float, str]:
            return (-values[name], -levels[name], -support[name], closeness.get(name, 0.0), name)

        ordered = sorted(actualised, key=rank)
        return Recognition(
            actualised=tuple((name, values[name]) for name in ordered),
            activations=tuple(activations),
            features=tuple(described),
            levels=tuple((name, levels[name]) for name in ordered),
            types=tuple((name, _ancestors(self.types, name)) for name in ordered),
        )


def _ancestors(types: TypeQueries, name: str) -> frozenset[str]:
    getter = getattr(types, "image_ancestors", None)
    return frozenset(getter(name)) if getter is not None else frozenset()


def _keep_best(active: dict[ColumnRef, tuple[int, int, str]], ref: ColumnRef, candidate: tuple[int, int, str]) -> bool:
    """Store ``candidate`` for a column unless a better activation is there; True if it changed."""
    current = active.get(ref)
    if current is None or (candidate[1], candidate[0]) > (current[1], current[0]):
        active[ref] = candidate
        return True
    return False


def recognize(
    kb_or_world: KnowledgeBase | World,
    features: Iterable[InputFeature],
    *,
    threshold: float = 1.0,
    tolerance: float = 0.0,
) -> Recognition:
    """Recognise ``features`` in the image hierarchy of a knowledge base or world.

    Examples
    --------
    >>> from kb import KnowledgeBase, Literal, Sign, CausalMatrix
    >>> kb = KnowledgeBase("A1", (Sign("ot1", image=(CausalMatrix(((Literal("ot1"),),)),)),), ())
    >>> recognize(kb, [Literal("ot1")]).actualised
    (('ot1', 1.0),)
    """
    return Recognizer(kb_or_world).recognize(features, threshold=threshold, tolerance=tolerance)


def obstacle_features(
    cells_world_points: Sequence[tuple[float, float]], obstacle_type: str | None
) -> list[InputFeature]:
    """The input of obstacle recognition: cell centres as points, the type as a sign link."""
    features: list[InputFeature] = [Point(float(x), float(y)) for x, y in cells_world_points]
    if obstacle_type is not None:
        features.append(SignLink(obstacle_type))
    return features


def recognize_obstacle(
    kb: KnowledgeBase | World | Recognizer,
    cells_world_points: Sequence[tuple[float, float]],
    obstacle_type: str | None,
    *,
    threshold: float = 1.0,
    tolerance: float = 0.0,
) -> Recognition:
    """Recognise a blocking obstacle from its cells (world coordinates of their centres) and type.

    The obstacle sign (e.g. ``"obstacle 1"``: image ``"place X6" | ot1``) is then the best
    actualised sign: both of its columns are activated, one level above the place and the type.

    Examples
    --------
    >>> # see tests/engine/test_recognition.py: the case study's two ot1 obstacles
    """
    recognizer = kb if isinstance(kb, Recognizer) else Recognizer(kb)
    return recognizer.recognize(
        obstacle_features(cells_world_points, obstacle_type),
        threshold=threshold,
        tolerance=tolerance,
    )


def recognize_place(
    kb: KnowledgeBase | World | Recognizer,
    point: tuple[float, float] | Point,
    *,
    tolerance: float = 1.0,
    threshold: float = 1.0,
) -> Recognition:
    """Where am I: the place signs whose geometry holds ``point`` (point places within ``tolerance``).

    ``tolerance`` should be the agent's radius or one cell, whichever is larger.

    Examples
    --------
    >>> from kb import CausalMatrix, Circle, KnowledgeBase, Sign
    >>> kb = KnowledgeBase("A1", (Sign("X1", image=(CausalMatrix(((Circle(52, 20, 3),),)),)),), ())
    >>> recognize_place(kb, (51.0, 21.0)).best()
    'X1'
    """
    recognizer = kb if isinstance(kb, Recognizer) else Recognizer(kb)
    feature = point if isinstance(point, Point) else Point(float(point[0]), float(point[1]))
    return recognizer.recognize([feature], threshold=threshold, tolerance=tolerance)


def record_recognition(
    trace: Trace,
    recognition: Recognition,
    *,
    parent: int | None = None,
    agent: str | None = None,
    summary: str | None = None,
) -> int:
    """Add a ``recognition`` record with one ``activation`` child per activation; its id."""
    best = recognition.best()
    text = summary or (
        f"recognised {quote_name(best)} from {', '.join(recognition.features)}"
        if best is not None
        else f"nothing recognised from {', '.join(recognition.features)}"
    )
    record = trace.add(
        "recognition",
        text,
        parent=parent,
        agent=agent,
        features=list(recognition.features),
        actualised=[{"sign": name, "value": value} for name, value in recognition.actualised],
    )
    signs = set(recognition.names())  # a source is one of them, "input" or a feature's summary
    for activation in recognition.activations:
        source = quote_name(activation.source) if activation.source in signs else activation.source
        trace.add(
            "activation",
            f"{source} → {quote_name(activation.target)} ({activation.value:.2f})",
            parent=record,
            agent=agent,
            source=activation.source,
            target=activation.target,
            value=activation.value,
        )
    return record


__all__ = [
    "Activation",
    "InputFeature",
    "Recognition",
    "Recognizer",
    "describe_feature",
    "obstacle_features",
    "record_recognition",
    "recognize",
    "recognize_obstacle",
    "recognize_place",
]
