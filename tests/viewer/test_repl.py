"""The shell: commands in-process on a hand-made world, and the real CLI driven through stdin."""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import pytest
from rich.console import Console

from engine.ui.repl import Repl, history_path
from engine.ui.text import parse_features
from kb.model import Literal, Point, Polygon, SignLink

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "relocation.sign"
needs_engine = pytest.mark.skipif(
    not EXAMPLE.exists() or not all((ROOT / "engine" / f).exists() for f in ("coalition.py", "cli/plan.py")),
    reason="end-to-end: needs the example world, the coalition and every CLI command",
)


class Shell:
    """A Repl over a recording console; ``run(line)`` returns what the command printed."""

    def __init__(self, world=None) -> None:
        self.out = io.StringIO()
        self.repl = Repl(Console(file=self.out, width=100, color_system=None))
        self.repl.world = world

    def run(self, line: str) -> str:
        start = self.out.tell()
        self.keep_going = self.repl.execute(line)
        self.out.seek(start)
        text = self.out.read()
        self.out.seek(0, io.SEEK_END)
        return text


@pytest.fixture
def shell(world) -> Shell:
    return Shell(world)


def test_help_lists_every_command(shell: Shell) -> None:
    text = shell.run("help")
    for name in (
        "load",
        "signs",
        "show",
        "agents",
        "beliefs",
        "recognize",
        "plan",
        "run",
        "trace",
        "explain",
        "path",
        "quit",
    ):
        assert name in text
    assert "trace [ID] [depth=N] [agent=NAME]" in text
    assert shell.run("help show").startswith("show SIGN: ")


def test_signs_filters_by_text_or_glob(shell: Shell) -> None:
    text = shell.run("signs place")
    assert '"place X1"' in text and "obstacle" not in text
    text = shell.run("signs obstacle*")
    assert '"obstacle 1"' in text and "obstacle_type" in text and '"place X1"' not in text
    assert "no sign matches" in shell.run("signs zebra")


def test_show_renders_the_sign_with_columns(shell: Shell) -> None:
    text = shell.run('show "obstacle 1"')
    assert 'matrix 1: "place X6" | ot1' in text and "column 2: ot1" in text
    assert shell.run("show obstacle 1") == text  # quotes are optional
    assert "specific to A1:" in shell.run("show I")


def test_agents_and_beliefs(shell: Shell) -> None:
    text = shell.run("agents")
    assert "destroy where ?o : ot1" in text and '"place X5"' in text
    beliefs = shell.run("beliefs A1")
    assert 'A1 believes: A1, "place X4" | A2, "place X5"' in beliefs
    assert 'A1 wants:    A1, "place X1"' in beliefs
    assert "must ask for: destroy → A2" in beliefs


def test_beliefs_and_plan_use_the_own_goal_the_coalition_plans(world) -> None:
    # the shell gave an agent the goal events naming it, and every event when none did, where the
    # coalition gives an event naming no member to the first agent: the shell showed goals nobody planned
    from dataclasses import replace

    shell = Shell(replace(world, goal=world.goal + (frozenset({"obstacle 1", "empty"}),)))
    wants = {
        agent: next(line for line in shell.run(f"beliefs {agent}").splitlines() if "wants:" in line)
        for agent in ("A1", "A2")
    }
    assert wants == {"A1": 'A1 wants:    A1, "place X1" | empty, "obstacle 1"', "A2": 'A2 wants:    A2, "place X1"'}


def test_errors_are_reported_and_the_shell_goes_on(shell: Shell) -> None:
    assert "error: unknown command 'frob'" in shell.run("frob")
    assert shell.keep_going
    assert "error: no agent 'A9'; the agents are A1, A2" in shell.run("beliefs A9")
    assert "error: no sign 'zebra'" in shell.run("show zebra")
    assert "error: no plan yet: run first" in shell.run("explain A1.1")
    assert "error: no trace yet" in shell.run("trace")
    assert "cannot read a feature" in shell.run("recognize point(1, 2) @@")
    assert shell.repl.failures == 6
    assert shell.keep_going
    shell.run("quit")
    assert not shell.keep_going


