"""A state invariant found from the significances: where the planning agent is.

The case study's regression would otherwise keep goals that hold the agent in two places at
once: :func:`single_valued` finds, from the procedural matrices alone, the signs of which the
agent is at exactly one in every reachable state, so that such goals are pruned.
"""

from __future__ import annotations

from engine.astep import ActorRules
from engine.templates import Template, TemplateColumn


def single_valued(rules: ActorRules) -> frozenset[str] | None:
    """Signs ``D`` such that, in every state reached by actions, at most one event ``{me, x}``
    with ``x`` in ``D`` holds (``me`` the planning agent), provided the start has at most one.

    Found from the significances, nothing hard-coded: a pattern like ``?a, ?from => ?a, ?to``
    (a consumed condition and an effect that differ in one variable) proposes ``D`` = the
    candidates of those variables; it is kept only if every effect that can state ``{me, x}``
    comes with a condition ``{me, y}`` (``y`` in ``D``) that it consumes or restates. None
    when there is no such invariant. Regressed goals that hold two such events are
    unreachable (in the case study: A1 in two places at once).
    """
    me = rules.kb.agent
    proposals: list[frozenset[str]] = []
    for template in rules.templates:
        for condition in template.conditions:
            if condition.links or len(condition.variables) != 2:
                continue
            for effect in template.effects:
                if effect.links or len(effect.variables) != 2:
                    continue
                shared = set(condition.variables) & set(effect.variables)
                if len(shared) != 1 or condition in template.effects:
                    continue
                (subject,) = shared
                if not _may_be(rules, template, subject, me):
                    continue
                (before,) = set(condition.variables) - shared
                (after,) = set(effect.variables) - shared
                values = frozenset(rules.domain_of(template, before)) | frozenset(rules.domain_of(template, after))
                if values and not values & rules.agents and values not in proposals:
                    proposals.append(values)
    for values in sorted(proposals, key=lambda v: (len(v), sorted(v))):
        if _preserves(rules, values):
            return values
    return None


def _may_be(rules: ActorRules, template: Template, variable: str, value: str) -> bool:
    type_name = template.types.get(variable)
    return type_name is None or rules.has_type(value, type_name)


def _slot_values(rules: ActorRules, template: Template, column: TemplateColumn) -> list[frozenset[str] | None]:
    """Possible values of each slot of a column (None: any sign)."""
    slots: list[frozenset[str] | None] = [frozenset({link}) for link in sorted(column.links)]
    for variable in column.variables:
        type_name = template.types.get(variable)
        slots.append(None if type_name is None else frozenset(rules.domain(type_name)))
    return slots


def _preserves(rules: ActorRules, values: frozenset[str]) -> bool:
    me = rules.kb.agent
    for template in rules.templates:
        for effect in template.effects:
            slots = _slot_values(rules, template, effect)
            if len(slots) < 2:
                continue
            fits_me = [s is None or me in s for s in slots]
            fits_value = [s is None or bool(s & values) for s in slots]
            if not any(fits_me) or not any(fits_value):
                continue
            if len(slots) > 2 or all(fits_me) or all(fits_value):
                return False  # ambiguous roles: do not claim an invariant
            subject = 0 if fits_me[0] else 1
            if not _balanced(rules, template, effect, subject, values):
                return False
    return True


def _balanced(
    rules: ActorRules, template: Template, effect: TemplateColumn, subject: int, values: frozenset[str]
) -> bool:
    """Whether ``effect`` (its slot ``subject`` being the agent) consumes or restates a
    condition that puts the same subject at a value of ``values``."""
    features = [("link", link) for link in sorted(effect.links)] + [("var", v) for v in effect.variables]
    who = features[subject]
    for condition in template.conditions:
        slots = [("link", link) for link in sorted(condition.links)] + [("var", v) for v in condition.variables]
        if len(slots) != 2 or who not in slots:
            continue
        other = slots[1 - slots.index(who)]
        if other[0] == "link":
            possible = frozenset({other[1]})
        else:
            type_name = template.types.get(other[1])
            if type_name is None:
                continue
            possible = frozenset(rules.domain(type_name))
        if not possible <= values:
            continue
        if condition == effect or condition not in template.effects:
            return True
    return False


__all__ = ["single_valued"]
