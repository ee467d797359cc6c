"""``signworld fmt FILE... [--write | --check]``: the canonical layout of ``.sign`` files.

Without an option the canonical text goes to stdout. ``--write`` rewrites each file atomically
(a temporary file in the same folder, then ``os.replace``); a file that does not parse is left
untouched and the run exits 1. ``--check`` exits 1 and names the files that are not canonical.
Comments are kept (see :mod:`signlang.fmt`); before writing, the output is re-parsed and must
give the same model and the same comments, or the file is not touched.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

from engine.cli import EXIT_BAD_INPUT, EXIT_OK


def register(subparsers: Any) -> None:
    """Add the ``fmt`` sub-command.

    Examples
    --------
    >>> from engine.cli import build_parser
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
    parser.add_argument("files", nargs="+", metavar="FILE", help=".sign files")
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--write", action="store_true", help="rewrite the files in place")
    mode.add_argument("--check", action="store_true", help="only check that the files are canonical")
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
        "w", encoding="utf-8", dir=path.parent, prefix=f".{path.name}.", suffix=".tmp",
        delete=False, newline="\n",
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


def _canonical(path: str) -> tuple[str, str]:
    """The file's text (exactly, line endings kept) and its canonical text.

    Raises :class:`signlang.SignError` when the file cannot be read or formatted.
    """
    from signlang import Diagnostic, SignError, fmt, parse
    from signlang.loader import decode

    try:
        data = Path(path).read_bytes()
    except OSError as error:
        raise SignError([Diagnostic(path, 0, 0, f"cannot read file: {error.strerror or error}")]) from None
    text = decode(data, path)
    module = parse(text, path)
    out = fmt(module)
    again = parse(out, path)
    if again != module or len(again.comments) != len(module.comments):
        raise SignError([Diagnostic(path, 0, 0, "formatting would change the model; file left as is")])
    return text, out


def run(args: argparse.Namespace) -> int:
    from signlang import SignError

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
                print(f"{path}: not in canonical form (signworld fmt --write {path})", file=sys.stderr)
                status = EXIT_BAD_INPUT
        elif args.write:
            if text != out:
                write_atomically(Path(path), out)
        else:
            sys.stdout.write(out)
    return status
