"""``signworld repl [FILE...]``: the interactive shell (scriptable through stdin)."""

from __future__ import annotations

import argparse
from typing import Any


def _run(args: argparse.Namespace) -> int:
    from engine.ui.repl import main

    interactive = None
    if args.script:
        interactive = False
    return main(args.files, interactive=interactive)


def register(subparsers: Any) -> None:
    """Add the ``repl`` sub-command."""
    parser = subparsers.add_parser(
        "repl",
        help="interactive shell: signs, beliefs, recognition, planning, trace, explanations",
        description=(
            "An interactive shell over a world. With a terminal: history and tab completion; "
            "otherwise (or with --script) commands are read from stdin, one per line. "
            "Type help inside for the commands."
        ),
    )
    parser.add_argument("files", nargs="*", metavar="FILE", help=".sign files to load first")
    parser.add_argument(
        "--script", action="store_true", help="read commands from stdin without a prompt even on a terminal"
    )
    parser.set_defaults(func=_run)
