"""``signworld plan FILE...``: plan the coalition, simulate the common plan, report.

Exit codes: 0 the plan passes the simulation, 1 bad input (arguments, ``.sign`` diagnostics on
stderr), 2 no plan (the reason on stderr; with ``--json`` the object says it too).
``--json`` prints :meth:`engine.result.CoalitionResult.to_dict`, byte-identical for the same input.
"""

from __future__ import annotations

import argparse
import io
import json
import sys
from pathlib import Path
from typing import Any

from engine.cli.program import EXIT_NO_PLAN, EXIT_OK, UsageError

PICTURE_SUFFIXES = (".png", ".svg")


def register(subparsers: Any) -> None:
    """Add the ``plan`` sub-command.

    Examples
    --------
    >>> from engine.cli.program import build_parser
    >>> build_parser().parse_args(["plan", "w.sign", "--json"]).json
    True
    """
    parser = subparsers.add_parser(
        "plan",
        help="plan the coalition, simulate the common plan and report it",
        description=(
            "Load the .sign files as one world, plan every member (PMA with path feedback and "
            "messages), simulate the common plan and print the per-agent report. Exit 0: the plan "
            "passes the simulation, 1: bad input, 2: no plan (the reason is printed)."
        ),
    )
    parser.add_argument("files", nargs="+", metavar="FILE", help=".sign files making one world")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the report")
    parser.add_argument("--trace", action="store_true", help="also print the trace tree")
    parser.add_argument(
        "--trace-depth", type=int, default=None, metavar="N", help="cut the trace tree below depth N (with --trace)"
    )
    parser.add_argument("--agent", metavar="NAME", help="show only NAME's part of the trace (with --trace)")
    parser.add_argument("--trace-json", metavar="FILE", help="write the trace as JSON lines to FILE ('-': stdout)")
    parser.add_argument(
        "--width",
        type=int,
        default=None,
        metavar="N",
        help="lay the report out in N columns (default: the terminal's width; unwrapped when piped)",
    )
    parser.add_argument("--picture", metavar="OUT", help="draw the plan into OUT (.png or .svg)")
    parser.add_argument(
        "--animate",
        metavar="OUT",
        help="write an animated replay of the common plan into OUT (.gif, .mp4 with ffmpeg, .html)",
    )
    parser.add_argument(
        "--dpi",
        type=int,
        default=100,
        metavar="N",
        help="resolution of a PNG picture and of the replay's frames, 30..600 (default 100)",
    )
    parser.add_argument(
        "--search",
        choices=("complete", "satisficing", "greedy"),
        default=None,
        help="override every agent's search parameter (a PDDL task: satisficing)",
    )
    parser.add_argument(
        "--timeout",
        type=float,
        default=None,
        metavar="SECONDS",
        help="override every agent's timeout parameter (seconds per PMA search)",
    )
    parser.set_defaults(func=run)


def _check_arguments(args: argparse.Namespace) -> None:
    if args.timeout is not None and not args.timeout >= 0:
        raise UsageError(f"--timeout: expected a number of seconds >= 0, got {args.timeout}")
    from engine.pipeline import is_pddl_task

    if any(f.lower().endswith(".pddl") for f in args.files) and not is_pddl_task(args.files):
        raise UsageError("FILE: a PDDL task is planned as DOMAIN.pddl PROBLEM.pddl")
    if args.trace_depth is not None and args.trace_depth < 0:
        raise UsageError(f"--trace-depth: expected an integer >= 0, got {args.trace_depth}")
    if not 30 <= args.dpi <= 600:
        raise UsageError(f"--dpi: expected an integer in 30..600, got {args.dpi}")
    if args.width is not None and args.width < 20:
        raise UsageError(f"--width: expected an integer >= 20, got {args.width}")
    for option, given in (("--trace-depth", args.trace_depth is not None), ("--agent", args.agent is not None)):
        if given and not args.trace:
            print(f"signworld plan: warning: {option} has no effect without --trace", file=sys.stderr)
    if args.picture is not None and Path(args.picture).suffix.lower() not in PICTURE_SUFFIXES:
        raise UsageError(f"--picture: {args.picture} must end in .png or .svg")
    if args.animate is not None and Path(args.animate).suffix.lower() not in (".gif", ".mp4", ".html"):
        raise UsageError(f"--animate: {args.animate} must end in .gif, .mp4 or .html")
    for option, target in (("--trace-json", args.trace_json), ("--picture", args.picture), ("--animate", args.animate)):
        if target is not None and target != "-" and not Path(target).resolve().parent.is_dir():
            raise UsageError(f"{option}: the folder of {target} does not exist")


