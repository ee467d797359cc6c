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
import types  # noqa: E402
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


@contextlib.contextmanager
def _llvm_calls_untimed() -> Iterator[None]:
    """A block whose calls into LLVM numba does not time.

    numba marks every call into LLVM with two events (llvmlite's lock callbacks), to report the
    time a compilation spent in LLVM in its metadata; loading a cached kernel makes thousands
    of such calls (listing the symbols of its code), a quarter of the load, for nothing: a
    kernel loaded from the cache has no metadata to record the time in. The callbacks are taken
    off for the load alone, which runs under numba's compiler lock (no compilation is timed
    meanwhile). Nothing changes should llvmlite's lock not look as expected.
    """
    ffi = sys.modules.get("llvmlite.binding.ffi")  # numba's import loaded it
    callbacks = getattr(getattr(getattr(ffi, "lib", None), "_lock", None), "_cblist", None)
    if not isinstance(callbacks, list):
        yield  # pragma: no cover - another llvmlite layout
        return
    taken = callbacks[:]
    callbacks.clear()
    try:
        yield
    finally:
        callbacks[:] = taken


def _lighter_numba_start() -> None:
    """Changes to how numba sets up its CPU target, for the start-up of every command.

    * Before loading a kernel from the disk cache numba "refreshes" its target: it imports and
      registers every implementation registry it has (``numba.np``, ``numba.typed``, random,
      polynomials, ...), a third of a second, which only a compilation needs: loaded machine code
      needs the runtime (NRT) alone.  The load is made to initialise just that; numba's compiler
      refreshes the target itself before any compilation, so a kernel compiled later (or a
      program's own numba code) finds everything registered.
    * That refresh probes BLAS (``import scipy.linalg.cython_blas``, ~0.25 s) to support
      ``np.dot`` and ``np.linalg`` in compiled code; the grid kernels use neither, so the probe is
      made to fail while the registries load (see :func:`_hidden`).
    * The load's calls into LLVM are not timed (:func:`_llvm_calls_untimed`).

    All are skipped, keeping numba's own behaviour, should its internals not look as expected.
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
        with self._guard_against_spurious_io_errors(), _llvm_calls_untimed():
            return self._load_overload(sig, target_context)

    def load_additional_registries(self: Any) -> None:
        _run_deferred_modules()  # what compiling registers, registered (see _environments_on_first_use)
        with _hidden("scipy.linalg.cython_blas"):
            load_registries(self)

    # deliberate replacements of numba's methods, for every numba user of this process (see above)
    cache.load_overload = load_overload  # type: ignore[method-assign]
    context.load_additional_registries = load_additional_registries  # type: ignore[method-assign]


_lighter_numba_start()


def _array_typing_without_numpy_ma() -> None:
    """numba types an array argument (the first call of a kernel with each kind of array) by
    first asking whether it is a ``numpy.ma.MaskedArray``, which numpy 2 imports on that first
    question (``np.ma``, ~20 ms of every command that runs a kernel). No masked array can exist
    before ``numpy.ma`` is loaded: until then arrays are typed without asking, as numba types
    them; after it, by numba's own function. Kept as numba does it should its layout differ."""
    try:
        from numba.core import errors, types
        from numba.core.typing.typeof import typeof_impl
        from numba.np.numpy_support import from_dtype, map_layout
    except ImportError:  # pragma: no cover - another numba layout
        return
    import numpy as np

    numbas: Callable[[Any, Any], Any] = typeof_impl.dispatch(np.ndarray)

    def typeof_array(val: Any, c: Any) -> Any:
        if "numpy.ma" in sys.modules:
            return numbas(val, c)
        try:
            dtype = from_dtype(val.dtype)
        except errors.NumbaNotImplementedError:
            raise errors.NumbaValueError(f"Unsupported array dtype: {val.dtype}") from None
        return types.Array(dtype, val.ndim, map_layout(val), readonly=not val.flags.writeable)

    typeof_array.numbas = numbas  # type: ignore[attr-defined]  # for the tests that compare the two
    typeof_impl.register(np.ndarray)(typeof_array)


_array_typing_without_numpy_ma()


class _RunOnFirstUse(types.ModuleType):
    """A module whose code runs when one of its attributes is first asked for; its ``__spec__``
    (which every ``import`` statement reads) and its ``__dict__`` (the namespace its code will
    fill) are given without running it. (signlang has a twin for lark's interegular: grid
    imports nothing of ours.)"""

    def __getattribute__(self, name: str) -> Any:
        if name in ("__spec__", "__dict__"):
            return super().__getattribute__(name)
        spec = super().__getattribute__("__spec__")
        object.__setattr__(self, "__class__", types.ModuleType)  # this method is not called again
        spec.loader.exec_module(self)
        return getattr(self, name)


