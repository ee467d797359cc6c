"""signworld's user folders follow the XDG base directories and never create a home."""

from __future__ import annotations

from pathlib import Path

import pytest

from kb.userdirs import user_dir


def test_the_signworld_variable_names_the_folder_outright() -> None:
    environ = {"SIGNWORLD_CACHE_DIR": "/c", "XDG_CACHE_HOME": "/x", "SIGNWORLD_DATA_DIR": "/d"}
    assert user_dir("cache", environ) == Path("/c")
    assert user_dir("data", environ) == Path("/d")


def test_the_xdg_variable_names_where_the_signworld_folder_goes() -> None:
    environ = {"SIGNWORLD_CACHE_DIR": "", "XDG_CACHE_HOME": "/x", "XDG_DATA_HOME": "/y"}
    assert user_dir("cache", environ) == Path("/x/signworld")
    assert user_dir("data", environ) == Path("/y/signworld")


def test_the_xdg_defaults_below_the_home_folder(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("HOME", str(tmp_path))
    assert user_dir("cache", {}) == tmp_path / ".cache" / "signworld"
    assert user_dir("data", {}) == tmp_path / ".local" / "share" / "signworld"
    assert list(tmp_path.iterdir()) == []  # only named, not made


def test_a_missing_home_gives_no_folder(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("HOME", str(tmp_path / "gone"))
    assert user_dir("cache", {}) is None
    assert user_dir("data", {}) is None
    assert not (tmp_path / "gone").exists()
