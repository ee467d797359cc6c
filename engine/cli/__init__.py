"""The ``signworld`` command line: :mod:`engine.cli.program` parses and dispatches, one module per
sub-command (``engine.cli.plan``, ``engine.cli.path``, ...). Importing the package imports none of
them: :func:`main` loads the program when it is called."""

from __future__ import annotations

from collections.abc import Sequence


def main(argv: Sequence[str] | None = None) -> int:
    """The ``signworld`` program (:func:`engine.cli.program.main`): run one command, ``argv``
    None meaning this process's command line (the program then ends the process itself)."""
    from engine.cli.program import main as program

    return program(argv)


__all__ = ["main"]
