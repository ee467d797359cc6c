"""Fixtures of the bad-input suite: run ``signworld`` in this process or as a real process.

Every case of the suite expects the documented exit code (0 ok, 1 bad input, 2 no plan,
130 interrupted, 141 broken pipe), one clear message and never a Python traceback.
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import pytest

import engine.cli.program as cli

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

Run = Callable[[Sequence[str]], tuple[int, str, str]]
Spawn = Callable[..., "subprocess.Popen[str]"]


@pytest.fixture()
def relocation() -> str:
    """The case study's text (a valid world to break in small ways)."""
    return (EXAMPLES / "relocation.sign").read_text(encoding="utf-8")


@pytest.fixture()
def run(capsys: pytest.CaptureFixture[str]) -> Run:
    """``run(argv)``: exit code, stdout and stderr of one command run in this process."""

    def run_in_process(argv: Sequence[str]) -> tuple[int, str, str]:
        code = cli.main(list(argv))
        out, err = capsys.readouterr()
        return code, out, err

    return run_in_process


@pytest.fixture()
def spawn() -> Spawn:
    """``spawn(argv, **popen_options)``: ``python -m engine.cli ARGV`` as a child process.

    numba's cache is left to its default, source-keyed folder: an explicit NUMBA_CACHE_DIR may
    hold kernels compiled with other options (the GIL held), which would hide what is tested.
    """
    env = dict(os.environ)
    env.pop("NUMBA_CACHE_DIR", None)

    def start(argv: Sequence[str], **options: object) -> subprocess.Popen[str]:
        return subprocess.Popen(  # type: ignore[call-overload]
            [sys.executable, "-m", "engine.cli", *argv], env=env, text=True, **options
        )

    return start


def clean(code: int, err: str, expected_code: int, fragment: str) -> None:
    """The documented exit code, the fragment in stderr, no Python traceback."""
    assert "Traceback" not in err, err
    assert code == expected_code, (code, err)
    assert fragment in err, err


@pytest.fixture()
def expect() -> Callable[[int, str, int, str], None]:
    """``expect(code, err, expected_code, fragment)``, see :func:`clean`."""
    return clean
