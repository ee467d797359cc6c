"""Bad command-line options: one line naming the option, exit 1; negative numbers parse."""

from __future__ import annotations

from pathlib import Path

import pytest

from engine.cli.program import NEGATIVE_NUMBERS, build_parser


@pytest.mark.parametrize("text", ["-1", "-1,0", "-1.5,-2", "-.5,3e2", "-1e-3,-0", "-2, -3"])
def test_negative_numbers_are_values(text: str) -> None:
    assert NEGATIVE_NUMBERS.match(text)
    args = build_parser().parse_args(["path", "m.map", "--start", text, "--goal", text])
    assert args.start == text and args.goal == text


@pytest.mark.parametrize("text", ["-x", "--start", "-1,a", "-"])
def test_options_stay_options(text: str) -> None:
    assert not NEGATIVE_NUMBERS.match(text)


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        build_parser().parse_args(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.startswith("signworld ")


@pytest.fixture()
def world(tmp_path: Path, relocation: str) -> Path:
    path = tmp_path / "w.sign"
    path.write_text(relocation)
    return path


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (
            ["path", "{world}", "--start", "5,8", "--goal", "52,20", "--hweight", "0.5"],
            "--hweight: expected a number >= 1",
        ),
        (
            ["path", "{world}", "--start", "5,8", "--goal", "52,20", "--alpha", "0"],
            "--alpha: expected degrees in (0, 180]",
        ),
        (["path", "{world}", "--start", "5,8", "--goal", "52,20", "--delta", "0"], "--delta: expected an integer >= 1"),
        (
            ["path", "{world}", "--start", "5,8", "--goal", "52,20", "--goal-radius", "-1"],
            "--goal-radius: expected a number >= 0",
        ),
        (["path", "{world}", "--start", "5;8", "--goal", "52,20"], "--start: expected X,Y"),
        (["path", "{world}", "--start", "nan,8", "--goal", "52,20"], "--start: coordinates must be finite"),
        (
            ["path", "{world}", "--start", "16.5,8", "--goal", "52,20"],
            "--start: 16.5,8 is inside an obstacle (obstacle 1)",
        ),
        (["path", "{world}", "--start", "5,8", "--goal", "31,20"], "--goal: 31,20 is inside an obstacle (obstacle 2)"),
        (["plan", "{world}", "--trace-depth", "-1"], "--trace-depth: expected an integer >= 0"),
        (["plan", "{world}", "--picture", "out.gif"], "--picture: out.gif must end in .png or .svg"),
        (["plan", "{world}", "--animate", "out.avi"], "--animate: out.avi must end in .gif, .mp4 or .html"),
        (["plan", "{world}", "--dpi", "5"], "--dpi: expected an integer in 30..600, got 5"),
        (
            ["path", "{world}", "--start", "5,8", "--goal", "52,20", "--dpi", "9000"],
            "--dpi: expected an integer in 30..600",
        ),
        (["plan", "{world}", "--trace-json", "/no/such/folder/t.jsonl"], "--trace-json: the folder of"),
        (["plan", "{world}", "--agent", "A9", "--trace"], "--agent: no agent 'A9'"),
        (["plan", "{world}", "--bogus"], "unrecognized arguments: --bogus"),
        (["explain", "{world}", "A7.1"], "A7.1"),
    ],
)
def test_bad_options(
    world: Path, run, expect, capsys: pytest.CaptureFixture[str], argv: list[str], fragment: str
) -> None:
    argv = [a.replace("{world}", str(world)) for a in argv]
    try:
        code, out, err = run(argv)
    except SystemExit as exit_:  # argparse's own errors end the parser, with its usage
        code, err = int(exit_.code or 0), capsys.readouterr().err
    expect(code, err, 1, fragment)
    assert len([line for line in err.splitlines() if "error" in line]) == 1


def test_trace_options_without_trace_warn_and_dash_is_stdout(world: Path, run) -> None:
    import json

    code, out, err = run(
        ["plan", str(world), "--agent", "A1", "--trace-depth", "2", "--trace-json", "-", "--width", "100"]
    )
    assert code == 0, err
    assert "signworld plan: warning: --trace-depth has no effect without --trace" in err
    assert "signworld plan: warning: --agent has no effect without --trace" in err
    first = out.splitlines()[0]
    assert json.loads(first)["id"] == 0  # the trace's JSON lines come first, then the report
    assert "✔ plan found" in out
    assert max(len(line) for line in out.splitlines() if "│" in line) <= 100
