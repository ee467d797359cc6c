"""Benchmark of the grid planners on the MovingAI instances in ``../shared/bench``.

For every map and planner: solved count (beside the reference C++'s), median and max search time
(the planner's own ``time_s``, map already loaded, JIT warmed), median expansions, median length
ratio to Theta* on the same task, and the ratio of the median time to the reference figure of
``REFERENCE.md``; plus ``pathfinding``'s A* median when that package is importable.  ``--memory``
adds the peak memory of the heaviest LIAN query of each map, measured in a fresh child process.

Usage::

    python bench/bench_grid.py [--maps random,maze] [--planners astar,theta,lian30,lian45]
                               [--tasks N] [--with-w1] [--memory] [--bench-dir DIR]
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.table import Table

from grid.astar import astar
from grid.lian import lian
from grid.mapio import read_map
from grid.result import PathResult
from grid.theta import theta_star

MAPS: dict[str, str] = {"random": "random512_blocks25", "maze": "maze512_p16w4"}

# (solved, median time s, median expansions, length / Theta*) of the reference C++ planners,
# copied from ../shared/bench/REFERENCE.md (measured on a 2-core machine of the same class).
REFERENCE: dict[tuple[str, str], tuple[int, float, int, float]] = {
    ("random", "theta"): (20, 0.038, 10664, 1.000),
    ("random", "astar"): (20, 0.033, 20537, 1.048),
    ("random", "lian45"): (20, 0.00025, 196, 1.042),
    ("random", "lian30"): (20, 0.00031, 240, 1.041),
    ("random", "lian30w1"): (20, 1.89, 69116, 1.002),
    ("maze", "theta"): (20, 0.094, 38460, 1.000),
    ("maze", "astar"): (20, 0.104, 41097, 1.041),
    ("maze", "lian45"): (20, 0.69, 72166, 1.056),
    ("maze", "lian30"): (17, 0.14, 45899, 1.092),
    ("maze", "lian30w1"): (17, 0.92, 302951, 1.022),
}

# Targets of the issue: Theta* at most 2x the reference, LIAN (weight 2) 5 ms on random and no
# slower than the reference on the maze.
TARGETS: dict[tuple[str, str], float] = {
    ("random", "theta"): 0.077, ("maze", "theta"): 0.19,
    ("random", "lian30"): 0.005, ("random", "lian45"): 0.005,
    ("maze", "lian30"): 0.14, ("maze", "lian45"): 0.69,
}

Cell = tuple[int, int]
Planner = Callable[[np.ndarray, Cell, Cell], PathResult]

PLANNERS: dict[str, Planner] = {
    "astar": lambda g, s, t: astar(g, s, t),
    "theta": lambda g, s, t: theta_star(g, s, t),
    "lian30": lambda g, s, t: lian(g, s, t, alpha=30.0, delta=5, hweight=2.0),
    "lian45": lambda g, s, t: lian(g, s, t, alpha=45.0, delta=5, hweight=2.0),
    "lian30w1": lambda g, s, t: lian(g, s, t, alpha=30.0, delta=5, hweight=1.0),
}


@dataclass(frozen=True)
class Row:
    """Aggregated figures of one planner on one map."""

    map: str
    planner: str
    solved: int
    tasks: int
    median_s: float
    max_s: float
    median_expansions: float
    length_ratio: float | None


def read_tasks(path: Path, limit: int | None) -> list[tuple[Cell, Cell]]:
    """``(start, goal)`` pairs of a ``*.tasks.csv`` file (x = column, y = row)."""
    with path.open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    tasks = [((int(r["start_x"]), int(r["start_y"])), (int(r["goal_x"]), int(r["goal_y"]))) for r in rows]
    return tasks if limit is None else tasks[:limit]


def warm(grid: np.ndarray, planner: Planner) -> None:
    """Run a short real search so every kernel is compiled (or loaded from the cache) before timing."""
    free = np.argwhere(~grid)
    (y0, x0), (y1, x1) = free[0], free[min(len(free) - 1, 40)]
    planner(grid, (int(x0), int(y0)), (int(x1), int(y1)))


def run_planner(grid: np.ndarray, tasks: list[tuple[Cell, Cell]], planner: Planner, repeat: int = 1) -> list[PathResult]:
    """One result per task; with ``repeat > 1`` the fastest of the repeated (identical) searches,
    which filters out the noise of other processes on a shared machine."""
    warm(grid, planner)
    results = []
    for s, t in tasks:
        results.append(min((planner(grid, s, t) for _ in range(repeat)), key=lambda r: r.time_s))
    return results


def summarise(map_key: str, name: str, results: list[PathResult], theta: list[PathResult] | None) -> Row:
    times = [r.time_s for r in results]
    ratios = []
    if theta is not None:
        ratios = [r.length / t.length for r, t in zip(results, theta) if r.found and t.found and t.length > 0]
    return Row(map_key, name, sum(r.found for r in results), len(results), statistics.median(times), max(times),
               statistics.median(r.expansions for r in results), statistics.median(ratios) if ratios else None)


def pathfinding_median(grid: np.ndarray, tasks: list[tuple[Cell, Cell]]) -> tuple[float, float] | None:
    """Median A* search time and grid-building time of the ``pathfinding`` package, if installed."""
    try:
        from pathfinding.core.diagonal_movement import DiagonalMovement
        from pathfinding.core.grid import Grid
        from pathfinding.finder.a_star import AStarFinder
    except ImportError:
        return None
    matrix = (~grid).astype(int).tolist()
    finder = AStarFinder(diagonal_movement=DiagonalMovement.only_when_no_obstacle)
    search, build = [], []
    for s, t in tasks:
        t0 = time.perf_counter()
        pf_grid = Grid(matrix=matrix)
        t1 = time.perf_counter()
        finder.find_path(pf_grid.node(*s), pf_grid.node(*t), pf_grid)
        search.append(time.perf_counter() - t1)
        build.append(t1 - t0)
    return statistics.median(search), statistics.median(build)


def _rss_kib(field: str) -> int:
    with open("/proc/self/status") as handle:
        for line in handle:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    raise RuntimeError(f"{field} not in /proc/self/status")


def memory_probe(map_path: str, planner: str, start: Cell, goal: Cell) -> dict[str, Any]:
    """In this (fresh) process: peak RSS growth of one query, after the map is loaded and the JIT warm."""
    grid = read_map(map_path)
    warm(grid, PLANNERS[planner])
    # Reset the peak-RSS counter so that map parsing and compilation do not count.
    with open("/proc/self/clear_refs", "w") as handle:
        handle.write("5")
    base = _rss_kib("VmRSS")
    result = PLANNERS[planner](grid, start, goal)
    peak = _rss_kib("VmHWM")
    return {"query_mb": (peak - base) / 1024, "process_peak_mb": peak / 1024, "expansions": result.expansions,
            "found": result.found}


def measure_memory(map_path: Path, planner: str, start: Cell, goal: Cell) -> dict[str, Any]:
    cmd = [sys.executable, __file__, "--memory-probe", json.dumps([str(map_path), planner, start, goal])]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=os.environ.copy())
    return json.loads(out.stdout.strip().splitlines()[-1])


def fmt_time(seconds: float) -> str:
    return f"{seconds * 1000:.2f} ms" if seconds < 1 else f"{seconds:.2f} s"


def main(argv: list[str] | None = None) -> int:
    default_dir = Path(os.environ.get("SIGNWORLD_BENCH_DIR", Path(__file__).resolve().parents[2] / "shared" / "bench"))
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--maps", default="random,maze", help="comma list of: " + ", ".join(MAPS))
    parser.add_argument("--planners", default="astar,theta,lian30,lian45", help="comma list of: " + ", ".join(PLANNERS))
    parser.add_argument("--tasks", type=int, default=None, help="use only the first N tasks of each map")
    parser.add_argument("--with-w1", action="store_true", help="add LIAN alpha 30 hweight 1 (slow)")
    parser.add_argument("--repeat", type=int, default=1, help="time each task N times and keep the fastest")
    parser.add_argument("--memory", action="store_true", help="peak memory of the heaviest LIAN query per map")
    parser.add_argument("--bench-dir", type=Path, default=default_dir, help="folder with the .map and .tasks.csv files")
    parser.add_argument("--memory-probe", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.memory_probe:
        map_path, planner, start, goal = json.loads(args.memory_probe)
        print(json.dumps(memory_probe(map_path, planner, tuple(start), tuple(goal))))
        return 0
    maps = [m.strip() for m in args.maps.split(",") if m.strip()]
    planners = [p.strip() for p in args.planners.split(",") if p.strip()]
    if args.with_w1 and "lian30w1" not in planners:
        planners.append("lian30w1")
    for name, known, label in ((maps, MAPS, "--maps"), (planners, PLANNERS, "--planners")):
        unknown = [n for n in name if n not in known]
        if unknown:
            parser.error(f"{label}: unknown {', '.join(unknown)} (choose from {', '.join(known)})")
    if args.tasks is not None and args.tasks < 1:
        parser.error("--tasks: expected an integer >= 1")
    if args.repeat < 1:
        parser.error("--repeat: expected an integer >= 1")
    load_before = os.getloadavg()[0]

    console = Console(width=max(Console().width, 150))
    table = Table(title="signworld grid planners vs reference C++ (search time, map loaded, JIT warm)")
    for col in ("map", "planner", "solved (ref)", "median", "max", "med. exp. (ref)", "len/Theta* (ref)",
                "median / ref", "target"):
        table.add_column(col, justify="right" if col not in ("map", "planner") else "left")
    notes: list[str] = []
    for map_key in maps:
        map_path = args.bench_dir / f"{MAPS[map_key]}.map"
        grid = read_map(map_path)
        tasks = read_tasks(args.bench_dir / f"{MAPS[map_key]}.tasks.csv", args.tasks)
        theta = run_planner(grid, tasks, PLANNERS["theta"], args.repeat)
        for name in planners:
            results = theta if name == "theta" else run_planner(grid, tasks, PLANNERS[name], args.repeat)
            row = summarise(map_key, name, results, theta)
            ref = REFERENCE.get((map_key, name))
            target = TARGETS.get((map_key, name))
            table.add_row(
                map_key, name,
                f"{row.solved}/{row.tasks}" + (f" ({ref[0]})" if ref else ""),
                fmt_time(row.median_s), fmt_time(row.max_s),
                f"{row.median_expansions:,.0f}" + (f" ({ref[2]:,})" if ref else ""),
                (f"{row.length_ratio:.3f}" if row.length_ratio is not None else "-") + (f" ({ref[3]:.3f})" if ref else ""),
                f"{row.median_s / ref[1]:.2f}x" if ref else "-",
                ("ok " if row.median_s <= target else "MISSED ") + fmt_time(target) if target else "-",
            )
            if args.memory and name.startswith("lian"):
                worst = max(range(len(tasks)), key=lambda i: results[i].expansions)
                mem = measure_memory(map_path, name, *tasks[worst])
                notes.append(f"{map_key} {name}: heaviest task #{worst} ({mem['expansions']:,} expansions, "
                             f"found={mem['found']}): +{mem['query_mb']:.1f} MB peak for the query "
                             f"(process peak {mem['process_peak_mb']:.1f} MB)")
        if "astar" in planners:
            pf = pathfinding_median(grid, tasks)
            if pf is None:
                notes.append(f"{map_key}: pathfinding is not installed; no same-run comparison")
            else:
                ours = statistics.median(r.time_s for r in run_planner(grid, tasks, PLANNERS["astar"]))  # same conditions as pathfinding (one run each)
                notes.append(f"{map_key}: pathfinding A* median {fmt_time(pf[0])} (+{fmt_time(pf[1])} grid build); "
                             f"ours {fmt_time(ours)} = {pf[0] / ours:.1f}x faster")
    console.print(table)
    console.print(f"load average (1 min) {load_before:.2f} before, {os.getloadavg()[0]:.2f} after, "
                  f"{os.cpu_count()} CPUs; repeat={args.repeat}")
    for note in notes:
        console.print(note)
    return 0


if __name__ == "__main__":
    sys.exit(main())
