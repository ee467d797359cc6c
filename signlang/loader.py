"""Reading ``.sign`` files into one :class:`kb.World`: decoding, includes, checks, build.

``include "common.sign"`` is resolved relative to the including file; a file reached twice is
read once (so diamonds are fine), a cycle and a missing file are diagnostics at the ``include``.
Statements of an included file count as if written where the include is (declaration order
matters for obstacle ids).

Examples
--------
>>> world = load_text('sign place\\nsign "place X1" : place { image { point(1, 2) } }')
>>> world.sign("place X1").geometry()
Point(x=1.0, y=2.0)
"""

from __future__ import annotations

import dataclasses
import errno
import itertools
import os
import stat
import zlib
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

import kb
from kb.gcpause import collector_paused
from signlang import ast
from signlang.check import Analyzer
from signlang.diagnostics import Diagnostic, SignError, lines_of
from signlang.parser import MAX_SYNTAX_ERRORS, _use_fast, parse, statement_chunks

MAX_ERRORS = MAX_SYNTAX_ERRORS  # per file and for every kind, as the parser caps syntax errors


def decode(data: bytes, filename: str) -> str:
    """UTF-8 text of a file (a leading BOM is dropped); :class:`SignError` at the first bad byte.

    Examples
    --------
    >>> decode(b"sign a", "f")
    'sign a'
    """
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        before = data[: error.start]
        line = before.count(b"\n") + 1
        column = len(before[before.rfind(b"\n") + 1 :].decode("utf-8", "replace")) + 1
        byte = data[error.start]
        raise SignError(
            [Diagnostic(filename, line, column, f"file is not UTF-8 text (byte 0x{byte:02x})")],
            {filename: data.decode("utf-8", "replace")},
        ) from None


class _NotRegular(OSError):
    """A device, a pipe or a socket: reading it may never end (``/dev/zero``) or block."""


def _read_regular(path: Path) -> bytes:
    """The bytes of a regular file; :class:`_NotRegular` for anything else, before reading.

    The file is opened without blocking (a FIFO would wait for a writer) and checked on the
    open descriptor, so a file swapped for a device between a check and the read cannot slip in.
    """
    descriptor = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    try:
        status = os.fstat(descriptor)
        if stat.S_ISDIR(status.st_mode):
            raise IsADirectoryError(errno.EISDIR, "is a directory", str(path))
        if not stat.S_ISREG(status.st_mode):
            raise _NotRegular("not a regular file")
        with os.fdopen(descriptor, "rb", closefd=False) as handle:
            return handle.read()
    finally:
        os.close(descriptor)


def normalize_newlines(text: str) -> str:
    r"""CR LF and a lone CR (old Mac files) end lines as LF does; lines and columns stay the same.

    Examples
    --------
    >>> normalize_newlines("a\rb\r\nc")
    'a\nb\nc'
    """
    return text.replace("\r\n", "\n").replace("\r", "\n") if "\r" in text else text


PIECE_CHARS = 1 << 23  # about how much of a file's text a streamed check holds (see _Reader._stream)


class _Packed:
    """A source text kept compressed, added a piece at a time; :meth:`text` gives it back.

    Examples
    --------
    >>> packed = _Packed()
    >>> packed.add("sign a\\n"); packed.add("sign b\\nsign c\\n", 7)
    >>> packed.text()
    'sign a\\nsign b\\n'
    """

    __slots__ = ("_packer", "_parts")
    _SLICE = 1 << 18  # characters encoded at a time: no whole bytes copy of a large text

    def __init__(self) -> None:
        self._packer = zlib.compressobj(1)  # the fastest level: most texts are never unpacked
        self._parts: list[bytes] = []  # as they come: joining them would copy them all once more

    def add(self, text: str, end: int | None = None) -> None:
        """Add ``text[:end]`` (all of it when ``end`` is None), a slice at a time: the part is
        never copied whole."""
        end = len(text) if end is None else end
        for start in range(0, end, self._SLICE):
            part = self._packer.compress(text[start : min(start + self._SLICE, end)].encode("utf-8", "surrogatepass"))
            if part:
                self._parts.append(part)

    def text(self) -> str:
        unpacker = zlib.decompressobj()
        data = [unpacker.decompress(part) for part in [*self._parts, self._packer.copy().flush()]]
        return b"".join([*data, unpacker.flush()]).decode("utf-8", "surrogatepass")


def _texts(sources: dict[str, str | _Packed], names: Iterable[str] | None = None) -> dict[str, str]:
    """The texts of the files ``names`` (None: all) among ``sources``, unpacked."""
    wanted = sources if names is None else {name: sources[name] for name in names if name in sources}
    return {name: value if isinstance(value, str) else value.text() for name, value in wanted.items()}


class _Broken(Exception):
    """A file of a streamed load does not parse: its statements must not count, and some of
    them may have been checked already (see :func:`_load`)."""