def _write(option: str, path: str, text: str) -> None:
    if path == "-":  # the usual spelling of standard output
        sys.stdout.write(text)
        return
    try:
        Path(path).write_text(text, encoding="utf-8")
    except OSError as error:
        raise UsageError(f"{option}: cannot write {path}: {error.strerror}") from None


def run(args: argparse.Namespace) -> int:
    """Plan, simulate and report (see the module documentation for the exit codes)."""
    _check_arguments(args)
    from engine.pipeline import is_symbolic, load_world, plan_world
    from engine.symbolic import SymbolicResult, with_parameters

    loaded = load_world(args.files)
    for warning in loaded.warnings:  # see docs/signlang.md, Warnings
        print(warning.render(), file=sys.stderr)
    world = with_parameters(loaded.world, search=args.search, timeout=args.timeout)
    if not is_symbolic(world) and args.agent is not None and args.agent not in world.agent_names:
        raise UsageError(f"--agent: no agent {args.agent!r} (the agents are {', '.join(world.agent_names)})")
    result = plan_world(world, args.files)
    if isinstance(result, SymbolicResult):
        return _report_symbolic(args, result)

    # everything is computed before anything is written, so nothing is written half-way
    _write_trace(args, result.trace)
    if args.picture is not None:
        from engine.ui.picture import save_plan_picture

        try:
            save_plan_picture(result, args.picture, dpi=args.dpi)
        except (OSError, ValueError) as error:
            raise UsageError(f"--picture: cannot draw {args.picture}: {error}") from None
    if args.animate is not None:
        from engine.ui.animate import save_plan_animation

        try:
            save_plan_animation(result, args.animate, dpi=args.dpi)
        except (OSError, ValueError) as error:
            raise UsageError(f"--animate: cannot write {args.animate}: {error}") from None

    if args.json:
        sys.stdout.write(json.dumps(result.to_dict(), indent=2, ensure_ascii=False) + "\n")
    elif not _print_plain_report(args, result):
        from engine.ui.viewer import PlanReport, TraceTree, report_console

        console = report_console(args.width)
        if args.trace:
            console.print(TraceTree(result.trace, depth=args.trace_depth, agent=args.agent))
        console.print(PlanReport(result))
    if not result.success:
        # the report's first line gives the reason; JSON readers get it once on stderr
        print(
            f"signworld plan: no plan: {result.reason}"
            if args.json
            else "signworld plan: no plan (the report's first line says why)",
            file=sys.stderr,
        )
        return EXIT_NO_PLAN
    return EXIT_OK


def _print_plain_report(args: argparse.Namespace, result: Any) -> bool:
    """Print the report without rich when rich would print plain text anyway (piped, no
    ``--width``, no ``--trace``): the same bytes, without rich's import (a tenth of a start-up).
    False when the report is left to rich (see :func:`engine.ui.report.plain_report`)."""
    from engine.ui.report import plain_report, plan_report_blocks, prints_plain

    if args.trace or not prints_plain(sys.stdout, args.width):
        return False
    text = plain_report(plan_report_blocks(result))
    if text is None:
        return False
    sys.stdout.write(text)
    return True


def _write_trace(args: argparse.Namespace, trace: Any) -> None:
    """``--trace-json``: the trace as JSON lines, written whole (``-`` is standard output)."""
    if args.trace_json is not None:
        buffer = io.StringIO()
        trace.write_jsonl(buffer)
        _write("--trace-json", args.trace_json, buffer.getvalue())


def _report_symbolic(args: argparse.Namespace, result: Any) -> int:
    """A world without workspace (a PDDL task): the one agent's plan, checked step by step."""
    _write_trace(args, result.trace)
    if args.picture is not None:
        raise UsageError("--picture: a world without workspace has nothing to draw")
    if args.json:
        sys.stdout.write(json.dumps(result.to_dict(), indent=2, ensure_ascii=False) + "\n")
    else:
        if args.trace:
            from rich.console import Console

            from engine.ui.viewer import TraceTree

            Console(highlight=False).print(TraceTree(result.trace, depth=args.trace_depth, agent=args.agent))
        print(result.report())
    if not result.success:
        print(f"signworld plan: no plan: {result.reason}", file=sys.stderr)
        return EXIT_NO_PLAN
    return EXIT_OK
