"""The ``.sign`` language: parse, check and load sign world models; pretty-print them.

Examples
--------
>>> from signlang import load_text
>>> world = load_text('''
... sign agent
... sign place
... sign "place X1" : place { image { point(5, 8) } }
... agent A1 : agent { at "place X1" }
... goal { A1, "place X1" }
... ''')
>>> world.agent("A1").position, [sorted(event) for event in world.goal]
((5.0, 8.0), [['A1', 'place X1']])
"""

from typing import Any

from signlang.diagnostics import Diagnostic, SignError
from signlang.fmt import fmt, fmt_text
from signlang.parser import parse

# the loader (and the checker's geometry) is imported on first use: a PDDL task does not need it
_LAZY = {"load": "signlang.loader", "load_text": "signlang.loader"}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'signlang' has no attribute {name!r}")


__all__ = ["Diagnostic", "SignError", "fmt", "fmt_text", "load", "load_text", "parse"]
