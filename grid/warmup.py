"""The compiled grid kernels, made ready at once: what the first run after an install waits for.

numba compiles a kernel on its first call and keeps the result in the on-disk cache
(:mod:`grid._jit`); later processes only load it.  :func:`prepare` compiles (or loads) every
kernel the commands use, one after the other, reporting each, and :func:`prepare_for_terminal`
does that with a progress line on a terminal: ``signworld`` calls it before a command that plans,
so that the one-time compilation says what it is doing instead of looking like a hang.  The
line goes to stderr and only when stderr is a terminal, so pipelines, logs and tests that read
stderr never see it; with a warm cache nothing is printed and nothing extra is loaded.

Each kernel is compiled for one argument signature only (grids are always passed read-only, and
no kernel receives a literal constant, which numba would specialise on), so a kernel is compiled
once, whoever calls it.

Examples
--------
>>> done = []
>>> seconds = prepare(lambda k, n, name: done.append(name))
>>> done[:2]
['A* / Theta*', 'path validation']
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Callable
from typing import Any, TextIO

import numpy as np

from grid.blocking import _min_distance
from grid.cellsearch import cell_search_kernel
from grid.label import _edge_kernel, flood_labels_kernel, merge_freed_kernel
from grid.liansearch import lian_kernel
from grid.los import line_of_sight, los_kernel
from grid.query import GridPlanner, _warm_cell_search, _warm_lian
from grid.search import path_valid_kernel
from grid.smoothing import smooth_kernel

Report = Callable[[int, int, str], None]


def _grid() -> np.ndarray:
    tiny = np.zeros((2, 2), dtype=np.bool_)
    tiny.setflags(write=False)
    return tiny


def _labels() -> None:
    planner = GridPlanner(np.ones((2, 2), dtype=np.bool_))
    planner.label_all()
    planner.without(np.zeros((2, 2), dtype=np.bool_), [0, 1, 2, 3])


# (shown name, the kernels it makes ready, a tiny call with the argument types of real queries)
STEPS: tuple[tuple[str, tuple[Any, ...], Callable[[], object]], ...] = (
    ("A* / Theta*", (cell_search_kernel,), _warm_cell_search),
    ("path validation", (path_valid_kernel,), lambda: path_valid_kernel(_grid(), np.zeros((1, 2), np.int64), 0, 0.0)),
    ("LIAN", (lian_kernel,), lambda: _warm_lian(False)),
    ("LIAN smoothing", (smooth_kernel,), lambda: _warm_lian(True)),
    ("connectivity", (flood_labels_kernel, merge_freed_kernel), _labels),
    (
        "blocking obstacles",
        (_edge_kernel, _min_distance),
        lambda: (
            _edge_kernel(2, np.zeros(1, np.int64), np.ones(1, np.int64)),
            _min_distance(np.zeros((1, 2), np.int64), np.ones((1, 2), np.int64)),
        ),
    ),
    ("line of sight", (los_kernel,), lambda: line_of_sight(_grid(), (0, 0), (1, 1))),
)


def _cached(kernel: Any) -> bool:
    """Whether numba's disk cache holds a current compilation of ``kernel`` (an index written for
    the present source).  Unknown (a numba without this layout, caching off) counts as cached:
    then nothing is announced."""
    try:
        return bool(kernel._cache._cache_file._load_index())
    except Exception:  # noqa: BLE001 - numba internals: any surprise means "do not announce"
        return True


def cold_steps() -> list[str]:
    """Names of the steps whose kernels must be compiled (not only loaded) in this process.

    Examples
    --------
    >>> isinstance(cold_steps(), list)
    True
    """
    return [name for name, kernels, _ in STEPS if not all(k.signatures or _cached(k) for k in kernels)]


# Compiled by a second process while this one compiles the rest, when both are cold and the
# machine has a core to spare: LIAN is the other half of the compilation time.
HELPER_STEPS = ("LIAN", "LIAN smoothing")


def spare_core() -> bool:
    """Whether a second compiling process would find room: more than one CPU, and a one-minute
    load average (where the system keeps one) below the number of CPUs.

    A helper on a machine the other processes keep busy only shares the cores they leave: it
    then adds its own start (numba's import and its first compilation, about a second) to the
    work and makes the first run longer, not shorter. Measured on 2 cores, a first plan on an
    empty cache: under a load of 1.2, 9.3 s with the helper and 12.6 s without; under 2.5
    (:func:`prepare` alone), 31.6 s with it and 18.2 s without; under 3.0-3.2, 21.8 s and 21.0 s.

    Examples
    --------
    >>> isinstance(spare_core(), bool)
    True
    """
    cpus = os.cpu_count() or 1
    if cpus < 2:
        return False
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):  # pragma: no cover - a system without a load average
        return True
    return load < cpus


def _run_steps(names: list[str], report: Report | None, done: int, total: int) -> int:
    for name, _, call in STEPS:
        if name in names:
            if report is not None:
                report(done, total, name)
            call()
            done += 1
    return done


def prepare(report: Report | None = None, *, parallel: bool = True) -> float:
    """Compile or load every step's kernels now; ``report(k, n, name)`` before step ``k`` of ``n``.

    With ``parallel`` (and a core to spare: :func:`spare_core`), when the LIAN kernels are to be
    compiled, a child process compiles them into the shared cache while this one compiles the
    others; this process then loads them.  Returns the seconds spent.
    """
    t0 = time.perf_counter()
    names = [name for name, _, _ in STEPS]
    cold = set(cold_steps())
    helper = None
    if parallel and cold & set(HELPER_STEPS) and cold - set(HELPER_STEPS) and spare_core():
        helper = subprocess.Popen(
            [sys.executable, "-m", "grid.warmup", *HELPER_STEPS], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
        )
        names = [n for n in names if n not in HELPER_STEPS]
    done = _run_steps(names, report, 0, len(STEPS))
    if helper is not None:
        if report is not None:
            report(done, len(STEPS), "LIAN")
        helper.wait()
        # loads what the helper compiled (or compiles it here, should the helper have failed)
        _run_steps(list(HELPER_STEPS), None, done, len(STEPS))
    return time.perf_counter() - t0


def prepare_for_terminal(stream: TextIO | None = None) -> None:
    """:func:`prepare` with a progress line on ``stream`` (stderr) when some kernel has to be
    compiled and the stream is a terminal; nothing otherwise (the kernels then load on first use,
    as they always do)."""
    out = sys.stderr if stream is None else stream
    try:
        terminal = out.isatty()
    except (AttributeError, ValueError):
        terminal = False
    if not terminal or not cold_steps():
        return
    width = max(len(name) for name, _, _ in STEPS)

    def show(index: int, total: int, name: str) -> None:
        bar = "#" * index + "." * (total - index)
        out.write(f"\rsignworld: compiling the grid planners, once… [{bar}] {name:<{width}}")
        out.flush()

    seconds = prepare(show)
    out.write(
        f"\rsignworld: compiled the grid planners in {seconds:.1f} s (kept in the cache for later runs)"
        + " " * width
        + "\n"
    )
    out.flush()


__all__ = ["STEPS", "cold_steps", "prepare", "prepare_for_terminal", "spare_core"]


if __name__ == "__main__":  # the helper process of prepare(): compile the named steps
    _run_steps(sys.argv[1:], None, 0, len(STEPS))
