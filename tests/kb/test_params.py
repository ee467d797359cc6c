"""Cognitive parameters: defaults, validation naming the parameter, reading AgentSpec settings."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kb import AgentSpec
from kb.params import PARAMETER_NAMES, CognitiveParameters, parameters_of


def agent(*settings: tuple[str, object]) -> AgentSpec:
    return AgentSpec("A1", "place X4", (5.0, 8.0), parameters=tuple(settings))


def test_defaults_match_the_contract() -> None:
    params = CognitiveParameters()
    assert (params.search, params.max_depth, params.max_expansions) == ("complete", 12, 50_000)
    assert (params.angle_ladder, params.may_ask, params.speed) == ((), True, 1.0)
    assert params.recognition_threshold == 1.0


def test_describe_lists_every_field_with_its_default() -> None:
    rows = CognitiveParameters.describe()
    assert tuple(name for name, _, _ in rows) == PARAMETER_NAMES
    assert dict((name, default) for name, default, _ in rows)["max_depth"] == "12"
    assert all(meaning for _, _, meaning in rows)


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("search", "sideways"),
        ("speed", 0),
        ("speed", "fast"),
        ("max_depth", 0),
        ("max_depth", True),
        ("max_expansions", -3),
        ("angle_ladder", (30.0, 200.0)),
        ("angle_ladder", (0,)),
        ("may_ask", "sometimes"),
        ("recognition_threshold", 0.0),
        ("recognition_threshold", 1.5),
    ],
)
def test_invalid_values_are_rejected_naming_the_parameter(name: str, value: object) -> None:
    with pytest.raises(ValueError, match=name):
        CognitiveParameters(**{name: value})
    with pytest.raises(ValueError, match=f"agent A1: cognitive parameter {name}"):
        parameters_of(agent((name, value)))


def test_parameters_of_reads_and_coerces_settings() -> None:
    params = parameters_of(
        agent(
            ("search", "greedy"),
            ("max_depth", 4.0),
            ("angle_ladder", 45),
            ("may_ask", "false"),
            ("recognition_threshold", 1),
        )
    )
    assert params == CognitiveParameters(search="greedy", max_depth=4, angle_ladder=(45.0,), may_ask=False)
    assert parameters_of(agent(("angle_ladder", (40, 60)))).angle_ladder == (40.0, 60.0)


def test_unknown_settings_are_ignored_unless_strict() -> None:
    spec = agent(("colour", "red"))
    assert parameters_of(spec) == CognitiveParameters()
    with pytest.raises(ValueError, match="unknown cognitive parameter 'colour'"):
        parameters_of(spec, strict=True)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(min_value=-10, max_value=400, allow_nan=False), max_size=4))
def test_angle_ladder_accepts_exactly_angles_in_range(angles: list[float]) -> None:
    valid = all(0 < a <= 180 for a in angles)
    if valid:
        assert CognitiveParameters(angle_ladder=tuple(angles)).angle_ladder == tuple(angles)
    else:
        with pytest.raises(ValueError, match="angle_ladder"):
            CognitiveParameters(angle_ladder=tuple(angles))


@pytest.mark.parametrize("module", ["engine.ground", "engine.recognition", "engine.pma"])
def test_the_examples_in_the_docstrings_run(module: str) -> None:
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module))
    assert result.attempted > 0 and result.failed == 0
