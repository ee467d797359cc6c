"""Semantic checks of parsed ``.sign`` modules, and the build of the :class:`kb.World`.

One :class:`Analyzer` pass resolves names across all modules and checks every rule of the
language (see ``docs/signlang.md``, section *Checks*), converting what it checks into kb values;
when nothing is wrong it assembles the world with the rules that define one, which live in the
model (:mod:`kb.build`: agents' ``I`` signs, meanings on the agent's own copy of the action sign,
capabilities, obstacle derivation, start positions, goal expansion), so that hand-built worlds
apply the same ones. The diagnostics about geometry and the world's layout are
:mod:`signlang.geometry_checks`', the warnings about traps :mod:`signlang.traps`'.

Why one module of this size, and why checking converts: the loader feeds the analyser one slice
of statements at a time (:meth:`Analyzer.add`) so that a large file's syntax tree is never held
whole; each statement is checked and turned into its kb value in the same step and its nodes are
dropped. A separate conversion pass would need every node kept until the end. The rules a
statement obeys and the value it becomes are read together here, one ``check_*`` method per kind
of statement; geometry and traps, which look at the whole world, live in their own modules.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import cast

import kb
from kb.build import (
    capabilities,
    expand_goal_column,
    i_sign,
    start_place,
    start_position,
    with_meanings,
    workspace_obstacles,
)
from kb.hierarchy import number_label, value_text
from kb.params import PARAMETER_NAMES, parameters_of
from kb.pathvocab import PATH_PLANNERS, PLANNER_ARGUMENTS
from signlang import ast
from signlang.check_base import ANY_VARIABLE, RESERVED, ROLE_DEFAULTS, _q
from signlang.geometry_checks import GeometryChecks, solid_obstacles
from signlang.traps import TrapChecks

_POLYGON_BATCH = 4096  # polygons checked for validity at once (see check_polygons)
# Positional constructors of what a large world has many of (kb.model.maker: every field given).
_SIGN, _MATRIX, _LINK = kb.model.maker(kb.Sign), kb.model.maker(kb.CausalMatrix), kb.model.maker(kb.SignLink)
_SIGNIFICANCE = kb.model.maker(kb.Significance)


class Analyzer(GeometryChecks, TrapChecks):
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
        super().__init__(modules)
        self._first_file: str | None = None
        self._ready = False  # the first workspace, or its absence, is known
        self._waiting: list[tuple[str, ast.Statement]] = []  # statements added before that
        self._workspace_spec: kb.WorkspaceSpec | None = None
        self._task: list[tuple[str, ast.Goal | ast.Fact]] = []

    # ---- pass 1: declarations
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
                filename,
                name,
                f"sign {_q(name.value)} defined twice (first at {self._where(previous)})",
            )
            return
        decl = self.where(filename, name)
        if agent is None:
            self.common[name.value] = decl
        else:
            self.specific.setdefault(agent, {})[name.value] = decl
            self._any_specific.setdefault(name.value, decl)

    def declare(self, filename: str, statement: ast.Statement) -> None:
        """Record the names ``statement`` declares (and the first workspace)."""
        if isinstance(statement, ast.SignDecl):
            self._declare(filename, statement.name, None)
        elif isinstance(statement, ast.AgentDecl):
            agent = statement.name.value
            self._declare(filename, statement.name, None)
            self.agents.append((filename, statement))
            self.specific.setdefault(agent, {})
            for item in statement.items:
                if isinstance(item, ast.SignDecl):
                    self._declare(filename, item.name, agent)
                    self._specific_nodes.setdefault((agent, item.name.value), item)
        elif isinstance(statement, ast.Workspace):
            if self.workspace is not None:
                first_file, first = self.workspace
                self.error(
                    filename,
                    statement,
                    f"workspace defined twice (first at {first_file}:{first.line}:{first.column})",
                )
            else:
                self.workspace = (filename, statement)
                for part in statement.items:
                    if isinstance(part, ast.Role):
                        self.roles[part.role] = part.name.value

    # ---- pass 2: checks and build
    def check_columns(
        self,
        filename: str,
        columns: ast.Columns,
        agent: str | None,
        variables: set[str] | frozenset[str] | None,
    ) -> tuple[kb.Column, ...]:
        """Resolve the features of a matrix; ``variables`` None means variables are not allowed."""
        built: list[kb.Column] = []
        common = self.common
        own = self.specific.get(agent, {}) if agent is not None else {}
        sign_links, known_variables = self._sign_links, self._variables
        shared = True  # every column is a shared tuple (of variables alone)
        for column in columns:
            features: list[kb.Feature] = []
            ordered = None
            if column.__class__ is not tuple:  # a set-style column (the parser's) is a tuple
                if isinstance(column, (ast.Negated, ast.Equality)):
                    self.error(
                        filename, column, "`not` and `=`/`!=` stand only in the matrix of a significance or meaning"
                    )
                    continue
                if isinstance(column, ast.Ordered):
                    ordered = column
                    if variables is None:
                        self.error(
                            filename,
                            column,
                            "an ordered event stands in a significance, a meaning, a fact or a goal, not in an image",
                        )
                    name = column.predicate.value
                    if name not in common and name not in own:
                        self.resolve(filename, column.predicate, agent)
                    column = column.arguments
            variables_only = True  # no link or geometry among the features (so far)
            for feature in column:
                kind = feature.__class__
                if kind is ast.Name:
                    variables_only = False
                    name = feature.value  # type: ignore[union-attr,assignment]  # a Name
                    if name not in common and name not in own:  # else known: see known()
                        self.resolve(filename, feature, agent)  # type: ignore[arg-type]
                    link = sign_links.get(name)
                    if link is None:
                        # the declared sign's name string, not this reference's copy of it
                        declared = self._built.get(name)
                        if declared is not None:
                            name = declared.name
                        link = sign_links[name] = _LINK(name)
                    features.append(link)
                elif kind is ast.Var:
                    name = feature.name  # type: ignore[union-attr]
                    if variables is None:
                        self.error(filename, feature, f"variable ?{name} outside a significance or meaning")
                    elif name not in variables:
                        self.error(filename, feature, f"undeclared variable ?{name}")
                    variable = known_variables.get(name)
                    if variable is None:
                        variable = known_variables[name] = kb.Variable(name)
                    features.append(variable)
                else:
                    variables_only = False
                    made: kb.Feature
                    if kind is ast.PointG:
                        made = self.checked_point(filename, feature)  # type: ignore[arg-type]
                    elif kind is ast.CircleG:
                        made = self.checked_circle(filename, feature)  # type: ignore[arg-type]
                    elif kind is ast.PolygonG:
                        made = self.checked_polygon(filename, feature)  # type: ignore[arg-type]
                    else:  # a literal
                        made = self.feature(feature)
                    if ordered is not None:
                        self.error(filename, feature, "an ordered event's arguments are signs or variables")
                    features.append(made)
            if ordered is not None:
                built.append(kb.Pattern(ordered.predicate.value, tuple(features)))
                shared = False
            elif variables_only:
                # an action's conditions (?a, ?p) recur in many signs: one tuple for them all
                built.append(self.shared(tuple(features)))
            else:
                built.append(tuple(features))
                shared = False
        return self.shared(tuple(built)) if shared else tuple(built)

    def check_matrix(
        self,
        filename: str,
        conditions: ast.Columns,
        effects: ast.Columns,
        agent: str | None,
        variables: set[str] | frozenset[str],
    ) -> kb.CausalMatrix:
        """A procedural matrix: ``not`` conditions are absences, ``not`` effects deletes, and
        ``?x = ?y`` / ``?x != ?y`` conditions equalities (docs/signlang.md, Ordered events)."""

        def split(columns: ast.Columns) -> tuple[list[ast.Column], list[ast.Column], list[ast.Equality]]:
            kept: list[ast.Column] = []
            negated: list[ast.Column] = []
            equal: list[ast.Equality] = []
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
            left, right = self.check_columns(filename, ((equality.left, equality.right),), agent, variables)[0]
            built_equalities.append(kb.Equality(left, right, equality.negated))
        # (most matrices have no absences and no deletes: nothing to check, an empty tuple)
        return _MATRIX(
            self.check_columns(filename, tuple(pre), agent, variables),
            self.check_columns(filename, tuple(add), agent, variables),
            True,
            self.check_columns(filename, tuple(absent), agent, variables) if absent else (),
            self.check_columns(filename, tuple(deletes), agent, variables) if deletes else (),
            tuple(built_equalities),
        )

    def check_params(self, filename: str, params: Iterable[ast.Param], agent: str | None) -> tuple[kb.Parameter, ...]:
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
        return self.shared(tuple(built))  # many actions declare the same parameters

    def check_sign(self, filename: str, node: ast.SignDecl, agent: str | None) -> kb.Sign:
        common = self.common
        for parent in node.isa:
            if parent.value not in common:
                self.resolve(filename, parent, agent)
        images: list[kb.CausalMatrix] = []
        significances: list[kb.Significance] = []
        for item in node.items:
            if isinstance(item, ast.Image):
                images.append(_MATRIX(self.check_columns(filename, item.columns, agent, None), (), False, (), (), ()))
            else:
                params = self.check_params(filename, item.params, agent)
                names = {p.name for p in params}
                matrix = self.check_matrix(filename, item.conditions, item.effects, agent, names)
                significances.append(_SIGNIFICANCE(node.name.value, params, matrix))
        link = self._sign_links.get(node.name.value)  # a link made before the declaration: one name string
        name = link.name if link is not None else node.name.value
        return _SIGN(name, self.isa(node.isa), tuple(images), tuple(significances), ())

    def action_variables(self, filename: str, action: ast.Name, agent: str | None, what: str) -> set[str] | None:
        """The significance's variables of ``action``, or None (with a diagnostic) if it has none."""
        if not self.resolve(filename, action, agent):
            return None
        params = self.significance_params(action.value, agent)
        if params is None:
            self.error(
                filename,
                action,
                f"{what} for {_q(action.value)}, which has no significance",
                reference=True,
            )
            return None
        return set(params)

    def check_constraints(
        self,
        filename: str,
        constraints: Iterable[ast.Constraint],
        agent: str,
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
                    filename,
                    arg,
                    f"unknown parameter {arg.name!r} of path {op.planner} (known: {', '.join(allowed)})",
                )
                continue
            if arg.name in seen:
                self.error(filename, arg, f"parameter {arg.name!r} given twice")
            seen.add(arg.name)
            value = arg.value
            if not PLANNER_ARGUMENTS[arg.name].accepts(value):
                self.error(
                    filename, arg, f"{arg.name} must be {PLANNER_ARGUMENTS[arg.name].must_be}, got {_cited(value)}"
                )
            elif arg.name == "delta":
                shape = self.grid_shape()
                # a section longer than the grid's diagonal never fits: LIAN would only spend
                # time and memory on a circle of candidate cells that lie outside the grid
                if (
                    shape is not None
                    and isinstance(value, (int, float))
                    and math.isfinite(shape[0] * shape[1])
                    and value > math.hypot(*shape)
                ):
                    self.error(
                        filename,
                        arg,
                        f"delta {_cited(value)} is longer than the workspace grid's diagonal "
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
                        filename,
                        item,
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
            agent,
            node.action.value,
            params,
            constraints,
            operator if not steps else None,
            tuple(steps),
            matrix,
        )

    def check_step(
        self, filename: str, step: ast.DoStep, agent: str, variables: set[str] | frozenset[str]
    ) -> kb.ActionCall:
        sub_vars = self.action_variables(filename, step.action, agent, "sub-action")
        if sub_vars is not None:
            params = self.significance_params(step.action.value, agent)
            arity = len(params) if params is not None else 0
            if len(step.arguments) != arity:
                self.error(
                    filename,
                    step,
                    f"{_q(step.action.value)} takes {arity} argument{'s' * (arity != 1)}, found {len(step.arguments)}",
                )
        arguments = self.check_columns(filename, (step.arguments,), agent, variables)
        first = arguments[0] if arguments else ()
        assert isinstance(first, tuple)  # the arguments are one set-style column, never an ordered event
        return kb.ActionCall(step.action.value, first)

    def check_setting(self, filename: str, node: ast.Setting, agent: str) -> None:
        if node.name not in PARAMETER_NAMES:
            self.error(
                filename,
                node,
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
            self.error(
                filename, at.place, f"place {_q(at.place.value)} has no geometry (point, circle or polygon) to start at"
            )
            return None
        return at.place.value, start_position(geometry)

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
            events.extend(expand_goal_column(names, agent_names))
        return tuple(dict.fromkeys(events))

    def obstacles(self, common: dict[str, kb.Sign]) -> tuple[kb.WorkspaceObstacle, ...]:
        """The workspace obstacles named by obstacle signs, in declaration order."""
        return workspace_obstacles(common, self.roles["obstacle_sign"], self.roles["type_sign"], self.reaching)

    def add(self, filename: str, statement: ast.Statement) -> None:
        """Take the next statement of the world (the files in order, an included file's where its
        ``include`` stands; includes themselves are the loader's): its names are declared, and
        it is checked and built at once unless that needs later statements; :meth:`finish` does
        the rest. So the syntax tree of a statement can go once it is added.

        A name not declared yet is resolved by :meth:`finish` (it may be declared later), and so
        are the agents, the goal and the facts (they read every declaration). The statements
        before the first workspace wait for it (geometry is checked against its bounds), or for
        :meth:`finish` when there is none.
        """
        if self._first_file is None:
            self._first_file = filename
        self.declare(filename, statement)
        if not self._ready:
            if self.workspace is None or self.workspace[1] is not statement:
                self._waiting.append((filename, statement))
                return
            self._start_checks()
        self._check_statement(filename, statement)

    def _start_checks(self) -> None:
        """The workspace is known (or known to be missing): check it and the waiting statements."""
        self._ready = True
        self._box = self.bounds()
        self._workspace_spec = self.check_workspace()
        waiting, self._waiting = self._waiting, []
        for filename, statement in waiting:
            self._check_statement(filename, statement)

    def _check_statement(self, filename: str, statement: ast.Statement) -> None:
        common = self._built
        if isinstance(statement, ast.SignDecl):
            sign = self.check_sign(filename, statement, None)
            if sign.name not in common:
                common[sign.name] = sign
            elif self._shadowed.get(sign.name, sign) is None:
                self._shadowed[sign.name] = sign  # after an agent of that name (an error)
        elif isinstance(statement, ast.AgentDecl):
            for parent in statement.isa:
                self.resolve(filename, parent, None)
            if statement.name.value not in common:
                common[statement.name.value] = None  # its sign: see finish
                self._shadowed[statement.name.value] = None
        elif isinstance(statement, (ast.Goal, ast.Fact)):
            self._task.append((filename, statement))
        if len(self._polygons) >= _POLYGON_BATCH:
            self.check_polygons()

    def run(self) -> kb.World | None:
        """Check everything; the world when there is no diagnostic, else None."""
        for module in self.modules:
            for statement in module.statements:
                self.add(module.filename, statement)
        return self.finish()

    def finish(self) -> kb.World | None:
        """Check what :meth:`add` left for the end; the world when there is no diagnostic, else None."""
        if not self._ready:
            self._start_checks()
        self._streaming = False
        for filename, unresolved, agent, context in self._unresolved:
            self.resolve(filename, unresolved, agent, context)
        self._unresolved = []
        workspace = self._workspace_spec
        for _, decl in self.agents:
            name = decl.name.value
            if self._built[name] is None:
                self._built[name] = kb.Sign(name, tuple(n.value for n in decl.isa) or self.default_agent_isa())
        common = cast(dict[str, kb.Sign], self._built)  # no None left
        goal: list[kb.Event] = []
        facts: list[kb.Event] = []
        for filename, statement in self._task:
            if isinstance(statement, ast.Goal):
                goal.extend(self.expand(filename, statement.columns, "goal"))
            else:
                facts.extend(self.expand(filename, statement.columns, "fact"))
        agents: list[kb.AgentSpec] = []
        specific: dict[str, dict[str, kb.Sign]] = {}
        starts: list[tuple[str, ast.At | ast.AgentDecl, str, tuple[float, float]]] = []
        for filename, decl in self.agents:
            own = specific.setdefault(decl.name.value, {})
            built = self.build_agent(filename, decl, common, own)
            if built is not None:
                spec, at = built
                agents.append(spec)
                starts.append((filename, at, spec.name, spec.position))
        # Every sign is built: the table that gave them one link object per name goes before the
        # checks of the whole world, which make large tables of their own.
        self._sign_links = {}
        if workspace is not None:
            workspace = kb.WorkspaceSpec(
                workspace.bounds,
                workspace.resolution,
                workspace.agent_radius,
                workspace.obstacles + self.obstacles(common),
            )
            solid = solid_obstacles(workspace)
            self.check_starts(starts, workspace, solid)
            self.check_goal_places(solid, common)
            del solid  # before the checks of the whole world's signs
        self.check_polygons()
        if self.diagnostics or self.references:
            return None
        has_goal = any(isinstance(statement, ast.Goal) for _, statement in self._task)
        self.check_traps(common, workspace, has_goal=has_goal, first_file=self._first_file)
        return kb.World(
            signs=tuple(common.values()),
            agents=tuple(agents),
            specific=tuple((a, tuple(s.values())) for a, s in specific.items()),
            workspace=workspace,
            goal=tuple(dict.fromkeys(goal)),
            facts=tuple(dict.fromkeys(facts)),
        )

    def build_agent(
        self,
        filename: str,
        decl: ast.AgentDecl,
        common: dict[str, kb.Sign],
        own: dict[str, kb.Sign],
    ) -> tuple[kb.AgentSpec, ast.At | ast.AgentDecl] | None:
        """Check one agent block; fill ``own`` (its specific signs) and maybe ``common`` (its
        start place); the agent's spec and its ``at`` item, or None when it cannot start."""
        agent = decl.name.value
        own[RESERVED] = i_sign(agent)
        for item in decl.items:
            if isinstance(item, ast.SignDecl):
                own.setdefault(item.name.value, self.check_sign(filename, item, agent))
        meanings: list[kb.Meaning] = []
        can: list[kb.Capability] = []
        settings: dict[str, ast.Setting] = {}
        for item in decl.items:
            if isinstance(item, ast.MeaningDecl):
                meaning = self.check_meaning(filename, item, agent)
                if meaning is not None:
                    meanings.append(meaning)
            elif isinstance(item, ast.Can):
                variables = self.action_variables(filename, item.action, agent, "capability")
                constraints = self.check_constraints(filename, item.constraints, agent, variables)
                can.append(kb.Capability(item.action.value, constraints))
            elif isinstance(item, ast.Setting):
                first = settings.get(item.name)
                if first is not None:
                    self.error(
                        filename,
                        item,
                        f"parameter {item.name!r} set twice (first at {filename}:{first.line}:{first.column})",
                    )
                    continue
                settings[item.name] = item
                self.check_setting(filename, item, agent)
        with_meanings(own, common, meanings)
        at_items = [i for i in decl.items if isinstance(i, ast.At)]
        if not at_items and self.workspace is None:
            # a purely symbolic world (a PDDL task): the agent is nowhere, its facts say it all
            spec = kb.AgentSpec(
                agent, "", (0.0, 0.0), capabilities(can, meanings), tuple((s.name, s.value) for s in settings.values())
            )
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
            if place not in common:
                common[place] = start_place(agent, xy, place_isa)
                self._shadowed[place] = None
        spec = kb.AgentSpec(
            agent,
            place,
            xy,
            capabilities(can, meanings),
            tuple((s.name, s.value) for s in settings.values()),
        )
        return spec, at


def _cited(value: ast.Value) -> str:
    """A value a diagnostic cites: a word in single quotes, as the diagnostics quote the words
    they cite (``got 'yes'``), any other value as a label writes it (:func:`kb.hierarchy.value_text`
    with :func:`kb.hierarchy.number_label`: ``got 200`` for 200.0, ``got 1e999`` for infinity)."""
    return repr(value) if isinstance(value, str) else value_text(value, number_label)


__all__ = ["ROLE_DEFAULTS", "Analyzer"]
