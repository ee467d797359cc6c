"""``signworld batch``: run a sweep of (task, configuration) jobs, keep their rows, report.

The pieces: :mod:`engine.batch_spec` reads the spec, :mod:`engine.batch_run` runs one job in its
own process within its limits, :mod:`engine.batch_dask` spreads jobs over a Dask cluster,
:mod:`engine.batch_report` prints the summary and draws the cactus plot. This module holds the
executors' choice, the results folder (:class:`ResultStore`) and the sweep (:func:`run_batch`).

The results folder gets ``results.jsonl`` and ``results.csv``, one row per job in both, each row
appended with a single write as soon as its run ends, so an interrupted sweep keeps whole rows
only. ``--resume`` reads them back (a torn last line is dropped) and runs the jobs without a row.
At the end (also after Ctrl-C) both files are rewritten in job order, so that the same sweep
gives the same files whatever the order the runs finished in.

Examples
--------
>>> parse_executor("process:3"), parse_executor("dask"), parse_executor("dask:tcp://h:8786")
(('process', 3, None), ('dask', 0, None), ('dask', 0, 'tcp://h:8786'))
"""

from __future__ import annotations

import csv
import gc
import io
import json
import os
from collections import deque
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from engine.batch_run import COLUMNS, SOLVED, Child, memory_problem, poll, row_text, start, warm_up
from engine.batch_spec import Job, Spec, SpecError

EXECUTORS = ("serial", "process", "dask")
JSONL = "results.jsonl"
CSV = "results.csv"
TICK = 0.25  # seconds between progress refreshes while nothing finishes


def parse_executor(text: str) -> tuple[str, int, str | None]:
    """``(kind, workers, address)`` of an ``--executor`` value; workers 0 = as many as cores.

    Examples
    --------
    >>> parse_executor("serial")
    ('serial', 1, None)
    >>> parse_executor("process:0")
    Traceback (most recent call last):
    ...
    engine.batch_spec.SpecError: --executor: process:N takes N >= 1, got '0'
    """
    kind, colon, rest = text.partition(":")
    if kind not in EXECUTORS:
        raise SpecError(f"--executor: expected serial, process[:N] or dask[:ADDRESS], got {text!r}")
    if kind == "serial":
        if colon:
            raise SpecError(f"--executor: serial takes no argument, got {text!r}")
        return "serial", 1, None
    if kind == "process":
        if not colon:
            return "process", os.cpu_count() or 1, None
        if not rest.isdigit() or int(rest) < 1:
            raise SpecError(f"--executor: process:N takes N >= 1, got {rest!r}")
        return "process", int(rest), None
    if colon and not rest:
        raise SpecError("--executor: dask:ADDRESS needs the scheduler's address (tcp://HOST:PORT)")
    return "dask", 0, rest or None


# ---- the results folder ------------------------------------------------------------------------


def _csv_line(row: Mapping[str, Any]) -> str:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(
        ["" if row.get(name) is None else row.get(name) for name in COLUMNS]
    )
    return buffer.getvalue()


def _header() -> str:
    return ",".join(COLUMNS) + "\n"


def _has_rows(path: Path, header_lines: int) -> bool:
    if not path.is_file():
        return False
    with open(path, encoding="utf-8", errors="replace") as handle:
        return sum(1 for _ in zip(range(header_lines + 1), handle)) > header_lines


class ResultStore:
    """``results.jsonl`` and ``results.csv`` in a folder, appended to one whole row at a time.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     store = ResultStore(Path(folder), resume=False)
    ...     store.append({"task": "t", "config": "c", "outcome": "solved"})
    ...     store.close()
    ...     sorted(ResultStore(Path(folder), resume=True).done)
    [('t', 'c')]
    """

    def __init__(self, folder: Path, *, resume: bool) -> None:
        self.folder = folder
        jsonl, table = folder / JSONL, folder / CSV
        if folder.exists() and not folder.is_dir():
            raise SpecError(f"--out: {folder} is not a folder")
        if not resume and (_has_rows(jsonl, 0) or _has_rows(table, 1)):  # an empty start may go again
            raise SpecError(
                f"--out: {folder} holds results already; add --resume to continue the sweep, or choose another folder"
            )
        if resume and table.exists() and not jsonl.exists():
            raise SpecError(f"--resume: {folder} has {CSV} but no {JSONL}, which the rows are read from")
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise SpecError(f"--out: cannot create {folder}: {error.strerror or error}") from None
        self.rows: list[dict[str, Any]] = self._read(jsonl) if resume else []
        # the CSV is rebuilt from the JSON lines: after a crash between the two writes they agree again
        self._replace(table, _header() + "".join(_csv_line(row) for row in self.rows))
        self._replace(jsonl, "".join(row_text(row) + "\n" for row in self.rows))
        flags = os.O_WRONLY | os.O_APPEND
        self._jsonl = os.open(jsonl, flags)
        self._csv = os.open(table, flags)

    @staticmethod
    def _read(path: Path) -> list[dict[str, Any]]:
        if not path.exists():
            return []
        rows = []
        with open(path, encoding="utf-8") as handle:
            for line in handle:
                if not line.endswith("\n"):
                    break  # torn by a crash mid-write: that run is simply run again
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:
                    break
                if isinstance(row, dict) and "task" in row and "config" in row:
                    rows.append(row)
        return rows

    def _replace(self, path: Path, text: str) -> None:
        """Write ``path`` whole: a temporary file beside it, then an atomic rename."""
        temporary = path.with_name(path.name + ".tmp")
        temporary.write_text(text, encoding="utf-8")
        os.replace(temporary, path)

    @property
    def done(self) -> set[tuple[str, str]]:
        return {(row["task"], row["config"]) for row in self.rows}

    def append(self, row: dict[str, Any]) -> None:
        # one os.write per file and row: a row is in a file whole or not at all
        os.write(self._jsonl, (row_text(row) + "\n").encode())
        os.write(self._csv, _csv_line(row).encode())
        self.rows.append(row)

    def close(self, order: Sequence[tuple[str, str]] = ()) -> None:
        """Close the files, rewritten with the rows of ``order`` first, in that order."""
        os.close(self._jsonl)
        os.close(self._csv)
        rank = {key: index for index, key in enumerate(order)}
        rows = sorted(self.rows, key=lambda row: rank.get((row["task"], row["config"]), len(rank)))
        self.rows = rows
        self._replace(self.folder / JSONL, "".join(row_text(row) + "\n" for row in rows))
        self._replace(self.folder / CSV, _header() + "".join(_csv_line(row) for row in rows))


