"""The Dask executor of ``signworld batch``: the same runs, spread over a Dask cluster.

Imported only for ``--executor dask[:ADDRESS]`` (it needs ``distributed``, the ``signworld[dask]``
extra). Every job is submitted with ``pure=False``: Dask would otherwise take two identical
submissions (the same task and configuration run twice) for one and hand the first result back,
faking the timings.

A Dask worker has threads, so it never forks a run itself: runs are forked, with their limits,
by single-threaded *host* processes (:func:`engine.batch_run.host_main`), one per worker thread,
which the worker's plugin hands the jobs to.

* ``dask:ADDRESS`` connects to a running scheduler; each worker spawns its hosts
  (``python -m engine.batch_run``, warmed up for the sweep's task kinds) when the plugin is
  registered. The workers need signworld installed, and the spec's files at the same paths.
* ``dask`` starts an embedded :class:`distributed.LocalCluster` of one single-threaded worker per
  core. Its workers live in the batch process (``processes=False``: the runs are processes
  anyway, the workers only wait for them), and their hosts are forked from the batch process
  before the cluster starts, already warm: the cluster costs its own start only.
"""

from __future__ import annotations

import json
import logging
import os
import signal
import subprocess
import threading
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from typing import IO, Any, cast

from distributed import Client, LocalCluster, WorkerPlugin, as_completed, get_worker

from engine.batch_run import die_with_parent, empty_row, host_command, host_main, send_job
from engine.batch_spec import Job, SpecError

PLUGIN = "signworld-batch-hosts"


class _Host:
    """One host process serving one run at a time through a pair of pipes."""

    def __init__(
        self, jobs: IO[bytes], rows: IO[bytes], process: subprocess.Popen[bytes] | None = None, pid: int | None = None
    ) -> None:
        self.jobs, self.rows, self.process, self.pid = jobs, rows, process, pid

    @classmethod
    def spawn(cls, command: list[str]) -> _Host:
        process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        assert process.stdin is not None and process.stdout is not None
        return cls(process.stdin, process.stdout, process=process)

    @classmethod
    def fork(cls, others: Sequence[_Host]) -> _Host:
        """A host forked from this (warm, single-threaded) process."""
        jobs_read, jobs_write = os.pipe()
        rows_read, rows_write = os.pipe()
        parent = os.getpid()
        pid = os.fork()
        if pid == 0:
            try:
                os.close(jobs_write)
                os.close(rows_read)
                for other in others:  # or the other hosts would never see the end of their input
                    other.jobs.close()
                    other.rows.close()
                die_with_parent(parent)
                host_main((), os.fdopen(jobs_read, "rb"), os.fdopen(rows_write, "wb"))
            finally:
                os._exit(0)
        os.close(jobs_read)
        os.close(rows_write)
        return cls(os.fdopen(jobs_write, "wb"), os.fdopen(rows_read, "rb"), pid=pid)

    def run(self, job: Job) -> dict[str, Any] | None:
        """The row, or None when the host died (it is not reused then)."""
        try:
            send_job(self.jobs, job)
            line = self.rows.readline()
        except (OSError, ValueError):
            return None
        return json.loads(line) if line else None

    def close(self) -> None:
        """End the host; SIGTERM makes it kill its running child first (see ``host_main``)."""
        for stream in (self.jobs, self.rows):
            try:
                stream.close()
            except OSError:
                pass
        if self.process is not None:
            self.process.terminate()
            try:
                self.process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        elif self.pid is not None:
            try:
                os.kill(self.pid, signal.SIGTERM)
                os.waitpid(self.pid, 0)
            except (ProcessLookupError, ChildProcessError):
                pass


class _Pool:
    """Hosts, each taken by one run at a time."""

    _free: list[_Host]
    _all: list[_Host]
    _ready: threading.Condition
    # each pool says how it finds a host: a free one, a new one, or None when none is left
    _take: Callable[[], _Host | None]

    def run(self, job: Job) -> dict[str, Any]:
        host = self._take()
        row = host.run(job) if host is not None else None
        if row is None:
            if host is not None:
                with self._ready:
                    self._all.remove(host)
                    self._ready.notify_all()
                host.close()
            row = empty_row(job)
            row.update(outcome="crash", reason="the worker's host process died")
            return row
        assert host is not None  # a run without a host has no row
        with self._ready:
            self._free.append(host)
            self._ready.notify()
        return row

    def close(self) -> None:
        with self._ready:
            hosts, self._all, self._free = self._all, [], []
            self._ready.notify_all()
        for host in hosts:
            host.close()


