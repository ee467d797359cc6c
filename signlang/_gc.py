"""Pausing the cyclic garbage collector while a large AST or world is built.

Parsing allocates hundreds of thousands of small objects that all stay alive, so every collection
the allocations trigger is wasted work (about a third of the load time of a 10,000-sign world).
Nothing built here forms reference cycles that need collecting, and the collector's state is
restored on exit, also on errors.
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
