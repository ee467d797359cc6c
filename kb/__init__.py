"""The sign world model: signs, causal matrices, situations, agents' knowledge bases.

``kb`` knows nothing about files or grids: :mod:`signlang` builds these objects from ``.sign``
text, :mod:`engine` plans with them. :mod:`kb.graph` is the networkx hypergraph view and its
queries, :mod:`kb.serialize` the JSON round trip; their names are exported here too, imported on
first use so that ``import kb`` stays cheap (networkx takes a while to import). The rules that
make a world out of declarations are :mod:`kb.build`'s, the action hierarchy
:mod:`kb.hierarchy`'s, an agent's cognitive parameters :mod:`kb.params`' and the vocabulary of
path operators :mod:`kb.pathvocab`'s.
"""

from typing import Any

from kb.model import (
    ActionCall,
    AgentSpec,
    Capability,
    CausalMatrix,
    Circle,
    Column,
    Constraint,
    Equality,
    Feature,
    Geometry,
    KnowledgeBase,
    Literal,
    Meaning,
    Operator,
    Parameter,
    Pattern,
    Point,
    Polygon,
    Sign,
    Significance,
    SignLink,
    Value,
    Variable,
    WorkspaceObstacle,
    WorkspaceSpec,
    World,
)
from kb.situations import (
    Atom,
    Event,
    Situation,
    event,
    event_key,
    format_event,
    format_situation,
    situation,
)

_LAZY = {
    "SignGraph": "kb.graph",
    "operator_label": "kb.graph",
    "dumps": "kb.serialize",
    "loads": "kb.serialize",
    "world_from_json": "kb.serialize",
    "world_to_json": "kb.serialize",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'kb' has no attribute {name!r}")


__all__ = [
    "ActionCall",
    "Atom",
    "Equality",
    "Pattern",
    "event_key",
    "AgentSpec",
    "Capability",
    "CausalMatrix",
    "Circle",
    "Column",
    "Constraint",
    "Event",
    "Feature",
    "Geometry",
    "KnowledgeBase",
    "Literal",
    "Meaning",
    "Operator",
    "Parameter",
    "Point",
    "Polygon",
    "Sign",
    "SignLink",
    "Significance",
    "SignGraph",
    "Situation",
    "Value",
    "Variable",
    "World",
    "WorkspaceObstacle",
    "WorkspaceSpec",
    "dumps",
    "event",
    "format_event",
    "format_situation",
    "loads",
    "operator_label",
    "situation",
    "world_from_json",
    "world_to_json",
]
