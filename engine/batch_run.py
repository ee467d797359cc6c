"""One run of a ``signworld batch`` sweep, in its own process, within its limits.

:func:`start` forks a child from the current process (warmed by :func:`warm_up`, so the child
starts with the planners compiled and imported), lowers its address space to the memory limit
(``RLIMIT_AS``) and runs :func:`execute` there; the parent reads the child's row from a pipe and
kills it at the wall-clock limit (:func:`poll`). One runaway run is one ``timeout`` / ``memout`` row,
never the sweep's end. Forking needs a single-threaded parent: the local executors fork from the
``batch`` process itself (its progress bar refreshes from the same thread); a Dask worker, which
has threads, forks from a host process (``python -m engine.batch_run``, :func:`host_main`).

What a run computes, and the row it fills, is :mod:`engine.batch_rows` (re-exported here).
"""

from __future__ import annotations

import json
import math
import os
import pickle
import select
import signal
import struct
import sys
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

from engine.batch_rows import COLUMNS, OUTCOMES, SOLVED, empty_row, execute, rounded, row_text, warm_up
from engine.batch_spec import Job

# ---- the child process ----------------------------------------------------------------------


def mapped_bytes() -> int | None:
    """The address space this process maps now (Linux ``/proc/self/statm``), None elsewhere."""
    try:
        with open("/proc/self/statm", encoding="ascii") as handle:
            return int(handle.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return None


_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def die_with_parent(parent: int) -> None:
    """Ask Linux to kill this process when its parent dies, however the parent ends (ended by
    ``os._exit`` on Ctrl-C, killed): a run never outlives its sweep. Elsewhere a no-op (the CPU
    limit is the backstop there)."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:  # the parent died before the request: nobody would kill us
        os._exit(0)


def _child(job: Job, read_fd: int, write_fd: int, parent: int) -> None:
    """The forked child: limits, the run, the row to the pipe; it never returns."""
    payload = b""
    try:
        os.close(read_fd)
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # the batch process handles Ctrl-C and kills us
        die_with_parent(parent)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)  # nothing a run prints may garble the progress bar
        os.dup2(devnull, 2)
        import resource

        limit = job.limits.memory_bytes
        _, hard = resource.getrlimit(resource.RLIMIT_AS)
        if hard != resource.RLIM_INFINITY:
            limit = min(limit, hard)
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        # a backstop should the parent die and never kill us: CPU time never exceeds wall time here
        seconds = math.ceil(job.limits.time) + 1
        if resource.getrlimit(resource.RLIMIT_CPU)[1] == resource.RLIM_INFINITY:
            resource.setrlimit(resource.RLIMIT_CPU, (seconds, seconds + 1))
        payload = json.dumps(execute(job)).encode()
    except BaseException:  # noqa: BLE001 - a child must reach os._exit, whatever happened
        payload = b""
    finally:
        try:
            view = memoryview(payload)
            while view:
                view = view[os.write(write_fd, view) :]
        finally:
            os._exit(0)


@dataclass
class Child:
    """A running job: its process, the read end of its pipe, its wall-clock deadline."""

    job: Job
    pid: int
    fd: int
    started: float
    deadline: float
    buffer: bytearray = field(default_factory=bytearray)

    def _reap(self) -> tuple[int, Any]:
        os.close(self.fd)
        _, status, usage = os.wait4(self.pid, 0)
        return status, usage

    def _finish(self, row: dict[str, Any], usage: Any) -> dict[str, Any]:
        row["time_wall"] = rounded(time.perf_counter() - self.started)
        # CPU time of the run: on a shared machine, what the run cost apart from waiting for a core
        row["time_cpu"] = rounded(usage.ru_utime + usage.ru_stime)
        row["memory_mb"] = rounded(usage.ru_maxrss / 1024, 1)  # KiB on Linux
        return row

    def collect(self) -> dict[str, Any]:
        """The row, once the pipe is at its end."""
        status, usage = self._reap()
        try:
            row = json.loads(bytes(self.buffer)) if self.buffer else None
        except json.JSONDecodeError:
            row = None
        if not isinstance(row, dict):
            row = empty_row(self.job)
            if os.WIFSIGNALED(status):
                number = os.WTERMSIG(status)
                row.update(
                    outcome="crash",
                    exit_code=-number,
                    reason=f"the run died of signal {number} ({signal.Signals(number).name})",
                )
            else:
                row.update(
                    outcome="crash",
                    exit_code=os.waitstatus_to_exitcode(status),
                    reason="the run ended without a result",
                )
        return self._finish(row, usage)

    def kill(self) -> dict[str, Any]:
        """Stop the run now; its row says ``timeout``."""
        try:
            os.kill(self.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        _, usage = self._reap()
        row = empty_row(self.job)
        row.update(
            outcome="timeout", exit_code=-signal.SIGKILL, reason=f"over the time limit of {self.job.limits.time:g} s"
        )
        return self._finish(row, usage)


def start(job: Job) -> Child:
    """Fork the child that runs ``job``; call from a single-threaded process only."""
    read_fd, write_fd = os.pipe()
    started = time.perf_counter()
    deadline = time.monotonic() + job.limits.time
    parent = os.getpid()
    # Ctrl-C held back across the fork: one arriving while the interpreter runs its at-fork
    # handlers would be swallowed there ("Exception ignored in _releaseLock") and the sweep would
    # go on; held, it is delivered right after, in ordinary code
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    pid = os.fork()
    signal.pthread_sigmask(signal.SIG_SETMASK, mask)
    if pid == 0:
        _child(job, read_fd, write_fd, parent)
    os.close(write_fd)
    return Child(job, pid, read_fd, started, deadline)


def poll(children: Sequence[Child], timeout: float) -> list[tuple[Child, dict[str, Any]]]:
    """Wait up to ``timeout`` seconds; the children that finished (or ran out of time), with rows."""
    if not children:
        return []
    now = time.monotonic()
    wait = max(0.0, min([timeout, *(child.deadline - now for child in children)]))
    ready, _, _ = select.select([child.fd for child in children], [], [], wait)
    done: list[tuple[Child, dict[str, Any]]] = []
    now = time.monotonic()
    for child in children:
        if child.fd in ready:
            chunk = os.read(child.fd, 1 << 16)
            if chunk:
                child.buffer += chunk
            else:
                done.append((child, child.collect()))
        elif now >= child.deadline:
            done.append((child, child.kill()))
    return done


def run_isolated(job: Job) -> dict[str, Any]:
    """Run ``job`` in a child process and wait for its row (one run at a time)."""
    child = start(job)
    try:
        while True:
            for _, row in poll([child], 1.0):
                return row
    except BaseException:
        child.kill()
        raise


def memory_problem(limits_memory: int) -> str | None:
    """Why a memory limit cannot work here: below what this (warm) process already maps."""
    mapped = mapped_bytes()
    if mapped is not None and mapped >= limits_memory * 1024 * 1024:
        return (
            f"{limits_memory} MiB is less than a warm planner process maps already "
            f"({mapped // (1024 * 1024)} MiB of address space)"
        )
    return None


# ---- the host process of a Dask worker ------------------------------------------------------

_LENGTH = struct.Struct("<I")


def send_job(stream: Any, job: Job) -> None:
    data = pickle.dumps(job)
    stream.write(_LENGTH.pack(len(data)) + data)
    stream.flush()


def _read_exactly(stream: Any, size: int) -> bytes | None:
    data = stream.read(size)
    return data if data is not None and len(data) == size else None


def host_command(kinds: Iterable[str], algorithms: Iterable[str] = ()) -> list[str]:
    """The command line of a host process that warms up for ``kinds`` before serving jobs.

    Examples
    --------
    >>> host_command(["path", "generate"], ["lian"])[1:]
    ['-m', 'engine.batch_run', 'generate,path', 'lian']
    """
    return [sys.executable, "-m", "engine.batch_run", ",".join(sorted(kinds)), ",".join(sorted(algorithms))]


def host_main(argv: Sequence[str] = (), stdin: Any = None, stdout: Any = None) -> int:
    """Serve jobs read from ``stdin`` (length-prefixed pickles) with one row a line on ``stdout``.

    A Dask worker has threads, so it does not fork; its host, a plain single-threaded process,
    does, and keeps the planners warm between runs. ``argv``: the task kinds and path algorithms
    to warm up for at once (comma-separated), as :func:`host_command` writes them; other kinds
    are warmed up by their first job. The host ends at the end of its input.
    """
    source = stdin if stdin is not None else sys.stdin.buffer
    sink = stdout if stdout is not None else os.fdopen(os.dup(1), "wb")
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the worker's client decides when we stop
    # SIGTERM (the worker closing) leaves through run_isolated, which kills the running child
    signal.signal(signal.SIGTERM, lambda number, frame: sys.exit(0))
    os.dup2(2, 1)  # only rows go to the worker: anything else printed goes to stderr
    sys.stdout = sys.stderr
    kinds = [kind for kind in (argv[0].split(",") if argv else ()) if kind]
    warm_up(kinds, [name for name in (argv[1].split(",") if len(argv) > 1 else ()) if name])
    warmed: set[str] = set(kinds)
    while True:
        header = _read_exactly(source, _LENGTH.size)
        if header is None:
            return 0
        data = _read_exactly(source, _LENGTH.unpack(header)[0])
        if data is None:
            return 0
        job: Job = pickle.loads(data)
        if job.task.kind not in warmed:
            warm_up([job.task.kind], [value for name, value in job.config.path if name == "algo"])
            warmed.add(job.task.kind)
        problem = memory_problem(job.limits.memory)
        if problem is not None:
            row = empty_row(job)
            row.update(outcome="error", exit_code=1, reason=f"limits.memory: {problem}")
        else:
            row = run_isolated(job)
        sink.write(json.dumps(row).encode() + b"\n")
        sink.flush()


# engine.batch, engine.batch_dask and engine.batch_report import the row's names from here too
__all__ = [
    "COLUMNS",
    "OUTCOMES",
    "SOLVED",
    "Child",
    "die_with_parent",
    "empty_row",
    "execute",
    "host_command",
    "host_main",
    "mapped_bytes",
    "memory_problem",
    "poll",
    "row_text",
    "run_isolated",
    "send_job",
    "start",
    "warm_up",
]


if __name__ == "__main__":
    sys.exit(host_main(sys.argv[1:]))
