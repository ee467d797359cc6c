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

from collections.abc import Iterable, Mapping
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


_BLOCK = 1 << 16  # characters whose newlines lines_of counts at once


def lines_of(text: str, numbers: Iterable[int]) -> dict[int, str]:
    """The lines ``numbers`` (1-based; lines end at ``"\\n"`` only, as for the lexer) of
    ``text`` that exist, without splitting all of it: a diagnostic shows a few lines of a file
    that may have millions.

    Examples
    --------
    >>> lines_of("a\\nbc\\n", [2, 3, 4, 0])
    {2: 'bc', 3: ''}
    """
    found: dict[int, str] = {}
    line, start, length = 1, 0, len(text)  # ``start``: a position in line ``line``
    for number in sorted(set(numbers)):
        if number < 1:
            continue
        # whole blocks whose newlines stay before the line are skipped by counting them
        while start + _BLOCK < length:
            inside = text.count("\n", start, start + _BLOCK)
            if line + inside >= number:
                break
            line, start = line + inside, start + _BLOCK
        while line < number:  # then line by line, which leaves ``start`` at the line's first character
            end = text.find("\n", start)
            if end < 0:
                return found
            line, start = line + 1, end + 1
        end = text.find("\n", start)
        found[number] = text[start : end if end >= 0 else length]
    return found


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
        # The source lines of the diagnostics only: a file may have millions.
        self._lines: dict[str, dict[int, str]] = {
            name: lines_of(text, (d.line for d in self.diagnostics if d.filename == name))
            for name, text in (sources or {}).items()
        }
        super().__init__(self.render())

    def source_line(self, diagnostic: Diagnostic) -> str | None:
        """The source line of one of the diagnostics, if its file's text was given."""
        return self._lines.get(diagnostic.filename, {}).get(diagnostic.line)

    def render(self) -> str:
        return "\n".join(d.render(self.source_line(d)) for d in self.diagnostics)


__all__ = ["Diagnostic", "SignError", "lines_of"]
