"""Tiny knowledge bases that docstring examples and quick experiments share.

Examples
--------
>>> kb = one_mover()
>>> kb.agent, [sign.name for sign in kb.signs][-1]
('A1', 'move')
"""

from __future__ import annotations

from kb.model import (
    CausalMatrix,
    KnowledgeBase,
    Meaning,
    Operator,
    Parameter,
    Sign,
    Significance,
    Variable,
)


def one_mover() -> KnowledgeBase:
    """A1's knowledge of two places, ``X1`` and ``X4``, and of ``move(a, from, to)``, which it
    performs with the path operator ``theta``."""
    a, fr, to = Variable("a"), Variable("from"), Variable("to")
    move = Significance(
        "move",
        (Parameter("a", "agent"), Parameter("from", "place"), Parameter("to", "place")),
        CausalMatrix(((a, fr),), ((a, to),), procedural=True),
    )
    return KnowledgeBase(
        "A1",
        (
            Sign("agent"),
            Sign("place"),
            Sign("A1", isa=("agent",)),
            Sign("X1", isa=("place",)),
            Sign("X4", isa=("place",)),
            Sign("move", significance=(move,), meanings=(Meaning("A1", "move", operator=Operator("path", "theta")),)),
        ),
        (),
    )


__all__ = ["one_mover"]
