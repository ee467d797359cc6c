"""``signworld check FILE...``: load ``.sign`` files as one world and report what is wrong.

Exit 0 with a one-line summary (``relocation.sign: 22 signs, 2 agents, 7 obstacles``), or the
diagnostics on stderr and exit 1.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from engine.cli.program import EXIT_BAD_INPUT, EXIT_OK


def register(subparsers: Any) -> None:
    """Add the ``check`` sub-command.

    Examples
    --------
    >>> from engine.cli.program import build_parser
    >>> build_parser().parse_args(["check", "a.sign", "b.sign"]).files
    ['a.sign', 'b.sign']
    """
    parser = subparsers.add_parser(
        "check",
        help="check .sign files (one world) and summarise them",
        description=(
            "Parse and check the .sign files as one world (includes followed). Exit 0 and a "
            "summary when valid; every diagnostic on stderr and exit 1 otherwise."
        ),
    )
    parser.add_argument("files", nargs="+", metavar="FILE", help=".sign files making one world")
    parser.set_defaults(func=run)


def summary(files: list[str], world: Any) -> str:
    """``a.sign, b.sign: 22 signs, 2 agents, 7 obstacles`` (signs: common plus agent-specific).

    Examples
    --------
    >>> from signlang import load_text
    >>> summary(["w.sign"], load_text("sign agent\\nagent A1 { at point(1, 2) }"))
    'w.sign: 4 signs, 1 agent, 0 obstacles'
    """
    signs = len(world.signs) + sum(len(specific) for _, specific in world.specific)
    agents = len(world.agents)
    obstacles = len(world.workspace.obstacles) if world.workspace is not None else 0

    from kb.situations import counted

    return f"{', '.join(files)}: {counted(signs, 'sign')}, {counted(agents, 'agent')}, {counted(obstacles, 'obstacle')}"


def run(args: argparse.Namespace) -> int:
    from signlang import SignError, load
    from signlang.diagnostics import Diagnostic

    warnings: list[Diagnostic] = []
    try:
        world = load(args.files, warnings=warnings)
    except SignError as error:
        print(error.render(), file=sys.stderr)
        count = error.total
        print(f"signworld check: {count} error{'' if count == 1 else 's'}", file=sys.stderr)
        return EXIT_BAD_INPUT
    for warning in warnings:
        print(warning.render(), file=sys.stderr)
    print(summary(list(args.files), world))
    if warnings:
        count = len(warnings)
        print(f"signworld check: {count} warning{'' if count == 1 else 's'}", file=sys.stderr)
    return EXIT_OK
