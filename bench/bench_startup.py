"""Benchmark of the start-up of the ``signworld`` command (issue 15's targets).

Runs, as subprocesses of the installed script from a temporary working directory, N times each:

* ``signworld plan examples/relocation.sign`` (the case study end to end), target <= 0.5 s warm;
* ``signworld path`` on a 512² benchmark map (``../shared/bench``, found relative to the project),
  target <= 0.4 s warm;

and prints median, minimum and maximum wall time, then one ``python -X importtime`` run of each:
the heaviest top-level imports and whether scipy, matplotlib, prompt_toolkit, rich or interegular
were imported at all (none of them should be: the commands neither ask, draw nor prompt, a piped
report needs no rich, a cached grammar no interegular).  ``--cold`` also times
the first run after an install: the same ``plan`` with an empty kernel cache (a temporary
``NUMBA_CACHE_DIR``), target <= 15 s, reporting wall and CPU time (user + sys, children included),
since on a shared machine the wall time mostly measures the other processes; once piped and once
with stderr on a pseudo-terminal, where the command compiles every kernel up front with its
progress line (:mod:`grid.warmup`), which the bench shows.  The caches are
filled by one run before the warm figures.

``--tree DIR`` (given twice: an A/B comparison) times ``python -m engine.cli`` from each source
tree instead of the installed script (a ``git worktree`` of the commit to compare with), the runs
of the trees interleaved so that both see the same load.

``--stages`` also says where a ``plan``'s CPU time goes: the same work in one process, stage by
stage (the imports in the order the command makes them, loading the world, planning with the
kernels it loads from numba's cache counted apart, the report), the fastest of ``--runs`` runs.

Every run has its bytecode cached, as an installed package has it: where the environment forbids
writing bytecode (``PYTHONDONTWRITEBYTECODE``) each process would compile the project's modules
again (~0.4 s of a ``plan``), so the runs write it to a private ``PYTHONPYCACHEPREFIX`` in the
temporary folder instead (filled by the untimed first run).

Usage: ``python bench/bench_startup.py [--runs 7] [--top 12] [--cold] [--stages] [--tree OLD --tree NEW]``
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def signworld_command() -> list[str]:
    """The installed ``signworld`` script next to this interpreter, else ``python -m engine.cli``.

    Examples
    --------
    >>> command = signworld_command()
    >>> command[0].endswith("signworld") or command[-1] == "engine.cli"
    True
    """
    script = Path(sys.executable).with_name("signworld")
    if script.exists():
        return [str(script)]
    found = shutil.which("signworld")
    return [found] if found else [sys.executable, "-m", "engine.cli"]


def time_runs(
    command: list[str], runs: int, cwd: str, env: dict[str, str] | None = None, cpu: list[float] | None = None
) -> list[float]:
    """Wall seconds of ``runs`` runs of ``command`` (output discarded); raises if one fails.
    With ``cpu``, each run's CPU seconds (user + sys, its children included) are appended."""
    times = []
    for _ in range(runs):
        before = cpu_of_children()
        t0 = time.perf_counter()
        done = subprocess.run(
            command, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, check=False, env=env
        )
        times.append(time.perf_counter() - t0)
        if cpu is not None:
            cpu.append(cpu_of_children() - before)
        if done.returncode not in (0, 2):
            raise RuntimeError(f"{' '.join(command)} failed ({done.returncode}): {done.stderr.strip()}")
    return times


def time_on_terminal(command: list[str], cwd: str, env: dict[str, str]) -> tuple[float, str]:
    """Wall seconds of one run of ``command`` with its stderr on a pseudo-terminal (stdout
    discarded), as a person at a terminal starts it, and the last line it drew there (the
    first run's progress line, which only a terminal gets); raises if the run fails."""
    import pty

    main_end, child_end = pty.openpty()
    t0 = time.perf_counter()
    process = subprocess.Popen(command, cwd=cwd, stdout=subprocess.DEVNULL, stderr=child_end, env=env)
    os.close(child_end)
    drawn = bytearray()
    while True:  # read while it runs: a full terminal buffer would stop the child
        try:
            chunk = os.read(main_end, 4096)
        except OSError:  # the child closed its end (Linux reports EIO)
            break
        if not chunk:
            break
        drawn += chunk
    code = process.wait()
    wall = time.perf_counter() - t0
    os.close(main_end)
    text = drawn.decode(errors="replace").replace("\r\n", "\n")
    if code not in (0, 2):
        raise RuntimeError(f"{' '.join(command)} failed ({code}): {text.strip()}")
    lines = [part.strip() for part in text.replace("\r", "\n").split("\n") if part.strip()]
    return wall, lines[-1] if lines else ""


