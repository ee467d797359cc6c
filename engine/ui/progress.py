"""A small rich progress bar for long runs (benchmarks, generating many tasks).

The bar goes to stderr and only appears when stderr is a terminal (or when forced), so piped
output and test logs stay clean.

Examples
--------
>>> total = 0
>>> for n in track(range(3), "adding", enabled=False):
...     total += n
>>> total
3
"""

from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator, Sized
from typing import TypeVar

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

T = TypeVar("T")


def track(
    iterable: Iterable[T],
    description: str,
    *,
    enabled: bool | None = None,
    total: int | None = None,
    console: Console | None = None,
) -> Iterator[T]:
    """Yield the items of ``iterable`` while a progress bar advances on stderr.

    Parameters
    ----------
    iterable
        The work items.
    description
        A few words shown left of the bar (``"planning tasks"``).
    enabled
        ``True`` forces the bar, ``False`` disables it, ``None`` (default) shows it only when
        stderr is a terminal.
    total
        Number of items, when ``iterable`` has no ``len``; without it the bar shows a count only.
    console
        Where to draw; a stderr console by default.

    Examples
    --------
    >>> list(track(["a", "b"], "letters", enabled=False))
    ['a', 'b']
    """
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        yield from iterable
        return
    if total is None and isinstance(iterable, Sized):
        total = len(iterable)
    progress = Progress(
        TextColumn("[progress.description]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        console=console if console is not None else Console(stderr=True),
        transient=True,
    )
    with progress:
        task = progress.add_task(description, total=total)
        for item in iterable:
            yield item
            progress.advance(task)


__all__ = ["track"]
