"""Templates: significances and own meanings prepared for matching and binding.

A :class:`Template` is one way an action can be grounded: its parameters, and its condition and
effect columns as :class:`TemplateColumn` (constant sign links and variables). The templates of a
knowledge base (:func:`templates_of`) are every significance and every own meaning of the
planning agent with a matrix of its own.

Examples
--------
>>> from kb import CausalMatrix, KnowledgeBase, Meaning, Operator, Parameter, Sign, Significance
>>> from kb import Variable
>>> a, to = Variable("a"), Variable("to")
>>> move = Significance("move", (Parameter("a"), Parameter("to")), CausalMatrix((), ((a, to),),
...                     procedural=True))
>>> kb = KnowledgeBase("A1", (Sign("move", significance=(move,)),), ())
>>> [(t.action, t.variables) for t in templates_of(kb)]
[('move', ('a', 'to'))]
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cached_property

from kb import Event, KnowledgeBase, Literal, Meaning, Parameter, SignLink, Variable


@dataclass(frozen=True)
class TemplateColumn:
    """A column of a procedural matrix: constant sign links and variables."""

    links: frozenset[str]
    variables: tuple[str, ...]

    def ground(self, binding: Mapping[str, str]) -> Event:
        if not self.links:
            return frozenset([binding[v] for v in self.variables])
        return self.links.union([binding[v] for v in self.variables])

    def bound_in(self, binding: Mapping[str, str]) -> bool:
        for v in self.variables:  # a loop, not all(): called for every candidate binding
            if v not in binding:
                return False
        return True


def _column(features: Iterable[object], owner: str) -> TemplateColumn | None:
    links: list[str] = []
    variables: list[str] = []
    for feature in features:
        if isinstance(feature, Variable):
            if feature.name not in variables:
                variables.append(feature.name)
        elif isinstance(feature, SignLink):
            # The link back to the sign that owns the significance is structural (the paper
            # requires one), not part of the fact the column states.
            if feature.name != owner:
                links.append(feature.name)
        elif isinstance(feature, Literal):
            links.append(str(feature.value))
    if not links and not variables:
        return None
    return TemplateColumn(frozenset(links), tuple(variables))


@dataclass(frozen=True)
class Template:
    """One way an action can be grounded: its parameters, conditions and effects.

    ``meaning`` is set for the planning agent's own meaning with its own matrix: such a template
    is only grounded with the planning agent as actor.
    """

    action: str
    parameters: tuple[Parameter, ...]
    conditions: tuple[TemplateColumn, ...]
    effects: tuple[TemplateColumn, ...]
    meaning: Meaning | None = None
    keep: frozenset[str] = frozenset()

    @cached_property
    def variables(self) -> tuple[str, ...]:
        """Variables to bind: parameters in order, then undeclared ones, sorted.

        A parameter no column uses is left unbound (its value would change nothing) unless it
        is in ``keep``: one that may name a member decides who the actor is.
        """
        used = {v for c in self.conditions + self.effects for v in c.variables}
        names = [p.name for p in self.parameters if p.name in used or p.name in self.keep]
        return tuple(names + sorted(used - set(names)))

    def binding_order(self, bound: frozenset[str] = frozenset()) -> tuple[str, ...]:
        """:attr:`variables` not in ``bound``, those the effects use first; within each group, one
        at a time, the one that completes the most condition columns given what is bound (ties in
        parameter order), so that conditions are checked, and bindings pruned, as early as
        possible (with ``?o`` bound: ``?o, ?p`` before ``?a, ?p``, one place per obstacle instead
        of every place per actor).

        Examples
        --------
        >>> from kb import Parameter
        >>> t = Template("destroy", (Parameter("a"), Parameter("o"), Parameter("p")),
        ...              (TemplateColumn(frozenset(), ("a", "p")), TemplateColumn(frozenset(), ("o", "p"))),
        ...              (TemplateColumn(frozenset(), ("a", "p")), TemplateColumn(frozenset({"empty"}), ("o",))))
        >>> t.binding_order(frozenset({"o"}))
        ('p', 'a')
        """
        order: list[str] = []
        done = set(bound)
        for group in (
            [v for v in self.variables if v in self.effect_variables and v not in bound],
            [v for v in self.variables if v not in self.effect_variables and v not in bound],
        ):
            while group:

                def completes(variable: str) -> int:
                    return sum(
                        1
                        for column in self.conditions
                        if variable in column.variables and set(column.variables) - {variable} <= done
                    )

                best = max(group, key=lambda v: (completes(v), -group.index(v)))
                order.append(best)
                done.add(best)
                group.remove(best)
        return tuple(order)

    @cached_property
    def types(self) -> Mapping[str, str | None]:
        return {p.name: p.type for p in self.parameters}

    @cached_property
    def effect_variables(self) -> frozenset[str]:
        return frozenset(v for c in self.effects for v in c.variables)


def templates_of(kb: KnowledgeBase) -> tuple[Template, ...]:
    templates: list[Template] = []
    for sign in sorted(kb.signs, key=lambda s: s.name):
        for significance in sign.significance:
            matrix = significance.matrix
            owner = significance.action
            templates.append(
                Template(
                    action=significance.action,
                    parameters=significance.parameters,
                    conditions=_columns(matrix.conditions, owner),
                    effects=_columns(matrix.effects, owner),
                )
            )
            for meaning in kb.own_meanings(significance.action):
                if meaning.matrix is None:
                    continue
                refined = {p.name: p for p in significance.parameters}
                refined.update({p.name: p for p in meaning.parameters})
                templates.append(
                    Template(
                        action=significance.action,
                        parameters=tuple(refined.values()),
                        conditions=_columns(meaning.matrix.conditions, owner),
                        effects=_columns(meaning.matrix.effects, owner),
                        meaning=meaning,
                    )
                )
    return tuple(templates)


def _columns(columns: Iterable[Iterable[object]], owner: str) -> tuple[TemplateColumn, ...]:
    result = []
    for features in columns:
        column = _column(features, owner)
        if column is not None:
            result.append(column)
    return tuple(result)


__all__ = ["Template", "TemplateColumn", "templates_of"]