class HostPool(_Pool, WorkerPlugin):
    """The plugin of a remote cluster's workers: each spawns its own hosts (one per thread, at
    once, warming up for the sweep's task kinds; more should more runs come at once)."""

    name = PLUGIN

    def __init__(self, kinds: Sequence[str] = (), algorithms: Sequence[str] = ()) -> None:
        # the state is made on the worker (setup): the plugin travels pickled, and a lock cannot
        self.command = host_command(kinds, algorithms)

    def _take(self) -> _Host | None:
        with self._ready:
            if self._free:
                return self._free.pop()
        host = _Host.spawn(self.command)
        with self._ready:
            self._all.append(host)
        return host

    def setup(self, worker: Any) -> None:
        self._ready = threading.Condition()
        self._all = [_Host.spawn(self.command) for _ in range(max(1, worker.state.nthreads))]
        self._free = list(self._all)

    def teardown(self, worker: Any) -> None:
        self.close()


class LocalHosts(_Pool, WorkerPlugin):
    """The plugin of an embedded LocalCluster's in-process workers: hosts forked from the batch
    process before the cluster starts, shared by its workers, closed by the batch process."""

    name = PLUGIN

    def __init__(self, count: int) -> None:
        self._ready = threading.Condition()
        self._all = []
        for _ in range(count):
            self._all.append(_Host.fork(self._all))
        self._free = list(self._all)

    def _take(self) -> _Host | None:
        # no new host can be forked now (the process has the cluster's threads): wait for one
        with self._ready:
            while not self._free and self._all:
                self._ready.wait()
            return self._free.pop() if self._free else None


def run_on_worker(job: Job) -> dict[str, Any]:
    """The task Dask runs: ``job`` on one of this worker's hosts."""
    started = time.perf_counter()
    pool = cast(_Pool, get_worker().plugins[PLUGIN])  # the plugin this module registered
    row = pool.run(job)
    row["worker_wall"] = round(time.perf_counter() - started, 6)
    return row


def start_client(address: str | None, plugin: HostPool | LocalHosts) -> tuple[Client, LocalCluster | None]:
    """A client of the scheduler at ``address`` (its workers get ``plugin``), or of a new in-process
    LocalCluster of one single-threaded worker per core when None."""
    if address is not None:
        try:
            client = Client(address, timeout="20s")
        except (OSError, TimeoutError, ValueError) as error:
            raise SpecError(f"--executor: cannot reach the Dask scheduler at {address}: {error}") from None
        client.register_plugin(plugin, name=PLUGIN)
        return client, None
    with warnings.catch_warnings():
        # "port 8787 is in use": the embedded cluster serves no dashboard (dashboard_address=None)
        warnings.simplefilter("ignore", UserWarning)
        cluster = LocalCluster(
            n_workers=os.cpu_count() or 1,
            threads_per_worker=1,
            processes=False,
            dashboard_address=None,
            silence_logs=logging.ERROR,
            memory_limit=0,
            plugins={plugin},
        )
    return Client(cluster), cluster


def dask_rows(jobs: Sequence[Job], address: str | None, tick: float = 0.25) -> Iterator[dict[str, Any] | None]:
    """The rows of ``jobs`` as they finish on the cluster; None every ``tick`` seconds without one.

    Without an address the caller has warmed this process up: the hosts are forked from it.
    """
    if address is None:
        plugin: HostPool | LocalHosts = LocalHosts(os.cpu_count() or 1)
    else:
        kinds = sorted({job.task.kind for job in jobs})
        algorithms = sorted({value for job in jobs for name, value in job.config.path if name == "algo"})
        plugin = HostPool(kinds, algorithms)
    client: Client | None = None
    cluster: LocalCluster | None = None
    futures: list[Any] = []
    try:
        client, cluster = start_client(address, plugin)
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
        if client is not None:
            if futures:
                client.cancel(futures)
            if cluster is None:  # a shared cluster: its workers' hosts go with the sweep
                try:
                    client.unregister_worker_plugin(PLUGIN)
                except Exception:  # noqa: BLE001 - a worker lost meanwhile: nothing left to stop
                    pass
            client.close()
        if cluster is not None:
            cluster.close()
        if isinstance(plugin, LocalHosts):
            plugin.close()


__all__ = ["HostPool", "LocalHosts", "dask_rows", "run_on_worker", "start_client"]
