"""Semantic checks of parsed ``.sign`` modules and the build of the :class:`kb.World`.

One :class:`Analyzer` pass resolves names across all modules, checks every rule of the language
(see ``docs/signlang.md``, section *Checks*) and, when nothing is wrong, builds the world with the
loader's derivations:

* every agent is a common sign (``agent A1 : agent {...}`` declares sign ``A1``; without ``:``
  it gets the ``agent_sign``, default ``agent``) and has a specific sign ``I`` with ``isa=(A1,)``;
* an agent's personal meanings live on its own copy of the action sign (a specific sign), so no
  agent sees another's meanings; the common action sign keeps only the significance;
* an agent's capabilities are its ``can`` lines, or else one per meaning (action + ``where``);
* a sign is a workspace obstacle iff its image hierarchy reaches the ``obstacle_sign`` (default
  ``obstacle``) and it has a polygon directly in its image or in the image of a sign its image
  links to (its place); its type is the first image link whose hierarchy reaches the
  ``type_sign`` (default ``obstacle_type``), no type meaning indestructible;
* an agent's position is its place's point, circle centre or polygon representative point;
  ``at point(x, y)`` creates a common place sign ``"A1 start"`` (isa the ``place_sign``);
* goal (and fact) columns naming several agents expand into one event per agent with the
  column's other signs.
"""

from __future__ import annotations

import difflib
import itertools
import math
from collections.abc import Iterable, Iterator, Sequence
from typing import NamedTuple

import numpy as np
import shapely

import kb
from kb.params import PARAMETER_NAMES, parameters_of
from kb.pathvocab import PATH_PLANNERS, PLANNER_ARGUMENTS
from signlang import ast
from signlang.diagnostics import Diagnostic

ROLE_DEFAULTS: dict[str, str] = {
    "obstacle_sign": "obstacle",
    "type_sign": "obstacle_type",
    "place_sign": "place",
    "agent_sign": "agent",
}
RESERVED = "I"
# The grid a workspace rasterises to holds several arrays of its cells (blocked, owners, labels,
# search state); past this many cells a plan needs gigabytes, so check refuses the world first.
MAX_GRID_CELLS = 4096 * 4096


class _Anything(frozenset):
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


def _q(name: str) -> str:
    """A sign name in a message: always in double quotes, so that it stands out from the text."""
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _fmt_number(value: float) -> str:
    if isinstance(value, int):
        return str(value)
    return str(int(value)) if value.is_integer() else repr(value)


