"""Numba import with the JIT cache kept out of site-packages and the work tree.

Every compiled grid module imports ``njit`` from here, so that ``NUMBA_CACHE_DIR`` is set before
numba reads its configuration.  The cache goes to ``$SIGNWORLD_CACHE_DIR/numba`` when that variable
is set, else ``$XDG_CACHE_HOME/signworld/numba``, else ``~/.cache/signworld/numba``, in a subfolder
keyed on the kernel sources (:func:`source_key`); an explicit ``NUMBA_CACHE_DIR`` always wins.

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

import hashlib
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


KERNEL_SOURCES: tuple[str, ...] = ("_jit.py", "los.py", "search.py", "lian.py")


def source_key() -> str:
    """Short key of the state (size, mtime) of the files that define compiled kernels.

    numba checks only the defining file of a cached kernel, not the files of the kernels it
    inlines (LIAN inlines the heap and the line of sight); keying the cache folder on all kernel
    sources makes an edit of any of them recompile everything.

    Examples
    --------
    >>> len(source_key())
    12
    """
    digest = hashlib.sha1()
    here = Path(__file__).resolve().parent
    for name in KERNEL_SOURCES:
        path = here / name
        st = path.stat()
        digest.update(f"{path.name}:{st.st_size}:{st.st_mtime_ns};".encode())
    return digest.hexdigest()[:12]


# Must happen before the first `import numba` anywhere in the process to take effect.
os.environ.setdefault("NUMBA_CACHE_DIR", str(cache_dir() / source_key()))

import sys  # noqa: E402
from typing import Any, Callable  # noqa: E402



def _import_numba() -> Any:
    """``import numba`` without its import of scipy, which only checks scipy's version.

    scipy costs 25-50 ms to import and the grid kernels use nothing of it; the check is skipped
    by making ``import scipy`` fail while numba loads (the entry is removed right after, so
    later imports of scipy work).  Not done when scipy is loaded already or when
    ``SIGNWORLD_NUMBA_BLAS`` is set (programs that compile linear algebra with numba).
    """
    if "scipy" in sys.modules or os.environ.get("SIGNWORLD_NUMBA_BLAS"):
        import numba as loaded

        return loaded
    sys.modules["scipy"] = None  # type: ignore[assignment]  # `import` of a None entry raises ImportError
    try:
        import numba as loaded
    finally:
        del sys.modules["scipy"]
    return loaded


numba = _import_numba()  # the environment above has to be set first


def _skip_blas_probe() -> None:
    """Load numba's array-math registry without its BLAS probe, which imports ``scipy.linalg``.

    numba probes BLAS (``import scipy.linalg.cython_blas``, ~0.25 s) when it first sets up its
    CPU target, only to support ``np.dot`` and ``np.linalg`` inside compiled code.  The grid
    kernels use neither, so the probe is made to fail while the registry loads: a third of the
    start-up of a small plan.  Skipped when scipy.linalg is loaded already (nothing to save) or
    when ``SIGNWORLD_NUMBA_BLAS`` is set (for programs that also compile linear algebra).
    """
    if "scipy.linalg" in sys.modules or os.environ.get("SIGNWORLD_NUMBA_BLAS"):
        return
    key = "scipy.linalg.cython_blas"
    sys.modules[key] = None  # type: ignore[assignment]  # `import` of a None entry raises ImportError
    try:
        import numba.np.arraymath  # noqa: F401
    finally:
        del sys.modules[key]


_skip_blas_probe()


def njit(*args: Any, **kwargs: Any) -> Any:
    """``numba.njit`` that caches only functions of the installed ``grid`` package.

    numba keys its cache on the source file but pickles the module name: a kernel compiled while
    a file runs under another name (``python -m doctest grid/los.py``) would poison the cache of
    the normal import, so such runs compile without caching.
    """
    if args and callable(args[0]) and len(args) == 1 and not kwargs:
        return njit()(args[0])

    def decorate(func: Callable[..., Any]) -> Any:
        # The kernels touch no Python object; releasing the GIL lets the command line's main
        # thread act on Ctrl-C while a long search runs (engine.cli._run_interruptible).
        options = {"nogil": True, **kwargs}
        in_package = str(getattr(func, "__module__", "")).startswith("grid.")
        if not (in_package and os.path.isfile(func.__code__.co_filename)):
            options["cache"] = False
        return numba.njit(*args, **options)(func)

    return decorate


__all__ = ["njit", "cache_dir"]