def _run_deferred_modules() -> None:
    """Run the code of every module :func:`_environments_on_first_use` put off."""
    for module in list(sys.modules.values()):
        if type(module) is _RunOnFirstUse:
            getattr(module, "__name__")  # noqa: B009 - asking for any attribute runs it


def _environments_on_first_use() -> None:
    """Loading a cached kernel without importing the numba modules of the functions it inlines.

    Each compiled function, the kernel and every function of numba's it inlines (``np.empty``,
    ``np.zeros``, ``max``, ...), has an environment holding its module's namespace, which the
    cache rebuilds by importing that module: ``numba.np.arrayobj``, with numba's strings, for a
    first kernel (~40 ms). The namespace is read only by code that runs in Python's object mode
    and while compiling, never by a loaded kernel: a numba module not imported yet is given to
    the environment as the namespace its code will fill, and runs when first used, at the
    latest before anything is compiled (see :func:`_lighter_numba_start`).
    """
    try:
        from numba.core import environment
    except ImportError:  # pragma: no cover - another numba layout
        return
    rebuild: Callable[..., Any] = environment._rebuild_env
    existing: Callable[[str], Any] = environment.lookup_environment

    def rebuild_env(modname: str, consts: Any, env_name: str) -> Any:
        if modname.startswith("numba.") and modname not in sys.modules and existing(env_name) is None:
            parent, _, child = modname.rpartition(".")
            spec = importlib.util.find_spec(modname)
            if spec is not None and spec.loader is not None and parent in sys.modules:
                module = importlib.util.module_from_spec(spec)
                module.__class__ = _RunOnFirstUse
                sys.modules[modname] = module
                setattr(sys.modules[parent], child, module)  # as the import system does for a submodule
        return rebuild(modname, consts, env_name)

    # pickle refers to the function by its module and name, in the cache files numba writes and
    # reads: the same reference as numba's own, so that either reads the other's files
    rebuild_env.__module__, rebuild_env.__qualname__ = environment.__name__, rebuild.__qualname__
    environment._rebuild_env = rebuild_env


_environments_on_first_use()

# numba's runtime compiled to machine code, kept beside the kernels: one file per IR and compiler
RUNTIME_FOLDER = "signworld-runtime"


def _runtime_from_cache() -> None:
    """Load numba's runtime (NRT: reference counting and allocation, which every kernel calls)
    from the kernel cache's folder instead of compiling it in each process.

    numba compiles it from LLVM IR on the first kernel call of a process, loaded from the cache
    or not: a third of that first call (~45 ms). The machine code is kept as numba keeps a
    kernel's (object code and the bitcode later compilations link in), under a digest of all it
    depends on: numba's and llvmlite's versions, the target (triple, CPU, its features), the
    optimisation level and the IR itself, which is built each time (a millisecond) to be
    compared. A file that cannot be read or written is not an error: the runtime is compiled.
    """
    try:
        from numba.core import config
        from numba.core.runtime import nrtdynmod
    except ImportError:  # pragma: no cover - another numba layout
        return
    compile_runtime: Callable[[Any], Any] = nrtdynmod.compile_nrt_functions
    runtime_module: Callable[[Any], tuple[Any, Any]] | None = getattr(nrtdynmod, "create_nrt_module", None)
    if runtime_module is None:
        return  # pragma: no cover - another numba layout

    def compile_nrt_functions(context: Any) -> Any:
        import pickle

        codegen = context.codegen()
        optimisation = getattr(config, "OPT", None)
        if not all(hasattr(codegen, a) for a in ("magic_tuple", "unserialize_library")):
            return compile_runtime(context)  # pragma: no cover - another numba layout
        ir_module, library = runtime_module(context)
        digest = hashlib.sha256(
            repr((numba.__version__, sys.modules["llvmlite"].__version__, codegen.magic_tuple(), optimisation)).encode()
            + str(ir_module).encode()
        ).hexdigest()[:24]
        path = Path(getattr(config, "CACHE_DIR", "") or cache_dir()) / RUNTIME_FOLDER / f"{digest}.pickle"
        try:
            state = pickle.loads(path.read_bytes())
        except Exception:  # noqa: BLE001 - no file, or a damaged one (unpickling raises anything): compiled
            state = None
        if isinstance(state, tuple) and len(state) == 3 and state[1] == "object":
            return codegen.unserialize_library(state)
        library.enable_object_caching()
        library.add_ir_module(ir_module)
        library.finalize()
        _write_whole(path, pickle.dumps(library.serialize_using_object_code(), protocol=pickle.HIGHEST_PROTOCOL))
        return library

    nrtdynmod.compile_nrt_functions = compile_nrt_functions