class Analyzer:
    """Checks modules and builds a world; diagnostics accumulate in :attr:`diagnostics`.

    ``references`` holds the diagnostics about unknown names: the loader drops them when a file
    had syntax errors, since the missing definition may be in the broken part.

    Examples
    --------
    >>> from signlang.parser import parse
    >>> analyzer = Analyzer([parse("sign a : b", "w.sign")])
    >>> analyzer.run() is None, [d.message for d in analyzer.references]
    (True, ['undefined sign "b"'])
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
        # One kb object per distinct link, variable and parameter: they are immutable values, so
        # the world can share them (fewer objects to make, keep and free).
        self._sign_links: dict[str, kb.SignLink] = {}
        self._variables: dict[str, kb.Variable] = {}
        self._parameters: dict[tuple[str, str | None], kb.Parameter] = {}

    # ---- reporting
    def error(self, filename: str, node: ast.Node, message: str, *, reference: bool = False) -> None:
        diagnostic = Diagnostic(filename, node.line, node.column, message)
        (self.references if reference else self.diagnostics).append(diagnostic)

    def warn(self, filename: str, node: ast.Node | None, message: str) -> None:
        line, column = (node.line, node.column) if node is not None else (0, 0)
        self.warnings.append(Diagnostic(filename, line, column, message, "warning"))

    def _where(self, decl: _Decl) -> str:
        return f"{decl.filename}:{decl.node.line}:{decl.node.column}"

    # ---- pass 1: declarations
    def _statements(self) -> Iterator[tuple[str, ast.Statement]]:
        for module in self.modules:
            for statement in module.statements:
                yield module.filename, statement

    def _declare(self, filename: str, name: ast.Name, agent: str | None) -> None:
        if name.value == RESERVED:
            self.error(filename, name, "sign I is reserved: the loader gives every agent its own I sign")
            return
        previous = self.common.get(name.value)
        if previous is None and agent is not None:
            previous = self.specific.get(agent, {}).get(name.value)
        if previous is None and agent is None:
            previous = self._any_specific.get(name.value)
        if previous is not None:
            self.error(
                filename, name,
                f"sign {_q(name.value)} defined twice (first at {self._where(previous)})",
            )
            return
        decl = _Decl(name.value, filename, name, agent)
        if agent is None:
            self.common[name.value] = decl
        else:
            self.specific.setdefault(agent, {})[name.value] = decl
            self._any_specific.setdefault(name.value, decl)

    def declare(self) -> None:
        self._sign_nodes: dict[tuple[str | None, str], tuple[str, ast.SignDecl]] = {}
        for filename, statement in self._statements():
            if isinstance(statement, ast.SignDecl):
                self._declare(filename, statement.name, None)
                self._sign_nodes.setdefault((None, statement.name.value), (filename, statement))
            elif isinstance(statement, ast.AgentDecl):
                agent = statement.name.value
                self._declare(filename, statement.name, None)
                self.agents.append((filename, statement))
                self.specific.setdefault(agent, {})
                for item in statement.items:
                    if isinstance(item, ast.SignDecl):
                        self._declare(filename, item.name, agent)
                        self._sign_nodes.setdefault((agent, item.name.value), (filename, item))
            elif isinstance(statement, ast.Workspace):
                if self.workspace is not None:
                    first_file, first = self.workspace
                    self.error(
                        filename, statement,
                        f"workspace defined twice (first at {first_file}:{first.line}:{first.column})",
                    )
                else:
                    self.workspace = (filename, statement)
                    for item in statement.items:
                        if isinstance(item, ast.Role):
                            self.roles[item.role] = item.name.value

    # ---- name resolution
    def known(self, name: str, agent: str | None) -> bool:
        return name in self.common or (
            agent is not None and name in self.specific.get(agent, {})
        ) or (agent is not None and name == RESERVED)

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

    # ---- geometry
    def bounds(self) -> tuple[float, float, float, float] | None:
        if self.workspace is None:
            return None
        for item in self.workspace[1].items:
            if isinstance(item, ast.Bounds):
                (x0, y0), (x1, y1) = item.low, item.high
                if x0 < x1 and y0 < y1:
                    return (float(x0), float(y0), float(x1), float(y1))
        return None

    def _inside_bounds(self, xs: Iterable[float], ys: Iterable[float]) -> bool:
        # The bounds are a box, so a shape is inside iff its extreme coordinates are.
        box = self._box
        if box is None:
            return True
        xs, ys = list(xs), list(ys)
        return box[0] <= min(xs) and max(xs) <= box[2] and box[1] <= min(ys) and max(ys) <= box[3]

    def _bounds_text(self) -> str:
        x0, y0, x1, y1 = self._box or (0, 0, 0, 0)
        return f"({_fmt_number(x0)}, {_fmt_number(y0)})-({_fmt_number(x1)}, {_fmt_number(y1)})"

    def check_geometry(self, filename: str, feature: ast.Feature) -> None:
        if isinstance(feature, ast.PointG):  # the most common geometry: checked without detours
            x, y = feature.x, feature.y
            if not (_finite(x) and _finite(y)):
                self.error(filename, feature, "a coordinate is too large to be a finite number")
                return
            box = self._box
            if box is not None and not (box[0] <= x <= box[2] and box[1] <= y <= box[3]):
                self.error(filename, feature, f"geometry outside the workspace bounds {self._bounds_text()}")
            return
        if isinstance(feature, ast.PolygonG):
            numbers: Iterable[float] = (c for vertex in feature.vertices for c in vertex)
        elif isinstance(feature, ast.CircleG):
            numbers = (feature.x, feature.y, feature.radius)
        elif isinstance(feature, ast.PointG):
            numbers = (feature.x, feature.y)
        else:
            return
        if not all(_finite(n) for n in numbers):
            self.error(filename, feature, "a coordinate is too large to be a finite number")
            return
        if isinstance(feature, ast.PolygonG):
            if len(feature.vertices) < 3:
                self.error(
                    filename, feature,
                    f"a polygon needs at least 3 vertices, found {len(feature.vertices)}",
                )
                return
            # Validity is checked for all polygons at once (see check_polygons): GEOS is fast,
            # creating one shapely object at a time is not.
            self._polygons.append((filename, feature))
            inside = self._inside_bounds([v[0] for v in feature.vertices], [v[1] for v in feature.vertices])
        elif isinstance(feature, ast.CircleG):
            if feature.radius < 0:
                self.error(filename, feature, f"negative radius {_fmt_number(feature.radius)}")
                return
            r = feature.radius
            inside = self._inside_bounds((feature.x - r, feature.x + r), (feature.y - r, feature.y + r))
        elif isinstance(feature, ast.PointG):
            inside = self._inside_bounds((feature.x,), (feature.y,))
        else:
            return
        if not inside:
            self.error(filename, feature, f"geometry outside the workspace bounds {self._bounds_text()}")

    # ---- pass 2: checks and build
    def check_workspace(self) -> kb.WorkspaceSpec | None:
        if self.workspace is None:
            return None
        filename, node = self.workspace
        seen: dict[str, ast.Node] = {}
        resolution, radius, walls = 1.0, 0.0, []
        bounds_ok = False
        for item in node.items:
            key = item.role if isinstance(item, ast.Role) else type(item).__name__
            if not isinstance(item, ast.Wall):
                if key in seen:
                    first = seen[key]
                    self.error(filename, item, f"{_setting_word(item)} given twice (first at {filename}:{first.line}:{first.column})")
                    continue
                seen[key] = item
            if isinstance(item, ast.Bounds):
                (x0, y0), (x1, y1) = item.low, item.high
                if not (x0 < x1 and y0 < y1):
                    self.error(filename, item, "bounds: the first corner must be below and left of the second")
                else:
                    bounds_ok = True
            elif isinstance(item, ast.Resolution):
                if not (_finite(item.value) and item.value > 0):
                    self.error(filename, item, f"resolution must be positive, got {_fmt_number(item.value)}")
                resolution = float(item.value)
            elif isinstance(item, ast.AgentRadius):
                if not _finite(item.value):
                    self.error(filename, item, "agent_radius must be a finite number")
                elif item.value < 0:
                    self.error(filename, item, f"negative radius {_fmt_number(item.value)}")
                radius = float(item.value)
            elif isinstance(item, ast.Wall):
                self.check_geometry(filename, item.polygon)
                walls.append(kb.WorkspaceObstacle(_polygon(item.polygon)))
            elif isinstance(item, ast.Role):
                self.resolve(filename, item.name, None)
        if "Bounds" not in seen:
            self.error(filename, node, "workspace needs bounds: add `bounds (x0, y0) (x1, y1)`")
        if not bounds_ok:
            return None
        if _finite(resolution) and resolution > 0:
            self.check_grid_size(filename, seen.get("Resolution") or seen["Bounds"], resolution)
        return kb.WorkspaceSpec(self.bounds() or (0, 0, 0, 0), resolution, radius, tuple(walls))

    def grid_shape(self) -> tuple[float, float] | None:
        """Columns and rows of the workspace grid (as :class:`grid.Workspace` counts them), as
        floats so that absurd bounds cannot overflow; None without valid bounds or resolution."""
        box, resolution = self._box, self._resolution
        if box is None or not (_finite(resolution) and resolution > 0):
            return None
        x0, y0, x1, y1 = box

        def count(extent: float) -> float:
            cells = extent / resolution  # inf, not an exception, when it overflows
            return float(max(1, math.ceil(cells - 1e-9))) if math.isfinite(cells) else math.inf

        return count(x1 - x0), count(y1 - y0)

    def check_grid_size(self, filename: str, node: ast.Node, resolution: float) -> None:
        self._resolution = resolution
        shape = self.grid_shape()
        if shape is None:
            return
        columns, rows = shape
        cells = columns * rows
        if cells > MAX_GRID_CELLS:
            size = f"{columns:.0f} x {rows:.0f}" if math.isfinite(cells) else "too many"
            self.error(
                filename, node,
                f"the workspace grid would have {size} cells, more than the limit of "
                f"{MAX_GRID_CELLS:,} (4096 x 4096): use a coarser resolution or smaller bounds",
            )
            self._resolution = math.nan  # no further checks against a grid that is never built

    def check_columns(
        self, filename: str, columns: ast.Columns, agent: str | None,
        variables: set[str] | frozenset[str] | None,
    ) -> tuple[kb.Column, ...]:
        """Resolve the features of a matrix; ``variables`` None means variables are not allowed."""
        built = []
        common = self.common
        own = self.specific.get(agent, {}) if agent is not None else {}
        sign_links, known_variables = self._sign_links, self._variables
        for column in columns:
            features: list[kb.Feature] = []
            ordered = None
            if isinstance(column, (ast.Negated, ast.Equality)):
                self.error(filename, column, "`not` and `=`/`!=` stand only in the matrix of a "
                                             "significance or meaning")
                continue
            if isinstance(column, ast.Ordered):
                ordered = column
                if variables is None:
                    self.error(filename, column, "an ordered event stands in a significance, a "
                                                 "meaning, a fact or a goal, not in an image")
                name = column.predicate.value
                if name not in common and name not in own:
                    self.resolve(filename, column.predicate, agent)
                column = column.arguments
            for feature in column:
                if isinstance(feature, ast.Name):
                    name = feature.value
                    if name not in common and name not in own:  # else known: see known()
                        self.resolve(filename, feature, agent)
                    link = sign_links.get(name)
                    if link is None:
                        link = sign_links[name] = kb.SignLink(name)
                    features.append(link)
                elif isinstance(feature, ast.Var):
                    name = feature.name
                    if variables is None:
                        self.error(filename, feature, f"variable ?{name} outside a significance or meaning")
                    elif name not in variables:
                        self.error(filename, feature, f"undeclared variable ?{name}")
                    variable = known_variables.get(name)
                    if variable is None:
                        variable = known_variables[name] = kb.Variable(name)
                    features.append(variable)
                else:
                    self.check_geometry(filename, feature)
                    if ordered is not None:
                        self.error(filename, feature, "an ordered event's arguments are signs or variables")
                    features.append(_feature(feature))
            if ordered is not None:
                built.append(kb.Pattern(ordered.predicate.value, tuple(features)))
            else:
                built.append(tuple(features))
        return tuple(built)

    def check_matrix(
        self, filename: str, conditions: ast.Columns, effects: ast.Columns, agent: str | None,
        variables: set[str] | frozenset[str],
    ) -> kb.CausalMatrix:
        """A procedural matrix: ``not`` conditions are absences, ``not`` effects deletes, and
        ``?x = ?y`` / ``?x != ?y`` conditions equalities (docs/signlang.md, Ordered events)."""
        def split(columns: ast.Columns) -> tuple[list[ast.Column], list[ast.Column], list[ast.Equality]]:
            kept, negated, equal = [], [], []
            for column in columns:
                if isinstance(column, ast.Negated):
                    negated.append(column.inner)
                elif isinstance(column, ast.Equality):
                    equal.append(column)
                else:
                    kept.append(column)
            return kept, negated, equal

        pre, absent, equalities = split(conditions)
        add, deletes, wrong = split(effects)
        for column in wrong:
            self.error(filename, column, "an effect cannot be an equality (`=`/`!=` are conditions)")
        built_equalities = []
        for equality in equalities:
            left, right = self.check_columns(filename, ((equality.left, equality.right),), agent,
                                             variables)[0]
            built_equalities.append(kb.Equality(left, right, equality.negated))
        return kb.CausalMatrix(
            self.check_columns(filename, tuple(pre), agent, variables),
            self.check_columns(filename, tuple(add), agent, variables),
            procedural=True,
            absent=self.check_columns(filename, tuple(absent), agent, variables),
            deletes=self.check_columns(filename, tuple(deletes), agent, variables),
            equalities=tuple(built_equalities),
        )

    def check_params(
        self, filename: str, params: Iterable[ast.Param], agent: str | None
    ) -> tuple[kb.Parameter, ...]:
        seen: set[str] = set()
        built = []
        for param in params:
            if param.name in seen:
                self.error(filename, param, f"variable ?{param.name} declared twice")
            seen.add(param.name)
            if param.type is not None:
                self.resolve(filename, param.type, agent)
            key = (param.name, param.type.value if param.type else None)
            parameter = self._parameters.get(key)
            if parameter is None:
                parameter = self._parameters[key] = kb.Parameter(*key)
            built.append(parameter)
        return tuple(built)

    def check_sign(self, filename: str, node: ast.SignDecl, agent: str | None) -> kb.Sign:
        common = self.common
        for parent in node.isa:
            if parent.value not in common:
                self.resolve(filename, parent, agent)
        images, significances = [], []
        for item in node.items:
            if isinstance(item, ast.Image):
                images.append(kb.CausalMatrix(self.check_columns(filename, item.columns, agent, None)))
            else:
                params = self.check_params(filename, item.params, agent)
                names = {p.name for p in params}
                matrix = self.check_matrix(filename, item.conditions, item.effects, agent, names)
                significances.append(kb.Significance(node.name.value, params, matrix))
        return kb.Sign(
            node.name.value, tuple([n.value for n in node.isa]), tuple(images), tuple(significances)
        )

    def significance_of(self, action: str, agent: str | None) -> ast.SignificanceDecl | None:
        node = self.sign_node(action, agent)
        if node is None:
            return None
        return next((i for i in node.items if isinstance(i, ast.SignificanceDecl)), None)

    def action_variables(
        self, filename: str, action: ast.Name, agent: str | None, what: str
    ) -> set[str] | None:
        """The significance's variables of ``action``, or None (with a diagnostic) if it has none."""
        if not self.resolve(filename, action, agent):
            return None
        significance = self.significance_of(action.value, agent)
        if significance is None:
            self.error(
                filename, action,
                f"{what} for {_q(action.value)}, which has no significance",
                reference=True,
            )
            return None
        return {p.name for p in significance.params}

    def check_constraints(
        self, filename: str, constraints: Iterable[ast.Constraint], agent: str,
        variables: set[str] | frozenset[str] | None,
    ) -> tuple[kb.Constraint, ...]:
        built = []
        for constraint in constraints:
            if constraint.variable not in (ANY_VARIABLE if variables is None else variables):
                self.error(filename, constraint, f"undeclared variable ?{constraint.variable}")
            self.resolve(filename, constraint.type, agent)
            built.append(kb.Constraint(constraint.variable, constraint.type.value))
        return tuple(built)

    def check_args(self, filename: str, op: ast.PathOp) -> None:
        allowed = PATH_PLANNERS[op.planner].arguments
        seen: set[str] = set()
        for arg in op.args:
            if arg.name not in allowed:
                self.error(
                    filename, arg,
                    f"unknown parameter {arg.name!r} of path {op.planner} (known: {', '.join(allowed)})",
                )
                continue
            if arg.name in seen:
                self.error(filename, arg, f"parameter {arg.name!r} given twice")
            seen.add(arg.name)
            value = arg.value
            if not PLANNER_ARGUMENTS[arg.name].accepts(value):
                self.error(filename, arg, f"{arg.name} must be {PLANNER_ARGUMENTS[arg.name].must_be}, got {_value_text(value)}")
            elif arg.name == "delta":
                shape = self.grid_shape()
                # a section longer than the grid's diagonal never fits: LIAN would only spend
                # time and memory on a circle of candidate cells that lie outside the grid
                if shape is not None and math.isfinite(shape[0] * shape[1]) and value > math.hypot(*shape):
                    self.error(
                        filename, arg,
                        f"delta {_value_text(value)} is longer than the workspace grid's diagonal "
                        f"({math.hypot(*shape):.1f} cells)",
                    )

    def check_meaning(self, filename: str, node: ast.MeaningDecl, agent: str) -> kb.Meaning | None:
        sig_vars = self.action_variables(filename, node.action, agent, "meaning")
        params = self.check_params(filename, node.params, agent)
        variables: set[str] | frozenset[str] = ANY_VARIABLE
        if sig_vars is not None:
            variables = sig_vars | {p.name for p in params}
        constraints = self.check_constraints(filename, node.constraints, agent, variables)
        operator: kb.Operator | None = None
        steps: list[kb.ActionCall] = []
        matrix: kb.CausalMatrix | None = None
        operators = 0
        for item in node.items:
            if isinstance(item, ast.PathOp):
                operators += 1
                if item.planner not in PATH_PLANNERS:
                    self.error(
                        filename, item,
                        f"unknown operator path {item.planner} (known: {', '.join(PATH_PLANNERS)})",
                    )
                else:
                    self.check_args(filename, item)
                operator = kb.Operator("path", item.planner, tuple((a.name, a.value) for a in item.args))
            elif isinstance(item, ast.SkillOp):
                operators += 1
                self.check_skill(filename, item, node.action.value, agent)
                operator = kb.Operator("skill", item.name.value, tuple((a.name, a.value) for a in item.args))
            elif isinstance(item, ast.MessageOp):
                operators += 1
                operator = kb.Operator("message", "message", tuple((a.name, a.value) for a in item.args))
            elif isinstance(item, ast.DoStep):
                steps.append(self.check_step(filename, item, agent, variables))
            elif matrix is not None:
                self.error(filename, item, "a meaning has at most one matrix")
            else:
                matrix = self.check_matrix(filename, item.conditions, item.effects, agent, variables)
        if operators > 1:
            self.error(filename, node, "a meaning has one operator (path, skill or message), found several")
        elif operators and steps:
            self.error(filename, node, "a meaning has either an operator or sub-actions (do ...), not both")
        elif not operators and not steps:
            self.error(filename, node, "a meaning needs an operator (path, skill or message) or sub-actions (do ...)")
        if sig_vars is None or operators > 1 or (operators and steps) or not (operators or steps):
            return None
        return kb.Meaning(
            agent, node.action.value, params, constraints,
            operator if not steps else None, tuple(steps), matrix,
        )

    def check_step(
        self, filename: str, step: ast.DoStep, agent: str, variables: set[str] | frozenset[str]
    ) -> kb.ActionCall:
        sub_vars = self.action_variables(filename, step.action, agent, "sub-action")
        if sub_vars is not None:
            significance = self.significance_of(step.action.value, agent)
            arity = len(significance.params) if significance else 0
            if len(step.arguments) != arity:
                self.error(
                    filename, step,
                    f"{_q(step.action.value)} takes {arity} argument{'s' * (arity != 1)}, "
                    f"found {len(step.arguments)}",
                )
        arguments = self.check_columns(filename, (step.arguments,), agent, variables)
        return kb.ActionCall(step.action.value, arguments[0] if arguments else ())

    def check_setting(self, filename: str, node: ast.Setting, agent: str) -> None:
        if node.name not in PARAMETER_NAMES:
            self.error(
                filename, node,
                f"unknown cognitive parameter {node.name!r} (known: {', '.join(PARAMETER_NAMES)})",
            )
            return
        try:
            parameters_of(kb.AgentSpec(agent, "", (0.0, 0.0), parameters=((node.name, node.value),)))
        except OverflowError:
            self.error(filename, node, f"bad parameter {node.name}: a number is too large")
        except (ValueError, TypeError) as error:
            message = str(error).removeprefix(f"agent {agent}: ").removeprefix("cognitive parameter ")
            self.error(filename, node, f"bad parameter {message}")

    def position(
        self, filename: str, at: ast.At, agent: str, common: dict[str, kb.Sign]
    ) -> tuple[str, tuple[float, float]] | None:
        if isinstance(at.place, ast.PointG):
            self.check_geometry(filename, at.place)
            return f"{agent} start", (float(at.place.x), float(at.place.y))
        if not self.resolve(filename, at.place, agent):
            return None
        sign = common.get(at.place.value)
        geometry = sign.geometry() if sign else None
        if geometry is None:
            self.error(filename, at.place, f"place {_q(at.place.value)} has no geometry (point, circle or polygon) to start at")
            return None
        return at.place.value, _centre(geometry)

    def expand(self, filename: str, columns: ast.Columns, what: str) -> tuple[kb.Event, ...]:
        agent_names = {decl.name.value for _, decl in self.agents}
        events: list[kb.Event] = []
        for column in columns:
            names = []
            if isinstance(column, (ast.Negated, ast.Equality)):
                self.error(filename, column, f"a {what} states events that hold: no `not`, `=` or `!=`")
                continue
            if isinstance(column, ast.Ordered):
                arguments = []
                for feature in (column.predicate, *column.arguments):
                    if not isinstance(feature, ast.Name):
                        self.error(filename, feature, f"a {what} names signs only")
                    elif self.resolve(filename, feature, None, f"the {what} names an "):
                        arguments.append(feature.value)
                if len(arguments) == 1 + len(column.arguments):
                    events.append(kb.Atom(*arguments))
                continue
            for feature in column:
                if isinstance(feature, ast.Name):
                    if self.resolve(filename, feature, None, f"the {what} names an "):
                        names.append(feature.value)
                        if what == "goal":
                            self._goal_names.append((filename, feature))
                else:
                    self.error(filename, feature, f"a {what} names signs only")
            agents = [n for n in names if n in agent_names]
            others = [n for n in names if n not in agent_names]
            if len(agents) > 1:
                events.extend(kb.event(a, *others) for a in agents)
            elif names:
                events.append(kb.event(*names))
        return tuple(dict.fromkeys(events))

    def obstacles(self, common: dict[str, kb.Sign]) -> tuple[kb.WorkspaceObstacle, ...]:
        """The workspace obstacles named by obstacle signs, in declaration order."""
        obstacle_sign, type_sign = self.roles["obstacle_sign"], self.roles["type_sign"]
        obstacles, types = self.reaching(obstacle_sign), self.reaching(type_sign)
        found = []
        for name, sign in common.items():
            if name == obstacle_sign or name not in obstacles:
                continue
            polygon = _own_polygon(sign)
            links = sign.image_links()
            if polygon is None:
                polygon = next(
                    (p for link in links if link in common for p in [_own_polygon(common[link])] if p),
                    None,
                )
            if polygon is None:
                continue
            kind = next(
                (link for link in links if link != type_sign and link in types),
                None,
            )
            found.append(kb.WorkspaceObstacle(polygon, kind, name))
        return tuple(found)

    def run(self) -> kb.World | None:
        """Check everything; the world when there is no diagnostic, else None."""
        self.declare()
        self._box = self.bounds()
        workspace = self.check_workspace()
        common: dict[str, kb.Sign] = {}
        goal: list[kb.Event] = []
        facts: list[kb.Event] = []
        for filename, statement in self._statements():
            if isinstance(statement, ast.SignDecl):
                sign = self.check_sign(filename, statement, None)
                common.setdefault(sign.name, sign)
            elif isinstance(statement, ast.AgentDecl):
                for parent in statement.isa:
                    self.resolve(filename, parent, None)
                isa = tuple(n.value for n in statement.isa) or self.default_agent_isa()
                common.setdefault(statement.name.value, kb.Sign(statement.name.value, isa))
            elif isinstance(statement, ast.Goal):
                goal.extend(self.expand(filename, statement.columns, "goal"))
            elif isinstance(statement, ast.Fact):
                facts.extend(self.expand(filename, statement.columns, "fact"))
        agents: list[kb.AgentSpec] = []
        specific: dict[str, dict[str, kb.Sign]] = {}
        starts: list[tuple[str, ast.At, str, tuple[float, float]]] = []
        for filename, decl in self.agents:
            own = specific.setdefault(decl.name.value, {})
            built = self.build_agent(filename, decl, common, own)
            if built is not None:
                spec, at = built
                agents.append(spec)
                starts.append((filename, at, spec.name, spec.position))
        if workspace is not None:
            workspace = kb.WorkspaceSpec(
                workspace.bounds, workspace.resolution, workspace.agent_radius,
                workspace.obstacles + self.obstacles(common),
            )
            self.check_starts(starts, workspace)
            self.check_goal_places(workspace, common)
        self.check_polygons()
        if self.diagnostics or self.references:
            return None
        self.check_traps(common, workspace, has_goal=any(
            isinstance(statement, ast.Goal) for _, statement in self._statements()
        ))
        return kb.World(
            signs=tuple(common.values()),
            agents=tuple(agents),
            specific=tuple((a, tuple(s.values())) for a, s in specific.items()),
            workspace=workspace,
            goal=tuple(dict.fromkeys(goal)),
            facts=tuple(dict.fromkeys(facts)),
        )

    def build_agent(
        self, filename: str, decl: ast.AgentDecl, common: dict[str, kb.Sign],
        own: dict[str, kb.Sign],
    ) -> tuple[kb.AgentSpec, ast.At] | None:
        """Check one agent block; fill ``own`` (its specific signs) and maybe ``common`` (its
        start place); the agent's spec and its ``at`` item, or None when it cannot start."""
        agent = decl.name.value
        own[RESERVED] = kb.Sign(RESERVED, (agent,))
        for item in decl.items:
            if isinstance(item, ast.SignDecl):
                own.setdefault(item.name.value, self.check_sign(filename, item, agent))
        meanings: list[kb.Meaning] = []
        capabilities: list[kb.Capability] = []
        settings: dict[str, ast.Setting] = {}
        for item in decl.items:
            if isinstance(item, ast.MeaningDecl):
                meaning = self.check_meaning(filename, item, agent)
                if meaning is not None:
                    meanings.append(meaning)
            elif isinstance(item, ast.Can):
                variables = self.action_variables(filename, item.action, agent, "capability")
                constraints = self.check_constraints(filename, item.constraints, agent, variables)
                capabilities.append(kb.Capability(item.action.value, constraints))
            elif isinstance(item, ast.Setting):
                first = settings.get(item.name)
                if first is not None:
                    self.error(
                        filename, item,
                        f"parameter {item.name!r} set twice (first at {filename}:{first.line}:{first.column})",
                    )
                    continue
                settings[item.name] = item
                self.check_setting(filename, item, agent)
        # Meanings go on the agent's own copy of the action sign: nobody else sees them.
        for meaning in meanings:
            base = own.get(meaning.action) or common.get(meaning.action)
            if base is not None:
                own[meaning.action] = kb.Sign(
                    base.name, base.isa, base.image, base.significance, base.meanings + (meaning,)
                )
        at_items = [i for i in decl.items if isinstance(i, ast.At)]
        if not at_items and self.workspace is None:
            # a purely symbolic world (a PDDL task): the agent is nowhere, its facts say it all
            if not capabilities:
                capabilities = [kb.Capability(m.action, m.constraints) for m in meanings]
            spec = kb.AgentSpec(agent, "", (0.0, 0.0), tuple(dict.fromkeys(capabilities)),
                                tuple((s.name, s.value) for s in settings.values()))
            return spec, decl
        if not at_items:
            self.error(filename, decl.name, f"agent {_q(agent)} has no start: add `at PLACE` or `at point(x, y)`")
            return None
        at = at_items[0]
        for extra in at_items[1:]:
            self.error(filename, extra, f"agent {_q(agent)} has two starts (first at {filename}:{at.line}:{at.column})")
        start = self.position(filename, at, agent, common)
        if start is None:
            return None
        place, xy = start
        if isinstance(at.place, ast.PointG):
            place_isa = (self.roles["place_sign"],) if self.roles["place_sign"] in self.common else ()
            image = (kb.CausalMatrix(((kb.Point(*xy),),)),)
            common.setdefault(place, kb.Sign(place, place_isa, image))
        if not capabilities:
            capabilities = [kb.Capability(m.action, m.constraints) for m in meanings]
        spec = kb.AgentSpec(
            agent, place, xy, tuple(dict.fromkeys(capabilities)),
            tuple((s.name, s.value) for s in settings.values()),
        )
        return spec, at

    def check_goal_places(self, workspace: kb.WorkspaceSpec, common: dict[str, kb.Sign]) -> None:
        """A goal place inside a wall or an obstacle (wholly: a circle or polygon that only
        overlaps one is fine) is unreachable; a circle of radius 0 is a trap (a warning)."""
        shapes = [
            (o, shapely.Polygon(o.polygon.vertices)) for o in workspace.obstacles if len(o.polygon.vertices) >= 3
        ]
        shapes = [(o, shape) for o, shape in shapes if shape.is_valid]  # invalid ones are reported
        tree = shapely.STRtree([shape for _, shape in shapes]) if shapes else None
        for filename, feature in dict.fromkeys(self._goal_names):
            sign = common.get(feature.value)
            geometry = sign.geometry() if sign is not None else None
            if geometry is None:
                continue
            if isinstance(geometry, kb.Circle) and geometry.radius == 0:
                self.warn(
                    filename, feature,
                    f"the goal place {_q(feature.value)} is a circle of radius 0: an agent must stop "
                    f"exactly at its centre; give the goal area a radius",
                )
            if tree is None:
                continue
            if isinstance(geometry, kb.Point) or (isinstance(geometry, kb.Circle) and geometry.radius == 0):
                shape: shapely.Geometry = shapely.Point(geometry.x, geometry.y)
            elif isinstance(geometry, kb.Circle):
                shape = shapely.Point(geometry.x, geometry.y).buffer(geometry.radius)
            else:
                shape = shapely.Polygon(geometry.vertices)
                if not shape.is_valid:
                    continue  # reported by check_polygons
            # only the obstacles whose boxes meet the goal can cover it: no union of them all
            near = [shapes[i] for i in sorted(tree.query(shape))]
            union = shapely.union_all([s for _, s in near]) if near else None
            inside = union is not None and (union.contains(shape) if isinstance(shape, shapely.Point)
                                            else shape.within(union))
            if inside:
                hit = next((o for o, s in near if s.intersects(shape)), None)
                what = f"obstacle {_q(hit.name)}" if hit is not None and hit.name else "a wall"
                self.error(filename, feature, f"the goal place {_q(feature.value)} lies inside {what}: no agent can reach it")

    def check_skill(self, filename: str, op: ast.SkillOp, action: str, agent: str) -> None:
        """A skill performs its meaning's action; one named after nothing is most likely a typo."""
        name = op.name.value
        if name == action or self.known(name, agent):
            return
        actions = [name for (_, name), (_, node) in self._sign_nodes.items()
                   if any(isinstance(item, ast.SignificanceDecl) for item in node.items)]
        close = difflib.get_close_matches(name, [action, *actions], n=1)
        hint = f" (did you mean {_q(close[0])}?)" if close else ""
        self.warn(
            filename, op.name,
            f"skill {_q(name)} names no action or sign of the world{hint}; the meaning of "
            f"{_q(action)} runs it as {_q(action)}'s significance says",
        )

    def check_traps(self, common: dict[str, kb.Sign], workspace: kb.WorkspaceSpec | None, *, has_goal: bool) -> None:
        """Warnings: things the language allows that are almost never meant (docs/signlang.md)."""
        if not has_goal and self.modules:
            self.warn(self.modules[0].filename, None, "the world has no goal: there is nothing to plan (add `goal { ... }`)")
        self.check_obstacle_like(common)
        if workspace is not None:
            self.check_removals(common, workspace)

    def _is_a(self, name: str, kind: str) -> bool:
        return name == kind or kind in self.ancestors(name)

    def _isa_reaches(self, name: str, target: str) -> bool:
        """``name : a``, ``a : b``, ... reaches ``target`` by ``:`` links alone (a type is a
        type by its declaration, not because an obstacle's image names one)."""
        seen, stack = set(), [name]
        while stack:
            current = stack.pop()
            if current == target:
                return True
            if current in seen:
                continue
            seen.add(current)
            found = self._sign_nodes.get((None, current))
            if found is not None:
                stack.extend(n.value for n in found[1].isa)
        return False

    def check_obstacle_like(self, common: dict[str, kb.Sign]) -> None:
        """A sign whose image is an obstacle's (a polygon, or a place with one, and a type) but
        whose hierarchy does not reach the obstacle role: no obstacle is made of it, silently."""
        obstacle_sign, type_sign = self.roles["obstacle_sign"], self.roles["type_sign"]
        types = self.reaching(type_sign)
        obstacles = self.reaching(obstacle_sign)
        for (agent, name), (filename, node) in self._sign_nodes.items():
            if agent is not None or name in obstacles or name == obstacle_sign:
                continue
            for item in node.items:
                if not isinstance(item, ast.Image):
                    continue
                features = [f for column in item.columns for f in column]  # "place" | type
                kind = next((f.value for f in features if isinstance(f, ast.Name) and f.value in types
                             and self._isa_reaches(f.value, type_sign)), None)
                where = any(
                    isinstance(f, ast.PolygonG)
                    or (isinstance(f, ast.Name) and f.value in common and _own_polygon(common[f.value]))
                    for f in features
                )
                if kind is None or not where:
                    continue
                role = (f"link it to {_q(obstacle_sign)} (`sign {_q(name)} : {obstacle_sign} {{ ... }}`)"
                        if obstacle_sign in self.common else
                        f"no sign {_q(obstacle_sign)} is declared: declare it, or name the obstacle "
                        f"role in the workspace (`obstacle_sign NAME`)")
                self.warn(
                    filename, node.name,
                    f"sign {_q(name)} has an obstacle's image (a place and the type {_q(kind)}) but is "
                    f"not an obstacle, so the workspace has no obstacle there: {role}",
                )
                break

    def check_removals(self, common: dict[str, kb.Sign], workspace: kb.WorkspaceSpec) -> None:
        """An obstacle that a removing significance (``?o, ?p => ?o, empty``) could take but can
        never match, because the obstacle's image names no sign for the place variable."""
        obstacle_sign = self.roles["obstacle_sign"]
        obstacle_types = self.reaching(obstacle_sign) | {obstacle_sign}
        removals = []  # (action, obstacle type, place variable types)
        for sign in common.values():
            for significance in sign.significance:
                removal = _removal_shape(significance, obstacle_types)
                if removal is not None:
                    removals.append((sign.name, *removal))
        if not removals:
            return
        nodes = {name: (filename, node) for (agent, name), (filename, node) in self._sign_nodes.items() if agent is None}
        for obstacle in workspace.obstacles:
            if obstacle.name is None or obstacle.type is None or obstacle.name not in common:
                continue
            links = common[obstacle.name].image_links()
            fitting = [r for r in removals if self._is_a(obstacle.name, r[1])]
            if not fitting:
                continue
            missing = []
            for action, _, place_types in fitting:
                lacking = [t for t in place_types if t is not None and not any(self._is_a(link, t) for link in links)]
                if not lacking:
                    break
                missing.append((action, lacking[0]))
            else:
                filename, node = nodes[obstacle.name]
                action, place_type = missing[0]
                self.warn(
                    filename, node.name,
                    f"obstacle {_q(obstacle.name)} can never be removed: {_q(action)} needs its "
                    f"{_q(place_type)}, but its image names none (write it as `{{ \"PLACE\" | TYPE }}`)",
                )

    def check_polygons(self) -> None:
        """Report every self-intersecting (or otherwise invalid) polygon seen by check_geometry."""
        shapes = _shapes([feature.vertices for _, feature in self._polygons])
        for index in np.flatnonzero(~shapely.is_valid(shapes)):
            filename, feature = self._polygons[index]
            self.error(filename, feature, f"invalid polygon: {_reason(shapes[index])}")

    def check_starts(
        self, starts: Sequence[tuple[str, ast.At, str, tuple[float, float]]], workspace: kb.WorkspaceSpec
    ) -> None:
        """An agent must not start inside a wall or an obstacle sign (its radius counts)."""
        radius = workspace.agent_radius
        obstacles = [o for o in workspace.obstacles if len(o.polygon.vertices) >= 3]
        if not starts or not obstacles:
            return
        shapes = _shapes([o.polygon.vertices for o in obstacles])
        low_x, low_y, high_x, high_y = shapely.bounds(shapes).T
        for filename, at, agent, xy in starts:
            x, y = xy
            # Only obstacles whose box, grown by more than the radius, holds the start can hit
            # (the slack covers rounding; NaN bounds stay in): the test below decides.
            slack = 2 * max(radius, 0.0) + 1.0 + 1e-6 * (abs(x) + abs(y))
            with np.errstate(invalid="ignore"):
                near = np.flatnonzero(~(
                    (x < low_x - slack) | (x > high_x + slack) | (y < low_y - slack) | (y > high_y + slack)
                ))
            if not len(near):
                continue
            candidates = shapes[near]
            # Inside, or closer than the agent's radius: its body overlaps the obstacle.
            with np.errstate(invalid="ignore"):  # an invalid polygon (reported) gives NaN
                distance = shapely.distance(candidates, shapely.Point(xy))
            hit = shapely.contains_xy(candidates, x, y) | (distance < radius)
            if hit.any():
                obstacle = obstacles[int(near[np.flatnonzero(hit)[0]])]
                what = f"obstacle {_q(obstacle.name)}" if obstacle.name else "a wall"
                where = f"({_fmt_number(xy[0])}, {_fmt_number(xy[1])})"
                self.error(filename, at, f"agent {_q(agent)} starts inside {what} at {where}")