# ---- executors ------------------------------------------------------------------------------


def _local_rows(jobs: Sequence[Job], workers: int) -> Iterator[dict[str, Any] | None]:
    """Up to ``workers`` children forked from this process at a time; None on a quiet tick."""
    pending = deque(jobs)
    running: list[Child] = []
    try:
        while pending or running:
            while pending and len(running) < workers:
                running.append(start(pending.popleft()))
            finished = poll(running, TICK)
            for child, row in finished:
                running.remove(child)
                yield row
            if not finished:
                yield None
    finally:
        for child in running:
            child.kill()


def _prepare_local(spec: Spec) -> None:
    """Warm this process up before it forks, and check that the memory limit can work."""
    algorithms = [value for config in spec.configs for name, value in config.path if name == "algo"]
    warm_up(spec.kinds, algorithms)
    problem = memory_problem(spec.limits.memory)
    if problem is not None:
        raise SpecError(f"--memory-limit: {problem}")
    # what the warm-up allocated is never collected again: the children do not copy the pages
    # that a collection would touch
    gc.freeze()


def job_rows(spec: Spec, jobs: Sequence[Job], executor: str) -> Iterator[dict[str, Any] | None]:
    """The rows of ``jobs`` on ``executor`` as they finish (None: nothing finished this tick)."""
    kind, workers, address = parse_executor(executor)
    if kind == "dask":
        try:
            from engine.batch_dask import dask_rows
        except ImportError:
            raise SpecError("--executor: dask needs the distributed package (pip install 'signworld[dask]')") from None
        if address is None:
            _prepare_local(spec)  # the embedded cluster's hosts are forked from this process
        return dask_rows(jobs, address, TICK)
    _prepare_local(spec)
    return _local_rows(jobs, workers)


# ---- the sweep ------------------------------------------------------------------------------


@dataclass(frozen=True)
class BatchOutcome:
    """What a sweep left: every row of its jobs (resumed ones included) and whether it finished."""

    rows: tuple[dict[str, Any], ...]
    ran: int
    interrupted: bool


def _progress(console: Console) -> Progress:
    # no refresh thread (auto_refresh off): the process forks children, which must not inherit a
    # thread holding the console's lock; the sweep's loop refreshes the bar every tick instead
    return Progress(
        TextColumn("[progress.description]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("[green]{task.fields[solved]} solved[/] [red]{task.fields[failed]} failed[/]"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=console,
        auto_refresh=False,
        transient=True,
    )


def run_batch(
    spec: Spec,
    out: Path,
    *,
    executor: str = "process",
    resume: bool = False,
    progress: bool | None = None,
    console: Console | None = None,
) -> BatchOutcome:
    """Run every job of ``spec`` without a row in ``out`` yet; rows go to ``out`` as they finish.

    Parameters
    ----------
    spec
        The sweep.
    out
        The results folder (created if needed); it must hold no results unless ``resume``.
    executor
        ``serial``, ``process[:N]`` or ``dask[:ADDRESS]`` (see :func:`parse_executor`).
    progress
        Show the progress bar (None: when the console is a terminal).
    console
        Where the bar goes (stderr by default).

    Raises
    ------
    SpecError
        A bad ``out``, ``executor`` or memory limit, before anything runs.
    """
    parse_executor(executor)  # a bad value fails before the folder is touched
    console = console if console is not None else Console(stderr=True)
    store = ResultStore(out, resume=resume)
    jobs = spec.jobs()
    done = store.done
    todo = [job for job in jobs if job.key not in done]
    interrupted = False
    ran = 0
    rows: Iterator[dict[str, Any] | None] | None = None
    bar = _progress(console)
    show = console.is_terminal if progress is None else progress
    try:
        rows = job_rows(spec, todo, executor) if todo else iter(())
        if show:
            bar.start()  # stopped only if started: stopping a bar never shown prints an empty line
        counts: dict[str, Any] = {"solved": 0, "failed": 0}
        task = bar.add_task("batch", total=len(todo), **counts)
        for row in rows:
            if row is not None:
                store.append(row)
                ran += 1
                counts["solved" if row["outcome"] == SOLVED else "failed"] += 1
                bar.update(task, advance=1, **counts)
            if show:
                bar.refresh()
    except KeyboardInterrupt:
        interrupted = True
    finally:
        try:
            if rows is not None and hasattr(rows, "close"):
                rows.close()  # kills the runs still going, closes a cluster
        finally:
            if show:
                bar.stop()
            store.close([job.key for job in jobs])
    keys = {job.key for job in jobs}
    return BatchOutcome(tuple(row for row in store.rows if (row["task"], row["config"]) in keys), ran, interrupted)


__all__ = ["BatchOutcome", "EXECUTORS", "ResultStore", "job_rows", "parse_executor", "run_batch"]
