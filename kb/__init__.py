"""The sign world model: signs, causal matrices, situations, agents' knowledge bases.

``kb`` knows nothing about files or grids: :mod:`signlang` builds these objects from ``.sign``
text, :mod:`engine` plans with them. :mod:`kb.graph` is the networkx hypergraph view and its
queries, :mod:`kb.serialize` the JSON round trip; their names are exported here too, imported on
first use so that ``import kb`` stays cheap (networkx takes a while to import). The rules that
make a world out of declarations are :mod:`kb.build`'s, the action hierarchy
:mod:`kb.hierarchy`'s, an agent's cognitive parameters :mod:`kb.params`' and the vocabulary of
path operators :mod:`kb.pathvocab`'s.
"""

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the names below, as the type checker sees them; loaded on first use
    from kb.graph import SignGraph, operator_label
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
    from kb.serialize import dumps, loads, world_from_json, world_to_json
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

# Every name is loaded on first use (PEP 562): a command that needs one module of the package
# (``signworld path`` reads kb.pathvocab's table) does not pay for the model's ~50 dataclasses,
# nor anyone for networkx (kb.graph) before the encoding is asked for. The modules that define
# the names, in the order they are looked in (kb.model imports kb.situations, the other two both).
_MODULES = ("kb.model", "kb.situations", "kb.serialize", "kb.graph")
_MISSING = object()


def __getattr__(name: str) -> Any:
    if name in __all__:
        import importlib

        for module in _MODULES:
            value = getattr(importlib.import_module(module), name, _MISSING)
            if value is not _MISSING:
                globals()[name] = value  # later look-ups skip this hook
                return value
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
