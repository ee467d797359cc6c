"""Pausing the cyclic garbage collector while many small acyclic objects are made.

Building a large AST or world, or running one PMA search, allocates hundreds of thousands of small
objects that either all stay alive (parsing) or are freed by reference counting (search), so the
collections those allocations trigger only rescan the heap: about a third of the load time of a
10,000-sign world, and most of the planning time in a process that holds large grids and traces.
The collector's state is restored on exit, also on errors.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def collector_paused() -> Iterator[None]:
    """Disable the cyclic collector inside the block if it was enabled (re-entrant).

    Examples
    --------
    >>> with collector_paused():
    ...     gc.isenabled()
    False
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()
