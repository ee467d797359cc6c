"""The ``signworld`` command line: one entry point, one module per sub-command.

Each sub-command lives in ``engine/cli/<name>.py`` and exposes ``register(subparsers)``, which adds
its parser and sets ``func`` (``args -> exit code``). Exit codes: 0 ok, 1 the input is wrong
(bad arguments, invalid ``.sign`` file, out of memory), 2 no plan exists, 130 interrupted (Ctrl-C,
one line on stderr), 141 the reader of the output went away (``| head``; no message).
"""

from __future__ import annotations

import argparse
import atexit
import gc
import importlib
import os
import re
import sys
import threading
from collections.abc import Sequence
from typing import Any, NoReturn

from engine.pipeline import WorldError

COMMAND_MODULES: tuple[str, ...] = (
    "engine.cli.check",
    "engine.cli.fmt",
    "engine.cli.path",
    "engine.cli.plan",
    "engine.cli.explain",
    "engine.cli.generate",
    "engine.cli.repl",
    "engine.cli.convert",
    "engine.cli.batch",
)

EXIT_OK = 0
EXIT_BAD_INPUT = 1
EXIT_NO_PLAN = 2
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE: the reader of stdout went away (``| head``)
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as a shell reports a process ended by Ctrl-C

# A number, or a comma-separated list of numbers, starting with '-' is an option's value
# ("--start -1,0"), not an option: argparse alone accepts only "-1" and "-1.5".
_NUMBER = r"(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
NEGATIVE_NUMBERS = re.compile(rf"^-{_NUMBER}(?:,\s*-?{_NUMBER})*$")


class UsageError(Exception):
    """A command-line argument is wrong; the message names the argument."""


