"""Benchmark of the engine end to end: the case study and generated coalition tasks.

Prints, per task, the median wall time of ``plan_coalition`` (planning + simulation, the world
already loaded), the path-planner calls really run, the PMA runs and regressed goals expanded, and
whether the plan passed the simulation; then the case study as a process (``signworld plan``,
interpreter start included).

Targets (issue 4): case study end to end < 2 s; 5 agents / 10 obstacles on 100x100 < 1 s median;
20 agents / 50 obstacles on 256x256 < 10 s.

Each generated task runs in a fresh process with a time budget (``--timeout``), so one slow task
cannot stall the run; a task over budget is reported as such.

Usage::

    python bench/bench_engine.py            # the curve: 2/5/10/20/50 agents, 5/10/30/50/100 obstacles
    python bench/bench_engine.py --quick    # the three smallest tasks only
"""

from __future__ import annotations

import argparse
import multiprocessing
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "relocation.sign"

# (agents, obstacles, size)
CURVE = ((2, 5, 60), (5, 10, 100), (10, 30, 160), (20, 50, 256), (50, 100, 256))
TARGETS = {(5, 10, 100): 1.0, (20, 50, 256): 10.0}


def _measure(agents: int, obstacles: int, size: int, seed: int, repeat: int) -> dict[str, Any]:
    sys.path.insert(0, str(ROOT))
    import signlang
    from engine.coalition import plan_coalition
    from engine.generate import TaskSpec, generate_task

    plan_coalition(signlang.load([EXAMPLE]))  # compiled kernels and imports warm
    world = signlang.load_text(generate_task(TaskSpec(agents, obstacles, 2, (size, size), seed)), "bench.sign")
    times = []
    result = None
    for _ in range(repeat):
        start = time.perf_counter()
        result = plan_coalition(world)
        times.append(time.perf_counter() - start)
    assert result is not None
    return {"median": statistics.median(times), "success": result.success, "reason": result.reason,
            "messages": len(result.messages), **result.stats}


def _in_process(args: tuple[int, int, int, int, int], timeout: float) -> dict[str, Any] | None:
    context = multiprocessing.get_context("spawn")
    with context.Pool(1) as pool:
        job = pool.apply_async(_measure, args)
        try:
            return job.get(timeout=timeout)
        except multiprocessing.TimeoutError:
            pool.terminate()
            return None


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

    curve = CURVE[:3] if args.quick else CURVE
    print(f"{'agents':>6} {'obst':>5} {'size':>5} {'median s':>9} {'path calls':>10} {'cache hits':>10} "
          f"{'PMA runs':>8} {'expanded':>9} {'msgs':>5}  result")
    for agents, obstacles, size in curve:
        repeat = args.repeat if agents * obstacles <= 100 else 1
        row = _in_process((agents, obstacles, size, args.seed, repeat), args.timeout)
        head = f"{agents:>6} {obstacles:>5} {size:>5}"
        if row is None:
            print(f"{head} {'> ' + format(args.timeout, 'g'):>9}  over the time budget")
            continue
        target = TARGETS.get((agents, obstacles, size))
        verdict = "ok" if row["success"] else "FAILED: " + row["reason"][:100]
        if target is not None:
            verdict += f"  (target < {target:g} s: ratio {row['median'] / target:.1f})"
        print(f"{head} {row['median']:>9.2f} {row['path_calls']:>10} {row['path_cache_hits']:>10} "
              f"{row['pma_calls']:>8} {row['pma_expansions']:>9} {row['messages']:>5}  {verdict}", flush=True)

    times = _case_study(args.repeat)
    median = statistics.median(times)
    print(f"case study as a process (signworld plan --json): median {median:.2f} s over {len(times)} runs "
          f"(target < 2 s: ratio {median / 2.0:.2f})")


if __name__ == "__main__":
    main()
