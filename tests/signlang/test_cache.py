"""The analysed-grammar cache is optional, and a home folder it cannot use is no error."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from signlang.cache import NO_CACHE_VARIABLE, cache_file, cached_lark

GRAMMAR = 'start: NAME\nNAME: /[a-z]+/\n%ignore " "'


def _no_cache_settings(monkeypatch: pytest.MonkeyPatch) -> None:
    for name in ("SIGNWORLD_CACHE_DIR", "XDG_CACHE_HOME", NO_CACHE_VARIABLE):
        monkeypatch.delenv(name, raising=False)


def test_the_cache_is_written_once_then_read(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    _no_cache_settings(monkeypatch)
    monkeypatch.setenv("SIGNWORLD_CACHE_DIR", str(tmp_path))
    assert cached_lark(GRAMMAR, "t", parser="lalr").parse("ab").children == ["ab"]
    (written,) = (tmp_path / "lark").iterdir()
    assert written == cache_file("t")
    assert cached_lark(GRAMMAR, "t", parser="lalr").parse("cd").children == ["cd"]


def test_no_cache_switch_reads_and_writes_nothing(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    _no_cache_settings(monkeypatch)
    monkeypatch.setenv("SIGNWORLD_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv(NO_CACHE_VARIABLE, "1")
    assert cache_file("t") is None
    assert cached_lark(GRAMMAR, "t", parser="lalr").parse("ab").children == ["ab"]
    assert list(tmp_path.iterdir()) == []


def test_a_missing_home_is_not_created(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    _no_cache_settings(monkeypatch)
    missing = tmp_path / "gone"
    monkeypatch.setenv("HOME", str(missing))
    assert cache_file("t") is None
    assert cached_lark(GRAMMAR, "t", parser="lalr").parse("ab").children == ["ab"]
    assert not missing.exists()


def test_a_cache_folder_that_cannot_be_made_is_no_error(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    _no_cache_settings(monkeypatch)
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    monkeypatch.setenv("SIGNWORLD_CACHE_DIR", str(blocker / "cache"))
    assert cache_file("t") is None
    assert cached_lark(GRAMMAR, "t", parser="lalr").parse("ab").children == ["ab"]


def test_check_runs_with_a_missing_home(tmp_path: Path) -> None:
    # A fresh process (no parser built yet) with nowhere to cache: the grammar is analysed anyway.
    world = tmp_path / "w.sign"
    world.write_text("sign agent\nagent A1 { at point(0, 0) }\ngoal { A1 }\n")
    env = {
        key: value
        for key, value in os.environ.items()
        if key not in ("SIGNWORLD_CACHE_DIR", "XDG_CACHE_HOME", NO_CACHE_VARIABLE)
    }
    env["HOME"] = str(tmp_path / "no_home")
    done = subprocess.run(
        [sys.executable, "-c", f"from signlang import load; load([{str(world)!r}])"],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""
    assert not (tmp_path / "no_home").exists()
