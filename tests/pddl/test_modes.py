"""Every search mode keeps the coalition of the case study working (set-style worlds)."""

from __future__ import annotations

from pathlib import Path

import pytest

import signlang
from engine.coalition import plan_coalition
from engine.symbolic import with_parameters

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize("mode", ["complete", "satisficing", "greedy"])
def test_relocation_plans_in_every_mode(mode: str) -> None:
    world = with_parameters(signlang.load([EXAMPLES / "relocation.sign"]), search=mode)
    result = plan_coalition(world)
    assert result.success, result.reason
    assert {step.agent for step in result.all_steps()} >= {"A1", "A2"}