class ArgumentParser(argparse.ArgumentParser):
    """argparse with exit code 1 (bad input) instead of argparse's 2, which means "no plan" here,
    and negative numbers (``-1,0``) read as values."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_NUMBERS  # argparse's hook for this very question

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def build_parser(command: str | None = None) -> ArgumentParser:
    """The ``signworld`` parser with every sub-command, or with ``command``'s alone.

    Registering a command imports its module; a run needs only the one it names (the others cost
    about 10 ms to import). An unknown ``command`` gets them all, so that the error lists them.

    Examples
    --------
    >>> build_parser("fmt").parse_args(["fmt", "w.sign"]).command
    'fmt'
    """
    module = f"engine.cli.{command}"
    modules = (module,) if module in COMMAND_MODULES else COMMAND_MODULES
    parser = ArgumentParser(
        prog="signworld",
        description="Behaviour and path planning for a coalition of cognitive robots.",
    )
    parser.add_argument("--version", action=_VersionAction)
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=ArgumentParser)
    subparsers.required = True
    for module_name in modules:
        importlib.import_module(module_name).register(subparsers)
    return parser


def _version() -> str:
    # importlib.metadata costs ~50 ms to import: only --version pays it
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("signworld")
    except PackageNotFoundError:  # run from a source tree that was never installed
        return "unknown"


class _VersionAction(argparse.Action):
    """argparse's ``version`` action, with the version looked up only when asked for."""

    def __init__(
        self,
        option_strings: Sequence[str],
        dest: str = argparse.SUPPRESS,
        default: str = argparse.SUPPRESS,
        help: str = "show the version and exit",
    ) -> None:
        super().__init__(option_strings=option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        print(f"signworld {_version()}")
        parser.exit()


def is_interrupt(error: BaseException) -> bool:
    """Ctrl-C, also when it arrived inside a compiled (numba) kernel.

    numba's dispatcher returns from the kernel with the interrupt pending and Python reports a
    ``SystemError`` ("returned a result with an exception set") caused by the KeyboardInterrupt.

    Examples
    --------
    >>> is_interrupt(KeyboardInterrupt()), is_interrupt(ValueError())
    (True, False)
    """
    seen = 0
    while error is not None and seen < 8:
        if isinstance(error, KeyboardInterrupt):
            return True
        if not isinstance(error, SystemError):
            return False
        error = error.__cause__ or error.__context__  # type: ignore[assignment]
        seen += 1
    return False


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; ``argv`` None means the command line of this process.

    Called as the program (``argv`` None: the ``signworld`` script, ``python -m engine.cli``) it
    ends the process itself, see :func:`exit_now`; called with a list it returns the exit code.
    """
    if argv is None:
        _single_threaded_blas()
    code = _run(argv)
    if argv is None:
        exit_now(code)
    return code


# OpenBLAS starts one thread per core when numpy is imported (~40 ms of CPU on two cores, more
# on larger machines), for linear algebra the commands never do on matrices large enough to share
# out; a value the user set is kept.
BLAS_THREADS_VARIABLE = "OPENBLAS_NUM_THREADS"


def _single_threaded_blas() -> None:
    """Have numpy's OpenBLAS run in one thread, unless the environment says otherwise or numpy is
    loaded already (then it is too late)."""
    if "numpy" not in sys.modules:
        os.environ.setdefault(BLAS_THREADS_VARIABLE, "1")


def _run(argv: Sequence[str] | None) -> int:
    words = sys.argv[1:] if argv is None else argv
    # the command is the first word (the options before it are --help and --version only)
    parser = build_parser(words[0] if words and not words[0].startswith("-") else None)
    args = parser.parse_args(argv)
    if argv is None and args.command not in IN_MAIN_THREAD:
        return _run_interruptible(args)
    return _dispatch(args)


# The shell reads the terminal and handles Ctrl-C itself, per command; batch handles it too
# (it stops its runs, keeps their rows and prints the summary).
IN_MAIN_THREAD = frozenset({"repl", "batch"})


# Commands whose process runs without the cyclic collector: nearly all they allocate are modules
# and a world that live until the process ends, so collections would only rescan them (~35 ms of
# a path on a 512² map; their planning parts pause it in any case). Not an animation: it renders
# hundreds of frames through matplotlib, whose artists hold reference cycles.
UNCOLLECTED_COMMANDS = frozenset({"plan", "path", "explain"})


def without_collector(args: argparse.Namespace) -> bool:
    """Whether the program may run ``args``' command with the cyclic collector off.

    Examples
    --------
    >>> without_collector(argparse.Namespace(command="path")), without_collector(argparse.Namespace(command="fmt"))
    (True, False)
    >>> without_collector(argparse.Namespace(command="plan", animate="run.gif"))
    False
    """
    return args.command in UNCOLLECTED_COMMANDS and not getattr(args, "animate", None)


def _run_interruptible(args: argparse.Namespace) -> int:
    """Run the command in a worker thread while the main thread waits for Ctrl-C.

    Python runs a signal handler only between bytecodes of the main thread, so an interrupt
    that arrives while a compiled kernel searches a large grid would wait for the kernel (a
    minute, on a 1500 x 1500 maze). The kernels release the GIL, the main thread notices the
    interrupt at once, prints one line and ends the process (:func:`exit_now`), worker and all.
    """
    outcome: list[int] = []
    failure: list[BaseException] = []
    if without_collector(args):
        gc.disable()  # for the rest of the process, which ends when the command does (exit_now)

    def work() -> None:
        try:
            outcome.append(_dispatch(args))
        except BaseException as error:  # noqa: BLE001 - handed to the main thread
            failure.append(error)

    worker = threading.Thread(target=work, name=f"signworld {args.command}", daemon=True)
    try:
        worker.start()
        while worker.is_alive():
            worker.join(0.05)
    except KeyboardInterrupt:
        print(f"signworld {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    if failure:
        raise failure[0]
    return outcome[0]


# Commands that run the grid planners: on a terminal, the first run after an install shows the
# one-time compilation of the planners with a progress line (grid.warmup) instead of a silence.
GRID_COMMANDS = frozenset({"plan", "path", "explain", "batch"})


def _dispatch(args: argparse.Namespace) -> int:
    try:
        if args.command in GRID_COMMANDS and sys.stderr.isatty():
            from grid.warmup import prepare_for_terminal

            prepare_for_terminal()
        return int(args.func(args))
    except UsageError as error:
        print(f"signworld {args.command}: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except WorldError as error:  # the same message from every command that plans a world
        print(error, file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        # the reader (``| head``) has all it wanted: no message, and no second failure when
        # the interpreter flushes stdout at exit
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    except MemoryError:
        print(f"signworld {args.command}: error: out of memory", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BaseException as error:  # KeyboardInterrupt, or a SystemError wrapping one
        if not is_interrupt(error):
            raise
        print(f"signworld {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def _silence_stdout() -> None:
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):
        pass  # stdout is not a real file (tests): nothing will be flushed to a pipe


def exit_now(code: int) -> NoReturn:
    """End the process without the interpreter's teardown.

    Freeing numba's compiled code and the rest of the heap at exit takes ~0.4 s after a plan, a
    quarter of the whole command, and nothing depends on it: the exit handlers run and the
    standard streams are flushed, then the process leaves.
    """
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except BrokenPipeError:
            # the reader went away before the buffered output was written: as if it had gone
            # while the command ran (see _dispatch), no message
            if stream is sys.stdout and code == EXIT_OK:
                code = EXIT_BROKEN_PIPE
        except (OSError, ValueError, AttributeError):
            pass  # closed: nothing more can be written anyway
    os._exit(code)


if __name__ == "__main__":
    sys.exit(main())
