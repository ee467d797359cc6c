"""``signworld fmt FILE... [--write | --check | --diff]``: the canonical layout of ``.sign`` files.

Without an option the canonical text goes to stdout; ``-`` as FILE reads standard input.
``--write`` rewrites each file atomically (a temporary file in the same folder, then
``os.replace``), through a symbolic link to the file it points to, keeping the file's mode and
its line endings (LF, CR LF or CR, as black and ruff do); a file that does not parse is left
untouched and the run exits 1. ``--check`` exits 1 and names the files that are not canonical;
``--diff`` prints a unified diff for each and exits 1 when there is one. Comments are kept (see
:mod:`signlang.fmt`); before writing, the output is re-parsed and must give the same model and
the same comments, or the file is not touched.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile
from pathlib import Path
from typing import Any

from engine.cli.program import EXIT_BAD_INPUT, EXIT_OK, UsageError


def register(subparsers: Any) -> None:
    """Add the ``fmt`` sub-command.

    Examples
    --------
    >>> from engine.cli.program import build_parser
    >>> build_parser().parse_args(["fmt", "--check", "a.sign"]).check
    True
    """
    parser = subparsers.add_parser(
        "fmt",
        help="print or rewrite .sign files in their canonical layout",
        description=(
            "Pretty-print .sign files in the canonical layout, comments kept. Default: to stdout; "
            "--write: rewrite the files in place (atomically); --check: exit 1 naming the files "
            "that are not canonical."
        ),
    )
    parser.add_argument("files", nargs="+", metavar="FILE", help=".sign files ('-': standard input)")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--write", action="store_true", help="rewrite the files in place")
    mode.add_argument("--check", action="store_true", help="only check that the files are canonical")
    mode.add_argument("--diff", action="store_true", help="print what would change as a unified diff")
    parser.set_defaults(func=run)


def write_atomically(path: Path, text: str) -> None:
    """Replace ``path``'s content by ``text`` so that readers see the old or the new file, whole.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "w.sign"
    >>> write_atomically(target, "sign a\\n"); target.read_text()
    'sign a\\n'
    """
    mode = path.stat().st_mode & 0o7777 if path.exists() else 0o644
    handle = tempfile.NamedTemporaryFile(
        "w",
        encoding="utf-8",
        dir=path.parent,
        prefix=f".{path.name}.",
        suffix=".tmp",
        delete=False,
        newline="\n",
    )
    try:
        with handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(handle.name, mode)
        os.replace(handle.name, path)
    except BaseException:
        Path(handle.name).unlink(missing_ok=True)
        raise


STDIN = "-"


def line_ending(text: str) -> str:
    r"""The text's line ending: that of its first line break (LF when it has none).

    Examples
    --------
    >>> line_ending("a\r\nb"), line_ending("a\rb"), line_ending("a")
    ('\r\n', '\r', '\n')
    """
    found = re.search("\r\n|\r|\n", text)
    return found.group() if found else "\n"


def _canonical(path: str) -> tuple[str, str]:
    """The file's text (exactly, line endings kept) and its canonical text, in the same line
    endings. ``-`` is standard input.

    Raises :class:`signlang.SignError` when the file cannot be read or formatted.
    """
    from signlang import Diagnostic, SignError
    from signlang.fmt import fmt_verified
    from signlang.loader import decode, normalize_newlines

    name = "<stdin>" if path == STDIN else path
    try:
        data = sys.stdin.buffer.read() if path == STDIN else Path(path).read_bytes()
    except OSError as error:
        raise SignError([Diagnostic(name, 0, 0, f"cannot read file: {error.strerror or error}")]) from None
    text = decode(data, name)
    del data  # a large file is not held twice
    out = fmt_verified(normalize_newlines(text), name)
    ending = line_ending(text)
    return text, out if ending == "\n" else out.replace("\n", ending)


def _diff(path: str, text: str, out: str) -> str:
    import difflib

    name = "<stdin>" if path == STDIN else path
    return "".join(
        difflib.unified_diff(
            text.splitlines(keepends=True),
            out.splitlines(keepends=True),
            f"{name} (original)",
            f"{name} (formatted)",
        )
    )


def run(args: argparse.Namespace) -> int:
    from signlang import SignError

    if args.files.count(STDIN) > 1:
        raise UsageError("FILE: standard input ('-') can be read once")
    if args.write and STDIN in args.files:
        raise UsageError("--write: standard input ('-') cannot be rewritten; leave out --write")
    status = EXIT_OK
    for path in args.files:
        try:
            text, out = _canonical(path)
        except SignError as error:
            print(error.render(), file=sys.stderr)
            status = EXIT_BAD_INPUT
            continue
        if args.check:
            if text != out:
                hint = "" if path == STDIN else f" (signworld fmt --write {path})"
                print(f"{'<stdin>' if path == STDIN else path}: not in canonical form{hint}", file=sys.stderr)
                status = EXIT_BAD_INPUT
        elif args.diff:
            if text != out:
                sys.stdout.write(_diff(path, text, out))
                status = EXIT_BAD_INPUT
        elif args.write:
            if text != out:
                # through a symbolic link to its target: the link stays a link
                write_atomically(Path(path).resolve(), out)
        else:
            sys.stdout.write(out)
    return status
