"""Pausing the cyclic garbage collector while many small acyclic objects are made.

Building a large AST or world, or running one PMA search, allocates hundreds of thousands of small
objects that either all stay alive (parsing) or are freed by reference counting (search), so the
collections those allocations trigger only rescan the heap: about a third of the load time of a
10,000-sign world, and most of the planning time in a process that holds large grids and traces.
The collector's state is restored on exit, also on errors.

The pause is process-wide while it lasts (``gc`` has one switch): a program that embeds the
library and needs its own collections to run meanwhile (another thread making cycles, a
long-running host) turns it off for its calls with :func:`collector_pausing`.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar

# Per thread and per asyncio task: a caller's choice never leaks into another thread's calls.
_PAUSING: ContextVar[bool] = ContextVar("signworld_collector_pausing", default=True)


@contextmanager
def collector_pausing(enabled: bool) -> Iterator[None]:
    """Whether the library's calls made inside the block may pause the cyclic collector.

    ``collector_pausing(False)`` leaves ``gc`` as the caller set it (the calls are then slower,
    see the module documentation); the previous choice is restored on exit. It applies to the
    calls of the current thread (or asyncio task) only.

    Examples
    --------
    >>> with collector_pausing(False), collector_paused():
    ...     gc.isenabled()
    True
    """
    token = _PAUSING.set(enabled)
    try:
        yield
    finally:
        _PAUSING.reset(token)


@contextmanager
def collector_paused() -> Iterator[None]:
    """Disable the cyclic collector inside the block if it was enabled (re-entrant), unless the
    caller chose otherwise with :func:`collector_pausing`.

    Examples
    --------
    >>> with collector_paused():
    ...     gc.isenabled()
    False
    """
    enabled = gc.isenabled()
    if not _PAUSING.get():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()
