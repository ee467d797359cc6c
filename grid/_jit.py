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


KERNEL_SOURCES: tuple[str, ...] = (
    "_jit.py",
    "los.py",
    "kernel.py",
    "cellsearch.py",
    "search.py",
    "smoothing.py",
    "liansearch.py",
)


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


# Must happen before the first `import numba` anywhere in the process to take effect: the imports
# below come after it on purpose.
os.environ.setdefault("NUMBA_CACHE_DIR", str(cache_dir() / source_key()))

import contextlib  # noqa: E402
import gc  # noqa: E402
import importlib.util  # noqa: E402
import sys  # noqa: E402
from collections.abc import Callable, Iterator  # noqa: E402
from typing import Any, TypeVar, cast  # noqa: E402


@contextlib.contextmanager
def _hidden(module: str) -> Iterator[None]:
    """A block in which ``import module`` fails (an entry of None in ``sys.modules``), removed
    afterwards so that later imports work.  Nothing is hidden when the module is loaded already
    (nothing to save) or when ``SIGNWORLD_NUMBA_BLAS`` is set (programs that compile linear
    algebra with numba)."""
    if module in sys.modules or os.environ.get("SIGNWORLD_NUMBA_BLAS"):
        yield
        return
    sys.modules[module] = None  # type: ignore[assignment]  # `import` of a None entry raises ImportError
    try:
        yield
    finally:
        del sys.modules[module]


# numba's configuration file, read from the working directory by numba's import (with PyYAML)
NUMBA_CONFIG_FILE = ".numba_config.yaml"


def _loaded_on_first_use(module: str) -> None:
    """Put ``module`` in ``sys.modules`` as a module whose code runs when one of its attributes is
    first asked for (:class:`importlib.util.LazyLoader`), unless it is loaded already; an importer
    that never asks for one never pays for it."""
    if module in sys.modules:
        return
    spec = importlib.util.find_spec(module)
    if spec is None or spec.loader is None:  # pragma: no cover - a Python without it
        return
    spec.loader = importlib.util.LazyLoader(spec.loader)
    loaded = importlib.util.module_from_spec(spec)
    sys.modules[module] = loaded
    spec.loader.exec_module(loaded)
    parent, _, name = module.rpartition(".")
    setattr(sys.modules[parent], name, loaded)  # as the import system does for a submodule


def _import_numba() -> Any:
    """``import numba`` without three imports the grid kernels do not need:

    * scipy, which numba imports only to check its version (25-50 ms);
    * PyYAML (~13 ms), which numba imports only to read a :data:`NUMBA_CONFIG_FILE` in the
      working directory: hidden only when there is no such file, so a configuration is still read;
    * :mod:`importlib.metadata` (20-40 ms with the email package it imports), which numba uses
      only to find the entry points of its extensions before a kernel first runs (see
      :func:`njit`): loaded on first use instead.
    """
    collecting = gc.isenabled()
    # numba's import makes ~100,000 objects that all stay alive: the cyclic collections they
    # trigger would only rescan them (~10 ms); paused as kb.gcpause does, which grid cannot import
    gc.disable()
    try:
        _loaded_on_first_use("importlib.metadata")
        with contextlib.ExitStack() as hiding:
            hiding.enter_context(_hidden("scipy"))
            if not os.path.isfile(NUMBA_CONFIG_FILE):
                hiding.enter_context(_hidden("yaml"))
            import numba as loaded
    finally:
        if collecting:
            gc.enable()
    return loaded


numba = _import_numba()  # the environment above has to be set first


def _lighter_numba_start() -> None:
    """Two changes to how numba sets up its CPU target, for the start-up of every command.

    * Before loading a kernel from the disk cache numba "refreshes" its target: it imports and
      registers every implementation registry it has (``numba.np``, ``numba.typed``, random,
      polynomials, ...), a third of a second, which only a compilation needs: loaded machine code
      needs the runtime (NRT) alone.  The load is made to initialise just that; numba's compiler
      refreshes the target itself before any compilation, so a kernel compiled later (or a
      program's own numba code) finds everything registered.
    * That refresh probes BLAS (``import scipy.linalg.cython_blas``, ~0.25 s) to support
      ``np.dot`` and ``np.linalg`` in compiled code; the grid kernels use neither, so the probe is
      made to fail while the registries load (see :func:`_hidden`).

    Both are skipped, keeping numba's own behaviour, should its internals not look as expected.
    """
    try:
        from numba.core import caching, cpu
        from numba.core.runtime import nrt
    except ImportError:  # pragma: no cover - another numba layout
        return
    cache = caching.Cache
    context = cpu.CPUContext
    if (
        not all(hasattr(cache, a) for a in ("load_overload", "_load_overload", "_guard_against_spurious_io_errors"))
        or not hasattr(context, "load_additional_registries")
        or not hasattr(nrt, "rtsys")
    ):
        return  # pragma: no cover
    load_registries: Callable[[Any], None] = context.load_additional_registries

    def load_overload(self: Any, sig: Any, target_context: Any) -> Any:
        nrt.rtsys.initialize(target_context)
        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)

    def load_additional_registries(self: Any) -> None:
        with _hidden("scipy.linalg.cython_blas"):
            load_registries(self)

    # deliberate replacements of numba's methods, for every numba user of this process (see above)
    cache.load_overload = load_overload  # type: ignore[method-assign]
    context.load_additional_registries = load_additional_registries  # type: ignore[method-assign]


_lighter_numba_start()


F = TypeVar("F", bound=Callable[..., Any])


def _no_extension_types() -> None:
    """A grid kernel's hook before it types its arguments: nothing to initialise (see :func:`njit`)."""


def njit(*, cache: bool = False) -> Callable[[F], F]:
    """``numba.njit`` (``nogil``) that caches only functions of the installed ``grid`` package.

    numba keys its cache on the source file but pickles the module name: a kernel compiled while
    a file runs under another name (``python -m doctest grid/los.py``) would poison the cache of
    the normal import, so such runs compile without caching.

    The decorated function keeps its annotated signature for type checkers (a numba dispatcher is
    called like the function it compiles); :func:`is_loaded` asks the dispatcher what it holds.

    Before a dispatcher first picks a kernel for its arguments, numba looks up the entry points
    of its extensions (which may add types): reading the metadata of every installed package,
    10 ms and the import of :mod:`importlib.metadata` on each start. The grid kernels take only
    arrays and numbers, so theirs skip that look-up; numba still makes it before it compiles
    anything (its target refresh), so compiled code sees every extension.
    """

    def decorate(func: F) -> F:
        # The kernels touch no Python object; releasing the GIL lets the command line's main
        # thread act on Ctrl-C while a long search runs (engine.cli._run_interruptible).
        in_package = str(getattr(func, "__module__", "")).startswith("grid.")
        keep = cache and in_package and os.path.isfile(func.__code__.co_filename)
        dispatcher = numba.njit(nogil=True, cache=keep)(func)
        dispatcher._compilation_chain_init_hook = _no_extension_types
        return cast(F, dispatcher)

    return decorate


def is_loaded(kernel: Callable[..., Any]) -> bool:
    """Whether a kernel made by :func:`njit` is compiled (or loaded from the cache) in this process.

    Examples
    --------
    >>> @njit()
    ... def thrice(x: int) -> int:
    ...     return 3 * x
    >>> is_loaded(thrice), thrice(2), is_loaded(thrice)
    (False, 6, True)
    """
    return bool(getattr(kernel, "signatures", ()))


__all__ = ["cache_dir", "is_loaded", "njit"]
