"""The PMA on the classical PDDL suites, beside pyperplan in the same run.

Reads ``../shared/pddl/SUITE/{domain,taskNN}.pddl`` relative to the project (never copied into
it). For every suite, task and configuration it runs one process, as a user would, and measures
its whole wall time (start-up included) under a per-task limit:

* ``signworld plan DOMAIN TASK --json --search MODE --timeout LIMIT`` for each search mode;
* ``pyperplan -s gbf -H hff`` (beside the non-optimal modes) and ``pyperplan -s astar -H lmcut``
  (beside ``complete``) when pyperplan is installed (GPL: a bench-only tool, run in a scratch
  folder because it writes its plan beside the task).

Every plan found is checked by unified-planning's sequential plan validator (when installed; a
plan it rejects is counted as not solved and listed). The table gives, per suite and
configuration: tasks solved, median and total wall time over all tasks tried (an unsolved task
counts as the limit), the median plan length, and for the optimal configurations the number of
tasks where both found plans of different lengths.

Both planners run with their bytecode cached as an installed package has it: when the
environment forbids writing bytecode (``PYTHONDONTWRITEBYTECODE``), every process would compile
the project's modules again (a quarter of a second), so the runs get a private
``PYTHONPYCACHEPREFIX`` in the temporary folder instead. One untimed run per mode first fills
that cache and numba's cache of the compiled LM-cut the complete search loads.

Run: ``python bench/bench_pddl.py [--limit 60] [--tasks 1-12] [--suites blocks,gripper]
[--modes satisficing,complete] [--csv OUT.csv]``. Timings are noisy on a shared machine: compare
configurations within one run only.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

PROJECT = Path(__file__).resolve().parent.parent
SHARED = PROJECT.parent / "shared" / "pddl"
SUITES = ("blocks", "gripper", "logistics", "miconic")


def _environment() -> dict[str, str]:
    """The runs' environment: bytecode written, to a cache of the bench's own."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPYCACHEPREFIX"] = str(Path(tempfile.gettempdir()) / "signworld-bench-pycache")
    return env


ENVIRONMENT = _environment()


@dataclass
class Run:
    suite: str
    task: str
    config: str
    solved: bool
    seconds: float
    length: int | None
    valid: bool | None
    plan: list[str]


def _tasks(folder: Path, wanted: set[int] | None) -> list[Path]:
    found = sorted(folder.glob("task*.pddl"))
    if wanted is not None:
        found = [p for p in found if int(p.stem[4:]) in wanted]
    return found


def _range(text: str | None) -> set[int] | None:
    if not text:
        return None
    numbers: set[int] = set()
    for part in text.split(","):
        low, _, high = part.partition("-")
        numbers.update(range(int(low), int(high or low) + 1))
    return numbers


def run_signworld(domain: Path, task: Path, mode: str, limit: float) -> tuple[bool, float, list[str]]:
    command = [
        sys.executable,
        "-m",
        "engine.cli",
        "plan",
        str(domain),
        str(task),
        "--json",
        "--search",
        mode,
        "--timeout",
        str(limit),
    ]
    began = time.perf_counter()
    try:
        done = subprocess.run(
            command, capture_output=True, text=True, timeout=limit + 15, cwd=tempfile.gettempdir(), env=ENVIRONMENT
        )
    except subprocess.TimeoutExpired:
        return False, time.perf_counter() - began, []
    seconds = time.perf_counter() - began
    if done.returncode != 0:
        return False, seconds, []
    return True, seconds, json.loads(done.stdout)["pddl_plan"]


def run_pyperplan(domain: Path, task: Path, search: str, heuristic: str, limit: float) -> tuple[bool, float, list[str]]:
    with tempfile.TemporaryDirectory() as scratch:
        local_domain = Path(scratch) / "domain.pddl"
        local_task = Path(scratch) / task.name
        shutil.copyfile(domain, local_domain)
        shutil.copyfile(task, local_task)
        command = ["pyperplan", "-s", search, "-H", heuristic, str(local_domain), str(local_task)]
        began = time.perf_counter()
        try:
            subprocess.run(command, capture_output=True, text=True, timeout=limit, cwd=scratch, env=ENVIRONMENT)
        except subprocess.TimeoutExpired:
            return False, limit, []
        seconds = time.perf_counter() - began
        solution = local_task.with_name(local_task.name + ".soln")
        if not solution.exists():
            return False, seconds, []
        plan = [line.strip().lower() for line in solution.read_text().splitlines() if line.strip()]
        return True, seconds, plan


