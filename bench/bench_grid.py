"""Benchmark of the grid planners on the MovingAI instances in ``../shared/bench``.

Every query goes through :class:`grid.query.GridPlanner`, one planner per map (the labels of the
free cells are computed by the warm-up query, outside the figures).

* **Long queries** (the 20 tasks of each map): solved count (beside the reference C++'s), median
  and max search time (the planner's own ``time_s``, map loaded, JIT warm), median expansions,
  median length ratio to Theta* on the same task, and the ratio of the median time to the
  reference's interleaved median (``REFERENCE.md``, "measured interleaved" table).
* **Short queries** (``--short N``, default 200 per map): goals 8-16 cells from a random free
  start in its region, on each 512² map and on its 1024² tiling (2 x 2 copies), plus the 20
  queries REFERENCE.md measured (12 cells straight from each task's start, or 9, 9 diagonally),
  all divided by the reference's short-query figures (``REFERENCE.md``: Theta* 0.039 ms, A*
  0.034 ms, LIAN α 30 Δ 5 0.014 ms); wall time per call (the Python call included) beside the
  search time.
* **Many calls** (``--many N``, default 1,000): the paper's protocol on one grid through one
  planner, against the functional API (a planner per call) on the same queries, interleaved.

``pathfinding``'s A* median is added when that package is importable.  ``--memory`` adds the peak
memory of the heaviest LIAN query of each map, measured in a fresh child process.

Usage::

    python bench/bench_grid.py [--maps random,maze] [--planners astar,theta,lian30,lian45]
                               [--tasks N] [--short N] [--many N] [--with-w1] [--memory]
                               [--bench-dir DIR]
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

from grid.mapio import read_map
from grid.protocol import plan_with_protocol
from grid.query import GridPlanner
from grid.result import PathResult

MAPS: dict[str, str] = {"random": "random512_blocks25", "maze": "maze512_p16w4"}

# (solved, median expansions, length / Theta*) of the reference C++ planners and their median time
# (s) from the interleaved run, all copied from ../shared/bench/REFERENCE.md.
REFERENCE: dict[tuple[str, str], tuple[int, int, float, float]] = {
    ("random", "theta"): (20, 10664, 1.000, 0.0223),
    ("random", "astar"): (20, 20537, 1.048, 0.0211),
    ("random", "lian45"): (20, 196, 1.042, 0.00025),
    ("random", "lian30"): (20, 240, 1.041, 0.000266),
    ("random", "lian30w1"): (20, 69116, 1.002, 0.338),
    ("maze", "theta"): (20, 38460, 1.000, 0.0592),
    ("maze", "astar"): (20, 41097, 1.041, 0.0399),
    ("maze", "lian45"): (20, 72166, 1.056, 0.181),
    ("maze", "lian30"): (17, 45899, 1.092, 0.0728),
    ("maze", "lian30w1"): (17, 302951, 1.022, 1.66),
}
REFERENCE_SOURCE = "REFERENCE.md, interleaved medians"

# Targets of issue 15, as a largest ratio to the reference median: Theta* 0.85x everywhere, LIAN
# alpha 45 on the maze 0.2x, LIAN on random512 1x.
TARGET_RATIOS: dict[tuple[str, str], float] = {
    ("random", "theta"): 0.85,
    ("maze", "theta"): 0.85,
    ("maze", "lian45"): 0.2,
    ("random", "lian30"): 1.0,
    ("random", "lian45"): 1.0,
}

# Short queries: the reference's figures (REFERENCE.md, goal 12 cells away, both maps) and the
# issue's targets on 512² (doubled on 1024²), in seconds.
SHORT_REFERENCE: dict[str, float] = {"theta": 0.039e-3, "astar": 0.034e-3, "lian30": 0.014e-3}
SHORT_TARGET: dict[str, float] = {"theta": 0.1e-3, "astar": 0.1e-3, "lian30": 0.05e-3}

Cell = tuple[int, int]
Planner = Callable[[GridPlanner, Cell, Cell], PathResult]

PLANNERS: dict[str, Planner] = {
    "astar": lambda p, s, t: p.astar(s, t),
    "theta": lambda p, s, t: p.theta_star(s, t),
    "lian30": lambda p, s, t: p.lian(s, t, alpha=30.0, delta=5, hweight=2.0),
    "lian45": lambda p, s, t: p.lian(s, t, alpha=45.0, delta=5, hweight=2.0),
    "lian30w1": lambda p, s, t: p.lian(s, t, alpha=30.0, delta=5, hweight=1.0),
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


def warm(grid: GridPlanner, planner: Planner) -> None:
    """Run a short real search so every kernel is compiled (or loaded from the cache) and the
    planner's connectivity labels exist before timing."""
    free = np.argwhere(~grid.blocked)
    (y0, x0), (y1, x1) = free[0], free[min(len(free) - 1, 40)]
    planner(grid, (int(x0), int(y0)), (int(x1), int(y1)))
    grid.label_all()


