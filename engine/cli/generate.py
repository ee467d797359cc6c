"""``signworld generate``: write a generated smart relocation task as ``.sign`` text."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any


def _size(text: str) -> tuple[int, int]:
    try:
        width, height = (int(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected W,H (two integers), got {text!r}") from None
    return width, height


def register(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "generate",
        help="write a generated smart relocation task (.sign)",
        description="Write a smart relocation task that is solvable by construction: agents in "
        "pockets closed by typed obstacles, a barrier with closed gaps before the goal area, a "
        "chain of help. With --unsolvable, a blocking obstacle's type no member can destroy.",
    )
    parser.add_argument("--agents", type=int, required=True, metavar="N", help="number of agents (>= 1)")
    parser.add_argument("--obstacles", type=int, required=True, metavar="M", help="number of typed obstacles (>= 0)")
    parser.add_argument("--types", type=int, default=2, metavar="K", help="number of obstacle types (default 2)")
    parser.add_argument("--size", type=_size, default=(60, 40), metavar="W,H", help="workspace size (default 60,40)")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="random seed (default 0)")
    parser.add_argument("--unsolvable", action="store_true", help="make the task unsolvable")
    parser.add_argument("-o", "--output", metavar="FILE", help="write to FILE instead of standard output")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from engine.cli.program import UsageError
    from engine.generate import TaskSpec, generate_task  # the language stack only when generating

    spec = TaskSpec(args.agents, args.obstacles, args.types, tuple(args.size), args.seed, args.unsolvable)
    try:
        text = generate_task(spec)
    except ValueError as error:
        raise UsageError(str(error)) from None
    if args.output is None:
        sys.stdout.write(text)
        return 0
    path = Path(args.output)
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as error:
        raise UsageError(f"-o: cannot write {args.output}: {error.strerror}") from None
    return 0
