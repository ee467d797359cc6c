"""Benchmark of ``signworld batch``: the overhead of running each task in its own limited process.

Two measurements, each A/B in the same run, interleaved when ``--rounds`` > 1:

* **Process pool.** A sweep of ``--tasks`` generated 5-agent tasks (5 agents, 10 obstacles,
  100 x 100, seeds 1..N), first with ``serial`` (one run at a time: the sum of its rows' wall times
  is the sum of the single-task times), then with ``process:2``. Target (issue 14): the
  ``process:2`` sweep takes at most 1.2 x (sum of single-task times) / 2.
* **LocalCluster start-up.** A short sweep on ``dask`` (an embedded LocalCluster) against the same
  sweep on ``process:2``: how much later the first row comes (the cluster's start, its workers'
  warm host processes). Target: at most 2 s. Skipped without ``distributed``.

Each sweep's time includes warming the batch process up (printed apart). The machine's load and
the CPU time of the runs are printed too: on a 2-core machine shared with other work,
``process:2`` cannot get two cores, and the ratio says more about the load than the executor.

Usage::

    python bench/bench_batch.py [--tasks 200] [--dask-tasks 10] [--rounds 1] [--no-dask]
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from engine.batch import job_rows, run_batch
from engine.batch_run import warm_up
from engine.batch_spec import Spec, parse_spec

TARGET_RATIO = 1.2
TARGET_DASK_STARTUP = 2.0


def _spec(tasks: int) -> Spec:
    text = f"[[generate]]\nagents = 5\nobstacles = 10\nsize = [100, 100]\nseeds = {{ first = 1, count = {tasks} }}\n"
    return parse_spec(text, "bench_batch.toml", base=Path.cwd())


def _sweep(spec: Spec, executor: str) -> tuple[float, list[dict[str, Any]]]:
    with tempfile.TemporaryDirectory(prefix="bench_batch_") as folder:
        started = time.perf_counter()
        outcome = run_batch(spec, Path(folder) / "out", executor=executor, progress=False)
        elapsed = time.perf_counter() - started
    if outcome.interrupted or len(outcome.rows) != len(spec.tasks):
        raise SystemExit(f"the {executor} sweep did not finish")
    return elapsed, list(outcome.rows)


def _cpu(rows: list[dict[str, Any]]) -> float:
    return sum(row["time_cpu"] or 0.0 for row in rows)


def _load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.1f} / {five:.1f} / {fifteen:.1f} on {os.cpu_count()} cores"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, default=200, help="generated tasks of the pool sweep (default 200)")
    parser.add_argument("--dask-tasks", type=int, default=10, help="tasks of the start-up sweep (default 10)")
    parser.add_argument("--rounds", type=int, default=1, help="repetitions, interleaved (median), default 1")
    parser.add_argument("--no-dask", action="store_true", help="skip the LocalCluster measurement")
    args = parser.parse_args()

    started = time.perf_counter()
    warm_up({"generate"})
    print(f"warm-up of the batch process (once): {time.perf_counter() - started:.2f} s; {_load()}")

    spec = _spec(args.tasks)
    ratios, serial_times, pool_times, sums = [], [], [], []
    for _ in range(args.rounds):
        serial, rows = _sweep(spec, "serial")
        single = sum(row["time_wall"] for row in rows)
        planning = sum(row["time_planning"] or 0.0 for row in rows)
        before = os.times()
        pool, pool_rows = _sweep(spec, "process:2")
        after = os.times()
        own = (after.user - before.user) + (after.system - before.system)
        solved = sum(row["outcome"] == "solved" for row in pool_rows)
        serial_times.append(serial)
        pool_times.append(pool)
        sums.append(single)
        ratios.append(pool / (single / 2))
        print(
            f"  round: serial sweep {serial:.1f} s (sum of single-task wall times {single:.1f} s, of planning "
            f"times {planning:.1f} s); process:2 sweep {pool:.1f} s, {solved}/{len(pool_rows)} solved; "
            f"ratio {pool / (single / 2):.2f}; CPU of the runs: serial {_cpu(rows):.1f} s, process:2 "
            f"{_cpu(pool_rows):.1f} s, of the batch process itself {own:.2f} s; {_load()}",
            flush=True,
        )
    ratio = statistics.median(ratios)
    print(
        f"process:2, {args.tasks} tasks of 5 agents: median sweep {statistics.median(pool_times):.1f} s against "
        f"(sum of single-task times) / 2 = {statistics.median(sums) / 2:.1f} s: ratio {ratio:.2f} "
        f"(target <= {TARGET_RATIO}: {'met' if ratio <= TARGET_RATIO else 'NOT met'})"
    )
    per_task = (statistics.median(serial_times) - statistics.median(sums)) / args.tasks
    print(
        f"serial: per-task overhead beyond the runs' own wall time {per_task * 1000:.1f} ms "
        f"(forking, the pipe, the results files, the progress loop)"
    )

    if args.no_dask:
        return
    if importlib.util.find_spec("distributed") is None:
        print("LocalCluster: skipped (distributed is not installed: pip install 'signworld[dask]')")
        return
    small = _spec(args.dask_tasks)
    added, firsts = [], {}
    for _ in range(args.rounds):
        timings = {executor: _timeline(small, executor) for executor in ("process:2", "dask")}
        for executor, timing in timings.items():
            firsts.setdefault(executor, []).append(timing)
        added.append(timings["dask"][0] - timings["process:2"][0])
        print(
            "  round: "
            + "; ".join(
                f"{executor}: first row after {first:.1f} s, all after {total:.1f} s, closed after {closed:.1f} s"
                for executor, (first, total, closed) in timings.items()
            )
            + f"; {_load()}",
            flush=True,
        )
    startup = statistics.median(added)
    print(
        f"LocalCluster: its first row comes {startup:.1f} s later than process:2's (the cluster's start and "
        f"its workers' warm host processes; target <= {TARGET_DASK_STARTUP:g} s: "
        f"{'met' if startup <= TARGET_DASK_STARTUP else 'NOT met'})"
    )


def _timeline(spec: Spec, executor: str) -> tuple[float, float, float]:
    """Seconds from the start to the first row, to the last row, and to the executor closed."""
    started = time.perf_counter()
    rows = job_rows(spec, spec.jobs(), executor)
    first = last = None
    for row in rows:
        if row is not None:
            last = time.perf_counter() - started
            first = last if first is None else first
    rows.close()
    assert first is not None and last is not None
    return first, last, time.perf_counter() - started


if __name__ == "__main__":
    main()
