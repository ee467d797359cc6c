"""What the checks of ``.sign`` modules share: declarations, name resolution, reporting.

:class:`CheckerBase` holds where every sign is declared (common or specific to an agent), resolves
names with a "did you mean" hint, walks the image hierarchy of the declarations (types are
checked before any kb sign exists) and records diagnostics. :class:`signlang.check.Analyzer` is
built on it, with the checks of :mod:`signlang.geometry_checks` and :mod:`signlang.traps`.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Iterator, Sequence
from typing import Any, NamedTuple, TypeVar

import kb
from kb.build import I_SIGN
from signlang import ast
from signlang.diagnostics import Diagnostic

ROLE_DEFAULTS: dict[str, str] = {
    "obstacle_sign": "obstacle",
    "type_sign": "obstacle_type",
    "place_sign": "place",
    "agent_sign": "agent",
}
RESERVED = I_SIGN


class _Anything(frozenset[str]):
    """The variables of an action whose significance is unknown: every name passes (the missing
    significance is reported once, not each variable)."""

    def __contains__(self, item: object) -> bool:
        return True


ANY_VARIABLE = _Anything()


class _Decl(NamedTuple):
    """Where a sign is declared (its name's position), for the "defined twice" diagnostic and
    the warnings about the sign; a position itself, as a node is. The checker keeps it packed
    into one int per sign (see :meth:`CheckerBase.where`): a large world declares many."""

    filename: str
    line: int
    column: int


# A packed declaration: (file index * _LINES + line) * _COLUMNS + column, below 2**60 (a two-digit
# int, 16 bytes less than a three-digit one) in the first file; a column past _COLUMNS (a line
# of a million characters) is packed with _LINES for both, negated.
_LINES = 1 << 40
_COLUMNS = 1 << 20

_T = TypeVar("_T")
# Positional constructors of the geometry a large world has many of (kb.model.maker).
_POINT, _CIRCLE, _POLYGON = kb.model.maker(kb.Point), kb.model.maker(kb.Circle), kb.model.maker(kb.Polygon)


class CheckerBase:
    """The state of one check of some modules; diagnostics accumulate in :attr:`diagnostics`.

    ``references`` holds the diagnostics about unknown names: the loader drops them when a file
    had syntax errors, since the missing definition may be in the broken part.
    """

    def __init__(self, modules: Sequence[ast.Module]) -> None:
        self.modules = modules
        self.diagnostics: list[Diagnostic] = []
        self.references: list[Diagnostic] = []
        self.warnings: list[Diagnostic] = []  # reported only when the world loads
        # Declared names: common ones, each agent's own; where each is declared, packed (see where).
        self.common: dict[str, int] = {}
        self.specific: dict[str, dict[str, int]] = {}
        self._files: dict[str, int] = {}
        self.agents: list[tuple[str, ast.AgentDecl]] = []
        self.workspace: tuple[str, ast.Workspace] | None = None
        self.roles = dict(ROLE_DEFAULTS)
        self._reaching_cache: dict[str, set[str]] = {}
        self._polygons: list[tuple[str, ast.PolygonG]] = []
        self._any_specific: dict[str, int] = {}  # a name -> its first agent-specific sign
        self._box: tuple[float, float, float, float] | None = None
        self._resolution = math.nan  # the workspace's, once checked: grid-size dependent checks
        self._goal_names: list[tuple[str, ast.Name]] = []
        self._linked_from: dict[str, str | list[str]] | None = None  # a name -> the names linking to it
        # The common signs in statement order (an agent's is made once every name is declared:
        # None until then); the names whose entry is not their first sign declaration, with
        # that one's sign (None: no sign declaration); see sign_decl. And the agents' own sign
        # declarations (their blocks are kept until they are checked).
        self._built: dict[str, kb.Sign | None] = {}
        self._shadowed: dict[str, kb.Sign | None] = {}
        self._specific_nodes: dict[tuple[str, str], ast.SignDecl] = {}
        # While statements stream in (see Analyzer.add), a name not declared yet may be declared
        # later: it is resolved once all are in.
        self._streaming = True
        self._unresolved: list[tuple[str, ast.Name, str | None, str]] = []
        # One kb object per distinct link, variable and parameter: they are immutable values, so
        # the world can share them (fewer objects to make, keep and free).
        self._sign_links: dict[str, kb.SignLink] = {}
        self._variables: dict[str, kb.Variable] = {}
        self._parameters: dict[tuple[str, str | None], kb.Parameter] = {}
        self._floats: dict[int, float] = {}
        self._isas: dict[tuple[str, ...], tuple[str, ...]] = {}
        # Tuples of shared values (see shared) by the identities of their items.
        self._shared: dict[tuple[int, ...], tuple[Any, ...]] = {}

    def coordinate(self, value: float) -> float:
        """``float(value)``, with one float per integer value: most coordinates are integers that
        recur, and the world keeps them all."""
        if value.__class__ is int:
            found = self._floats.get(value)
            if found is None:
                found = self._floats[value] = _float(value)
            return found
        return _float(value)

    def shared(self, values: tuple[_T, ...]) -> tuple[_T, ...]:
        """One tuple per distinct sequence of values that are themselves one object per value
        (variables, parameters, tuples this returned): for them, being the same object is being
        equal, so their identities are the key. The world keeps what the checker returns.

        Examples
        --------
        >>> checker = CheckerBase([])
        >>> a, p = kb.Variable("a"), kb.Variable("p")
        >>> checker.shared((a, p)) is checker.shared((a, p)), checker.shared((a, p)) is checker.shared((p, a))
        (True, False)
        """
        key = tuple(map(id, values))
        found = self._shared.get(key)
        if found is None:
            found = self._shared[key] = values  # keeps the values, so no identity is reused
        return found

    def polygon(self, node: ast.PolygonG) -> kb.Polygon:
        coordinate = self.coordinate
        return _POLYGON(tuple((coordinate(x), coordinate(y)) for x, y in node.vertices))

    def feature(self, feature: ast.Feature) -> kb.Feature:
        """The kb feature of a geometry or literal feature (names and variables: see check_columns)."""
        if isinstance(feature, ast.PointG):
            return _POINT(self.coordinate(feature.x), self.coordinate(feature.y))
        if isinstance(feature, ast.Name):
            return kb.SignLink(feature.value)
        if isinstance(feature, ast.Var):
            return kb.Variable(feature.name)
        if isinstance(feature, (ast.Num, ast.Text)):
            return kb.Literal(feature.value)
        if isinstance(feature, ast.CircleG):
            coordinate = self.coordinate
            return _CIRCLE(coordinate(feature.x), coordinate(feature.y), coordinate(feature.radius))
        return self.polygon(feature)

    def isa(self, names: tuple[ast.Name, ...]) -> tuple[str, ...]:
        """The names of ``: a, b`` links, one tuple per distinct list (the world keeps them all)."""
        isa = tuple([n.value for n in names])
        return self._isas.setdefault(isa, isa)

    def error(self, filename: str, node: ast.Node, message: str, *, reference: bool = False) -> None:
        diagnostic = Diagnostic(filename, node.line, node.column, message)
        (self.references if reference else self.diagnostics).append(diagnostic)

    def warn(self, filename: str, node: ast.Node | _Decl | None, message: str) -> None:
        line, column = (node.line, node.column) if node is not None else (0, 0)
        self.warnings.append(Diagnostic(filename, line, column, message, "warning"))

    def where(self, filename: str, node: ast.Node) -> int:
        """The position of ``node`` in ``filename``, packed into one int (see :meth:`declared`)."""
        index = self._files.setdefault(filename, len(self._files))
        if node.column < _COLUMNS:
            return (index * _LINES + node.line) * _COLUMNS + node.column
        return -((index * _LINES + node.line) * _LINES + node.column)

    def declared(self, where: int) -> _Decl:
        """The position that :meth:`where` packed."""
        rest, column = divmod(where, _COLUMNS) if where >= 0 else divmod(-where, _LINES)
        index, line = divmod(rest, _LINES)
        return _Decl(next(name for name, i in self._files.items() if i == index), line, column)

    def _where(self, where: int) -> str:
        decl = self.declared(where)
        return f"{decl.filename}:{decl.line}:{decl.column}"

    def known(self, name: str, agent: str | None) -> bool:
        return (
            name in self.common
            or (agent is not None and name in self.specific.get(agent, {}))
            or (agent is not None and name == RESERVED)
        )

    def resolve(self, filename: str, name: ast.Name, agent: str | None, context: str = "") -> bool:
        if self.known(name.value, agent):
            return True
        if self._streaming:
            self._unresolved.append((filename, name, agent, context))
            return False  # not used while streaming: only the checks of whole statements run
        message = f"{context}undefined sign {_q(name.value)}"
        if name.value == RESERVED:
            message += " (I exists only inside an agent's block; name the agent instead)"
        else:
            pool = list(self.common) + list(self.specific.get(agent, {}) if agent else [])
            close = difflib.get_close_matches(name.value, pool, n=1) if len(pool) < 5000 else []
            if close:
                message += f" (did you mean {_q(close[0])}?)"
        self.error(filename, name, message, reference=True)
        return False

    def default_agent_isa(self) -> tuple[str, ...]:
        """The image link of an agent declared without ``:``: the agent_sign, if it exists."""
        role = self.roles["agent_sign"]
        return (role,) if role in self.common else ()

    def sign_decl(self, name: str) -> kb.Sign | None:
        """The checked sign of the first common sign declaration of ``name``, if any."""
        if name in self._shadowed:
            return self._shadowed[name]
        return self._built.get(name)

    def sign_decls(self) -> Iterator[tuple[str, kb.Sign]]:
        """Every name with a common sign declaration and its first one's sign, as checked."""
        shadowed = self._shadowed
        for name, sign in self._built.items():
            if name in shadowed:
                sign = shadowed[name]
            if sign is not None:
                yield name, sign

    def significance_params(self, name: str, agent: str | None) -> tuple[str, ...] | None:
        """The variables of the first significance of the sign ``name`` (the agent's own sign of
        that name first), or None when it has none."""
        node = self._specific_nodes.get((agent, name)) if agent else None
        if node is not None:
            found = next((i for i in node.items if isinstance(i, ast.SignificanceDecl)), None)
            return tuple(p.name for p in found.params) if found is not None else None
        sign = self.sign_decl(name)
        if sign is None or not sign.significance:
            return None
        return tuple(p.name for p in sign.significance[0].parameters)

    def image_links(self, name: str) -> tuple[str, ...]:
        sign = self.sign_decl(name)
        if sign is None:
            for _, decl in self.agents:
                if decl.name.value == name:
                    return tuple(n.value for n in decl.isa) or self.default_agent_isa()
            return ()
        return _sign_links(sign)

    def _linking(self) -> Iterator[tuple[str, tuple[str, ...]]]:
        """Every name that has image links, with them: common signs, then agents."""
        for name, sign in self.sign_decls():
            yield name, _sign_links(sign)
        for _, decl in self.agents:
            name = decl.name.value
            if self.sign_decl(name) is None:
                yield name, self.image_links(name)

    def _links_against(self) -> dict[str, str | list[str]]:
        """The image links against their direction: a name -> the name linking to it, or the
        list of several (most names are linked to once, a place from its obstacle, and a list
        for each would be most of the table); made once the world's signs are all checked."""
        table = self._linked_from
        if table is None:
            table = self._linked_from = {}
            for name, links in self._linking():
                for link in links:
                    before = table.get(link)
                    if before is None:
                        table[link] = name
                    elif isinstance(before, str):
                        table[link] = [before, name]
                    else:
                        before.append(name)
        return table

    def linking_to(self, targets: Iterable[str]) -> set[str]:
        """The names whose image links name one of ``targets`` directly (one step), from the
        table :meth:`reaching` walks."""
        table = self._links_against()
        found: set[str] = set()
        for target in targets:
            linking = table.get(target)
            if linking is None:
                continue
            if isinstance(linking, str):
                found.add(linking)
            else:
                found.update(linking)
        return found

    def reaching(self, target: str) -> set[str]:
        """Every name whose image links reach ``target``, in one step or more (cycles allowed),
        found in one walk against the links; asked once the world's signs are all checked, and
        kept per target (the set is shared: not to be changed)."""
        cached = self._reaching_cache.get(target)
        if cached is not None:
            return cached
        table = self._links_against()
        found: set[str] = set()
        stack = [target]
        while stack:
            linking = table.get(stack.pop(), ())
            for name in (linking,) if isinstance(linking, str) else linking:
                if name not in found:
                    found.add(name)
                    stack.append(name)
        self._reaching_cache[target] = found
        return found


def _q(name: str) -> str:
    """A sign name in a message: always in double quotes, so that it stands out from the text."""
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _finite(value: float) -> bool:
    """A number usable as a float coordinate (``1e400`` is infinite, ``10**400`` too large)."""
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


def _sign_links(sign: kb.Sign) -> tuple[str, ...]:
    """The image links of a checked sign declaration: its ``: isa`` names, then the names in its
    images. An ordered event in an image (reported by check_columns) links nothing, unlike in
    :meth:`kb.Sign.image_links`: the declaration is what the author wrote, errors aside.

    Asked of every sign of a large world (see :meth:`CheckerBase.reaching`): most images name
    no sign (a place's point), and the ``isa`` tuple is then the answer itself."""
    links = sign.isa
    for matrix in sign.image:
        for column in matrix.conditions:
            if isinstance(column, tuple):
                named = [feature.name for feature in column if isinstance(feature, kb.SignLink)]
                if named:
                    links += tuple(named)
    return links


def _float(value: float) -> float:
    """``float(value)``; an integer too large for a float (already diagnosed) becomes infinite."""
    try:
        return float(value)
    except OverflowError:
        return math.inf
