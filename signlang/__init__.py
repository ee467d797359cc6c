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

import importlib.util
import sys
import types
from typing import Any

from signlang.diagnostics import Diagnostic, SignError


class _RunOnFirstUse(types.ModuleType):
    """A module whose code runs when one of its attributes is first asked for.

    Unlike :class:`importlib.util.LazyLoader`'s modules, reading ``__spec__`` (which every
    ``import`` statement does to a module found in ``sys.modules``) does not run it: ``import
    interegular`` alone costs nothing.
    """

    def __getattribute__(self, name: str) -> Any:
        if name == "__spec__":
            return super().__getattribute__(name)
        spec = super().__getattribute__("__spec__")
        object.__setattr__(self, "__class__", types.ModuleType)  # this method is not called again
        spec.loader.exec_module(self)
        return getattr(self, name)


def _interegular_on_first_use() -> None:
    """Make ``interegular`` (lark's optional extra, ~30 ms to import) load when first used.

    lark's lexer imports it at its own import, but uses it only to check the terminals of a
    grammar it analyses (the .sign grammar is strict: a collision is an error), never for one it
    loads from the grammar cache (:mod:`signlang.cache`), as every command after the first does.
    Nothing changes when it is loaded already or not installed; otherwise lark sees it installed
    and an analysis checks with it, as before.
    """
    if "interegular" in sys.modules:
        return
    spec = importlib.util.find_spec("interegular")
    if spec is None or spec.loader is None:
        return  # not installed: lark finds that out itself
    module = importlib.util.module_from_spec(spec)
    module.__class__ = _RunOnFirstUse
    sys.modules["interegular"] = module


_interegular_on_first_use()

# Imported on first use, so that reading a PDDL task (signlang.pddl) pays neither for the .sign
# parser nor for the checker. ``fmt`` and ``parse`` are functions of this package that share
# their names with modules of it: importing those modules must not replace the functions.
_LAZY = {
    "fmt": "signlang.fmt",
    "fmt_text": "signlang.fmt",
    "parse": "signlang.parser",
    "load": "signlang.loader",
    "load_text": "signlang.loader",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'signlang' has no attribute {name!r}")


class _Package(types.ModuleType):
    """The package module: a submodule import never hides the function of the same name."""

    def __setattr__(self, name: str, value: Any) -> None:
        if name in _LAZY and isinstance(value, types.ModuleType):
            self.__dict__.pop(name, None)  # looked up through __getattr__ again: the function
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


__all__ = ["Diagnostic", "SignError", "fmt", "fmt_text", "load", "load_text", "parse"]