def import_breakdown(arguments: list[str], cwd: str, env: dict[str, str] | None = None) -> list[tuple[int, int, str]]:
    """``(cumulative us, self us, module)`` of every import of one run, from ``-X importtime``."""
    done = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "engine.cli", *arguments],
        cwd=cwd,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        check=False,
    )
    rows = []
    for line in done.stderr.splitlines():
        if not line.startswith("import time:") or "|" not in line:
            continue
        parts = line[len("import time:") :].split("|")
        if len(parts) != 3 or not parts[0].strip().isdigit():
            continue
        rows.append((int(parts[1]), int(parts[0]), parts[2].rstrip()[1:]))  # keep the nesting indent
    return rows


def report_imports(rows: list[tuple[int, int, str]], top: int) -> None:
    top_level = [r for r in rows if not r[2].startswith(" ")]
    total = sum(r[0] for r in top_level)
    print(f"  imports: {total / 1e6:.3f} s in total (one -X importtime run); heaviest top-level imports:")
    for cumulative, _, name in sorted(top_level, reverse=True)[:top]:
        print(f"    {cumulative / 1e6:8.3f} s  {name.strip()}")
    # an import that failed on purpose (grid._jit hides scipy from numba) costs a few microseconds
    for package in ("scipy", "matplotlib", "prompt_toolkit", "rich", "interegular"):
        spent = sum(own for _, own, name in rows if name.strip().split(".")[0] == package)
        print(f"  {package}: " + (f"imported ({spent / 1e3:.0f} ms self time)" if spent >= 1000 else "not imported"))


# One plan, stage by stage, in a process of its own: prints {stage: CPU seconds} as JSON. Each
# import stage is what it adds to the ones before (the sign model first: the language needs it).
_STAGES = """
import json, os, sys, time
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the program does
import gc
gc.disable()  # as the program does for plan
stages = {}
clock = [time.process_time()]

def stage(name):
    now = time.process_time()
    stages[name] = stages.get(name, 0.0) + now - clock[0]
    clock[0] = now

from engine.cli.program import build_parser
build_parser("plan").parse_args(["plan", sys.argv[1]])
stage("the command line")
import numpy
stage("numpy")
import grid._jit
stage("numba")
import kb.model
stage("the sign model")
import signlang.loader
stage("the language (lark, shapely, the syntax tree, the checks)")
from engine.pipeline import load_world, plan_world
world = load_world([sys.argv[1]]).world
stage("loading the world")
import engine.coalition
stage("the engine's and the grid's modules")

from numba.core import caching
load = caching.Cache.load_overload
loading = [0.0]

def timed_load(self, *args):
    begun = time.process_time()
    try:
        return load(self, *args)
    finally:
        loading[0] += time.process_time() - begun

caching.Cache.load_overload = timed_load
result = plan_world(world, [sys.argv[1]])
stage("planning, scheduling, simulating")
stages["planning, scheduling, simulating"] -= loading[0]
stages["loading the kernels from numba's cache"] = loading[0]
# as the command prints it on a pipe (no --width): without rich when it can (engine.ui.report)
try:
    from engine.ui.report import plain_report, plan_report_blocks
    text = plain_report(plan_report_blocks(result))
except ImportError:  # a tree from before it (an A/B comparison)
    text = None
if text is None:
    from engine.ui.viewer import PlanReport, report_console
    report_console(None).print(PlanReport(result))
else:
    sys.stdout.write(text)  # on the captured output: only the last line is read
stage("the report")
print(json.dumps(stages))
"""


def plan_stages(world: Path, runs: int, cwd: str, env: dict[str, str]) -> dict[str, float]:
    """CPU seconds of each stage of a plan of ``world``, from the fastest of ``runs`` runs."""
    fastest: dict[str, float] = {}
    for _ in range(max(1, runs)):
        done = subprocess.run(
            [sys.executable, "-c", _STAGES, str(world)], cwd=cwd, capture_output=True, text=True, env=env, check=True
        )
        stages = json.loads(done.stdout.splitlines()[-1])
        if not fastest or sum(stages.values()) < sum(fastest.values()):
            fastest = stages
    return fastest


