"""Benchmark of conflict handling (issue 10): what :func:`engine.schedule.schedule` adds.

Two parts:

* the coalition rows of ``bench/bench_engine.py`` (generated tasks): the median wall time of
  ``plan_coalition`` alone and of ``plan_coalition`` followed by ``schedule`` (which also runs the
  simulator with conflict checking), interleaved in the same process, and their ratio (target:
  at most 2);
* a crowd: 20 robots on the left of a 128 x 128 workspace pass one gap of 3 free cells in a wall
  to a common goal area on the right (target: a conflict-free plan in at most 5 s; the time of
  ``schedule`` alone and of planning plus scheduling).

Usage::

    python bench/bench_schedule.py            # rows 2/5, 5/10, 10/30, 20/50 and the crowd
    python bench/bench_schedule.py --quick    # rows 2/5 and 5/10 and the crowd
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# (agents, obstacles, size), as bench/bench_engine.py
ROWS = ((2, 5, 60), (5, 10, 100), (10, 30, 160), (20, 50, 256))


def crowd_world(robots: int = 20, size: int = 128) -> str:
    """``.sign`` text: ``robots`` robots in a block left of a wall whose only gap has 3 free cells
    (the opening is 5 units; the agent radius 0.4 closes the cells at its edges), all going to one
    goal area right of the wall."""
    wall_x = size // 2
    gap_lo = size // 2 - 2
    lines = [
        "workspace {",
        f"  bounds (0, 0) ({size}, {size})",
        "  resolution 1.0",
        "  agent_radius 0.4",
        f"  wall polygon(({wall_x}, 0), ({wall_x + 2}, 0), ({wall_x + 2}, {gap_lo}), ({wall_x}, {gap_lo}))",
        f"  wall polygon(({wall_x}, {gap_lo + 5}), ({wall_x + 2}, {gap_lo + 5}), ({wall_x + 2}, {size}), "
        f"({wall_x}, {size}))",
        "}",
        "sign agent",
        "sign place",
        f'sign "goal area" : place {{ image {{ circle({wall_x + 30}.5, {size // 2}.5, 6) }} }}',
        "sign move {",
        "  significance (?a: agent, ?from: place, ?to: place) {",
        "    ?a, ?from => ?a, ?to",
        "  }",
        "}",
    ]
    names = []
    for index in range(robots):
        row, column = divmod(index, 5)
        x, y = wall_x - 30 + 3 * column, size // 2 - 6 + 3 * row
        names.append(f"R{index + 1}")
        lines.append(f'sign "start {index + 1}" : place {{ image {{ point({x}.5, {y}.5) }} }}')
    for index, name in enumerate(names):
        lines += [f"agent {name} : agent {{", f'  at "start {index + 1}"', "  meaning move { path theta }", "}"]
    lines.append(f'goal {{ {", ".join(names)}, "goal area" }}')
    return "\n".join(lines) + "\n"


def _row(agents: int, obstacles: int, size: int, seed: int, repeat: int) -> None:
    import signlang
    from engine.coalition import plan_coalition
    from engine.generate import TaskSpec, generate_task
    from engine.schedule import schedule

    world = signlang.load_text(generate_task(TaskSpec(agents, obstacles, 2, (size, size), seed)), "bench.sign")
    plain, both = [], []
    result = scheduled = None
    for _ in range(repeat):
        # interleaved: planning alone, then planning followed by scheduling
        start = time.perf_counter()
        result = plan_coalition(world)
        plain.append(time.perf_counter() - start)
        start = time.perf_counter()
        scheduled = schedule(world, plan_coalition(world))
        both.append(time.perf_counter() - start)
    assert result is not None and scheduled is not None
    conflicts = "-"
    if result.success:
        from engine.conflicts import find_conflicts

        conflicts = str(len(find_conflicts(world, result)))
    a, b = statistics.median(plain), statistics.median(both)
    print(
        f"{agents:>3} / {obstacles:<4} {size:>4}²  plan {a:7.2f} s   plan+schedule {b:7.2f} s   ratio {b / a:5.2f}   "
        f"conflicts before {conflicts:>3}   scheduled ok {scheduled.success}"
        + ("" if scheduled.success else f"  ({scheduled.reason[:120]})"),
        flush=True,
    )


def _crowd(repeat: int) -> None:
    import signlang
    from engine.coalition import plan_coalition
    from engine.conflicts import find_conflicts
    from engine.schedule import schedule

    world = signlang.load_text(crowd_world(), "crowd.sign")
    plan_times, schedule_times = [], []
    result = None
    for _ in range(repeat):
        start = time.perf_counter()
        planned = plan_coalition(world)
        middle = time.perf_counter()
        result = schedule(world, planned)
        plan_times.append(middle - start)
        schedule_times.append(time.perf_counter() - middle)
    assert result is not None
    before = len(find_conflicts(world, planned))
    p, s = statistics.median(plan_times), statistics.median(schedule_times)
    print(
        f"crowd: 20 robots, 3-cell gap, 128²: plan {p:.2f} s, schedule {s:.2f} s, total {p + s:.2f} s "
        f"(target 5 s); conflicts before {before}, after {len(result.simulation.conflicts) if result.simulation else '-'}; "
        f"ok {result.success}; makespan {result.makespan:.1f} s" + ("" if result.success else f" ({result.reason})")
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the two smallest rows only")
    parser.add_argument("--repeat", type=int, default=3, help="runs per row (median), default 3")
    parser.add_argument("--seed", type=int, default=1, help="generator seed, default 1")
    args = parser.parse_args()
    if args.repeat < 1:
        parser.error("--repeat: must be at least 1")
    sys.path.insert(0, str(ROOT))
    import signlang
    from engine.coalition import plan_coalition

    plan_coalition(signlang.load([ROOT / "examples" / "relocation.sign"]))  # imports and kernels warm
    print("medians of", args.repeat, "runs, interleaved in one process")
    for agents, obstacles, size in ROWS[:2] if args.quick else ROWS:
        _row(agents, obstacles, size, args.seed, args.repeat)
    _crowd(args.repeat)


if __name__ == "__main__":
    main()
