"""Cognitive parameters of an agent: how its behaviour planner and recognition are tuned.

The paper (section 5) lets an agent's *cognitive qualities* steer the PMA procedure. Here they
are plain, validated values read from the agent's ``param`` settings in a ``.sign`` file
(:attr:`kb.AgentSpec.parameters`): how the behaviour search runs, which angle limits the agent
may relax to, whether it may ask for help, when recognition actualises a sign, and how fast the
agent moves (the one physical quality, which the plan's timeline needs).

Examples
--------
>>> CognitiveParameters(max_depth=6).max_depth
6
>>> CognitiveParameters(search="sideways")
Traceback (most recent call last):
...
ValueError: cognitive parameter search: 'sideways' is not one of 'complete', 'satisficing', 'greedy'
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

from kb.model import AgentSpec

SEARCH_MODES = ("complete", "satisficing", "greedy")

_MEANINGS: Mapping[str, str] = {
    "search": "behaviour search: 'complete' (shortest plan, backtracking into every candidate), "
    "'satisficing' (best first on the estimate alone: a plan fast, not always a shortest one) "
    "or 'greedy' (the paper's rule: only the candidates of maximal coverage, depth first)",
    "max_depth": "longest plan searched, in actions",
    "max_expansions": "regressed goals the planner may expand before it gives up",
    "angle_ladder": "angle limits in degrees, in (0, 180], tried in order when a path operator "
    "reports that the angle limit is too strict",
    "may_ask": "whether the agent may ask coalition members for help (communication meanings)",
    "recognition_threshold": "activation in (0, 1] at which recognition actualises a sign",
    "speed": "how fast the agent moves, in workspace units per second (> 0): the plan's timeline",
    "timeout": "seconds one behaviour search may take before it gives up (>= 0; 0: no limit)",
    "turn_in_place": "whether the agent can turn on the spot once stopped (after a skill or a wait): "
    "true for differential-drive robots, the common case; false for car-like ones, whose heading then "
    "carries across every move. Between two moves in a row the heading always carries: the first "
    "section of a move may turn at most its alpha from where the previous move ended",
    "ask_when_faster": "whether an agent that has a plan of its own also plans with requests and takes "
    "that plan when its estimated makespan is shorter (each wait lasting until the asked member could "
    "have acted: its straight-line travel at its speed plus the skill); off: the own meaning first",
}


def _fail(name: str, message: str) -> ValueError:
    return ValueError(f"cognitive parameter {name}: {message}")


@dataclass(frozen=True)
class CognitiveParameters:
    """The tunable cognitive qualities of one agent (see :meth:`describe` for their meaning).

    Examples
    --------
    >>> params = CognitiveParameters(angle_ladder=(45.0, 60.0))
    >>> params.search, params.angle_ladder
    ('complete', (45.0, 60.0))
    """

    search: str = "complete"
    max_depth: int = 12
    max_expansions: int = 50_000
    angle_ladder: tuple[float, ...] = ()
    may_ask: bool = True
    recognition_threshold: float = 1.0
    speed: float = 1.0
    timeout: float = 0.0
    turn_in_place: bool = True
    ask_when_faster: bool = False

    def __post_init__(self) -> None:
        if self.search not in SEARCH_MODES:
            raise _fail("search", f"{self.search!r} is not one of " + ", ".join(repr(m) for m in SEARCH_MODES))
        for name in ("max_depth", "max_expansions"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise _fail(name, f"{value!r} is not a positive integer")
        for name in ("may_ask", "turn_in_place", "ask_when_faster"):
            if not isinstance(getattr(self, name), bool):
                raise _fail(name, f"{getattr(self, name)!r} is not true or false")
        if not isinstance(self.angle_ladder, tuple):
            raise _fail("angle_ladder", f"{self.angle_ladder!r} is not a tuple of angles")
        for angle in self.angle_ladder:
            if not _is_number(angle) or not 0.0 < float(angle) <= 180.0:
                raise _fail("angle_ladder", f"{angle!r} is not an angle in (0, 180]")
        threshold = self.recognition_threshold
        if not _is_number(threshold) or not 0.0 < float(threshold) <= 1.0:
            raise _fail("recognition_threshold", f"{threshold!r} is not a number in (0, 1]")
        if not _is_number(self.speed) or not float(self.speed) > 0.0:
            raise _fail("speed", f"{self.speed!r} is not a number > 0")
        if not _is_number(self.timeout) or float(self.timeout) < 0.0:
            raise _fail("timeout", f"{self.timeout!r} is not a number >= 0")

    @classmethod
    def describe(cls) -> tuple[tuple[str, str, str], ...]:
        """``(name, default, meaning)`` of every parameter, for the documentation and the REPL.

        Examples
        --------
        >>> CognitiveParameters.describe()[0][:2]
        ('search', "'complete'")
        """
        defaults = cls()
        return tuple((f.name, repr(getattr(defaults, f.name)), _MEANINGS[f.name]) for f in fields(cls))


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(float(value))


def _coerce(name: str, value: Any) -> Any:
    """The ``.sign`` value of ``name`` as the field expects it (an integer for an integral float…)."""
    if name in ("max_depth", "max_expansions"):
        if isinstance(value, float) and value.is_integer():
            return int(value)
        return value
    if name == "angle_ladder":
        if _is_number(value):
            return (float(value),)
        if isinstance(value, tuple):
            return tuple(float(v) if _is_number(v) else v for v in value)
        return value
    if name in ("recognition_threshold", "speed", "timeout") and _is_number(value):
        return float(value)
    if (
        name in ("may_ask", "turn_in_place", "ask_when_faster")
        and isinstance(value, str)
        and value in ("true", "false")
    ):
        return value == "true"
    return value


PARAMETER_NAMES = tuple(f.name for f in fields(CognitiveParameters))


def parameters_of(agent: AgentSpec, *, strict: bool = False) -> CognitiveParameters:
    """The cognitive parameters set by ``agent``'s ``param`` settings, defaults elsewhere.

    Settings whose names are not parameters are ignored, unless ``strict`` is true (the
    ``.sign`` checker is strict, so they never reach a world loaded from a file).

    Raises
    ------
    ValueError
        Naming the parameter when a value is invalid (or unknown, with ``strict``).

    Examples
    --------
    >>> spec = AgentSpec("A1", "place X4", (5.0, 8.0), parameters=(("max_depth", 4),))
    >>> parameters_of(spec).max_depth
    4
    """
    values: dict[str, Any] = {}
    for name, value in agent.parameters:
        if name in PARAMETER_NAMES:
            values[name] = _coerce(name, value)
        elif strict:
            raise ValueError(
                f"agent {agent.name}: unknown cognitive parameter {name!r} (known: {', '.join(PARAMETER_NAMES)})"
            )
    try:
        return CognitiveParameters(**values)
    except ValueError as error:
        raise ValueError(f"agent {agent.name}: {error}") from None


__all__ = ["CognitiveParameters", "PARAMETER_NAMES", "parameters_of"]
