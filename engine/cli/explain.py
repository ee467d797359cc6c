"""``signworld explain FILE... STEP``: plan the world, then say why a step is in the plan."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from engine.cli.program import EXIT_BAD_INPUT, EXIT_NO_PLAN, EXIT_OK


def _run(args: argparse.Namespace) -> int:
    from engine.pipeline import is_symbolic, load_world, plan_world
    from engine.result import CoalitionResult
    from engine.ui.explain import UnknownStep, explain_step

    loaded = load_world(args.files)
    for warning in loaded.warnings:  # as `signworld plan` prints them
        print(warning.render(), file=sys.stderr)
    if is_symbolic(loaded.world):
        # a purely symbolic world (a PDDL task) is planned without the coalition: its trace says why
        print(
            f"signworld explain: error: {args.files[0]}: the world declares no workspace; "
            "see why each step was chosen with `signworld plan FILE --trace`",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    result = plan_world(loaded.world, args.files)
    assert isinstance(result, CoalitionResult)  # a symbolic world was refused above
    try:
        text = explain_step(result, args.step)
    except UnknownStep as error:
        if not result.success and not result.all_steps():
            print(f"signworld explain: no plan: {result.reason}", file=sys.stderr)
            return EXIT_NO_PLAN
        print(f"signworld explain: error: STEP: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if args.json:
        json.dump(
            {"step": args.step, "success": result.success, "explanation": text.splitlines()},
            sys.stdout,
            ensure_ascii=False,
            indent=2,
        )
        sys.stdout.write("\n")
    else:
        print(text)
    return EXIT_OK


def register(subparsers: Any) -> None:
    """Add the ``explain`` sub-command."""
    parser = subparsers.add_parser(
        "explain",
        help="why a step (A2.2) or message (m1) is in the coalition's plan",
        description=(
            "Plan the world, then explain one step of the common plan in plain sentences: the goal "
            "events it serves, the regressions that chose it, the failure or message that caused it."
        ),
    )
    parser.add_argument("files", nargs="+", metavar="FILE", help=".sign files of the world")
    parser.add_argument("step", metavar="STEP", help="a step id such as A2.2, or a message such as m1")
    parser.add_argument("--json", action="store_true", help="print {step, success, explanation} as JSON")
    parser.set_defaults(func=_run)
