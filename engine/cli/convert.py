"""``signworld convert DOMAIN.pddl PROBLEM.pddl [-o OUT.sign]``: a PDDL task as a ``.sign`` world.

The world written is the one ``signworld plan DOMAIN.pddl PROBLEM.pddl`` plans (see
docs/pddl.md): it ``check``s clean and plans to the same plan. Exit codes: 0 written, 1 bad input
(the PDDL diagnostic on stderr, or an output file that cannot be written).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

from engine.cli.program import EXIT_BAD_INPUT, EXIT_OK, UsageError


def register(subparsers: Any) -> None:
    """Add the ``convert`` sub-command.

    Examples
    --------
    >>> from engine.cli.program import build_parser
    >>> build_parser().parse_args(["convert", "d.pddl", "p.pddl", "-o", "w.sign"]).output
    'w.sign'
    """
    parser = subparsers.add_parser(
        "convert",
        help="write a PDDL domain and problem as an equivalent .sign world",
        description=(
            "Read a PDDL domain and problem (STRIPS, typing, negative preconditions, equality) and "
            "write the equivalent .sign world: one agent with a skill per action, ordered events, "
            "the initial state as facts. Default: to stdout."
        ),
    )
    parser.add_argument("domain", metavar="DOMAIN.pddl")
    parser.add_argument("problem", metavar="PROBLEM.pddl")
    parser.add_argument("-o", "--output", metavar="OUT.sign", help="write the world to this file")
    parser.set_defaults(func=run)


def _write_atomically(path: Path, text: str) -> None:
    # written beside the target, then renamed: a reader never sees half a file
    handle, partial = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as out:
            out.write(text)
        os.replace(partial, path)
    except OSError:
        Path(partial).unlink(missing_ok=True)
        raise


def run(args: argparse.Namespace) -> int:
    """Convert and write (see the module documentation for the exit codes)."""
    from signlang import SignError
    from signlang.pddl import load_pddl, sign_text

    if args.output is not None and not Path(args.output).resolve().parent.is_dir():
        raise UsageError(f"--output: the folder of {args.output} does not exist")
    try:
        world = load_pddl(args.domain, args.problem)
    except SignError as error:
        print(error.render(), file=sys.stderr)
        return EXIT_BAD_INPUT
    source = f"converted from {Path(args.domain).name} and {Path(args.problem).name} by signworld convert"
    text = sign_text(world, source=source)
    if args.output is None:
        sys.stdout.write(text)
        return EXIT_OK
    try:
        _write_atomically(Path(args.output), text)
    except OSError as error:
        raise UsageError(f"--output: cannot write {args.output}: {error.strerror}") from None
    return EXIT_OK