def _write_whole(path: Path, data: bytes) -> None:
    """``data`` into ``path`` under a private name, then renamed: a concurrent reader never sees
    half a file; a folder that cannot be written leaves nothing."""
    partial = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        partial.write_bytes(data)
        os.replace(partial, path)
    except OSError:
        with contextlib.suppress(OSError):
            partial.unlink()


_runtime_from_cache()

# the names each cached library defines, kept beside the kernels under a digest of its bitcode
SYMBOLS_FOLDER = "signworld-symbols"


def _symbols_path(bitcode: bytes) -> Path:
    from numba.core import config

    digest = hashlib.sha256(bitcode).hexdigest()[:32]
    return Path(getattr(config, "CACHE_DIR", "") or cache_dir()) / SYMBOLS_FOLDER / f"{digest}.json"


def _read_symbols(path: Path) -> list[str] | None:
    """The names kept in ``path``; None when there is no such file or it is not a list of names."""
    import json

    try:
        names = json.loads(path.read_bytes())
    except (OSError, ValueError):
        return None
    if isinstance(names, list) and all(isinstance(name, str) for name in names):
        return names
    return None


def _bitcode_parsed_when_linked() -> None:
    """Load a cached kernel without parsing the bitcode kept for linking it into later code.

    numba's cache keeps, beside a kernel's machine code, its LLVM bitcode, which a later
    compilation links in when it calls the kernel; loading the kernel parses that bitcode (30 ms
    of the ten libraries a plan loads, a third of their load) only to list the names it defines,
    which numba's execution engine must know to find the kernel's entry points. The names are
    kept in a file beside the kernels under a digest of the bitcode (written by the first load
    that parses it), and the bitcode is parsed when something is linked against it, if ever
    (never in a command that only loads kernels). The library is otherwise made as numba makes
    it; a file that cannot be read or written is not an error: the bitcode is parsed then.
    """
    try:
        from numba.core import codegen as numba_codegen
    except ImportError:  # pragma: no cover - another numba layout
        return
    llvm = importlib.import_module("llvmlite.binding")  # numba's import loaded it
    library_class = getattr(numba_codegen, "CPUCodeLibrary", None)
    needed = ("_unserialize", "_get_module_for_linking", "enable_object_caching", "_set_compiled_object")
    if library_class is None or not all(hasattr(library_class, a) for a in needed + ("_finalize_final_module",)):
        return  # pragma: no cover - another numba layout
    unserialize: Callable[..., Any] = library_class._unserialize.__func__
    module_for_linking: Callable[[Any], Any] = library_class._get_module_for_linking

    def _unserialize(cls: Any, codegen: Any, state: Any) -> Any:
        name, kind, data = state
        known = getattr(getattr(codegen, "_engine", None), "_defined_symbols", None)  # the engine's names
        if kind != "object" or not isinstance(known, set):
            return unserialize(cls, codegen, state)
        object_code, bitcode = data
        path = _symbols_path(bitcode)
        names = _read_symbols(path)
        if names is None:
            library = unserialize(cls, codegen, state)  # parses the bitcode: its names, as numba lists them
            module = library._shared_module
            values = (module.functions, module.global_variables)
            defined = sorted({value.name for group in values for value in group if not value.is_declaration})
            import json

            _write_whole(path, json.dumps(defined).encode())
            return library
        library = codegen.create_library(name)
        library.enable_object_caching()
        library._set_compiled_object(object_code)
        library._signworld_bitcode = bitcode  # parsed by _get_module_for_linking, if ever
        library._finalize_final_module()
        known.update(names)  # what numba's load adds to them, from the bitcode
        return library

    def _get_module_for_linking(self: Any) -> Any:
        bitcode = self.__dict__.pop("_signworld_bitcode", None)
        if bitcode is not None and self._shared_module is None:
            self._shared_module = llvm.parse_bitcode(bitcode)
        return module_for_linking(self)

    # deliberate replacements of numba's methods, for every numba user of this process (see above)
    library_class._unserialize = classmethod(_unserialize)
    library_class._get_module_for_linking = _get_module_for_linking


_bitcode_parsed_when_linked()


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
