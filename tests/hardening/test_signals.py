"""Ctrl-C: the command line exits 130 with one line; the shell says ``interrupted`` and keeps
its world. SIGINT is sent to a real process in the middle of a long plan or path search."""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from grid.mapio import write_map

STARTED = 4.0  # seconds: the child has set up its Ctrl-C handling and is working
ANSWERED = 30.0  # seconds to wait for the exit; a search left to finish takes minutes


@pytest.fixture(scope="module")
def maze(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 1500 x 1500 serpentine whose LIAN search with a 20 degree limit runs for minutes."""
    blocked = np.zeros((1500, 1500), dtype=bool)
    for row in range(50, 1450, 100):
        blocked[row, :-20] = True
        blocked[row + 50, 20:] = True
    path = tmp_path_factory.mktemp("maze") / "maze.map"
    write_map(path, blocked)
    return path


@pytest.fixture(scope="module")
def large_world(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from engine.generate import TaskSpec, generate_task

    path = tmp_path_factory.mktemp("world") / "large.sign"
    path.write_text(generate_task(TaskSpec(agents=20, obstacles=50, types=2, size=(256, 256), seed=0)))
    return path


@pytest.fixture(scope="module")
def maze_world(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The serpentine as a .sign world: A1's LIAN (20 degrees) searches it for minutes."""
    walls = []
    for row in range(50, 1450, 100):
        walls.append(f"  wall polygon((0, {row}), (1480, {row}), (1480, {row + 1}), (0, {row + 1}))")
        walls.append(f"  wall polygon((20, {row + 50}), (1500, {row + 50}), (1500, {row + 51}), (20, {row + 51}))")
    text = (
        "workspace {\n  bounds (0, 0) (1500, 1500)\n"
        + "\n".join(walls)
        + "\n}\n"
        + """sign agent
sign place
sign move { significance (?a: agent, ?from: place, ?to: place) { ?a, ?from => ?a, ?to } }
sign "place G" : place { image { point(1499, 1499) } }
agent A1 : agent {
  at point(1, 1)
  meaning move { path lian(alpha = 20, delta = 3) }
}
goal { A1, "place G" }
"""
    )
    path = tmp_path_factory.mktemp("maze") / "maze.sign"
    path.write_text(text)
    return path


def _interrupt(process: subprocess.Popen[str], stdin: str | None = None) -> tuple[int, str, str]:
    time.sleep(STARTED)
    assert process.poll() is None, "the command ended before it could be interrupted"
    process.send_signal(signal.SIGINT)
    try:
        out, err = process.communicate(stdin, timeout=ANSWERED)
    except subprocess.TimeoutExpired:
        process.kill()
        process.communicate()
        pytest.fail("the interrupt was not answered")
    return process.returncode, out, err


def test_path_search_in_a_compiled_kernel(maze: Path, spawn) -> None:
    process = spawn(
        ["path", str(maze), "--start", "0,0", "--goal", "1499,1499", "--algo", "lian", "--alpha", "20", "--delta", "3"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    code, out, err = _interrupt(process)
    assert (code, out, err) == (130, "", "signworld path: interrupted\n")


def test_plan(large_world: Path, spawn) -> None:
    process = spawn(["plan", str(large_world)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    code, out, err = _interrupt(process)
    assert (code, out, err) == (130, "", "signworld plan: interrupted\n")


def test_shell_keeps_its_world(large_world: Path, spawn) -> None:
    process = spawn(["repl", "--script"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert process.stdin is not None
    process.stdin.write(f"load {large_world}\nrun\n")
    process.stdin.flush()
    code, out, err = _interrupt(process, "agents\nquit\n")
    assert "Traceback" not in err and "internal error" not in err, err
    assert err.count("interrupted") == 1
    assert "loaded" in out and "A20" in out.split("loaded", 1)[1]  # `agents` still sees the world
    assert code == 0


def _failing(error: BaseException):
    def func(args) -> int:
        raise error

    return func


def _interrupt_in_a_kernel() -> SystemError:
    """What numba's dispatcher raises when Ctrl-C arrives while a compiled kernel runs."""
    try:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as interrupt:
            raise SystemError("CPUDispatcher(<function lian>) returned a result with an exception set") from interrupt
    except SystemError as error:
        return error


@pytest.mark.parametrize(
    ("error", "code", "message"),
    [
        (KeyboardInterrupt(), 130, "signworld check: interrupted\n"),
        (_interrupt_in_a_kernel(), 130, "signworld check: interrupted\n"),
        (MemoryError(), 1, "signworld check: error: out of memory\n"),
    ],
    ids=["interrupt", "interrupt in a kernel", "out of memory"],
)
def test_one_line_and_the_documented_code(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], error: BaseException, code: int, message: str
) -> None:
    import engine.cli.check
    from engine.cli.program import main

    monkeypatch.setattr(engine.cli.check, "run", _failing(error))
    assert main(["check", "w.sign"]) == code
    captured = capsys.readouterr()
    assert (captured.out, captured.err) == ("", message)


def test_other_system_errors_are_not_taken_for_interrupts(monkeypatch: pytest.MonkeyPatch) -> None:
    import engine.cli.check
    from engine.cli.program import is_interrupt, main

    assert not is_interrupt(SystemError("something else"))
    monkeypatch.setattr(engine.cli.check, "run", _failing(SystemError("something else")))
    with pytest.raises(SystemError):
        main(["check", "w.sign"])


def test_shell_answers_ctrl_c_inside_a_compiled_search(maze_world: Path, spawn) -> None:
    process = spawn(
        ["repl", "--script", str(maze_world)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    assert process.stdin is not None and process.stdout is not None
    assert process.stdout.readline().startswith("loaded ")
    process.stdin.write('path A1 "place G"\n')
    process.stdin.flush()
    code, out, err = _interrupt(process, "agents\nquit\n")
    assert "Traceback" not in err and "SystemError" not in err and "internal error" not in err, err
    assert err.count("interrupted") == 1
    assert "A1 start" in out  # `agents` ran after the interrupt, on the same world
    assert "A1 →" not in out  # the interrupted search printed nothing
    assert code == 0
