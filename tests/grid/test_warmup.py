"""grid.warmup: every kernel ready in one call, and no output unless a terminal waits for a compilation."""

from __future__ import annotations

import io
import os
import subprocess
import sys

import pytest

from grid.warmup import STEPS, cold_steps, prepare, prepare_for_terminal


class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_prepare_reports_every_step_and_leaves_nothing_to_compile() -> None:
    seen: list[tuple[int, int, str]] = []
    prepare(lambda k, n, name: seen.append((k, n, name)), parallel=False)
    assert [name for _, _, name in seen] == [name for name, _, _ in STEPS]
    assert [k for k, _, _ in seen] == list(range(len(STEPS)))
    assert cold_steps() == []
    assert all(k.signatures for _, kernels, _ in STEPS for k in kernels)


def test_a_command_needs_one_specialisation_of_each_kernel() -> None:
    # in a process of its own: tests elsewhere call kernels directly with other argument types
    code = (
        "from grid.warmup import STEPS, prepare; prepare(parallel=False); "
        "print(sorted({len(k.signatures) for _, ks, _ in STEPS for k in ks}))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[1]"


def test_nothing_is_printed_with_a_warm_cache_or_without_a_terminal() -> None:
    prepare(parallel=False)
    for stream in (FakeTerminal(), io.StringIO()):
        prepare_for_terminal(stream)
        assert stream.getvalue() == ""


def test_a_second_compiling_process_only_when_a_core_is_spare(monkeypatch: pytest.MonkeyPatch) -> None:
    import grid.warmup as warmup

    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    monkeypatch.setattr(os, "getloadavg", lambda: (0.3, 0.0, 0.0))
    assert warmup.spare_core()
    monkeypatch.setattr(os, "getloadavg", lambda: (1.2, 0.0, 0.0))  # a core partly free: the helper still gains
    assert warmup.spare_core()
    monkeypatch.setattr(os, "getloadavg", lambda: (2.5, 0.0, 0.0))  # the others keep both cores busy
    assert not warmup.spare_core()
    monkeypatch.setattr(os, "cpu_count", lambda: 1)
    monkeypatch.setattr(os, "getloadavg", lambda: (0.0, 0.0, 0.0))
    assert not warmup.spare_core()


def test_no_helper_process_on_a_busy_machine(monkeypatch: pytest.MonkeyPatch) -> None:
    import grid.warmup as warmup

    def no_process(*args: object, **kwargs: object) -> None:
        raise AssertionError("a helper process was started")

    # every step cold, no core to spare: everything is compiled (here: loaded) in this process
    monkeypatch.setattr(warmup, "cold_steps", lambda: [name for name, _, _ in STEPS])
    monkeypatch.setattr(warmup, "spare_core", lambda: False)
    monkeypatch.setattr(subprocess, "Popen", no_process)
    seen: list[str] = []
    warmup.prepare(lambda k, n, name: seen.append(name))
    assert seen == [name for name, _, _ in STEPS]
