"""Benchmark of the start-up of the ``signworld`` command: the case study end to end.

Runs ``signworld plan examples/relocation.sign`` (the installed script, from a temporary working
directory) N times as a subprocess and prints the median, minimum and maximum wall time, then one
``python -X importtime`` run of the same command: the heaviest top-level imports (cumulative) and
whether scipy was imported at all.  Target (issue 4): median under 2 s including interpreter
start.  The first run also fills the caches (numba kernels, lark tables) when they are cold, so it
is run once before measuring.

Usage: ``python bench/bench_startup.py [--runs 7] [--file examples/relocation.sign] [--top 15]``
"""

from __future__ import annotations

import argparse
import os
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


def time_runs(command: list[str], runs: int, cwd: str) -> list[float]:
    """Wall seconds of ``runs`` runs of ``command`` (output discarded); raises if one fails."""
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        done = subprocess.run(command, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        times.append(time.perf_counter() - t0)
        if done.returncode not in (0, 2):
            raise RuntimeError(f"{' '.join(command)} failed ({done.returncode}): {done.stderr.strip()}")
    return times


def import_breakdown(file: str, cwd: str) -> list[tuple[int, int, str]]:
    """``(cumulative us, self us, module)`` of every import of one run, from ``-X importtime``."""
    done = subprocess.run([sys.executable, "-X", "importtime", "-m", "engine.cli", "plan", file], cwd=cwd,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    rows = []
    for line in done.stderr.splitlines():
        if not line.startswith("import time:") or "|" not in line:
            continue
        parts = line[len("import time:"):].split("|")
        if len(parts) != 3 or not parts[0].strip().isdigit():
            continue
        rows.append((int(parts[1]), int(parts[0]), parts[2].rstrip()[1:]))  # keep the nesting indent
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--file", default=str(ROOT / "examples" / "relocation.sign"))
    parser.add_argument("--top", type=int, default=15)
    args = parser.parse_args()
    file = str(Path(args.file).resolve())
    command = signworld_command() + ["plan", file]
    with tempfile.TemporaryDirectory() as cwd:
        time_runs(command, 1, cwd)  # warm the caches
        times = time_runs(command, max(1, args.runs), cwd)
        rows = import_breakdown(file, cwd)
    print(f"command: {' '.join(command)}")
    print(f"runs: {len(times)}  median {statistics.median(times):.3f} s  min {min(times):.3f} s  "
          f"max {max(times):.3f} s  (target < 2 s)")
    if os.environ.get("PYTHONDONTWRITEBYTECODE"):
        print("note: PYTHONDONTWRITEBYTECODE is set, so every project module is compiled on each run")
    top_level = [r for r in rows if not r[2].startswith(" ")]
    total = sum(r[0] for r in top_level)
    print(f"imports: {total / 1e6:.3f} s in total (one -X importtime run); heaviest top-level imports:")
    for cumulative, _, name in sorted(top_level, reverse=True)[: args.top]:
        print(f"  {cumulative / 1e6:8.3f} s  {name.strip()}")
    # scipy costs 0.2-0.4 s to import: name its subpackages that took time (>= 1 ms of their own)
    spent: dict[str, int] = {}
    for _, own, name in rows:
        if name.strip().startswith("scipy.") and not name.strip().startswith("scipy._"):
            part = ".".join(name.strip().split(".")[:2])
            spent[part] = spent.get(part, 0) + own
    scipy_parts = sorted(part for part, us in spent.items() if us >= 1000)
    scipy_ms = sum(r[1] for r in rows if r[2].strip().split(".")[0] == "scipy") / 1e3
    print(f"scipy: {', '.join(scipy_parts) if scipy_parts else 'not imported'} ({scipy_ms:.0f} ms self time)")


if __name__ == "__main__":
    main()
