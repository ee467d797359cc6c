"""``signworld batch SPEC.toml | FILE...``: a benchmark sweep with per-run limits and resumable rows.

Exit codes: 0 the sweep ran every job (whatever their outcomes: those are the rows), 1 bad input
(the spec, an option; nothing runs), 130 interrupted by Ctrl-C (the finished rows are kept).
See ``docs/batch.md``.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

from engine.cli.program import EXIT_BAD_INPUT, EXIT_OK, UsageError

EXIT_INTERRUPTED = 130


def register(subparsers: Any) -> None:
    """Add the ``batch`` sub-command.

    Examples
    --------
    >>> from engine.cli.program import build_parser
    >>> build_parser().parse_args(["batch", "s.toml", "--out", "r"]).executor
    'process'
    """
    parser = subparsers.add_parser(
        "batch",
        help="run a benchmark sweep: tasks x configurations, each run in its own process with limits",
        description=(
            "Run every (task, configuration) of SPEC.toml, or the default configuration on the "
            "FILEs (.sign worlds, .scen scenarios, PDDL problems with --domain), each run in its own "
            "process with a wall-time and a memory limit. Rows go to DIR/results.csv and "
            "DIR/results.jsonl as each run ends; a summary table follows. Exit 0: the sweep ran, "
            "1: bad input, 130: interrupted (finished rows kept)."
        ),
    )
    parser.add_argument(
        "inputs", nargs="+", metavar="SPEC|FILE", help="one .toml spec, or task files (.sign, .scen, .pddl problems)"
    )
    parser.add_argument("--domain", metavar="D.pddl", help="the PDDL domain of the .pddl problem files")
    parser.add_argument("--out", metavar="DIR", required=True, help="the results folder (created if needed)")
    parser.add_argument("--resume", action="store_true", help="keep DIR's rows and run only the jobs without one")
    parser.add_argument(
        "--executor",
        default="process",
        metavar="KIND",
        help="serial, process[:N] (a local pool, N = cores by default) or "
        "dask[:ADDRESS] (a LocalCluster, or the scheduler at ADDRESS)",
    )
    parser.add_argument("--time-limit", type=float, metavar="S", help="wall-time seconds per run (spec: limits.time)")
    parser.add_argument(
        "--memory-limit", type=int, metavar="MIB", help="address space per run in MiB (spec: limits.memory)"
    )
    parser.add_argument("--plot", metavar="OUT.png", help="draw a cactus plot (solved vs time) per configuration")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar even on a terminal")
    parser.set_defaults(func=run)


def _check_arguments(args: argparse.Namespace) -> None:
    if args.time_limit is not None and not (math.isfinite(args.time_limit) and args.time_limit > 0):
        raise UsageError(f"--time-limit: expected seconds > 0, got {args.time_limit:g}")
    if args.memory_limit is not None and args.memory_limit < 1:
        raise UsageError(f"--memory-limit: expected MiB >= 1, got {args.memory_limit}")
    if args.plot is not None:
        if Path(args.plot).suffix.lower() != ".png":
            raise UsageError(f"--plot: {args.plot} must end in .png")
        if not Path(args.plot).resolve().parent.is_dir():
            raise UsageError(f"--plot: the folder of {args.plot} does not exist")
    specs = [name for name in args.inputs if name.lower().endswith(".toml")]
    if specs and len(args.inputs) > 1:
        raise UsageError("SPEC: give one .toml spec alone, or task files without a spec")
    if specs and args.domain is not None:
        raise UsageError("--domain: a spec names its domains itself ([[pddl]] domain = ...)")


def run(args: argparse.Namespace) -> int:
    """Validate, sweep, write, summarise (see the module documentation for the exit codes)."""
    _check_arguments(args)
    from rich.console import Console

    from engine.batch import parse_executor, run_batch
    from engine.batch_report import cactus_plot, summarize, summary_table
    from engine.batch_spec import SpecError, files_spec, load_spec

    try:
        parse_executor(args.executor)
        if len(args.inputs) == 1 and args.inputs[0].lower().endswith(".toml"):
            spec = load_spec(args.inputs[0])
        else:
            spec = files_spec(args.inputs, args.domain)
        if args.time_limit is not None or args.memory_limit is not None:
            limits = replace(
                spec.limits,
                **{
                    key: value
                    for key, value in (("time", args.time_limit), ("memory", args.memory_limit))
                    if value is not None
                },
            )
            spec = replace(spec, limits=limits)
        outcome = run_batch(
            spec,
            Path(args.out),
            executor=args.executor,
            resume=args.resume,
            progress=False if args.no_progress else None,
        )
    except SpecError as error:
        print(error, file=sys.stderr)
        return EXIT_BAD_INPUT

    console = Console(highlight=False)
    if not console.is_terminal:
        console = Console(highlight=False, width=132)  # a file or a pipe: no reason to wrap the table
    names = [config.name for config in spec.configs]
    console.print(summary_table(summarize(outcome.rows, names, spec.baseline), spec.baseline))
    total = len(spec.tasks) * len(spec.configs)
    console.print(f"{len(outcome.rows)} of {total} runs in {args.out} ({outcome.ran} run now)")
    if args.plot is not None:
        try:
            cactus_plot(outcome.rows, names, Path(args.plot))
        except OSError as error:
            raise UsageError(f"--plot: cannot write {args.plot}: {error.strerror or error}") from None
    if outcome.interrupted:
        print(
            f"signworld batch: interrupted; the {len(outcome.rows)} finished runs are kept in {args.out} "
            "(--resume continues)",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    return EXIT_OK