def report_stages(stages: dict[str, float]) -> None:
    print(f"  CPU by stage (fastest run, {sum(stages.values()):.3f} s in all):")
    for name, seconds in stages.items():
        print(f"    {seconds:8.3f} s  {name}")


def cpu_of_children() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def cached_bytecode_environment() -> dict[str, str]:
    """This process's environment with bytecode written, to a cache of the bench's own.

    Examples
    --------
    >>> "PYTHONDONTWRITEBYTECODE" in cached_bytecode_environment()
    False
    """
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPYCACHEPREFIX"] = str(Path(tempfile.gettempdir()) / "signworld-bench-pycache")
    return env


def tree_environment(tree: Path | None) -> dict[str, str]:
    """The environment that makes ``python -m engine.cli`` run the sources of ``tree`` (None: as
    installed), bytecode cached."""
    env = cached_bytecode_environment()
    return env if tree is None else dict(env, PYTHONPATH=str(tree.resolve()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--top", type=int, default=12)
    parser.add_argument("--cold", action="store_true", help="also time a run with an empty kernel cache")
    parser.add_argument("--stages", action="store_true", help="also give a plan's CPU time stage by stage")
    parser.add_argument("--bench-dir", type=Path, default=ROOT.parent / "shared" / "bench")
    parser.add_argument(
        "--tree",
        type=Path,
        action="append",
        default=[],
        metavar="DIR",
        help="run `python -m engine.cli` from this source tree (twice: A/B, interleaved)",
    )
    args = parser.parse_args()
    trees: list[Path | None] = list(args.tree) or [None]
    command = signworld_command() if trees == [None] else [sys.executable, "-m", "engine.cli"]
    plan = ["plan", str(ROOT / "examples" / "relocation.sign")]
    path = ["path", str(args.bench_dir / "random512_blocks25.map"), "--start", "10,10", "--goal", "500,500"]
    print(f"load average (1 min) {os.getloadavg()[0]:.2f}, {os.cpu_count()} CPUs")
    with tempfile.TemporaryDirectory() as cwd:
        for arguments, target in ((plan, 0.5), (path, 0.4)):
            print(f"{' '.join(['signworld', *arguments])}  (target <= {target} s warm)")
            times: dict[Path | None, list[float]] = {tree: [] for tree in trees}
            cpu: dict[Path | None, list[float]] = {tree: [] for tree in trees}
            for tree in trees:
                time_runs(command + arguments, 1, cwd, tree_environment(tree))  # warm the caches
            for _ in range(max(1, args.runs)):  # interleaved: every tree sees the same load
                for tree in trees:
                    times[tree] += time_runs(command + arguments, 1, cwd, tree_environment(tree), cpu=cpu[tree])
            for tree in trees:
                wall = times[tree]
                print(
                    f"  {tree or 'installed'}: runs {len(wall)}  wall median {statistics.median(wall):.3f} s  "
                    f"min {min(wall):.3f} s  max {max(wall):.3f} s;  CPU median {statistics.median(cpu[tree]):.3f} s  "
                    f"min {min(cpu[tree]):.3f} s"
                )
            for tree in trees:
                if len(trees) > 1:
                    print(f"  {tree}:")
                report_imports(import_breakdown(arguments, cwd, tree_environment(tree)), args.top)
                if args.stages and arguments is plan:
                    report_stages(plan_stages(Path(plan[1]), args.runs, cwd, tree_environment(tree)))
        if args.cold:
            for terminal in (False, True):
                for tree in trees:
                    with tempfile.TemporaryDirectory() as cache:
                        env = dict(tree_environment(tree), NUMBA_CACHE_DIR=cache)
                        before = cpu_of_children()
                        if terminal:
                            cold_wall, shown = time_on_terminal(command + plan, cwd, env)
                        else:
                            (cold_wall,) = time_runs(command + plan, 1, cwd, env)
                        spent = cpu_of_children() - before
                        how = "stderr on a terminal" if terminal else "output piped"
                        said = f"; progress line: {shown!r}" if terminal else ""
                        print(
                            f"{tree or 'installed'}: first run with an empty kernel cache ({how}): wall "
                            f"{cold_wall:.1f} s, CPU {spent:.1f} s (user + sys, children included; target <= 15 s, "
                            f"load average {os.getloadavg()[0]:.2f}){said}"
                        )


if __name__ == "__main__":
    main()
