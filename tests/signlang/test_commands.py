"""``signworld check`` and ``signworld fmt``: exit codes, messages, atomic rewriting."""

from __future__ import annotations

from pathlib import Path

import pytest

import engine.cli.check as cmd_check
import engine.cli.fmt as cmd_fmt
from engine.cli.program import ArgumentParser

ROOT = Path(__file__).resolve().parents[2]
RELOCATION = ROOT / "examples" / "relocation.sign"


def run(*argv: str) -> int:
    parser = ArgumentParser(prog="signworld")
    subparsers = parser.add_subparsers(dest="command", parser_class=ArgumentParser)
    cmd_check.register(subparsers)
    cmd_fmt.register(subparsers)
    args = parser.parse_args([str(a) for a in argv])
    return args.func(args)


def test_check_prints_a_summary(capsys: pytest.CaptureFixture[str]) -> None:
    assert run("check", RELOCATION) == 0
    assert capsys.readouterr().out == f"{RELOCATION}: 22 signs, 2 agents, 7 obstacles\n"


def test_check_reports_diagnostics_on_stderr(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.sign"
    bad.write_text("sign a : b\nsign a\n", encoding="utf-8")
    assert run("check", bad) == 1
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.splitlines() == [
        f'{bad}:1:10: error: undefined sign "b"',
        "sign a : b",
        "         ^",
        f'{bad}:2:6: error: sign "a" defined twice (first at {bad}:1:6)',
        "sign a",
        "     ^",
        "signworld check: 2 errors",
    ]


def test_unknown_argument_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as caught:
        run("check", "--frobnicate", RELOCATION)
    assert caught.value.code == 1
    assert "unrecognized arguments: --frobnicate" in capsys.readouterr().err


def test_fmt_prints_canonical_text(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "w.sign"
    path.write_text("sign   a # the a\n", encoding="utf-8")
    assert run("fmt", path) == 0
    assert capsys.readouterr().out == "sign a  # the a\n"
    assert path.read_text(encoding="utf-8") == "sign   a # the a\n"


def test_fmt_check_names_non_canonical_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good, messy = tmp_path / "good.sign", tmp_path / "messy.sign"
    good.write_text("sign a\n", encoding="utf-8")
    messy.write_text("sign  a\n", encoding="utf-8")
    assert run("fmt", "--check", good) == 0
    assert run("fmt", "--check", good, messy) == 1
    err = capsys.readouterr().err
    assert str(messy) in err and str(good) not in err


def test_fmt_write_rewrites_good_files_and_leaves_bad_ones(tmp_path: Path) -> None:
    good, bad = tmp_path / "good.sign", tmp_path / "bad.sign"
    good.write_text("sign  a   :b\n", encoding="utf-8")
    bad.write_text("sign  a : {\n", encoding="utf-8")
    good.chmod(0o640)
    assert run("fmt", "--write", good, bad) == 1
    assert good.read_text(encoding="utf-8") == "sign a : b\n"
    assert good.stat().st_mode & 0o777 == 0o640
    assert bad.read_text(encoding="utf-8") == "sign  a : {\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.sign", "good.sign"]


def test_fmt_write_and_check_are_exclusive(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as caught:
        run("fmt", "--write", "--check", RELOCATION)
    assert caught.value.code == 1
    assert "not allowed with argument" in capsys.readouterr().err


def test_fmt_of_a_missing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert run("fmt", tmp_path / "none.sign") == 1
    assert "cannot read file" in capsys.readouterr().err


@pytest.mark.parametrize("ending", [b"\n", b"\r\n", b"\r"])
def test_fmt_write_keeps_line_endings(tmp_path: Path, ending: bytes) -> None:
    path = tmp_path / "w.sign"
    path.write_bytes(b"sign   a" + ending + b"sign b :a" + ending)
    assert run("fmt", "--check", path) == 1
    assert run("fmt", "--write", path) == 0
    assert path.read_bytes() == b"sign a" + ending + b"sign b : a" + ending
    assert run("fmt", "--check", path) == 0


def test_fmt_write_goes_through_a_symbolic_link(tmp_path: Path) -> None:
    target = tmp_path / "real.sign"
    target.write_text("sign   a\n")
    target.chmod(0o640)
    link = tmp_path / "link.sign"
    link.symlink_to(target)
    assert run("fmt", "--write", link) == 0
    assert link.is_symlink() and target.read_text() == "sign a\n"
    assert target.stat().st_mode & 0o777 == 0o640


def test_fmt_reads_standard_input(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    import io
    import sys

    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"sign   a\r\n")))
    assert run("fmt", "-") == 0
    assert capsys.readouterr().out == "sign a\r\n"
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(b"sign   a\n")))
    assert run("fmt", "--check", "-") == 1
    assert capsys.readouterr().err == "<stdin>: not in canonical form\n"


def test_fmt_write_refuses_standard_input() -> None:
    from engine.cli.program import UsageError

    with pytest.raises(UsageError, match="--write: standard input"):
        run("fmt", "--write", "-")


def test_fmt_diff(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good, bad = tmp_path / "good.sign", tmp_path / "bad.sign"
    good.write_text("sign a\n")
    bad.write_text("sign   a\n")
    assert run("fmt", "--diff", good) == 0 and capsys.readouterr().out == ""
    assert run("fmt", "--diff", bad) == 1
    assert capsys.readouterr().out == (
        f"--- {bad} (original)\n+++ {bad} (formatted)\n@@ -1 +1 @@\n-sign   a\n+sign a\n"
    )
    assert bad.read_text() == "sign   a\n"  # --diff writes nothing


@pytest.mark.parametrize(
    "argv, code, stream, text",
    [
        (["check", str(RELOCATION)], 0, "stdout", "22 signs, 2 agents, 7 obstacles"),
        (["fmt", "--check", str(ROOT / "no such.sign")], 1, "stderr", "cannot read file"),
    ],
)
def test_the_program_exits_with_its_code_and_all_output(argv: list[str], code: int, stream: str, text: str) -> None:
    # as a program, main() leaves through exit_now (no interpreter teardown): the output must be
    # complete and the exit code the command's
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-m", "engine.cli", *argv], capture_output=True, text=True, cwd=ROOT, timeout=120
    )
    assert done.returncode == code
    assert text in getattr(done, stream)