class _Reader:
    """Reads the files of a run, depth first through includes: their statements go to
    ``analyzer`` as they are parsed, a slice at a time, or, with no analyzer, are collected in
    :attr:`modules` (split at the includes) for one :class:`Analyzer` of them all."""

    def __init__(self, analyzer: Analyzer | None = None, broken: dict[str, SignError] | None = None) -> None:
        self.analyzer = analyzer
        # The syntax errors of a file, by its name, found by a streamed run before this one.
        self.broken = broken if broken is not None else {}
        self.modules: list[ast.Module] = []
        self.sources: dict[str, str | _Packed] = {}
        self.syntax: list[Diagnostic] = []
        self.other: list[Diagnostic] = []
        self.seen: set[Path] = set()
        self.kept: list[ast.Statement] = []  # the statements of the module being collected

    def read_path(self, path: Path, display: str, stack: tuple[Path, ...], at: Diagnostic | None) -> None:
        resolved = path.resolve()
        if resolved in stack:
            chain = " -> ".join([*(p.name for p in stack[stack.index(resolved) :]), resolved.name])
            assert at is not None  # a top-level path cannot be on the include stack
            self.other.append(Diagnostic(at.filename, at.line, at.column, f"include cycle: {chain}"))
            return
        if resolved in self.seen:
            return
        try:
            data = _read_regular(path)
        except FileNotFoundError:
            self._missing(display, at, "no such file")
            return
        except IsADirectoryError:
            self._missing(display, at, "is a directory")
            return
        except _NotRegular as error:
            self._missing(display, at, str(error))
            return
        except OSError as error:
            self._missing(display, at, error.strerror or str(error))
            return
        self.seen.add(resolved)
        try:
            text = decode(data, display)
        except SignError as error:
            self.syntax.extend(error.diagnostics)
            return
        del data  # the text is all that is needed: a large file is not held twice
        if self.analyzer is None:
            self.read_text(text, display, path.parent, stack + (resolved,))
            return
        held = [text]  # so that _stream holds the text alone and can let it go
        del text
        self._stream(held, display, path.parent, stack + (resolved,))

    def _stream(self, held: list[str], display: str, base: Path, stack: tuple[Path, ...]) -> None:
        """Check a file's text (which only ``held`` holds) as it is parsed, letting it go a piece
        at a time: the rest of the text after a statement boundary past :data:`PIECE_CHARS` is
        parsed as a text of its own, and the part before it, which no check reads again, is kept
        compressed for the diagnostics' source lines (few runs show one). So a large file's text
        is not held whole beside the world that grows from it."""
        text = normalize_newlines(held.pop())
        self.sources[display] = ""  # the place of the file among the sources; its text below
        if display in self.broken:
            self.sources[display] = text
            self.syntax.extend(self.broken[display].diagnostics)
            return
        packed = _Packed()
        line = 1  # the line number of the text's first line
        try:
            # lark numbers the lines of a text from 1 wherever it starts: only the fast parser
            # reads the rest of a file as a text of its own
            pieces = _use_fast(None)
            while True:
                cut = None
                for _, end, statements in statement_chunks(text, display, line=line):
                    for statement in statements:
                        self._take(statement, display, base, stack)
                    if pieces and end >= PIECE_CHARS and end < len(text):
                        cut = end
                        break
                if cut is None:
                    break
                packed.add(text, cut)
                line += text.count("\n", 0, cut)
                text = text[cut:]
        except SignError as error:
            if line == 1:  # else its lines count from a later piece: the fallback parses all
                self.broken[display] = error
            raise _Broken from None
        packed.add(text)
        self.sources[display] = packed

    def _missing(self, display: str, at: Diagnostic | None, why: str) -> None:
        if at is None:
            self.other.append(Diagnostic(display, 0, 0, f"cannot read file: {why}"))
        else:
            self.other.append(Diagnostic(at.filename, at.line, at.column, f"cannot include {display!r}: {why}"))

    def read_text(self, text: str, display: str, base: Path, stack: tuple[Path, ...]) -> None:
        text = normalize_newlines(text)
        self.sources[display] = text
        if display in self.broken:
            self.syntax.extend(self.broken[display].diagnostics)
            return
        if self.analyzer is not None:
            try:
                for _, _, statements in statement_chunks(text, display):
                    for statement in statements:
                        self._take(statement, display, base, stack)
            except SignError as error:
                self.broken[display] = error
                raise _Broken from None
            return
        try:
            module = parse(text, display, layout=False)  # comments matter to fmt only
        except SignError as error:
            self.syntax.extend(error.diagnostics)
            return
        for statement in module.statements:
            self._take(statement, display, base, stack)
        self._flush(display)

    def _take(self, statement: ast.Statement, display: str, base: Path, stack: tuple[Path, ...]) -> None:
        if not isinstance(statement, ast.Include):
            if self.analyzer is not None:
                self.analyzer.add(display, statement)
            else:
                self.kept.append(statement)
            return
        # Statements before the include keep their place, the included file's follow.
        self._flush(display)
        at = Diagnostic(display, statement.line, statement.column, "")
        target = base / statement.path
        shown = os.path.normpath(Path(display).parent / statement.path) if display != "<string>" else statement.path
        self.read_path(target, shown, stack, at)

    def _flush(self, display: str) -> None:
        if self.kept:
            self.modules.append(ast.Module(tuple(self.kept), filename=display))
            self.kept = []