class Validator:
    """unified-planning's sequential plan validator, imported once; None answers when missing."""

    def __init__(self) -> None:
        try:
            from unified_planning.io import PDDLReader
            from unified_planning.shortcuts import PlanValidator, get_environment
        except ImportError:
            self.reader = None
            return
        get_environment().credits_stream = None
        self.reader = PDDLReader
        self.validator = PlanValidator(name="sequential_plan_validator")
        self._problems: dict[tuple[Path, Path], object] = {}

    def __call__(self, domain: Path, task: Path, plan: list[str]) -> bool | None:
        if self.reader is None:
            return None
        key = (domain, task)
        reader = self.reader()
        if key not in self._problems:
            self._problems[key] = reader.parse_problem(str(domain), str(task))
        problem = self._problems[key]
        with tempfile.NamedTemporaryFile("w", suffix=".plan", delete=False) as handle:
            handle.write("\n".join(plan) + "\n")
            name = handle.name
        try:
            parsed = reader.parse_plan(problem, name)
            return self.validator.validate(problem, parsed).status.name == "VALID"
        finally:
            Path(name).unlink()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--limit", type=float, default=60.0, help="seconds per task (60)")
    parser.add_argument("--tasks", default=None, help="task numbers, e.g. 1-12 or 1,3,5 (all)")
    parser.add_argument("--optimal-tasks", default="1-12", help="task numbers for the optimal configurations (1-12)")
    parser.add_argument("--suites", default=",".join(SUITES))
    parser.add_argument("--modes", default="satisficing,complete")
    parser.add_argument("--no-pyperplan", action="store_true")
    parser.add_argument("--csv", default=None, help="also write one row per run to this file")
    args = parser.parse_args()
    if not SHARED.is_dir():
        sys.exit(f"bench_pddl: {SHARED} not found (the shared PDDL suites)")
    have_pyperplan = shutil.which("pyperplan") is not None and not args.no_pyperplan
    validate = Validator()
    modes = args.modes.split(",")
    configs: list[tuple[str, bool]] = [(f"pma-{m}", m == "complete") for m in modes]
    if have_pyperplan:
        # the reference of each kind asked for: GBFS/hFF beside the non-optimal modes, A*/LM-cut
        # beside the complete one
        if any(m != "complete" for m in modes):
            configs.append(("pyperplan-gbf-hff", False))
        if "complete" in modes:
            configs.append(("pyperplan-astar-lmcut", True))
    wanted, optimal_wanted = _range(args.tasks), _range(args.optimal_tasks)
    runs: list[Run] = []
    # one untimed run each first: it fills the bytecode cache, as an installation would have, and
    # numba's cache of the complete search's compiled LM-cut (compiled once per installation)
    warm_domain = SHARED / "blocks" / "domain.pddl"
    warm_task = _tasks(SHARED / "blocks", {1})[0]
    for mode in modes:
        run_signworld(warm_domain, warm_task, mode, args.limit)
    if have_pyperplan:
        run_pyperplan(warm_domain, warm_task, "gbf", "hff", args.limit)
    for suite in args.suites.split(","):
        folder = SHARED / suite
        domain = folder / "domain.pddl"
        for task in _tasks(folder, wanted):
            number = int(task.stem[4:])
            for config, optimal in configs:
                if optimal and optimal_wanted is not None and number not in optimal_wanted:
                    continue
                if config.startswith("pma-"):
                    solved, seconds, plan = run_signworld(domain, task, config[4:], args.limit)
                elif config == "pyperplan-gbf-hff":
                    solved, seconds, plan = run_pyperplan(domain, task, "gbf", "hff", args.limit)
                else:
                    solved, seconds, plan = run_pyperplan(domain, task, "astar", "lmcut", args.limit)
                valid = validate(domain, task, plan) if solved else None
                if valid is False:
                    solved = False
                run = Run(
                    suite,
                    task.stem,
                    config,
                    solved,
                    min(seconds, args.limit) if solved else args.limit,
                    len(plan) if solved else None,
                    valid,
                    plan,
                )
                runs.append(run)
                print(
                    f"{suite:9} {task.stem} {config:22} {'yes' if solved else 'no ':3} "
                    f"{run.seconds:7.2f} s  len {run.length if run.length is not None else '-':>4}"
                    f"{'  INVALID' if valid is False else ''}",
                    flush=True,
                )
    _table(runs, configs, args.limit)
    if args.csv:
        with open(args.csv, "w", newline="", encoding="utf-8") as handle:
            writer = csv.writer(handle)
            writer.writerow(["suite", "task", "config", "solved", "wall_s", "plan_len", "valid"])
            for r in runs:
                writer.writerow(
                    [
                        r.suite,
                        r.task,
                        r.config,
                        "yes" if r.solved else "no",
                        f"{r.seconds:.3f}",
                        r.length or "",
                        r.valid,
                    ]
                )


def _table(runs: list[Run], configs: list[tuple[str, bool]], limit: float) -> None:
    print()
    print(
        "| suite | configuration | solved | median s | total s | median length | "
        "solved by both / same length (vs pyperplan same kind) |"
    )
    print("|---|---|---|---|---|---|---|")
    for suite in dict.fromkeys(r.suite for r in runs):
        for config, optimal in configs:
            mine = [r for r in runs if r.suite == suite and r.config == config]
            if not mine:
                continue
            solved = [r for r in mine if r.solved]
            times = [r.seconds for r in mine]
            lengths = [r.length for r in solved if r.length is not None]
            reference = "pyperplan-astar-lmcut" if optimal else "pyperplan-gbf-hff"
            other = {r.task: r for r in runs if r.suite == suite and r.config == reference}
            both = [r for r in solved if r.task in other and other[r.task].solved]
            same = sum(1 for r in both if r.length == other[r.task].length)
            invalid = sum(1 for r in mine if r.valid is False)
            compare = f"{len(both)} / {same}" if other and not config.startswith("pyperplan") else ""
            print(
                f"| {suite} | {config} | {len(solved)}/{len(mine)}"
                f"{f' ({invalid} invalid)' if invalid else ''} | {statistics.median(times):.2f} | "
                f"{sum(times):.1f} | {statistics.median(lengths) if lengths else '-'} | {compare} |"
            )
    unsolved_by_me = [
        (r.suite, r.task)
        for r in runs
        if r.config == "pyperplan-gbf-hff"
        and r.solved
        and not any(
            m.suite == r.suite and m.task == r.task and m.config == "pma-satisficing" and m.solved for m in runs
        )
    ]
    if any(r.config == "pyperplan-gbf-hff" for r in runs):
        print(
            f"\ntasks pyperplan GBFS/hFF solves and pma-satisficing does not: "
            f"{', '.join(f'{s}/{t}' for s, t in unsolved_by_me) or 'none'}"
        )
    print(f"(limit {limit:g} s per task; an unsolved task counts as the limit in the times)")


if __name__ == "__main__":
    main()
