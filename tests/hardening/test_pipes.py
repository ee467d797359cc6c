"""Output into a pipe whose reader is gone (``| head``): no traceback, exit 141, no message."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def open_map(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("map") / "open.map"
    path.write_text("type octile\nheight 30\nwidth 40\nmap\n" + ("." * 40 + "\n") * 30)
    return path


@pytest.mark.parametrize(
    "argv",
    [
        ["path", "{map}", "--start", "0,0", "--goal", "39,29"],
        ["path", "{map}", "--start", "0,0", "--goal", "39,29", "--json"],
        ["explain", str(EXAMPLES / "relocation.sign"), "m0"],
        ["check", str(EXAMPLES / "relocation.sign")],
        ["fmt", str(EXAMPLES / "relocation.sign")],
    ],
    ids=["path", "path --json", "explain", "check", "fmt"],
)
def test_reader_gone(open_map: Path, spawn, argv: list[str]) -> None:
    process = spawn([a.replace("{map}", str(open_map)) for a in argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert process.stdout is not None and process.stderr is not None
    process.stdout.close()  # the reader leaves before the command writes anything
    err = process.stderr.read()
    code = process.wait(timeout=120)
    assert err == "", err
    assert code == 141
