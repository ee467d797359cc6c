"""Benchmark of the ``.sign`` front end: parse + check + build of generated worlds.

Generates worlds of 1,000 / 10,000 / 50,000 signs in memory (places with points, circles and
polygons, typed obstacle signs, actions with significances, agents with meanings, a goal) in the
canonical layout, then prints per size: signs, lines, median wall and CPU seconds of
``load_text`` over a few runs, lines per second for both, the peak memory of one run measured separately with tracemalloc
(tracing slows Python down, so it is not timed), and the time of ``fmt_text``. Targets: >= 30,000 lines/s end to end; 10,000
signs in < 2 s and < 200 MB. A second table breaks ``load_text`` into its phases (median CPU seconds): ``parse`` (text to
syntax tree), ``check + build`` (one pass of :class:`signlang.check.Analyzer`: names, rules, the ``kb.World``), and ``rest``
(end to end minus both: reading includes, freeing the trees, the collector's first pass after the load).

With ``--file-mb 50`` a third table runs ``signworld check`` and ``signworld fmt`` as processes on a
generated file of that size (issue 12, *Large inputs*): per command the medians of wall and CPU
seconds (user + system of the process: on a shared machine the wall time also counts the time
other processes hold the cores), lines per second by each, the peak resident memory and its
ratio to the file size, and each figure against its target (``x target``: >= 30,000 lines/s and
< 10x the file; >= 1.0 meets the speed target, <= 1.0 the memory one), then the range of the CPU
seconds and of the peaks over the runs (a loaded machine spreads them). ``--against DIR`` runs
the same commands with the code of another checkout too (a ``git worktree`` of an older commit),
interleaved run by run, for an A/B in the same minutes. ``--sizes ''`` skips the first two tables.

Usage: ``python bench/bench_signlang.py [--sizes 1000,10000,50000] [--repeat 3] [--file-mb 50
[--against DIR]]``
"""

from __future__ import annotations

import argparse
import statistics
import time
import tracemalloc

from kb.gcpause import collector_paused
from signlang import fmt_text, load_text, parse
from signlang.check import Analyzer


def generate(signs: int, agents: int = 8) -> str:
    """Canonical ``.sign`` text of a world with about ``signs`` signs (deterministic).

    Examples
    --------
    >>> "agent A1" in generate(100)
    True
    """
    side = 10_000
    lines = [
        "workspace {",
        f"  bounds (0, 0) ({side}, {side})",
        "  resolution 10.0",  # a 1000 x 1000 grid: within the cell limit (signlang.geometry_checks.MAX_GRID_CELLS)
        "  agent_radius 0.4",
        "  wall polygon((0, 0), (10, 0), (10, 1), (0, 1))",
        "}",
        "",
        "sign agent",
        "sign place",
        "sign obstacle",
        "sign empty",
        "sign obstacle_type",
    ]
    types = 20
    lines += [f"sign ot{t} : obstacle_type" for t in range(types)]
    lines += [
        "",
        "sign move {",
        "  significance (?a: agent, ?from: place, ?to: place) {",
        "    ?a, ?from => ?a, ?to",
        "  }",
        "}",
        "",
        "sign destroy {",
        "  significance (?a: agent, ?o: obstacle, ?p: place) {",
        "    ?a, ?p | ?o, ?p => ?a, ?p | ?o, empty",
        "  }",
        "}",
        "",
    ]
    made = 5 + types + 2 + agents
    index = 0
    while made < signs:
        # One block: 2 point places, 1 circle place, 1 polygon place with its obstacle, 1 action.
        x, y = 20 + (index * 37) % (side - 40), 20 + (index * 53) % (side - 40)
        lines += [
            f'sign "place P{index}" : place {{ image {{ point({x}, {y}) }} }}',
            f'sign "place Q{index}" : place {{ image {{ point({x + 5}, {y + 1}) }} }}',
            f'sign "area C{index}" : place {{ image {{ circle({x + 2}, {y + 9}, 1.5) }} }}',
            f'sign "door D{index}" : place {{ image {{ polygon(({x + 8}, {y}), ({x + 9}, {y}), ({x + 9}, {y + 4}), ({x + 8}, {y + 4})) }} }}',
            f'sign "obstacle O{index}" : obstacle {{ image {{ "door D{index}" | ot{index % types} }} }}',
            "",
            f'sign "act {index}" {{',
            "  significance (?a: agent, ?p: place) {",
            f'    ?a, ?p => ?a, "place P{index}"',
            "  }",
            "}",
            "",
        ]
        made += 6
        index += 1
    for a in range(agents):
        lines += [
            f"agent A{a + 1} : agent {{",
            f"  at point({5 + a}, 5000)",
            "  param max_depth = 10",
            "  meaning move { path lian(alpha = 30, delta = 4) }",
            f"  meaning destroy where ?o : ot{a % types} {{ skill destroy }}",
            "}",
            "",
        ]
    lines.append("goal { " + ", ".join(f"A{a + 1}" for a in range(agents)) + ', "place P0" }')
    return "\n".join(lines) + "\n"