def test_commands_that_need_a_world_say_so() -> None:
    empty = Shell()
    assert "no world loaded: load FILE first" in empty.run("signs")
    assert "no world loaded" in empty.run("run")


def test_recognize_reports_actualised_signs_and_activations(shell: Shell) -> None:
    text = shell.run("recognize point(16.5, 7.5) ot1")
    assert '"obstacle 1"' in text and '"place X6"' in text
    assert 'point(16.5, 7.5) → "place X6" (1.00) → "obstacle 1"' in text
    assert '"place X4"' in shell.run("recognize point(5, 8) as A1")
    assert "threshold must be in (0, 1]" in shell.run("recognize ot1 threshold=3")


def test_path_reports_the_blocking_obstacles(shell: Shell) -> None:
    text = shell.run("path A1 place X1")
    assert 'A1 → "place X1" with path lian(alpha=30, delta=4): blocked' in text
    assert 'blocked by "obstacle 1"' in text and 'blocked by "obstacle 2"' in text
    found = shell.run("path A2 place X6")
    assert ": ok, length" in found and "path: (5.5, 32.5)" in found


def test_path_and_explain_report_a_detour_the_turn_limit_forces() -> None:
    # `plan` printed the detour line under such a move; the shell's path and explain said nothing
    detour = "detour: turn limit 30°, 44.5 vs 25.2 any-angle"
    shell = Shell()
    shell.run(f"load {ROOT / 'tests' / 'viewer' / 'data' / 'turn_limit_pocket.sign'}")
    found = shell.run('path A1 "place G"')
    assert ": ok, length 44.46" in found and f"\n  {detour}\n" in found
    shell.run("run")
    assert "\nDetour: turn limit 30°, 44.5 vs 25.2 any-angle.\n" in shell.run("explain A1.1") + "\n"
    shell.run(f"load {EXAMPLE}")
    assert "detour" not in shell.run("path A2 place X6")  # a path without a loop has no such line


def test_trace_and_explain_browse_the_last_result(shell: Shell, result) -> None:
    shell.repl.result, shell.repl.trace = result, result.trace
    assert "because A1 asked (message 1)" in shell.run("explain A2.2")
    assert "valid ids: A1.1, A1.2, A1.3, A2.1, A2.2, A2.3, m1" in shell.run("explain A7.1")
    assert shell.run("trace 9").startswith("recognition [A1] blocked cells recognised  #9")
    filtered = shell.run("trace depth=3 agent=A2")
    assert filtered.startswith("trace: 33 records, agent A2")
    assert "A2 plans with the request" in filtered and "A1 plans" not in filtered
    assert "trace: 'x' is not a number" in shell.run("trace x")
    assert "cannot read 'colour=red'" in shell.run("trace colour=red")


def test_picture_draws_the_last_result(shell: Shell, result, tmp_path: Path) -> None:
    out = tmp_path / "plan.svg"
    assert "no plan yet: run first" in shell.run(f"picture {out}")
    shell.repl.result = result
    assert "use .png or .svg" in shell.run(f"picture {tmp_path / 'plan.gif'}")
    assert "needs one file name" in shell.run("picture")
    assert shell.run(f"picture {out}") == f"wrote {out}\n"
    assert out.read_bytes().startswith(b"<?xml")
    assert "error:" in shell.run(f"picture {tmp_path / 'missing' / 'plan.png'}")


def test_parse_features() -> None:
    assert parse_features('point(1, 2.5), "place X6" ot1 3 0.5') == [
        Point(1.0, 2.5),
        SignLink("place X6"),
        SignLink("ot1"),
        Literal(3),
        Literal(0.5),
    ]
    assert parse_features("polygon((0,0), (1,0), (1,1))") == [Polygon(((0.0, 0.0), (1.0, 0.0), (1.0, 1.0)))]
    assert parse_features("") == []
    for bad in ("circle(1, 2, 3)", "polygon((0,0), (1,0))", "point(1)"):
        with pytest.raises(ValueError):
            parse_features(bad)


def test_recognize_without_features_says_how_to_write_them(shell: Shell) -> None:
    assert "recognize needs features, e.g. recognize point(16.5, 7.5) ot1" in shell.run("recognize  ")
    assert "error: cannot read a feature at '§'" in shell.run("recognize §")