def run_planner(
    grid: GridPlanner, tasks: list[tuple[Cell, Cell]], planner: Planner, repeat: int = 1
) -> list[PathResult]:
    """One result per task; with ``repeat > 1`` the fastest of the repeated (identical) searches,
    which filters out the noise of other processes on a shared machine."""
    warm(grid, planner)
    results = []
    for s, t in tasks:
        results.append(min((planner(grid, s, t) for _ in range(repeat)), key=lambda r: r.time_s))
    return results


def short_tasks(blocked: np.ndarray, count: int, seed: int = 15) -> list[tuple[Cell, Cell]]:
    """``count`` deterministic (start, goal) pairs of free cells 8 to 16 cells apart (Euclidean),
    in the same 4-connected free region (so that every planner has something to find)."""
    rng = np.random.default_rng(seed)
    planner = GridPlanner(blocked)
    h, w = blocked.shape
    free = np.argwhere(~blocked)
    tasks: list[tuple[Cell, Cell]] = []
    while len(tasks) < count:
        y, x = free[rng.integers(len(free))]
        angle, dist = rng.uniform(0, 2 * np.pi), rng.uniform(8, 16)
        gx, gy = round(x + dist * np.cos(angle)), round(y + dist * np.sin(angle))
        if not (0 <= gx < w and 0 <= gy < h) or blocked[gy, gx] or not 8 <= np.hypot(gx - x, gy - y) <= 16:
            continue
        if planner.connected((int(x), int(y)), [(gx, gy)])[0]:
            tasks.append(((int(x), int(y)), (gx, gy)))
    return tasks


def reference_short_tasks(blocked: np.ndarray, tasks: list[tuple[Cell, Cell]]) -> list[tuple[Cell, Cell]]:
    """The short queries of REFERENCE.md: from each task's start, the goal 12 cells straight away
    (+x, -x, +y, -y, the first free one) or else 9, 9 diagonally."""
    h, w = blocked.shape
    out = []
    for (sx, sy), _ in tasks:
        for dx, dy in ((12, 0), (-12, 0), (0, 12), (0, -12), (9, 9), (-9, 9), (9, -9), (-9, -9)):
            gx, gy = sx + dx, sy + dy
            if 0 <= gx < w and 0 <= gy < h and not blocked[gy, gx]:
                out.append(((sx, sy), (gx, gy)))
                break
    return out


def timed_calls(
    call: Callable[[Cell, Cell], PathResult], tasks: list[tuple[Cell, Cell]]
) -> tuple[list[float], list[float], int]:
    """Search times, wall times per call and the number of paths found."""
    search, wall, found = [], [], 0
    for s, t in tasks:
        t0 = time.perf_counter()
        result = call(s, t)
        wall.append(time.perf_counter() - t0)
        search.append(result.time_s)
        found += result.found
    return search, wall, found


def summarise(map_key: str, name: str, results: list[PathResult], theta: list[PathResult] | None) -> Row:
    times = [r.time_s for r in results]
    ratios = []
    if theta is not None:
        ratios = [r.length / t.length for r, t in zip(results, theta) if r.found and t.found and t.length > 0]
    return Row(
        map_key,
        name,
        sum(r.found for r in results),
        len(results),
        statistics.median(times),
        max(times),
        statistics.median(r.expansions for r in results),
        statistics.median(ratios) if ratios else None,
    )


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
    grid = GridPlanner(read_map(map_path))
    warm(grid, PLANNERS[planner])
    # Reset the peak-RSS counter so that map parsing and compilation do not count.
    with open("/proc/self/clear_refs", "w") as handle:
        handle.write("5")
    base = _rss_kib("VmRSS")
    result = PLANNERS[planner](grid, start, goal)
    peak = _rss_kib("VmHWM")
    return {
        "query_mb": (peak - base) / 1024,
        "process_peak_mb": peak / 1024,
        "expansions": result.expansions,
        "found": result.found,
    }