def measure(text: str, repeat: int) -> tuple[float, float, int, int]:
    """(median wall seconds, median CPU seconds, number of signs, peak bytes) of loading ``text``.

    The CPU time of the process is printed too: on a shared machine the wall time also counts
    the time other processes hold the cores.
    """
    times, cpu = [], []
    world = None
    for _ in range(repeat):
        started, started_cpu = time.perf_counter(), time.process_time()
        world = load_text(text, "bench.sign")
        times.append(time.perf_counter() - started)
        cpu.append(time.process_time() - started_cpu)
    assert world is not None
    count = len(world.signs) + sum(len(s) for _, s in world.specific)
    tracemalloc.start()
    load_text(text, "bench.sign")
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return statistics.median(times), statistics.median(cpu), count, peak


def phases(text: str, repeat: int) -> tuple[float, float]:
    """Median CPU seconds of the two phases of ``load_text``: parse, then check + build."""
    parsing, checking = [], []
    for _ in range(repeat):
        with collector_paused():  # as load_text
            started = time.process_time()
            module = parse(text, "bench.sign", layout=False)
            parsed = time.process_time()
            world = Analyzer([module]).run()
            checking.append(time.process_time() - parsed)
            parsing.append(parsed - started)
            assert world is not None
            del module, world
    return statistics.median(parsing), statistics.median(checking)


def signs_for_megabytes(megabytes: float) -> int:
    """About how many signs :func:`generate` needs for a text of ``megabytes`` (10^6 bytes)."""
    sample = generate(6_000)
    return max(100, int(6_000 * megabytes * 1e6 / len(sample)))


LINES_PER_SECOND_TARGET = 30_000
MEMORY_TARGET = 10.0  # peak resident memory, in file sizes


def run_command(command: str, path: str, root: str | None) -> tuple[float, float, int]:
    """(wall seconds, CPU seconds, peak resident bytes) of one ``signworld COMMAND PATH`` process,
    with the code of the checkout ``root`` (None: this one). A parent process measures it, so
    that ru_maxrss and the CPU times are that one run's."""
    import os
    import subprocess
    import sys

    script = (
        "import resource, subprocess, sys, time; started = time.perf_counter(); "
        f"subprocess.run([sys.executable, '-m', 'engine.cli', {command!r}, {path!r}], "
        "stdout=subprocess.DEVNULL, check=True); "
        "usage = resource.getrusage(resource.RUSAGE_CHILDREN); "
        "print(time.perf_counter() - started, usage.ru_utime + usage.ru_stime, usage.ru_maxrss)"
    )
    env = dict(os.environ)
    if root is not None:
        env["PYTHONPATH"] = root  # before the editable install of this checkout
    out = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        check=True,
        env=env,
        cwd=root,
    )
    wall, cpu, peak_kb = out.stdout.split()
    return float(wall), float(cpu), int(peak_kb) * 1024


