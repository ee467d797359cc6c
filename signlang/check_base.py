"""What the checks of ``.sign`` modules share: declarations, name resolution, reporting.

:class:`CheckerBase` holds where every sign is declared (common or specific to an agent), resolves
names with a "did you mean" hint, walks the image hierarchy of the declarations (types are
checked before any kb sign exists) and records diagnostics. :class:`signlang.check.Analyzer` is
built on it, with the checks of :mod:`signlang.geometry_checks` and :mod:`signlang.traps`.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterator, Sequence
from typing import NamedTuple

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
    """Where a sign is declared, for the "defined twice" diagnostic."""

    name: str
    filename: str
    node: ast.Node
    agent: str | None  # owner of a specific sign, None for a common sign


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
        self.common: dict[str, _Decl] = {}
        self.specific: dict[str, dict[str, _Decl]] = {}
        self.agents: list[tuple[str, ast.AgentDecl]] = []
        self.workspace: tuple[str, ast.Workspace] | None = None
        self.roles = dict(ROLE_DEFAULTS)
        self._ancestors: dict[str, frozenset[str]] = {}
        self._polygons: list[tuple[str, ast.PolygonG]] = []
        self._any_specific: dict[str, _Decl] = {}  # a name -> its first agent-specific sign
        self._box: tuple[float, float, float, float] | None = None
        self._resolution = math.nan  # the workspace's, once checked: grid-size dependent checks
        self._goal_names: list[tuple[str, ast.Name]] = []
        self._linked_from: dict[str, list[str]] | None = None  # a name -> the names linking to it
        self._sign_nodes: dict[tuple[str | None, str], tuple[str, ast.SignDecl]] = {}
        # One kb object per distinct link, variable and parameter: they are immutable values, so
        # the world can share them (fewer objects to make, keep and free).
        self._sign_links: dict[str, kb.SignLink] = {}
        self._variables: dict[str, kb.Variable] = {}
        self._parameters: dict[tuple[str, str | None], kb.Parameter] = {}

    def error(self, filename: str, node: ast.Node, message: str, *, reference: bool = False) -> None:
        diagnostic = Diagnostic(filename, node.line, node.column, message)
        (self.references if reference else self.diagnostics).append(diagnostic)

    def warn(self, filename: str, node: ast.Node | None, message: str) -> None:
        line, column = (node.line, node.column) if node is not None else (0, 0)
        self.warnings.append(Diagnostic(filename, line, column, message, "warning"))

    def _where(self, decl: _Decl) -> str:
        return f"{decl.filename}:{decl.node.line}:{decl.node.column}"

    def _statements(self) -> Iterator[tuple[str, ast.Statement]]:
        for module in self.modules:
            for statement in module.statements:
                yield module.filename, statement

    def known(self, name: str, agent: str | None) -> bool:
        return (
            name in self.common
            or (agent is not None and name in self.specific.get(agent, {}))
            or (agent is not None and name == RESERVED)
        )

    def resolve(self, filename: str, name: ast.Name, agent: str | None, context: str = "") -> bool:
        if self.known(name.value, agent):
            return True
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

    def sign_node(self, name: str, agent: str | None) -> ast.SignDecl | None:
        found = self._sign_nodes.get((agent, name)) if agent else None
        found = found or self._sign_nodes.get((None, name))
        return found[1] if found else None

    def image_links(self, name: str, agent: str | None = None) -> tuple[str, ...]:
        node = self.sign_node(name, agent)
        if node is None:
            for _, decl in self.agents:
                if decl.name.value == name:
                    return tuple(n.value for n in decl.isa) or self.default_agent_isa()
            return ()
        return _node_links(node)

    def ancestors(self, name: str) -> frozenset[str]:
        """Every sign reachable from ``name`` by image links (common signs; cycles allowed)."""
        cached = self._ancestors.get(name)
        if cached is not None:
            return cached
        seen: set[str] = set()
        stack = list(self.image_links(name))
        while stack:
            current = stack.pop()
            if current in seen:
                continue
            seen.add(current)
            done = self._ancestors.get(current)
            if done is not None:
                seen.update(done)
            else:
                stack.extend(self.image_links(current))
        result = frozenset(seen)
        self._ancestors[name] = result
        return result

    def reaching(self, target: str) -> set[str]:
        """Every name whose image links reach ``target``, in one step or more: the names ``n``
        with ``target in self.ancestors(n)``, found in one walk against the links."""
        if self._linked_from is None:
            linked_from: dict[str, list[str]] = {}
            # image_links(name) of every name that has links: common signs, then agents
            for (agent, name), (_, node) in self._sign_nodes.items():
                if agent is None:
                    for link in _node_links(node):
                        linked_from.setdefault(link, []).append(name)
            for _, decl in self.agents:
                name = decl.name.value
                if (None, name) not in self._sign_nodes:
                    for link in self.image_links(name):
                        linked_from.setdefault(link, []).append(name)
            self._linked_from = linked_from
        found: set[str] = set()
        stack = [target]
        while stack:
            for name in self._linked_from.get(stack.pop(), ()):
                if name not in found:
                    found.add(name)
                    stack.append(name)
        return found


def _q(name: str) -> str:
    """A sign name in a message: always in double quotes, so that it stands out from the text."""
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _fmt_number(value: float) -> str:
    if isinstance(value, int):
        return str(value)
    return str(int(value)) if value.is_integer() else repr(value)


def _finite(value: float) -> bool:
    """A number usable as a float coordinate (``1e400`` is infinite, ``10**400`` too large)."""
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


def _node_links(node: ast.SignDecl) -> tuple[str, ...]:
    """The image links of a sign declaration: its ``: isa`` names, then the names in its images."""
    links = [n.value for n in node.isa]
    for item in node.items:
        if isinstance(item, ast.Image):
            for column in item.columns:
                if isinstance(column, (ast.Ordered, ast.Negated, ast.Equality)):
                    continue  # not in an image (reported by check_columns): no link
                for feature in column:
                    if isinstance(feature, ast.Name):
                        links.append(feature.value)
    return tuple(links)


def _polygon(node: ast.PolygonG) -> kb.Polygon:
    return kb.Polygon(tuple((_float(x), _float(y)) for x, y in node.vertices))


def _float(value: float) -> float:
    """``float(value)``; an integer too large for a float (already diagnosed) becomes infinite."""
    try:
        return float(value)
    except OverflowError:
        return math.inf