def _removal_shape(
    significance: kb.Significance, obstacle_types: set[str] | frozenset[str]
) -> tuple[str, tuple[str | None, ...]] | None:
    """(obstacle variable type, place variable types) when the significance removes what one of
    its obstacle-typed variables names: a condition column with the variable that the effects
    drop, and an effect column with the variable and constant signs only (``?o, empty``); else
    None. Mirrors how the engine finds removals (engine.pathops)."""
    typed = {p.name: p.type for p in significance.parameters}
    matrix = significance.matrix
    for name, kind in typed.items():
        if kind is None or kind not in obstacle_types:
            continue
        target = kb.Variable(name)
        after = [c for c in matrix.effects if target in c]
        if not any(len(c) > 1 and all(isinstance(f, kb.SignLink) for f in c if f != target) for c in after):
            continue
        before = [c for c in matrix.conditions if target in c]
        if not before or any(c in matrix.effects for c in before):
            continue
        places = tuple(typed.get(f.name) for f in before[0] if isinstance(f, kb.Variable) and f != target)
        return kind, places
    return None


def _shapes(vertex_lists: Sequence[Sequence[tuple[float, float]]]) -> np.ndarray:
    """Shapely polygons for many vertex lists (of 3 or more vertices), created in bulk."""
    shapes = np.empty(len(vertex_lists), dtype=object)
    by_size: dict[int, list[int]] = {}
    for index, vertices in enumerate(vertex_lists):
        by_size.setdefault(len(vertices), []).append(index)
    chain = itertools.chain.from_iterable
    for size, indices in by_size.items():
        # Flat, then shaped: numpy reads a flat iterator of numbers faster than nested tuples.
        flat = chain(chain(vertex_lists[i] for i in indices))
        coordinates = np.fromiter(flat, float, count=len(indices) * size * 2)
        shapes[indices] = shapely.polygons(coordinates.reshape(len(indices), size, 2))
    return shapes


