"""Shared helpers of the PDDL tests: the small tasks in data/ and an independent plan validator."""

from __future__ import annotations

from pathlib import Path

import pytest

DATA = Path(__file__).with_name("data")


@pytest.fixture(scope="session")
def validate():
    """``validate(domain, problem, calls, tmp_path) -> bool``: unified-planning's plan validator."""
    reader_module = pytest.importorskip("unified_planning.io")
    shortcuts = pytest.importorskip("unified_planning.shortcuts")
    shortcuts.get_environment().credits_stream = None

    def check(domain: Path, problem: Path, calls: list[str], folder: Path) -> bool:
        reader = reader_module.PDDLReader()
        task = reader.parse_problem(str(domain), str(problem))
        plan_file = folder / "plan.txt"
        plan_file.write_text("\n".join(calls) + "\n", encoding="utf-8")
        plan = reader.parse_plan(task, str(plan_file))
        with shortcuts.PlanValidator(name="sequential_plan_validator") as validator:
            return validator.validate(task, plan).status.name == "VALID"

    return check
