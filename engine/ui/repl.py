"""The interactive shell: load worlds, look at signs and beliefs, recognise, plan, explain.

``signworld repl [FILE...]`` reads commands with history and tab completion when stdin is a
terminal, and line by line without a prompt otherwise (so it can be scripted and tested). A bad
command prints a message and the shell goes on; a bad file in ``load`` shows its diagnostics and
keeps the previous world.

The session state (the world, the last coalition result, the last trace) lives in a
:class:`Repl` object, never in module globals.

Why one module of this size: the shell is one class with one ``cmd_*`` method per command, so
the command table reads in one place; the helpers above it serve only the shell (the feature
syntax ``recognize`` reads is :func:`engine.ui.text.parse_features`, beside its writer).

Examples
--------
>>> import io
>>> from rich.console import Console
>>> out = Console(file=io.StringIO(), width=80, color_system=None)
>>> shell = Repl(out, out)
>>> shell.execute("frobnicate")
True
>>> "unknown command 'frobnicate'" in out.file.getvalue()
True
>>> shell.execute("quit")
False
"""

from __future__ import annotations

import copy
import ctypes
import fnmatch
import io
import re
import shlex
import sys
import threading
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.console import Console
from rich.markup import escape
from rich.table import Table
from rich.text import Text

from engine.cli.program import is_interrupt
from engine.pipeline import WorldError, load_world, plan_world
from engine.trace import Trace
from engine.ui.text import NUMBER, format_feature, format_situation_data, measure, parse_features
from engine.ui.viewer import PlanReport, SignView, TraceTree
from kb.hierarchy import operator_label
from kb.model import World
from kb.situations import counted, format_situation, quote_name, situation_data
from kb.userdirs import user_dir

if TYPE_CHECKING:
    from engine.result import CoalitionResult
    from engine.symbolic import SymbolicResult


class CommandError(Exception):
    """A command cannot run as typed; the message says what to type instead."""


@dataclass(frozen=True)
class Command:
    name: str
    usage: str
    help: str
    run: Callable[[str], None]
    completes: str = ""  # what the arguments complete to: "sign", "agent", "agent sign", "file"


def history_path() -> Path | None:
    """Where the shell's history lives: ``history`` in signworld's user data folder
    (:func:`kb.userdirs.user_dir`: ``$SIGNWORLD_DATA_DIR``, else ``$XDG_DATA_HOME/signworld``,
    else ``~/.local/share/signworld``); None without a home folder (the history is then kept in
    memory).

    Examples
    --------
    >>> history_path().name
    'history'
    """
    folder = user_dir("data")
    return folder / "history" if folder is not None else None


def _raise_in(thread: threading.Thread, error: type[BaseException]) -> None:
    """Have ``thread`` raise ``error`` at its next Python bytecode (CPython's async exception)."""
    if thread.ident is not None:
        ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(thread.ident), ctypes.py_object(error))


def did_you_mean(name: str, choices: Iterable[str]) -> str | None:
    """The choice closest to a mistyped ``name``, if one is close enough.

    Examples
    --------
    >>> did_you_mean("agnets", ["agents", "beliefs"]), did_you_mean("zz", ["agents"])
    ('agents', None)
    """
    import difflib

    pool = list(choices)
    folded = {c.lower(): c for c in pool}
    close = difflib.get_close_matches(name.lower(), list(folded), n=1, cutoff=0.6)
    return folded[close[0]] if close else None


# ---- the shell -------------------------------------------------------------------------------


