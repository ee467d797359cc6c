"""Diagnostics of the ``.sign`` language: ``FILE:LINE:COL: error: message``, source line, caret.

Examples
--------
>>> d = Diagnostic("w.sign", 1, 6, "undefined sign 'x'")
>>> print(d.render("sign x"))
w.sign:1:6: error: undefined sign 'x'
sign x
     ^
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field


@dataclass(frozen=True, order=True)
class Diagnostic:
    """One problem at a 1-based line and column of a file (line 0: the file as a whole).

    ``severity`` is ``"error"`` (the world is not loaded) or ``"warning"`` (it is, but probably
    not as meant); ``source`` is the source line, filled in for warnings, which outlive the run
    that read the file.

    Examples
    --------
    >>> print(Diagnostic("w.sign", 2, 1, "no goal", "warning", source="sign a").render())
    w.sign:2:1: warning: no goal
    sign a
    ^
    """

    filename: str
    line: int
    column: int
    message: str
    severity: str = "error"
    source: str | None = field(default=None, compare=False, repr=False)

    def header(self) -> str:
        if self.line <= 0:
            return f"{self.filename}: {self.severity}: {self.message}"
        return f"{self.filename}:{self.line}:{self.column}: {self.severity}: {self.message}"

    def render(self, source_line: str | None = None) -> str:
        """The header, then (when known) the source line and a caret under the column.

        Examples
        --------
        >>> print(Diagnostic("f", 2, 3, "oops").render("ab?d"))
        f:2:3: error: oops
        ab?d
          ^
        """
        if source_line is None:
            source_line = self.source
        if source_line is None or self.line <= 0:
            return self.header()
        line = source_line.rstrip("\r\n").expandtabs(1)
        caret = " " * max(self.column - 1, 0) + "^"
        return f"{self.header()}\n{line}\n{caret}"


class SignError(Exception):
    """Every diagnostic of a failed run; :meth:`render` shows them all with their source lines.

    Examples
    --------
    >>> error = SignError([Diagnostic("f", 1, 6, "undefined sign")], {"f": "sign a"})
    >>> print(error.render())
    f:1:6: error: undefined sign
    sign a
         ^
    """

    def __init__(
        self,
        diagnostics: Iterable[Diagnostic],
        sources: Mapping[str, str] | None = None,
        *,
        total: int | None = None,
    ) -> None:
        self.diagnostics: tuple[Diagnostic, ...] = tuple(diagnostics)
        #: how many problems were found; more than ``len(diagnostics)`` when the list was capped
        self.total = len(self.diagnostics) if total is None else total
        self._lines: dict[str, Sequence[str]] = {
            # Lines end at "\n" only, as for the lexer (str.splitlines also splits at \f, \x1c…).
            name: text.split("\n")
            for name, text in (sources or {}).items()
        }
        super().__init__(self.render())

    def source_line(self, diagnostic: Diagnostic) -> str | None:
        lines = self._lines.get(diagnostic.filename)
        if lines is None or not 1 <= diagnostic.line <= len(lines):
            return None
        return lines[diagnostic.line - 1]

    def render(self) -> str:
        return "\n".join(d.render(self.source_line(d)) for d in self.diagnostics)


__all__ = ["Diagnostic", "SignError"]