def commands(megabytes: float, repeat: int, against: str | None = None) -> None:
    """``signworld check`` and ``signworld fmt`` as processes on a generated file of about
    ``megabytes``: medians of wall and CPU seconds, lines per second, the peak resident memory
    against the file size, each against its target; with ``against``, the same for that
    checkout's code, run for run interleaved."""
    import os
    import tempfile

    text = generate(signs_for_megabytes(megabytes))
    lines = text.count("\n")
    codes: list[tuple[str, str | None]] = [("this", None)]
    if against is not None:
        codes.append((os.path.basename(os.path.abspath(against)), os.path.abspath(against)))
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "big.sign")
        with open(path, "w", encoding="utf-8") as handle:
            handle.write(text)
        size = os.path.getsize(path)
        print(
            f"\n{size / 1e6:.1f} MB, {lines} lines: signworld COMMAND as a process (median of {repeat}; "
            f"targets >= {LINES_PER_SECOND_TARGET:,} lines/s, peak < {MEMORY_TARGET:g}x the file)"
        )
        print(
            f"{'command':>8} {'code':>10} {'wall s':>7} {'lines/s':>8} {'cpu s':>7} {'cpu lines/s':>11} "
            f"{'x target':>8} {'peak MB':>8} {'peak/file':>9} {'x target':>8} {'cpu s range':>12} {'peak MB range':>14}"
        )
        for command in ("check", "fmt"):
            runs: dict[str, list[tuple[float, float, int]]] = {label: [] for label, _ in codes}
            for _ in range(repeat):
                for label, root in codes:
                    runs[label].append(run_command(command, path, root))
            for label, _ in codes:
                wall = statistics.median(r[0] for r in runs[label])
                cpu = statistics.median(r[1] for r in runs[label])
                peak = statistics.median(r[2] for r in runs[label])
                cpus, peaks = [r[1] for r in runs[label]], [r[2] / 1e6 for r in runs[label]]
                print(
                    f"{command:>8} {label:>10} {wall:>7.1f} {lines / wall:>8.0f} {cpu:>7.1f} {lines / cpu:>11.0f} "
                    f"{lines / cpu / LINES_PER_SECOND_TARGET:>8.2f} {peak / 1e6:>8.0f} {peak / size:>9.1f} "
                    f"{peak / size / MEMORY_TARGET:>8.2f} {f'{min(cpus):.1f}-{max(cpus):.1f}':>12} "
                    f"{f'{min(peaks):.0f}-{max(peaks):.0f}':>14}"
                )


def in_process(sizes: list[int], repeat: int) -> None:
    """The first two tables: ``load_text`` end to end, then in phases, per generated size."""
    load_text("sign warm_up", "warm.sign")  # builds the LALR parser once, as any process does
    print(
        f"{'signs':>8} {'lines':>8} {'wall s':>8} {'lines/s':>9} {'cpu s':>8} {'cpu lines/s':>11} "
        f"{'peak MB':>8} {'fmt s':>7}"
    )
    rows = []
    for size in sizes:
        text = generate(size)
        lines = text.count("\n")
        seconds, cpu, count, peak = measure(text, repeat)
        started = time.perf_counter()
        assert fmt_text(text) == text  # the generated text is canonical
        fmt_seconds = time.perf_counter() - started
        print(
            f"{count:>8} {lines:>8} {seconds:>8.3f} {lines / seconds:>9.0f} {cpu:>8.3f} "
            f"{lines / cpu:>11.0f} {peak / 2**20:>8.1f} {fmt_seconds:>7.3f}"
        )
        rows.append((count, lines, cpu, *phases(text, repeat)))
    print(f"\n{'signs':>8} {'parse s':>8} {'lines/s':>9} {'check+build s':>14} {'lines/s':>9} {'rest s':>7}")
    for count, lines, cpu, parsing, checking in rows:
        print(
            f"{count:>8} {parsing:>8.3f} {lines / parsing:>9.0f} {checking:>14.3f} "
            f"{lines / checking:>9.0f} {max(cpu - parsing - checking, 0.0):>7.3f}"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1000,10000,50000", help="comma-separated sign counts")
    parser.add_argument("--repeat", type=int, default=3, help="timed runs per size (median)")
    parser.add_argument(
        "--file-mb",
        type=float,
        default=0.0,
        metavar="MB",
        help="also run `signworld check` and `signworld fmt` on a generated file of MB megabytes",
    )
    parser.add_argument(
        "--against",
        metavar="DIR",
        default=None,
        help="with --file-mb: also run the commands with the code of the checkout DIR, interleaved",
    )
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",") if s.strip()]
    if sizes:
        in_process(sizes, args.repeat)
    if args.file_mb > 0:
        commands(args.file_mb, args.repeat, args.against)


if __name__ == "__main__":
    main()