class Repl:
    """One interactive session.

    Parameters
    ----------
    console
        Where results go.
    errors
        Where error messages go (the same console by default).
    """

    def __init__(self, console: Console, errors: Console | None = None) -> None:
        self.console = console
        self.errors = errors if errors is not None else console
        self.world: World | None = None
        self.paths: tuple[str, ...] = ()
        self.result: CoalitionResult | SymbolicResult | None = None
        self.trace: Trace | None = None
        self.failures = 0
        self.commands: dict[str, Command] = {}
        for command in (
            Command("help", "help [COMMAND]", "list the commands, or explain one", self.cmd_help, "command"),
            Command(
                "load",
                "load FILE...",
                "load a world from .sign files (replaces the current one)",
                self.cmd_load,
                "file",
            ),
            Command(
                "signs",
                "signs [PATTERN]",
                "list the common signs (PATTERN: text or a glob like 'place*')",
                self.cmd_signs,
            ),
            Command(
                "show",
                "show SIGN",
                "a sign's image, significance and personal meanings, with columns",
                self.cmd_show,
                "sign",
            ),
            Command("agents", "agents", "the coalition members, where they start, what they can do", self.cmd_agents),
            Command(
                "beliefs",
                "beliefs AGENT",
                "what an agent believes and wants, and whom it can ask",
                self.cmd_beliefs,
                "agent",
            ),
            Command(
                "recognize",
                "recognize FEATURES [threshold=T] [as AGENT]",
                "bottom-up recognition, e.g. recognize point(16.5, 7.5) ot1",
                self.cmd_recognize,
                "sign",
            ),
            Command(
                "plan",
                "plan AGENT",
                "one agent's PMA plan for its part of the goal (no coalition)",
                self.cmd_plan,
                "agent",
            ),
            Command("run", "run", "plan the whole coalition, simulate, report", self.cmd_run),
            Command(
                "trace",
                "trace [ID] [depth=N] [agent=NAME]",
                "the trace of the last run or plan, or one record's subtree",
                self.cmd_trace,
            ),
            Command(
                "explain",
                "explain STEP",
                "why a step (A2.2) or message (m1) of the last run is there",
                self.cmd_explain,
                "step",
            ),
            Command(
                "path",
                "path AGENT PLACE",
                "one path query from the agent's start to a place",
                self.cmd_path,
                "agent sign",
            ),
            Command(
                "picture", "picture OUT.png|OUT.svg", "draw the last run's plan into a file", self.cmd_picture, "file"
            ),
            Command("quit", "quit", "leave the shell (also: exit, end of input)", self.cmd_quit),
        ):
            self.commands[command.name] = command
        self._quit = False

    # -- running commands

    def execute(self, line: str) -> bool:
        """Run one command line; False when the shell should stop."""
        text = line.strip()
        if not text or text.startswith("#"):
            return True
        name, _, rest = text.partition(" ")
        name = name.lower()
        if name == "exit":
            name = "quit"
        command = self.commands.get(name)
        try:
            if command is None:
                close = did_you_mean(name, list(self.commands) + ["exit"])
                hint = f" (did you mean {close}?)" if close else ""
                raise CommandError(f"unknown command {name!r}{hint}; type help for the list")
            self._run_stoppable(command, rest.strip())
        except CommandError as error:
            self._error(str(error))
        except WorldError as error:  # the message `signworld plan` prints for the same world
            self.failures += 1
            self.errors.print(str(error), markup=False, highlight=False, soft_wrap=True)
        except (KeyError, ValueError) as error:
            message = error.args[0] if error.args else str(error)
            self._error(str(message))
        except MemoryError:
            self._error(f"{name}: out of memory")
        except BaseException as error:  # noqa: BLE001 - a shell outlives a failing command
            if is_interrupt(error):
                # Ctrl-C ends the command, not the shell: the world and the last result stay
                # (commands assign them only once they are complete).
                self.errors.print(Text("interrupted", style="bold red"))
            elif isinstance(error, Exception):
                self._error(f"internal error in {name}: {type(error).__name__}: {error}")
            else:
                raise  # SystemExit and the like
        return not self._quit

    # the state a command may change; copied back from its session only when it completes
    _STATE = ("world", "paths", "result", "trace", "failures", "_quit")

    def _run_stoppable(self, command: Command, rest: str) -> None:
        """Run a command in a worker thread, so that Ctrl-C is answered at once.

        Python handles a signal only in the main thread and between bytecodes; a compiled
        path search (which releases the GIL) can run for a minute without either. The command
        runs on a shallow copy of the session; the main thread waits for it. When it completes,
        its state becomes the session's. On Ctrl-C the copy's output is silenced, the worker
        gets a KeyboardInterrupt at its next bytecode (when the kernel returns) and the
        session keeps its world and last result.
        """
        session = copy.copy(self)
        run = command.run
        if getattr(run, "__self__", None) is self:  # a bound cmd_* method: bind it to the copy
            run = run.__func__.__get__(session)  # type: ignore[attr-defined]
        failure: list[BaseException] = []

        def work() -> None:
            try:
                run(rest)
            except BaseException as error:  # noqa: BLE001 - handed to the main thread
                failure.append(error)

        worker = threading.Thread(target=work, name=f"repl {command.name}", daemon=True)
        worker.start()
        try:
            while worker.is_alive():
                worker.join(0.05)
        except KeyboardInterrupt:
            quiet = Console(file=io.StringIO())
            session.console = session.errors = quiet
            _raise_in(worker, KeyboardInterrupt)
            raise
        if failure:
            raise failure[0]
        for name in self._STATE:
            setattr(self, name, getattr(session, name))

    def _error(self, message: str) -> None:
        self.failures += 1
        self.errors.print(Text(f"error: {message}", style="bold red"), soft_wrap=True)

    def run_lines(self, lines: Iterable[str]) -> int:
        """Run commands from lines (non-interactive); 1 when a command failed, else 0."""
        iterator = iter(lines)
        while True:
            try:
                line = next(iterator)
            except StopIteration:
                break
            except KeyboardInterrupt:  # while waiting for the next line: the shell goes on
                self.errors.print(Text("interrupted", style="bold red"))
                continue
            if not self.execute(line):
                break
        return 1 if self.failures else 0

    def run_interactive(self, *, input: Any = None, output: Any = None) -> int:
        """Read commands with prompt_toolkit: history file and completion.

        ``input`` and ``output`` are prompt_toolkit's, for driving the shell without a terminal.
        """
        # prompt_toolkit only for a terminal: a scripted shell never imports it
        from prompt_toolkit import PromptSession
        from prompt_toolkit.history import FileHistory, InMemoryHistory

        from engine.ui.completion import ShellCompleter

        history: Any = InMemoryHistory()  # without a home, or a folder that cannot be written
        path = history_path()
        if path is not None:
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
                history = FileHistory(str(path))
            except OSError:
                pass
        session: PromptSession[str] = PromptSession(
            history=history, completer=ShellCompleter(self), input=input, output=output
        )
        self.console.print("signworld shell: type help for the commands, quit to leave")
        while True:
            try:
                line = session.prompt("signworld> ")
            except KeyboardInterrupt:
                continue
            except EOFError:
                break
            if not self.execute(line):
                break
        return 0

    # -- helpers

    def _world(self) -> World:
        if self.world is None:
            raise CommandError("no world loaded: load FILE first")
        return self.world

    def _agent(self, name: str) -> str:
        world = self._world()
        if not name:
            raise CommandError(f"name an agent: {', '.join(world.agent_names) or 'the world has none'}")
        if name not in world.agent_names:
            close = did_you_mean(name, world.agent_names)
            hint = f" (did you mean {close}?)" if close else ""
            raise CommandError(f"no agent {name!r}{hint}; the agents are {', '.join(world.agent_names) or 'none'}")
        return name

    def sign_names(self) -> list[str]:
        """Every sign name of the loaded world (common, then agents' specific ones), sorted."""
        if self.world is None:
            return []
        names = {sign.name for sign in self.world.signs}
        for _, signs in self.world.specific:
            names.update(sign.name for sign in signs)
        return sorted(names)

    def _unquote(self, text: str) -> str:
        text = text.strip()
        if len(text) >= 2 and text[0] == text[-1] == '"':
            return text[1:-1]
        return text

    # -- commands

    def cmd_help(self, rest: str) -> None:
        if rest:
            command = self.commands.get(rest.split()[0].lower())
            if command is None:
                raise CommandError(f"no command {rest!r}; type help for the list")
            self.console.print(f"{command.usage}: {command.help}", markup=False)
            return
        table = Table(show_header=False, box=None, pad_edge=False)
        table.add_column(style="bold")
        table.add_column()
        for command in self.commands.values():
            table.add_row(escape(command.usage), escape(command.help))
        self.console.print(table)

    def cmd_load(self, rest: str) -> None:
        try:
            paths = shlex.split(rest)
        except ValueError as error:
            raise CommandError(f"load: {error}") from None
        if not paths:
            raise CommandError("load needs a file: load FILE...")
        try:
            loaded = load_world(paths)
        except WorldError as error:
            self.errors.print(str(error), markup=False, highlight=False, soft_wrap=True)
            kept = f"kept the world of {', '.join(self.paths)}" if self.world else "no world loaded"
            raise CommandError(f"{', '.join(paths)} not loaded ({kept})") from None
        world = loaded.world
        for warning in loaded.warnings:
            self.errors.print(warning.render(), markup=False, highlight=False, soft_wrap=True)
        self.world = world
        self.paths = tuple(paths)
        self.result = None
        self.trace = None
        from engine.cli.check import summary

        # the counts and words of `signworld check`, then who is in the world
        self.console.print(
            f"loaded {summary(paths, world)} ({', '.join(world.agent_names) or 'no agents'})",
            markup=False,
        )

    def cmd_signs(self, rest: str) -> None:
        world = self._world()
        pattern = self._unquote(rest).lower()
        if pattern and not any(ch in pattern for ch in "*?["):
            pattern = f"*{pattern}*"
        table = Table("sign", "is a", "image", "significance", "meanings")
        shown = 0
        for sign in sorted(world.signs, key=lambda s: s.name):
            if pattern and not fnmatch.fnmatchcase(sign.name.lower(), pattern):
                continue
            shown += 1
            table.add_row(
                escape(quote_name(sign.name)),
                escape(", ".join(sign.isa)),
                str(len(sign.image) or ""),
                ", ".join(s.action for s in sign.significance),
                ", ".join(sorted({m.agent for m in sign.meanings})),
            )
        if not shown:
            self.console.print(f"no sign matches {rest!r}", markup=False)
            return
        self.console.print(table)

    def cmd_show(self, rest: str) -> None:
        world = self._world()
        name = self._unquote(rest)
        if not name:
            raise CommandError("show needs a sign name: show SIGN")
        found = False
        if name in world.by_name:
            self.console.print(SignView(world.by_name[name]))
            found = True
        for agent, signs in world.specific:
            for sign in signs:
                if sign.name == name:
                    self.console.print(Text(f"specific to {agent}:", style="magenta"))
                    self.console.print(SignView(sign))
                    found = True
        if not found:
            names = self.sign_names()
            best = did_you_mean(name, names)
            close = [n for n in names if name.lower() in n.lower() and n != best][:8]
            hint = f" (did you mean {quote_name(best)}?)" if best else ""
            hint += f"; similar: {', '.join(close)}" if close else ""
            raise CommandError(f"no sign {name!r}{hint}")

    def cmd_agents(self, rest: str) -> None:
        world = self._world()
        table = Table("agent", "starts at", "position", "can", "parameters")
        for spec in world.agents:
            can = ", ".join(
                c.action + "".join(f" where ?{k.variable} : {k.type}" for k in c.constraints) for c in spec.capabilities
            )
            table.add_row(
                spec.name,
                escape(quote_name(spec.start)),
                f"({spec.position[0]:g}, {spec.position[1]:g})",
                escape(can),
                escape(", ".join(f"{k}={v}" for k, v in spec.parameters)),
            )
        self.console.print(table)

    def cmd_beliefs(self, rest: str) -> None:
        world = self._world()
        agent = self._agent(self._unquote(rest))
        kb = world.knowledge_base(agent)
        start = world.start_situation()
        goal = world.own_goal(agent)
        lines = [
            f"{agent} believes: {format_situation(start)}",
            f"{agent} wants:    {format_situation(goal)}",
        ]
        specific = sorted(s.name for s in world.specific_signs(agent))
        lines.append(f"specific signs: {', '.join(quote_name(n) for n in specific) or 'none'}")
        own: list[str] = []
        for sign in sorted(kb.signs, key=lambda s: s.name):
            for meaning in sign.meanings_of(agent):
                how = (
                    operator_label(meaning.operator)
                    if meaning.operator is not None
                    else (" then ".join(call.action for call in meaning.steps))
                )
                own.append(f"{meaning.action} → {how}")
        lines.append("can do itself: " + ("; ".join(own) or "nothing"))
        actions = sorted({sig.action for sign in kb.signs for sig in sign.significance})
        asks = []
        for action in actions:
            if kb.own_meanings(action):
                continue
            helpers = [m.name for m in kb.helpers_for(action)]
            asks.append(f"{action} → {', '.join(helpers) if helpers else 'nobody'}")
        lines.append("must ask for: " + ("; ".join(asks) or "nothing"))
        for line in lines:
            self.console.print(line, markup=False, highlight=False)

    def cmd_recognize(self, rest: str) -> None:
        from engine.recognition import recognize

        world = self._world()
        agent = None
        match = re.search(r"\s+as\s+(\S+)\s*$", rest)
        if match:
            agent = self._agent(match.group(1))
            rest = rest[: match.start()]
        threshold = 1.0
        match = re.search(rf"(?:^|\s)threshold\s*=\s*({NUMBER})(?=\s|$)", rest)
        if match:
            threshold = float(match.group(1))
            if not 0.0 < threshold <= 1.0:
                raise CommandError(f"threshold must be in (0, 1], got {match.group(1)}")
            rest = rest[: match.start()] + rest[match.end() :]
        features = parse_features(rest)
        if not features:
            raise CommandError("recognize needs features, e.g. recognize point(16.5, 7.5) ot1")
        source: Any = world.knowledge_base(agent) if agent else world
        recognition = recognize(source, features, threshold=threshold)
        if not recognition.actualised:
            self.console.print("nothing is recognised", markup=False)
        else:
            table = Table("sign", "activation")
            for name, value in recognition.actualised:
                table.add_row(escape(quote_name(name)), measure(value, "activation"))
            self.console.print(table)
        trace = Trace()
        root = trace.add(
            "recognition",
            "recognition from the REPL",
            features=[format_feature(f) for f in features],
            actualised=[{"sign": n, "value": v} for n, v in recognition.actualised],
        )
        for activation in recognition.activations:
            trace.add(
                "activation",
                f"{activation.source} activates {activation.target}",
                parent=root,
                source=activation.source,
                target=activation.target,
                value=activation.value,
            )
        if recognition.activations:
            self.console.print(TraceTree(trace, root=root))

    def cmd_plan(self, rest: str) -> None:
        from engine.pma import pma
        from kb.params import parameters_of

        world = self._world()
        agent = self._agent(self._unquote(rest))
        kb = world.knowledge_base(agent)
        trace = Trace()
        start = world.start_situation()
        goal = world.own_goal(agent)
        root = trace.add(
            "agent", f"{agent} plans alone", agent=agent, start=situation_data(start), goal=situation_data(goal)
        )
        result = pma(
            kb,
            start,
            goal,
            agents=frozenset(world.agent_names),
            params=parameters_of(world.agent(agent)),
            trace=trace,
            parent=root,
        )
        self.trace = trace
        if not result.found:
            self.console.print(Text(f"no plan for {agent}: {result.reason}", style="red"))
        else:
            table = Table(
                "#",
                "action",
                "how",
                "serves",
                title=f"{agent}'s plan ({counted(result.expansions, 'expansion')})",
                title_justify="left",
            )
            for index, step in enumerate(result.steps, 1):
                how = "own meaning" if step.mode == "own" else f"ask {step.helper}"
                if step.mode == "own" and step.meaning is not None and step.meaning.operator is not None:
                    how = operator_label(step.meaning.operator)
                table.add_row(
                    str(index),
                    escape(step.action.label()),
                    escape(how),
                    escape(format_situation_data(situation_data(step.serves))),
                )
            self.console.print(table)
        self.console.print("(the trace command shows how it was found)", style="dim")

    def cmd_run(self, rest: str) -> None:
        from engine.symbolic import SymbolicResult

        result = plan_world(self._world(), self.paths)
        self.result = result
        self.trace = result.trace
        if isinstance(result, SymbolicResult):
            self.console.print(result.report(), markup=False, highlight=False)
        else:
            self.console.print(PlanReport(result))

    def coalition_result(self) -> CoalitionResult:
        """The last run's result, for the commands that need a coalition's steps."""
        from engine.symbolic import SymbolicResult

        if self.result is None:
            raise CommandError("no plan yet: run first")
        if isinstance(self.result, SymbolicResult):
            raise CommandError(
                "the world declares no workspace: its plan has no coalition steps to explain "
                "or draw; trace shows why each step was chosen"
            )
        return self.result

    def cmd_trace(self, rest: str) -> None:
        if self.trace is None:
            raise CommandError("no trace yet: run or plan AGENT first")
        root: int | None = None
        depth: int | None = None
        agent: str | None = None
        for word in rest.split():
            key, sep, value = word.partition("=")
            try:
                if not sep and root is None:
                    root = int(key.lstrip("#"))
                elif key == "depth":
                    depth = int(value)
                elif key == "agent":
                    agent = value
                else:
                    raise CommandError(f"trace: cannot read {word!r}; usage: trace [ID] [depth=N] [agent=NAME]")
            except ValueError:
                raise CommandError(f"trace: {word!r} is not a number") from None
        self.console.print(TraceTree(self.trace, root=root, depth=depth, agent=agent))

    def cmd_explain(self, rest: str) -> None:
        from engine.ui.explain import UnknownStep, explain_step

        result = self.coalition_result()
        if not rest:
            raise CommandError("explain needs a step, e.g. explain A2.2 or explain m1")
        try:
            self.console.print(explain_step(result, rest), markup=False, highlight=False, soft_wrap=True)
        except UnknownStep as error:
            raise CommandError(str(error)) from None

    def cmd_path(self, rest: str) -> None:
        from engine.pathops import PathOperators, PlannerSettings, target_of
        from engine.worldgrid import workspace_of

        world = self._world()
        agent_name, _, place_text = rest.strip().partition(" ")
        agent = self._agent(agent_name)
        place = self._unquote(place_text)
        if not place:
            raise CommandError("path needs a place: path AGENT PLACE")
        kb = world.knowledge_base(agent)
        target = target_of(kb, place)
        paths = [m.operator for m in kb.own_meanings("move") if m.operator is not None and m.operator.kind == "path"]
        settings = PlannerSettings.from_operator(paths[0]) if paths else PlannerSettings("auto")
        operators = PathOperators(workspace_of(world))
        start = world.agent(agent).position
        outcome = operators.plan(start, target, settings)
        line = Text(f"{agent} → {quote_name(place)} with {settings.label()}: ")
        line.append(outcome.status, style="green" if outcome.ok else "red")
        if outcome.ok:
            line.append(
                f", length {measure(outcome.length, 'length')}, {counted(len(outcome.points), 'point')}, "
                f"max turn {measure(outcome.max_turn_deg, 'angle')}°, {counted(outcome.expansions, 'expansion')}"
            )
        self.console.print(line)
        if outcome.detour is not None:  # the line `signworld plan` prints under such a move
            self.console.print(f"  {outcome.detour.text()}", markup=False)
        if outcome.reason and not outcome.ok:
            self.console.print(f"  {outcome.reason}", markup=False)
        for obstacle in outcome.blocking:
            label = obstacle.name or f"obstacle #{obstacle.id}"
            self.console.print(
                f"  blocked by {quote_name(label)} ({obstacle.type or 'wall'}, {len(obstacle.cells)} cells)",
                markup=False,
            )
        if outcome.ok:
            shown = ", ".join(f"({x:g}, {y:g})" for x, y in outcome.points[:12])
            more = f", … {len(outcome.points) - 12} more" if len(outcome.points) > 12 else ""
            self.console.print(f"  path: {shown}{more}", markup=False)

    def cmd_picture(self, rest: str) -> None:
        from engine.ui.picture import save_plan_picture

        result = self.coalition_result()
        try:
            (target,) = shlex.split(rest)
        except ValueError:
            raise CommandError("picture needs one file name: picture OUT.png or picture OUT.svg") from None
        try:
            save_plan_picture(result, target)
        except OSError as error:
            raise CommandError(f"{target}: {error.strerror or error}") from None
        self.console.print(f"wrote {target}", markup=False, highlight=False)

    def cmd_quit(self, rest: str) -> None:
        self._quit = True


def main(paths: Sequence[str], *, interactive: bool | None = None) -> int:
    """Start a shell over ``paths``; interactive when stdin is a terminal (unless told)."""
    console = Console(highlight=False)
    errors = Console(stderr=True, highlight=False)
    repl = Repl(console, errors)
    if paths:
        repl.execute("load " + " ".join(shlex.quote(p) for p in paths))
    if interactive is None:
        interactive = sys.stdin.isatty()
    if interactive:
        return repl.run_interactive()
    return repl.run_lines(sys.stdin)


__all__ = ["Command", "CommandError", "Repl", "did_you_mean", "history_path", "main"]
