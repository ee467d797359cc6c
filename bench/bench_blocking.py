"""Benchmark: blocking-obstacle identification on 512x512 grids (target: < 1 s per query).

Instances (deterministic, seeded):
* ``rings``: 500 obstacles in a 512x512 workspace: two nested square rings of walls around the
  goal, each with destroyable doors (so the answer needs 2 obstacles), plus random rectangles
  (walls and two destroyable types, overlapping freely); agent radius 0 and 0.5 (inflation makes
  owner sets overlap).
* ``maze``: the benchmark maze map with every component destroyable and the goal sealed in by an
  extra ring.

Prints, per instance: queries, median and max wall-clock time (and CPU time, the machine may be
shared) of ``blocking_obstacles`` (pieces, exact search
and the Theta* tie-break included), the size of the answer, and the ratio of the median to 1 s.
Run: ``python bench/bench_blocking.py``.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import numpy as np
import shapely

from grid.blocking import blocking_obstacles
from grid.mapio import grid_from_blocked, read_map
from grid.raster import Grid, rasterize
from grid.workspace import Obstacle, Workspace

BENCH = Path("/work/shared/bench")
SIZE = 512


def ring(center: float, half: float, width: float) -> list[shapely.Polygon]:
    """Four wall bars of a square ring, each split in two around a door gap in its middle."""
    c0, c1 = center - half, center + half
    gap = 6.0
    bars = []
    for a, b in ((c0, center - gap / 2), (center + gap / 2, c1 + width)):
        bars.append(shapely.box(a, c0, b, c0 + width))  # bottom
        bars.append(shapely.box(a, c1, b, c1 + width))  # top
        bars.append(shapely.box(c0, a, c0 + width, b))  # left
        bars.append(shapely.box(c1, a, c1 + width, b))  # right
    return bars


def door_boxes(center: float, half: float, width: float) -> list[shapely.Polygon]:
    c0, c1 = center - half, center + half
    gap = 6.0
    g0, g1 = center - gap / 2, center + gap / 2
    return [
        shapely.box(g0, c0, g1, c0 + width),
        shapely.box(g0, c1, g1, c1 + width),
        shapely.box(c0, g0, c0 + width, g1),
        shapely.box(c1, g0, c1 + width, g1),
    ]


def rings_workspace(radius: float, seed: int = 7) -> Workspace:
    rng = np.random.default_rng(seed)
    center = SIZE / 2
    polygons: list[tuple[shapely.Polygon, str | None]] = []
    for half in (60.0, 30.0):
        polygons += [(p, None) for p in ring(center, half, 3.0)]
        polygons += [(p, kind) for p, kind in zip(door_boxes(center, half, 3.0), ("ot1", "ot2", "ot1", "ot2"))]
    free_zone = shapely.box(center - 70, center - 70, center + 70, center + 70)
    while len(polygons) < 500:
        x, y = rng.uniform(0, SIZE - 30, 2)
        w, h = rng.integers(4, 25, 2)
        box = shapely.box(x, y, x + w, y + h)
        if box.intersects(free_zone):
            continue
        kind = rng.choice(np.array(["ot1", "ot2", "wall"], dtype=object))
        polygons.append((box, None if kind == "wall" else str(kind)))
    obstacles = tuple(Obstacle(i, p, kind, f"obstacle {i}") for i, (p, kind) in enumerate(polygons))
    return Workspace((0.0, 0.0, float(SIZE), float(SIZE)), 1.0, radius, obstacles)


def free_starts(grid: Grid, count: int, seed: int) -> list[tuple[int, int]]:
    rng = np.random.default_rng(seed)
    ys, xs = np.nonzero(~grid.blocked)
    far = np.hypot(xs - SIZE / 2, ys - SIZE / 2) > 120
    pick = rng.choice(np.flatnonzero(far), size=count, replace=False)
    return [(int(xs[i]), int(ys[i])) for i in pick]


def timed(
    grid: Grid, starts: list[tuple[int, int]], goal: tuple[int, int], **options: object
) -> tuple[list[float], list[float], list[int]]:
    times, sizes = [], []
    cpu = []
    for start in starts:
        t0, c0 = time.perf_counter(), time.process_time()
        report = blocking_obstacles(grid, start, goal, **options)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        sizes.append(len(report.obstacles) if report.reachable_without else -1)
    return times, cpu, sizes


def show(name: str, measured: tuple[list[float], list[float], list[int]], extra: str = "") -> None:
    times, cpu, sizes = measured
    median = statistics.median(times)
    print(
        f"{name:<34} queries {len(times):>2}  median {median:.3f} s  max {max(times):.3f} s  "
        f"(cpu median {statistics.median(cpu):.3f} s, max {max(cpu):.3f} s)  "
        f"answer sizes {sorted(set(sizes))}  median/1s {median:.2f}{extra}"
    )


def main() -> None:
    goal = (SIZE // 2, SIZE // 2)
    for radius in (0.0, 0.5):
        t0 = time.perf_counter()
        grid = rasterize(rings_workspace(radius))
        build = time.perf_counter() - t0
        starts = free_starts(grid, 10, seed=3)
        blocking_obstacles(grid, starts[0], goal)  # warm the JIT (Theta*) once
        measured = timed(grid, starts, goal)
        overlap = int((grid.count > 1).sum())
        show(f"rings, 500 obstacles, r={radius:g}", measured, f"  (rasterise {build:.2f} s, {overlap} overlap cells)")
        show(f"rings, only ot1 destroyable, r={radius:g}", timed(grid, starts, goal, destroyable_types={"ot1"}))
    blocked = read_map(BENCH / "maze512_p16w4.map")
    gy, gx = 233, 248
    sealed = blocked.copy()
    sealed[gy - 8 : gy + 9, gx - 8 : gx + 9] = True
    sealed[gy - 6 : gy + 7, gx - 6 : gx + 7] = False
    grid = grid_from_blocked(sealed, destroyable=True)
    starts = free_starts(grid, 10, seed=5)
    show(f"maze512 sealed goal, {len(grid.workspace.obstacles)} obstacles", timed(grid, starts, (gx, gy)))


if __name__ == "__main__":
    main()