def _finite(value: float) -> bool:
    """A number usable as a float coordinate (``1e400`` is infinite, ``10**400`` too large)."""
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


def _reason(shape: shapely.Geometry) -> str:
    """GEOS's ``Self-intersection[8.5 5]`` as ``self-intersection at (8.5, 5)``."""
    reason = shapely.is_valid_reason(shape)
    text, _, where = reason.partition("[")
    coordinates = where.rstrip("]").split()
    if len(coordinates) == 2:
        x, y = (_fmt_number(float(c)) for c in coordinates)
        return f"{text.lower()} at ({x}, {y})"
    return reason.lower()


def _setting_word(item: ast.Node) -> str:
    return {
        ast.Bounds: "bounds", ast.Resolution: "resolution", ast.AgentRadius: "agent_radius"
    }.get(type(item), getattr(item, "role", "setting"))


def _value_text(value: ast.Value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, tuple):
        return "(" + ", ".join(_fmt_number(v) for v in value) + ")"
    return _fmt_number(value)


def _polygon(node: ast.PolygonG) -> kb.Polygon:
    return kb.Polygon(tuple((_float(x), _float(y)) for x, y in node.vertices))


def _feature(feature: ast.Feature) -> kb.Feature:
    if isinstance(feature, ast.PointG):
        return kb.Point(_float(feature.x), _float(feature.y))
    if isinstance(feature, ast.Name):
        return kb.SignLink(feature.value)
    if isinstance(feature, ast.Var):
        return kb.Variable(feature.name)
    if isinstance(feature, (ast.Num, ast.Text)):
        return kb.Literal(feature.value)
    if isinstance(feature, ast.CircleG):
        return kb.Circle(_float(feature.x), _float(feature.y), _float(feature.radius))
    return _polygon(feature)


