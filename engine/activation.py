"""Top-down activation (the S-step's walk down the action hierarchy, paper, section 5).

A planned ground action is executed by activating, level by level, the meanings of its action
down to the operators (``path lian(...)``, ``skill destroy``) that the agent really runs.
"""

from __future__ import annotations

from dataclasses import dataclass

from engine.ground import GroundAction, TypeQueries, type_queries
from kb import KnowledgeBase, Meaning, Operator
from kb.hierarchy import activation_path, operator_label  # an operator shown as .sign text writes it


@dataclass(frozen=True)
class Activated:
    """One level of a top-down activation: a meaning of an action with its bindings, or an operator.

    ``operator`` is None for the meaning levels; ``depth`` 0 is the planned action itself.
    """

    label: str
    operator: Operator | None
    action: str
    bindings: tuple[tuple[str, str], ...]
    depth: int


def expand(
    kb: KnowledgeBase,
    action: GroundAction,
    meaning: Meaning | None,
    *,
    types: TypeQueries | None = None,
) -> tuple[Activated, ...]:
    """The activation path of ``action`` down the action hierarchy to operators, pre-order.

    A decomposed meaning is expanded into its sub-actions (their parameters bound positionally to
    the call's arguments, variables substituted), each through the agent's own meaning for it
    whose ``where`` constraints hold. ``meaning`` None is a communication meaning: the path ends
    in a ``message`` operator addressed to the actor.

    Raises
    ------
    ValueError
        When a sub-action has no applicable own meaning, or decompositions form a cycle.

    Examples
    --------
    >>> from engine.ground import GroundAction
    >>> act = GroundAction("destroy", (("a", "A2"),), "A2", frozenset(), frozenset())
    >>> [a.label for a in expand(KnowledgeBase("A1", (), ()), act, None)]
    ['A2 destroy', 'message']
    """
    if meaning is None:
        message = Operator("message", "", (("to", action.actor), ("action", action.action)))
        return (
            Activated(f"{action.actor} {action.action}", None, action.action, action.bindings, 0),
            Activated("message", message, action.action, action.bindings, 1),
        )
    queries = types if types is not None else type_queries(kb)
    return tuple(
        Activated(operator_label(level.operator), level.operator, level.action, level.bindings, level.depth)
        if level.operator is not None
        else Activated(f"I {level.action}", None, level.action, level.bindings, level.depth)
        for level in activation_path(kb, action.action, action.bindings, meaning, queries)
    )


def top_down(kb: KnowledgeBase, action: GroundAction, meaning: Meaning | None) -> list[tuple[str, Operator | None]]:
    """``(label, operator)`` of each level of the activation path (see :func:`expand`).

    Examples
    --------
    >>> from engine.ground import GroundAction
    >>> act = GroundAction("destroy", (("a", "A2"),), "A2", frozenset(), frozenset())
    >>> [label for label, _ in top_down(KnowledgeBase("A1", (), ()), act, None)]
    ['A2 destroy', 'message']
    """
    return [(level.label, level.operator) for level in expand(kb, action, meaning)]


__all__ = ["Activated", "expand", "operator_label", "top_down"]