def test_history_lives_in_the_user_data_dir(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("SIGNWORLD_DATA_DIR", str(tmp_path))
    assert history_path() == tmp_path / "history"
    monkeypatch.delenv("SIGNWORLD_DATA_DIR")
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg"))
    assert history_path() == tmp_path / "xdg" / "signworld" / "history"


def test_the_history_never_creates_a_missing_home(
    shell: Shell, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from prompt_toolkit.input import create_pipe_input
    from prompt_toolkit.output import DummyOutput

    for name in ("SIGNWORLD_DATA_DIR", "XDG_DATA_HOME"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("HOME", str(tmp_path / "gone"))
    assert history_path() is None
    with create_pipe_input() as pipe:
        pipe.send_text("beliefs A1\rquit\r")
        assert shell.repl.run_interactive(input=pipe, output=DummyOutput()) == 0
    assert 'A1 believes: A1, "place X4"' in shell.out.getvalue()
    assert not (tmp_path / "gone").exists()


def run_cli(args: list[str], stdin: str, data: Path) -> subprocess.CompletedProcess[str]:
    # Run from the repository root so the packages resolve the same way as in this process.
    env = dict(os.environ, COLUMNS="100", SIGNWORLD_DATA_DIR=str(data / "data"))
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    return subprocess.run(
        [sys.executable, "-m", "engine.cli", *args],
        input=stdin,
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
        timeout=300,
    )


@needs_engine
def test_cli_repl_reads_commands_from_stdin(tmp_path: Path) -> None:
    bad = tmp_path / "bad.sign"
    bad.write_text('sign place\nsign "place X1" : plaice\n')
    script = (
        "\n".join(
            [
                "signs place",
                "bogus command",
                f"load {bad}",
                'show "obstacle 1"',
                "recognize point(16.5, 7.5) ot1",
                "run",
                "explain m1",
                "quit",
                "signs",  # never reached
            ]
        )
        + "\n"
    )
    done = run_cli(["repl", str(EXAMPLE)], script, tmp_path)
    out, err = done.stdout, done.stderr
    assert "Traceback" not in out + err
    assert "loaded" in out and "22 signs, 2 agents, 7 obstacles (A1, A2)" in out
    assert '"place X1"' in out
    assert "unknown command 'bogus'" in err
    assert f"{bad}:2:" in err  # the loader's diagnostics, then the old world is kept
    assert "kept the world of" in err
    assert 'matrix 1: "place X6" | ot1' in out  # the previous world still answers
    assert "plan found" in out
    assert "Message" in out and "A1 asked A2" in out
    assert out.count("obstacle_type") == 0  # `signs` after quit did not run
    assert "signworld>" not in out  # no prompt noise when stdin is not a terminal
    assert done.returncode == 1  # some commands failed
    assert [p.name for p in tmp_path.iterdir()] == ["bad.sign"]  # scripted mode keeps no history


@needs_engine
def test_cli_explain(tmp_path: Path) -> None:
    done = run_cli(["explain", str(EXAMPLE), "A2.99"], "", tmp_path)
    assert done.returncode == 1
    assert "STEP: no step 'A2.99' in the plan; valid ids:" in done.stderr
    assert "Traceback" not in done.stderr
    step = done.stderr.split("valid ids: ")[1].split(",")[0].strip()
    again = run_cli(["explain", str(EXAMPLE), step], "", tmp_path)
    assert again.returncode == 0, again.stderr
    assert again.stdout.startswith(f"{step}: ")


def completions(shell: Shell, text: str) -> list[str]:
    from prompt_toolkit.completion import CompleteEvent
    from prompt_toolkit.document import Document

    from engine.ui.completion import ShellCompleter

    found = ShellCompleter(shell.repl).get_completions(Document(text), CompleteEvent(completion_requested=True))
    return [c.text for c in found]


def test_completion_of_commands_signs_agents_and_steps(shell: Shell, result) -> None:
    assert completions(shell, "be") == ["beliefs"]
    assert set(completions(shell, "")) == set(shell.repl.commands)
    assert completions(shell, "show place X") == ["place X1", "place X4", "place X5", "place X6"]
    assert completions(shell, 'show "obst') == ["obstacle", "obstacle 1", "obstacle 2", "obstacle_type"]
    assert completions(shell, "beliefs ") == ["A1", "A2"]
    assert completions(shell, "path A2 place Y") == ["place Y3"]
    assert completions(shell, "path A") == ["A1", "A2"]
    assert completions(shell, "recognize point(1, 2) o") == [
        "obstacle",
        "obstacle 1",
        "obstacle 2",
        "obstacle_type",
        "ot1",
    ]
    assert completions(shell, "explain A") == []  # nothing planned yet
    shell.repl.result = result
    assert completions(shell, "explain A2") == ["A2.1", "A2.2", "A2.3"]
    assert completions(shell, "agents x") == []


def test_interactive_shell_keeps_history_in_the_data_dir(
    shell: Shell, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from prompt_toolkit.input import create_pipe_input
    from prompt_toolkit.output import DummyOutput

    monkeypatch.setenv("SIGNWORLD_DATA_DIR", str(tmp_path / "data"))
    with create_pipe_input() as pipe:
        pipe.send_text("beliefs A1\rfrob\rquit\r")
        assert shell.repl.run_interactive(input=pipe, output=DummyOutput()) == 0
    printed = shell.out.getvalue()
    assert 'A1 believes: A1, "place X4"' in printed
    assert "error: unknown command 'frob'" in printed
    history = (tmp_path / "data" / "history").read_text()
    assert "beliefs A1" in history and "frob" in history and "quit" in history


def test_an_unexpected_failure_does_not_end_the_shell(shell: Shell, monkeypatch: pytest.MonkeyPatch) -> None:
    from dataclasses import replace

    def broken(rest: str) -> None:
        raise RuntimeError("boom")

    shell.repl.commands["agents"] = replace(shell.repl.commands["agents"], run=broken)
    assert "error: internal error in agents: RuntimeError: boom" in shell.run("agents")
    assert shell.keep_going
    assert '"place X1"' in shell.run("signs place")


def test_completion_of_file_names(shell: Shell, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "worlds").mkdir()
    (tmp_path / "worlds" / "a.sign").write_text("sign a\n")
    (tmp_path / "worlds" / "b.txt").write_text("")
    (tmp_path / "worlds" / "p.png").write_bytes(b"")
    (tmp_path / ".hidden.sign").write_text("")
    monkeypatch.chdir(tmp_path)
    assert completions(shell, "load ") == ["worlds/"]
    assert completions(shell, "load wor") == ["worlds/"]
    assert completions(shell, "load worlds/") == ["a.sign"]
    assert completions(shell, "load x.sign worlds/a") == ["a.sign"]  # the last of several files
    assert completions(shell, "picture worlds/") == ["p.png"]
    assert completions(shell, f"load {tmp_path}/worlds/") == ["a.sign"]
    assert completions(shell, "load nowhere/") == []


def test_did_you_mean_on_unknown_names(shell: Shell) -> None:
    assert "did you mean agents?" in shell.run("agnets")
    assert "no agent 'A3'" in shell.run("beliefs A3")
    assert "(did you mean A1?)" in shell.run("beliefs a1")
    assert 'did you mean "place X1"?' in shell.run('show "place X11"')


def test_an_interrupt_ends_the_command_not_the_shell(shell: Shell, monkeypatch: pytest.MonkeyPatch) -> None:
    from dataclasses import replace

    world = shell.repl.world

    def interrupted(rest: str) -> None:
        raise KeyboardInterrupt

    def interrupted_in_a_kernel(rest: str) -> None:
        # what numba's dispatcher raises when Ctrl-C arrives while a kernel runs
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as error:
            raise SystemError("CPUDispatcher(<function lian>) returned a result with an exception set") from error

    for broken in (interrupted, interrupted_in_a_kernel):
        shell.repl.commands["run"] = replace(shell.repl.commands["run"], run=broken)
        text = shell.run("run")
        assert "interrupted" in text and "internal error" not in text and "SystemError" not in text
        assert shell.keep_going and shell.repl.world is world