def _load(read: Callable[[_Reader], None], warnings: list[Diagnostic] | None) -> kb.World:
    """Read the files with ``read`` and check them as one world.

    The statements are checked as they are parsed (see :meth:`Analyzer.add`), so that no file's
    whole syntax tree is ever held. A file that does not parse must not count at all, and the
    statements before its error were checked already: the files are then read again and checked
    as before streaming, all trees first (the syntax errors found are not looked for twice).
    """
    analyzer = Analyzer([])
    reader = _Reader(analyzer)
    try:
        read(reader)
        world = analyzer.finish()
    except _Broken:
        reader = _Reader(broken=reader.broken)
        read(reader)
        analyzer = Analyzer(reader.modules)
        world = analyzer.run()
    # Called with the collector paused: the reader and the analyzer go on return, before its
    # first pass after waking would scan every object made meanwhile.
    return _report(reader, analyzer, world, warnings)


def _report(reader: _Reader, analyzer: Analyzer, world: kb.World | None, warnings: list[Diagnostic] | None) -> kb.World:
    diagnostics = reader.syntax + reader.other + analyzer.diagnostics
    if not reader.syntax:
        diagnostics += analyzer.references
    if diagnostics or world is None:
        order = {name: index for index, name in enumerate(reader.sources)}
        diagnostics = sorted(set(diagnostics), key=lambda d: (order.get(d.filename, -1), d.line, d.column, d.message))
        raise SignError(_capped(diagnostics), _texts(reader.sources), total=len(diagnostics))
    if warnings is not None:
        found = sorted(analyzer.warnings)
        lines = {
            name: lines_of(text, (w.line for w in found if w.filename == name))
            for name, text in _texts(reader.sources, {w.filename for w in found}).items()
        }
        for warning in found:
            source = lines.get(warning.filename, {}).get(warning.line)
            warnings.append(dataclasses.replace(warning, source=source))
    return world


def _capped(diagnostics: Sequence[Diagnostic]) -> list[Diagnostic]:
    """At most :data:`MAX_ERRORS` diagnostics per file, whatever their kind, then one line that
    says how many more there are (a file with 20,000 undefined names shows 50 of them)."""
    shown: list[Diagnostic] = []
    for filename, group in itertools.groupby(diagnostics, key=lambda d: d.filename):
        items = list(group)
        shown.extend(items[:MAX_ERRORS])
        if len(items) > MAX_ERRORS:
            first = items[MAX_ERRORS]
            more = len(items) - MAX_ERRORS
            shown.append(
                Diagnostic(
                    filename,
                    first.line,
                    first.column,
                    f"too many errors; stopped after {MAX_ERRORS} ({more:,} more not shown)",
                )
            )
    return shown


def load(
    paths: str | os.PathLike[str] | Sequence[str | os.PathLike[str]], *, warnings: list[Diagnostic] | None = None
) -> kb.World:
    """Load one world from one ``.sign`` file or several (and the files they include): ``paths``
    is a path or a sequence of paths (a single string is one file name, not its characters).

    ``warnings``, when given, receives the warnings of a successful load (things that are
    allowed but rarely meant, see docs/signlang.md, *Warnings*), with their source lines.

    Raises
    ------
    SignError
        With every diagnostic of the run (syntax errors of every file, then the checks).

    Examples
    --------
    >>> world = load(["examples/relocation.sign"])  # doctest: +SKIP
    >>> world.agent_names  # doctest: +SKIP
    ('A1', 'A2')
    """
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    if not paths:
        raise SignError([Diagnostic("<command line>", 0, 0, "no .sign file given")])

    def read(reader: _Reader) -> None:
        for path in paths:
            reader.read_path(Path(path), str(path), (), None)

    with collector_paused():
        return _load(read, warnings)


def load_text(text: str, filename: str = "<string>", *, warnings: list[Diagnostic] | None = None) -> kb.World:
    """Load one world from ``.sign`` text; includes are relative to ``filename``'s folder;
    ``warnings`` as for :func:`load`.

    Examples
    --------
    >>> load_text("sign agent\\nagent A1 { at point(0, 0) }").agent("A1").position
    (0.0, 0.0)
    """
    base = Path(filename).parent if filename != "<string>" else Path.cwd()
    stack = (Path(filename).resolve(),) if filename != "<string>" else ()
    with collector_paused():
        return _load(lambda reader: reader.read_text(text, filename, base, stack), warnings)


__all__ = ["decode", "load", "load_text", "normalize_newlines"]
