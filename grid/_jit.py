"""Numba import with the JIT cache kept out of site-packages and the work tree.

Every compiled grid module imports ``njit`` from here, so that ``NUMBA_CACHE_DIR`` is set before
numba reads its configuration.  The cache goes to ``$SIGNWORLD_CACHE_DIR/numba`` when that variable
is set, else ``$XDG_CACHE_HOME/signworld/numba``, else ``~/.cache/signworld/numba``; an explicit
``NUMBA_CACHE_DIR`` always wins.

Examples
--------
>>> from grid._jit import njit
>>> @njit(cache=True)
... def twice(x: int) -> int:
...     return 2 * x
>>> twice(21)
42
"""

from __future__ import annotations

import os
from pathlib import Path


def cache_dir() -> Path:
    """Directory used for compiled kernels (not created here; numba creates it on first write).

    Examples
    --------
    >>> cache_dir().name
    'numba'
    """
    explicit = os.environ.get("SIGNWORLD_CACHE_DIR")
    if explicit:
        return Path(explicit) / "numba"
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg else Path.home() / ".cache"
    return base / "signworld" / "numba"


# Must happen before the first `import numba` anywhere in the process to take effect.
os.environ.setdefault("NUMBA_CACHE_DIR", str(cache_dir()))

from numba import njit  # noqa: E402  (the environment above has to be set first)

__all__ = ["njit", "cache_dir"]
