"""Benchmark of the engine end to end: the case study and generated coalition tasks.

Prints, per task, the median wall time of ``plan_coalition`` (planning + simulation, the world
already loaded), the path-planner calls really run, the PMA runs and regressed goals expanded, and
whether the plan passed the simulation; then the case study as a process (``signworld plan``,
interpreter start included).

Targets (issue 4): case study end to end < 2 s; 5 agents / 10 obstacles on 100x100 < 1 s median;
20 agents / 50 obstacles on 256x256 < 10 s.

The curve is the sweep ``bench/specs/engine_curve.toml``, run by ``signworld batch`` (serial: each
task in its own process forked from a warm one, with a time budget, ``--timeout``), so one slow
task cannot stall the run; a task over budget is reported as such.

Usage::

    python bench/bench_engine.py            # the curve: 2/5/10/20/50 agents, 5/10/30/50/100 obstacles
    python bench/bench_engine.py --quick    # the three smallest tasks only
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from engine.batch import run_batch
from engine.batch_spec import Spec, generated_id, load_spec

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "relocation.sign"
CURVE = ROOT / "bench" / "specs" / "engine_curve.toml"

# (agents, obstacles, size): seconds
TARGETS = {(5, 10, 100): 1.0, (20, 50, 256): 10.0}


def _curve(quick: bool, seed: int, timeout: float) -> Spec:
    spec = load_spec(str(CURVE))
    tasks = []
    for task in spec.tasks[:3] if quick else spec.tasks:
        assert task.generate is not None
        generate = replace(task.generate, seed=seed)
        tasks.append(replace(task, id=generated_id(generate), generate=generate))
    return replace(spec, tasks=tuple(tasks), limits=replace(spec.limits, time=timeout))


def _rows(spec: Spec, repeat: int) -> list[list[dict[str, Any]]]:
    """Each task's rows: every task once, then the small ones (agents x obstacles <= 100) again."""
    rounds = []
    for index in range(repeat):
        tasks = tuple(t for t in spec.tasks if index == 0 or t.generate.agents * t.generate.obstacles <= 100)
        with tempfile.TemporaryDirectory(prefix="bench_engine_") as folder:
            rounds.append(run_batch(replace(spec, tasks=tasks), Path(folder) / "out", executor="serial").rows)
    return [[row for rows in rounds for row in rows if row["task"] == task.id] for task in spec.tasks]


def _case_study(repeat: int) -> list[float]:
    command = [sys.executable, "-m", "engine.cli", "plan", str(EXAMPLE), "--json"]
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        completed = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, check=False)
        times.append(time.perf_counter() - start)
        if completed.returncode != 0:
            raise SystemExit(f"the case study failed: {completed.stderr.strip()}")
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="only the three smallest tasks")
    parser.add_argument("--repeat", type=int, default=3, help="runs per task (median), default 3")
    parser.add_argument("--timeout", type=float, default=300.0, help="seconds per task, default 300")
    parser.add_argument("--seed", type=int, default=1, help="generator seed, default 1")
    args = parser.parse_args()

    spec = _curve(args.quick, args.seed, args.timeout)
    print(
        f"{'agents':>6} {'obst':>5} {'size':>5} {'median s':>9} {'path calls':>10} {'cache hits':>10} "
        f"{'PMA runs':>8} {'expanded':>9} {'msgs':>5}  result"
    )
    for task, rows in zip(spec.tasks, _rows(spec, args.repeat)):
        generate = task.generate
        assert generate is not None
        head = f"{generate.agents:>6} {generate.obstacles:>5} {generate.size[0]:>5}"
        if rows[0]["time_planning"] is None:  # over the time budget, or worse
            print(f"{head}  {rows[0]['outcome']}: {rows[0]['reason']}")
            continue
        median = statistics.median(row["time_planning"] for row in rows)
        row, stats = rows[0], rows[0].get("stats", {})
        target = TARGETS.get((generate.agents, generate.obstacles, generate.size[0]))
        verdict = "ok" if row["outcome"] == "solved" else "FAILED: " + (row["reason"] or "")[:100]
        if target is not None:
            verdict += f"  (target < {target:g} s: ratio {median / target:.1f})"
        print(
            f"{head} {median:>9.2f} {stats['path_calls']:>10} {stats['path_cache_hits']:>10} "
            f"{stats['pma_calls']:>8} {row['expansions']:>9} {row['messages']:>5}  {verdict}",
            flush=True,
        )

    times = _case_study(args.repeat)
    median = statistics.median(times)
    print(
        f"case study as a process (signworld plan --json): median {median:.2f} s over {len(times)} runs "
        f"(target < 2 s: ratio {median / 2.0:.2f})"
    )


if __name__ == "__main__":
    main()
