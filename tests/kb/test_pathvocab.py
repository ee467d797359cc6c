"""The path-operator vocabulary: which values each planner argument accepts."""

from __future__ import annotations

import math

import pytest

from kb.pathvocab import PATH_PLANNERS, PLANNER_ARGUMENTS


@pytest.mark.parametrize(
    ("name", "value", "valid"),
    [
        ("alpha", 180, True),
        ("alpha", 180.5, False),
        ("alpha", 0, False),
        ("alpha", 1e-9, True),
        ("alpha", math.nan, False),
        ("alpha", 10**400, False),
        ("alpha", True, False),
        ("delta", 4.0, True),
        ("delta", 4.5, False),
        ("delta", 0, False),
        ("delta", math.inf, False),
        ("delta", 10**400, True),
        ("delta", -(10**400), False),
        ("hweight", 1, True),
        ("hweight", 0.99, False),
        ("hweight", math.inf, False),
        ("hweight", "2", False),
        ("smoothing", False, True),
        ("smoothing", True, True),
        ("smoothing", 0, False),
        ("smoothing", "true", False),
    ],
)
def test_an_argument_accepts_exactly_its_range(name: str, value: object, valid: bool) -> None:
    assert PLANNER_ARGUMENTS[name].accepts(value) is valid


def test_every_planner_argument_is_described_and_its_default_valid() -> None:
    for planner in PATH_PLANNERS.values():
        for name in planner.arguments:
            assert PLANNER_ARGUMENTS[name].accepts(PLANNER_ARGUMENTS[name].default)


def test_lian_and_auto_run_the_protocol_theta_and_astar_alone() -> None:
    assert {name for name, p in PATH_PLANNERS.items() if p.runs_protocol} == {"auto", "lian"}
