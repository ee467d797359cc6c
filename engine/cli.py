"""The ``signworld`` command line: one entry point, one module per sub-command.

Each sub-command lives in ``engine/cmd_<name>.py`` and exposes ``register(subparsers)``, which adds
its parser and sets ``func`` (``args -> exit code``). Exit codes: 0 ok, 1 the input is wrong
(bad arguments, invalid ``.sign`` file), 2 no plan exists.
"""

from __future__ import annotations

import argparse
import atexit
import importlib
import os
import sys
from collections.abc import Sequence
from typing import NoReturn

COMMAND_MODULES: tuple[str, ...] = (
    "engine.cmd_check",
    "engine.cmd_fmt",
    "engine.cmd_path",
    "engine.cmd_plan",
    "engine.cmd_explain",
    "engine.cmd_generate",
    "engine.cmd_repl",
    "engine.cmd_batch",
)

EXIT_OK = 0
EXIT_BAD_INPUT = 1
EXIT_NO_PLAN = 2


class UsageError(Exception):
    """A command-line argument is wrong; the message names the argument."""


class ArgumentParser(argparse.ArgumentParser):
    """argparse with exit code 1 (bad input) instead of argparse's 2, which means "no plan" here."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="signworld",
        description="Behaviour and path planning for a coalition of cognitive robots.",
    )
    subparsers = parser.add_subparsers(
        dest="command", metavar="COMMAND", parser_class=ArgumentParser
    )
    subparsers.required = True
    for module_name in COMMAND_MODULES:
        importlib.import_module(module_name).register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; ``argv`` None means the command line of this process.

    Called as the program (``argv`` None: the ``signworld`` script, ``python -m engine.cli``) it
    ends the process itself, see :func:`exit_now`; called with a list it returns the exit code.
    """
    code = _run(argv)
    if argv is None:
        exit_now(code)
    return code


def _run(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except UsageError as error:
        print(f"signworld {args.command}: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        return 130


def exit_now(code: int) -> NoReturn:
    """End the process without the interpreter's teardown.

    Freeing numba's compiled code and the rest of the heap at exit takes ~0.4 s after a plan, a
    quarter of the whole command, and nothing depends on it: the exit handlers run and the
    standard streams are flushed, then the process leaves.
    """
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError, AttributeError):
            pass  # closed or broken pipe: nothing more can be written anyway
    os._exit(code)


if __name__ == "__main__":
    sys.exit(main())
