"""Benchmark: rasterising 1,000 polygons into a 1,000x1,000 grid (target: < 1 s), removal, map loading.

Polygons (seeded): a third axis-aligned boxes, a third triangles, a third discs (64-gons), sizes
3-30 cells, overlapping freely.  Prints the median of 5 runs (wall clock, and CPU time since the machine may be shared) for: rasterise (agent radius 0 and 0.7,
with and without double outlining), removing half the obstacles incrementally versus re-rasterising
the rest, and reading the two 512x512 benchmark maps into a Grid (components as obstacles).
Run: ``python bench/bench_raster.py``.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import shapely

from grid.mapio import read_map_grid
from grid.raster import rasterize
from grid.workspace import Obstacle, Workspace

BENCH = Path("/work/shared/bench")


def polygons(count: int = 1000, size: float = 1000.0, seed: int = 0) -> list[shapely.Polygon]:
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        x, y = rng.uniform(0, size - 32, 2)
        w, h = rng.uniform(3, 30, 2)
        if i % 3 == 0:
            out.append(shapely.box(x, y, x + w, y + h))
        elif i % 3 == 1:
            out.append(shapely.Polygon([(x, y), (x + w, y + h * 0.3), (x + w * 0.4, y + h)]))
        else:
            out.append(shapely.Point(x + w / 2, y + w / 2).buffer(w / 2, quad_segs=16))
    return out


def median_time(action: Callable[[], object], runs: int = 5) -> tuple[float, float]:
    """Median wall-clock and CPU time (the CPU time matters when the machine is shared)."""
    times, cpu = [], []
    for _ in range(runs):
        t0, c0 = time.perf_counter(), time.process_time()
        action()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(times), statistics.median(cpu)


def main() -> None:
    shapes = polygons()
    for radius in (0.0, 0.7):
        obstacles = tuple(Obstacle(i, p, "ot1") for i, p in enumerate(shapes))
        ws = Workspace((0.0, 0.0, 1000.0, 1000.0), 1.0, radius, obstacles)
        for outline in (False, True):
            t, cpu = median_time(lambda: rasterize(ws, double_outline=outline))
            grid = rasterize(ws, double_outline=outline)
            print(
                f"rasterise 1000 polygons into 1000x1000, r={radius:g}, double_outline={outline!s:<5}: "
                f"median {t:.3f} s (cpu {cpu:.3f} s)  {grid.blocked.mean():.1%} blocked  ratio to 1 s {t:.2f}"
            )
        grid = rasterize(ws)
        half = range(0, 1000, 2)
        t_without, _ = median_time(lambda: grid.without(half))
        rest = Workspace(
            ws.bounds, 1.0, radius, tuple(Obstacle(j, o.polygon, "ot1") for j, o in enumerate(obstacles[1::2]))
        )
        t_again, _ = median_time(lambda: rasterize(rest))
        print(
            f"remove 500 obstacles, r={radius:g}: incremental {t_without:.3f} s, re-rasterising the rest "
            f"{t_again:.3f} s, speed-up {t_again / t_without:.1f}x"
        )
    for name in ("random512_blocks25", "maze512_p16w4"):
        path = BENCH / f"{name}.map"
        t, cpu = median_time(lambda: read_map_grid(path, destroyable=True))
        count = len(read_map_grid(path).workspace.obstacles)
        print(f"read {name}.map into a Grid ({count} component obstacles): median {t:.3f} s (cpu {cpu:.3f} s)")


if __name__ == "__main__":
    main()
