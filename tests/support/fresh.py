"""Determinism checked across processes: the same code run in fresh interpreters must print the same.

Calling a pure function twice in one process proves nothing about determinism (caches, module
state and ``hash()`` of strings are all shared); two interpreters with different hash seeds do.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def fresh_outputs(code: str, *args: str, seeds: tuple[str, ...] = ("1", "2")) -> list[str]:
    """What ``python -c code args...`` prints, once per hash seed, each in a new interpreter.

    The project root is the working directory; ``tests/support`` is importable as for the tests.
    A run that fails raises :class:`subprocess.CalledProcessError` with its stderr.
    """
    path = os.pathsep.join((str(ROOT), str(ROOT / "tests" / "support")))
    outputs = []
    for seed in seeds:
        env = dict(os.environ, PYTHONHASHSEED=seed, PYTHONPATH=path)
        done = subprocess.run(
            [sys.executable, "-c", code, *args], env=env, capture_output=True, text=True, cwd=ROOT, check=False
        )
        if done.returncode != 0:
            raise subprocess.CalledProcessError(done.returncode, done.args, done.stdout, done.stderr)
        outputs.append(done.stdout)
    return outputs


def importing(path: Path) -> str:
    """Python code that imports the test module at ``path`` as ``module`` (for its builders)."""
    return (
        "import importlib.util\n"
        f"spec = importlib.util.spec_from_file_location('module', {str(path)!r})\n"
        "module = importlib.util.module_from_spec(spec); spec.loader.exec_module(module)\n"
    )