def measure_memory(map_path: Path, planner: str, start: Cell, goal: Cell) -> dict[str, Any]:
    cmd = [sys.executable, __file__, "--memory-probe", json.dumps([str(map_path), planner, start, goal])]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=os.environ.copy())
    return json.loads(out.stdout.strip().splitlines()[-1])


def fmt_time(seconds: float) -> str:
    """Seconds shown with three significant figures or more, in a unit that fits (the short
    queries take microseconds: two decimals of a millisecond would not tell them apart)."""
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} us"
    return f"{seconds * 1000:.2f} ms" if seconds < 1 else f"{seconds:.2f} s"


def main(argv: list[str] | None = None) -> int:
    # ../shared/bench relative to the project (this file is bench/bench_grid.py in it)
    default_dir = Path(os.environ.get("SIGNWORLD_BENCH_DIR", Path(__file__).resolve().parents[2] / "shared" / "bench"))
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--maps", default="random,maze", help="comma list of: " + ", ".join(MAPS))
    parser.add_argument("--planners", default="astar,theta,lian30,lian45", help="comma list of: " + ", ".join(PLANNERS))
    parser.add_argument("--tasks", type=int, default=None, help="use only the first N tasks of each map")
    parser.add_argument("--short", type=int, default=200, help="short queries per map (0: none)")
    parser.add_argument("--many", type=int, default=1000, help="queries of the many-calls row (0: none)")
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
    for option in ("repeat",):
        if getattr(args, option) < 1:
            parser.error(f"--{option}: expected an integer >= 1")
    for option in ("short", "many"):
        if getattr(args, option) < 0:
            parser.error(f"--{option}: expected an integer >= 0")
    load_before = os.getloadavg()[0]

    console = Console(width=max(Console().width, 150))
    table = Table(title="long queries: signworld grid planners vs reference C++ (search time, map loaded, JIT warm)")
    for col in (
        "map",
        "planner",
        "solved (ref)",
        "median",
        "max",
        "med. exp. (ref)",
        "len/Theta* (ref)",
        f"ref median ({REFERENCE_SOURCE})",
        "median / ref",
        "target",
    ):
        table.add_column(col, justify="right" if col not in ("map", "planner") else "left")
    short = Table(title=f"short queries: {args.short} per map, goal 8-16 cells away (medians)")
    for col in (
        "map",
        "planner",
        "found",
        "search",
        "wall per call",
        "ref (REFERENCE.md short queries)",
        "search / ref",
        "target",
    ):
        short.add_column(col, justify="right" if col not in ("map", "planner") else "left")
    notes: list[str] = []
    grids: dict[str, np.ndarray] = {}
    for map_key in maps:
        map_path = args.bench_dir / f"{MAPS[map_key]}.map"
        blocked = read_map(map_path)
        grids[map_key] = blocked
        grid = GridPlanner(blocked)
        tasks = read_tasks(args.bench_dir / f"{MAPS[map_key]}.tasks.csv", args.tasks)
        theta = run_planner(grid, tasks, PLANNERS["theta"], args.repeat)
        for name in planners:
            results = theta if name == "theta" else run_planner(grid, tasks, PLANNERS[name], args.repeat)
            row = summarise(map_key, name, results, theta)
            ref = REFERENCE.get((map_key, name))
            target = TARGET_RATIOS.get((map_key, name))
            ratio = row.median_s / ref[3] if ref else None
            table.add_row(
                map_key,
                name,
                f"{row.solved}/{row.tasks}" + (f" ({ref[0]})" if ref else ""),
                fmt_time(row.median_s),
                fmt_time(row.max_s),
                f"{row.median_expansions:,.0f}" + (f" ({ref[1]:,})" if ref else ""),
                (f"{row.length_ratio:.3f}" if row.length_ratio is not None else "-")
                + (f" ({ref[2]:.3f})" if ref else ""),
                fmt_time(ref[3]) if ref else "-",
                f"{ratio:.3f}x" if ratio is not None else "-",
                (("ok" if ratio <= target else "MISSED") + f" <= {target:g}x") if target and ratio is not None else "-",
            )
            if args.memory and name.startswith("lian"):
                worst = max(range(len(tasks)), key=lambda i: results[i].expansions)
                mem = measure_memory(map_path, name, *tasks[worst])
                notes.append(
                    f"{map_key} {name}: heaviest task #{worst} ({mem['expansions']:,} expansions, "
                    f"found={mem['found']}): +{mem['query_mb']:.1f} MB peak for the query "
                    f"(process peak {mem['process_peak_mb']:.1f} MB)"
                )
        if "astar" in planners:
            pf = pathfinding_median(blocked, tasks)
            if pf is None:
                notes.append(f"{map_key}: pathfinding is not installed; no same-run comparison")
            else:
                ours = statistics.median(
                    r.time_s for r in run_planner(grid, tasks, PLANNERS["astar"])
                )  # same conditions as pathfinding (one run each)
                notes.append(
                    f"{map_key}: pathfinding A* median {fmt_time(pf[0])} (+{fmt_time(pf[1])} grid build); "
                    f"ours {fmt_time(ours)} = {pf[0] / ours:.1f}x faster"
                )
    if args.short:
        for map_key, blocked in grids.items():
            long_tasks = read_tasks(args.bench_dir / f"{MAPS[map_key]}.tasks.csv", None)
            for size, shown in ((1, f"{map_key} 512²"), (2, f"{map_key} 1024²"), (0, f"{map_key} 512², ref. set")):
                tiled = np.tile(blocked, (max(1, size), max(1, size)))
                tasks = short_tasks(tiled, args.short) if size else reference_short_tasks(blocked, long_tasks)
                grid = GridPlanner(tiled)
                for name in ("astar", "theta", "lian30"):
                    warm(grid, PLANNERS[name])
                    search, wall, found = timed_calls(
                        lambda s, t, name=name, grid=grid: PLANNERS[name](grid, s, t), tasks
                    )
                    med = statistics.median(search)
                    ref, target = SHORT_REFERENCE[name], SHORT_TARGET[name] * max(1, size)
                    short.add_row(
                        shown,
                        name,
                        f"{found}/{len(tasks)}",
                        fmt_time(med),
                        fmt_time(statistics.median(wall)),
                        fmt_time(ref),
                        f"{med / ref:.3f}x",
                        ("ok" if med <= target else "MISSED") + f" <= {fmt_time(target)}",
                    )
    console.print(table)
    if args.short:
        console.print(short)
    if args.many and grids:
        map_key, blocked = next(iter(grids.items()))
        free = np.argwhere(~blocked)
        rng = np.random.default_rng(1000)
        picks = rng.integers(len(free), size=(args.many, 2))
        queries = [((int(free[a][1]), int(free[a][0])), (int(free[b][1]), int(free[b][0]))) for a, b in picks]
        queries = [
            (s, (min(max(t[0], s[0] - 40), s[0] + 40), min(max(t[1], s[1] - 40), s[1] + 40))) for s, t in queries
        ]  # goals within 40 cells: the coalition's typical move
        grid = GridPlanner(blocked)
        warm(grid, lambda p, s, t: p.plan(s, t))
        one: list[float] = []
        each: list[float] = []
        statuses = 0
        for s, t in queries:  # interleaved, query by query
            t0 = time.perf_counter()
            a = grid.plan(s, t)
            t1 = time.perf_counter()
            b = plan_with_protocol(blocked, s, t)
            t2 = time.perf_counter()
            one.append(t1 - t0)
            each.append(t2 - t1)
            statuses += a.status == b.status and a.path == b.path
        console.print(
            f"many calls: {len(queries)} protocol queries on {map_key}512 (goal within 40 cells): "
            f"one GridPlanner {sum(one):.3f} s in all (median {fmt_time(statistics.median(one))} a call), "
            f"the functional API {sum(each):.3f} s (median {fmt_time(statistics.median(each))}); "
            f"{sum(each) / sum(one):.1f}x; identical answers {statuses}/{len(queries)}"
        )
    console.print(
        f"load average (1 min) {load_before:.2f} before, {os.getloadavg()[0]:.2f} after, "
        f"{os.cpu_count()} CPUs; repeat={args.repeat}"
    )
    for note in notes:
        console.print(note)
    return 0


if __name__ == "__main__":
    sys.exit(main())