def _float(value: float) -> float:
    """``float(value)``; an integer too large for a float (already diagnosed) becomes infinite."""
    try:
        return float(value)
    except OverflowError:
        return math.inf


def _node_links(node: ast.SignDecl) -> tuple[str, ...]:
    """The image links of a sign declaration: its ``: isa`` names, then the names in its images."""
    links = [n.value for n in node.isa]
    for item in node.items:
        if isinstance(item, ast.Image):
            for column in item.columns:
                for feature in column:
                    if isinstance(feature, ast.Name):
                        links.append(feature.value)
    return tuple(links)


def _own_polygon(sign: kb.Sign) -> kb.Polygon | None:
    for matrix in sign.image:
        for columns in (matrix.conditions, matrix.effects):  # matrix.features(), in order
            for column in columns:
                for feature in column:
                    if isinstance(feature, kb.Polygon):
                        return feature
    return None


def _centre(geometry: kb.Geometry) -> tuple[float, float]:
    if isinstance(geometry, kb.Point):
        return (geometry.x, geometry.y)
    if isinstance(geometry, kb.Circle):
        return (geometry.x, geometry.y)
    point = shapely.Polygon(geometry.vertices).representative_point()
    return (float(point.x), float(point.y))


__all__ = ["Analyzer", "ROLE_DEFAULTS"]
