"""The ``.sign`` language: parse, check and load sign world models; pretty-print them.

Examples
--------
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

from signlang.diagnostics import Diagnostic, SignError
from signlang.fmt import fmt, fmt_text
from signlang.loader import load, load_text
from signlang.parser import parse

__all__ = ["Diagnostic", "SignError", "fmt", "fmt_text", "load", "load_text", "parse"]
