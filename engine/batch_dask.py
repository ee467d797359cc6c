"""The Dask executor of ``signworld batch``: the same runs, spread over a Dask cluster.

Imported only for ``--executor dask[:ADDRESS]`` (it needs ``distributed``, the ``signworld[dask]``
extra). Without an address an embedded :class:`distributed.LocalCluster` is started (one
single-threaded worker per core); with one, the client connects to that scheduler, and the
workers need signworld installed. Every job is submitted with ``pure=False``: Dask would otherwise
take two identical submissions (the same task and configuration run twice) for one and return the
first result again, faking the timings.

A worker has threads, so it does not fork runs itself: each worker keeps warm host processes
(``python -m engine.batch_run``, one per task running at once), and the host forks one child per
run with the limits, as the local executors do (:mod:`engine.batch_run`).
"""

from __future__ import annotations

import json
import logging
import os
import signal
import subprocess
import threading
import time
from collections.abc import Iterator, Sequence
from typing import Any

from distributed import Client, LocalCluster, WorkerPlugin, as_completed, get_worker

from engine.batch_run import empty_row, host_command, send_job
from engine.batch_spec import Job, SpecError

PLUGIN = "signworld-batch-hosts"


class _Host:
    """One warm host process on a worker, serving one run at a time."""

    def __init__(self, command: list[str]) -> None:
        self.process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                        stderr=subprocess.DEVNULL)

    def run(self, job: Job) -> dict[str, Any] | None:
        """The row, or None when the host died (it is not reused then)."""
        assert self.process.stdin is not None and self.process.stdout is not None
        try:
            send_job(self.process.stdin, job)
            line = self.process.stdout.readline()
        except (BrokenPipeError, OSError):
            return None
        return json.loads(line) if line else None

    def close(self) -> None:
        # SIGTERM: the host kills its running child (see engine.batch_run.host_main) and leaves
        self.process.terminate()
        try:
            self.process.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()


class HostPool(WorkerPlugin):
    """A worker plugin that owns the worker's host processes.

    One host per worker thread starts with the worker (warming up for the sweep's task kinds
    while the cluster comes up); more are started should more runs come at once.
    """

    name = PLUGIN

    # the state is made on the worker (setup): the plugin travels pickled, and a lock cannot
    _free: list[_Host]
    _all: list[_Host]
    _lock: threading.Lock

    def __init__(self, kinds: Sequence[str] = (), algorithms: Sequence[str] = ()) -> None:
        self.command = host_command(kinds, algorithms)

    def setup(self, worker: Any) -> None:
        self._lock = threading.Lock()
        self._all = [_Host(self.command) for _ in range(max(1, worker.state.nthreads))]
        self._free = list(self._all)

    def teardown(self, worker: Any) -> None:
        with self._lock:
            hosts, self._all, self._free = self._all, [], []
        for host in hosts:
            host.close()

    def run(self, job: Job) -> dict[str, Any]:
        with self._lock:
            host = self._free.pop() if self._free else None
        if host is None:
            host = _Host(self.command)
            with self._lock:
                self._all.append(host)
        row = host.run(job)
        if row is None:
            with self._lock:
                self._all.remove(host)
            host.close()
            row = empty_row(job)
            row.update(outcome="crash", exit_code=None, reason="the worker's host process died")
            return row
        with self._lock:
            self._free.append(host)
        return row


def run_on_worker(job: Job) -> dict[str, Any]:
    """The task Dask runs: ``job`` on one of this worker's hosts."""
    started = time.perf_counter()
    row = get_worker().plugins[PLUGIN].run(job)
    row["worker_wall"] = round(time.perf_counter() - started, 6)
    return row


def start_client(address: str | None, hosts: HostPool | None = None) -> tuple[Client, LocalCluster | None]:
    """A client of the scheduler at ``address``, or of a new LocalCluster when None; the workers
    get the ``hosts`` plugin (a LocalCluster's as they start)."""
    if address is not None:
        try:
            client = Client(address, timeout="20s")
        except (OSError, TimeoutError, ValueError) as error:
            raise SpecError(f"--executor: cannot reach the Dask scheduler at {address}: {error}") from None
        if hosts is not None:
            client.register_plugin(hosts, name=PLUGIN)
        return client, None
    # The workers are started with Ctrl-C ignored (a disposition their interpreters keep): the
    # batch process alone handles it, and closes the cluster.
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        cluster = LocalCluster(n_workers=os.cpu_count() or 1, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR, memory_limit=0,
                               plugins=set() if hosts is None else {hosts})
    finally:
        signal.signal(signal.SIGINT, previous)
    return Client(cluster), cluster


def dask_rows(jobs: Sequence[Job], address: str | None, tick: float = 0.25) -> Iterator[dict[str, Any] | None]:
    """The rows of ``jobs`` as they finish on the cluster; None every ``tick`` seconds without one."""
    kinds = sorted({job.task.kind for job in jobs})
    algorithms = sorted({value for job in jobs for name, value in job.config.path if name == "algo"})
    client, cluster = start_client(address, HostPool(kinds, algorithms))
    futures: list[Any] = []
    try:
        futures = [client.submit(run_on_worker, job, pure=False) for job in jobs]
        job_of = {future.key: job for future, job in zip(futures, jobs)}
        pending = as_completed(futures)
        while not pending.is_empty():
            if not pending.has_ready():
                time.sleep(tick)
                yield None
                continue
            for future in pending.next_batch(block=False):
                try:
                    yield future.result()
                except Exception as error:  # the worker itself failed (lost, killed): one row says so
                    row = empty_row(job_of[future.key])
                    row.update(outcome="crash", reason=f"the Dask task failed: {type(error).__name__}: {error}")
                    yield row
    finally:
        if futures:
            client.cancel(futures)
        client.close()
        if cluster is not None:
            cluster.close()


__all__ = ["HostPool", "dask_rows", "run_on_worker", "start_client"]
