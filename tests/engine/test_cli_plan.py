"""`signworld plan` and `signworld generate` on the command line: output, exit codes, files."""

from __future__ import annotations

import io
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from engine.cli.program import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = str(ROOT / "examples" / "relocation.sign")


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_plan_json_has_the_promised_fields_and_is_byte_identical(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "plan", EXAMPLE, "--json")
    assert code == 0
    data = json.loads(out)
    assert data["success"] is True and data["reason"] == ""
    for name in ("A1", "A2"):
        agent = data["agents"][name]
        assert agent["in_goal"] is True and len(agent["final"]) == 2
        for step in agent["steps"]:
            assert {"id", "action", "args", "operator"} <= set(step)
            if step["kind"] == "move":
                assert len(step["path"]) >= 2
    assert {"id", "from", "to", "action", "args", "accepted"} <= set(data["messages"][0])
    assert sorted(data["destroyed"]) == ["obstacle 1", "obstacle 2"]
    assert data["makespan"] > 0 and data["simulation"]["ok"] is True
    _, again, _ = run(capsys, "plan", EXAMPLE, "--json")
    assert again == out


def test_plan_report_and_trace(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    trace_file = tmp_path / "trace.jsonl"
    code, out, _ = run(
        capsys, "plan", EXAMPLE, "--trace", "--trace-depth", "2", "--agent", "A1", "--trace-json", str(trace_file)
    )
    assert code == 0
    assert "A1" in out and "obstacle 1" in out
    records = [json.loads(line) for line in trace_file.read_text().splitlines()]
    assert records[0]["kind"] == "run" and any(r["kind"] == "message" for r in records)


def test_plan_picture(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    picture = tmp_path / "plan.svg"
    code, _, _ = run(capsys, "plan", EXAMPLE, "--json", "--picture", str(picture))
    assert code == 0 and picture.read_text().lstrip().startswith("<")


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["--agent", "A9"], "--agent"),
        (["--trace-depth", "-1"], "--trace-depth"),
        (["--picture", "out.gif"], "--picture"),
        (["--trace-json", "/no/such/folder/t.jsonl"], "--trace-json"),
    ],
)
def test_bad_arguments_exit_1_naming_the_option(
    capsys: pytest.CaptureFixture[str], argv: list[str], fragment: str
) -> None:
    code, out, err = run(capsys, "plan", EXAMPLE, *argv)
    assert code == 1 and fragment in err and out == ""


def test_an_invalid_file_exits_1_with_its_diagnostic(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    bad = tmp_path / "bad.sign"
    bad.write_text("sign a : nowhere\n")
    code, out, err = run(capsys, "plan", str(bad))
    assert code == 1 and "bad.sign:1:" in err and out == ""
    code, _, err = run(capsys, "plan", str(tmp_path / "missing.sign"))
    assert code == 1 and "missing.sign" in err


NO_WORKSPACE_TWO_AGENTS = """sign agent
sign place
sign "place X1" : place { image { point(1, 1) } }
agent A1 : agent { at "place X1" }
agent A2 : agent { at "place X1" }
goal { A1, "place X1" }
"""


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (NO_WORKSPACE_TWO_AGENTS, "bad.sign: error: the world declares no workspace, nothing to plan in"),
        ("sign place {\n", "bad.sign:1:13: error: expected 'image', 'significance' or '}', found end of file"),
        (None, "bad.sign: error: cannot read file: no such file"),
    ],
    ids=["no_workspace", "syntax_error", "missing_file"],
)
def test_plan_explain_and_the_shell_refuse_a_bad_world_alike(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, tmp_path: Path, text: str | None, message: str
) -> None:
    # explain ended in a traceback or said it differently where plan printed a diagnostic
    bad = tmp_path / "bad.sign"
    if text is not None:
        bad.write_text(text)
    monkeypatch.chdir(tmp_path)
    plan = run(capsys, "plan", "bad.sign")
    explain = run(capsys, "explain", "bad.sign", "A1.1")
    monkeypatch.setattr(sys, "stdin", io.StringIO("run\n"))
    shell = run(capsys, "repl", "bad.sign", "--script")
    for code, out, err in (plan, explain):
        assert (code, out) == (1, "") and err.splitlines()[0] == message
    assert shell[0] == 1 and message in shell[2].splitlines()


def test_generate_then_plan_unsolvable_exits_2_with_the_reason(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    task = tmp_path / "task.sign"
    code, _, _ = run(
        capsys,
        "generate",
        "--agents",
        "2",
        "--obstacles",
        "2",
        "--types",
        "2",
        "--size",
        "40,40",
        "--seed",
        "4",
        "--unsolvable",
        "-o",
        str(task),
    )
    assert code == 0 and task.exists()
    code, out, err = run(capsys, "plan", str(task), "--json")
    assert code == 2
    assert json.loads(out)["success"] is False
    assert "no plan" in err and '"obstacle 1"' in err


def test_generate_validates_its_arguments(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)  # generate prints the task: nothing lands in the working directory
    code, out, err = run(capsys, "generate", "--agents", "0", "--obstacles", "1")
    assert code == 1 and "--agents" in err and out == ""
    with pytest.raises(SystemExit) as raised:
        main(["generate", "--agents", "1", "--obstacles", "1", "--size", "40x40"])
    assert raised.value.code == 1
    code, out, _ = run(capsys, "generate", "--agents", "1", "--obstacles", "1", "--size", "40,40")
    assert code == 0 and out.startswith("# generated by signworld generate")
    assert not list(tmp_path.iterdir())


def test_the_case_study_runs_as_a_process() -> None:
    completed = subprocess.run(
        [sys.executable, "-m", "engine.cli", "plan", EXAMPLE, "--json"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert completed.returncode == 0, completed.stderr
    assert json.loads(completed.stdout)["success"] is True


def test_the_pipeline_docstring_examples_hold() -> None:
    import doctest

    import engine.pipeline

    assert doctest.testmod(engine.pipeline).attempted > 0 and doctest.testmod(engine.pipeline).failed == 0


def test_a_move_the_turn_limit_makes_a_loop_is_reported_as_a_detour(capsys: pytest.CaptureFixture[str]) -> None:
    world = str(ROOT / "tests" / "engine" / "worlds" / "turn_limit_detour.sign")
    code, out, _ = run(capsys, "plan", world, "--width", "120")
    assert code == 0
    assert out.count("detour: turn limit 30°, 41.5 vs 9.1 straight") == 1
    code, out, _ = run(capsys, "plan", world, "--json")
    first, second = json.loads(out)["agents"]["A1"]["steps"]
    assert "detour" not in first  # facing the stop from the start: a straight 25 units
    assert second["detour"] == {
        "alpha": 30.0,
        "length": second["length"],
        # the straight line from the stop's cell (30.5, 20.5) to the cell the loop enters X1 at
        "any_angle": pytest.approx(math.hypot(9, 1), abs=1e-6),
        "straight": True,
        "ratio": pytest.approx(second["length"] / math.hypot(9, 1), abs=1e-6),
    }


def test_the_package_s_main_is_the_program_regression() -> None:
    # 'from engine.cli import main' gave the dispatcher's module once the command line became a
    # package, and calling it raised TypeError
    from engine.cli import main

    assert main(["check", "examples/relocation.sign"]) == 0
    assert main(["check", "no/such/file.sign"]) == 1
