"""The vocabulary of ``path`` operators: planner names, their arguments, ranges and defaults.

A ``path`` operator is the lowest level of a ``move`` meaning (``path lian(alpha = 30, delta = 4)``,
``path lian(smoothing = false)``).
This table is the one place that says which planners exist, which arguments each takes, what
values are valid and what an argument left out means; the ``.sign`` checker, the engine's path
operators and the ``path`` command read it.

Two planners run **the paper's protocol** (section 6): LIAN plans, and Theta* tells a failure
``blocked`` (no path at all) from ``angle`` (only the turn limit fails). ``lian`` names the
planner that does the work, ``auto`` the protocol itself; both run the same search
(:attr:`PathPlanner.runs_protocol`). ``theta`` and ``astar`` run that planner alone, with no
angle limit.

Examples
--------
>>> PATH_PLANNERS["lian"].arguments
('alpha', 'delta', 'hweight', 'smoothing')
>>> PLANNER_ARGUMENTS["alpha"].default, PLANNER_ARGUMENTS["alpha"].accepts(181)
(30.0, False)
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass


@dataclass(frozen=True)
class PlannerArgument:
    """One argument of a path planner: its default and the values it accepts.

    Attributes
    ----------
    name : str
        As written in ``.sign`` text and on the command line (``--alpha``).
    default : float, int or bool
        The value when the operator leaves it out.
    integer : bool
        Only whole numbers are valid (a ``.sign`` ``4.0`` is one).
    low, high : float
        The valid range; ``low`` is excluded when ``low_open`` is true, ``high`` is included.
    low_open : bool
        Whether ``low`` itself is invalid.
    must_be : str
        The range in the words of a ``.sign`` diagnostic (``alpha must be ...``).
    expected : str
        The range in the words of a command-line error (``--alpha: expected ...``).
    switch : bool
        A yes/no argument: ``true`` or ``false`` (the range fields do not apply).

    Examples
    --------
    >>> PLANNER_ARGUMENTS["delta"].accepts(4.0), PLANNER_ARGUMENTS["delta"].accepts(4.5)
    (True, False)
    >>> PLANNER_ARGUMENTS["smoothing"].accepts(False), PLANNER_ARGUMENTS["smoothing"].accepts(0)
    (True, False)
    """

    name: str
    default: float | int | bool
    integer: bool
    low: float
    high: float
    low_open: bool
    must_be: str
    expected: str
    switch: bool = False

    def accepts(self, value: object) -> bool:
        """Whether ``value`` (a value read from ``.sign`` text or a command line) is valid."""
        if self.switch:
            return isinstance(value, bool)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return False
        try:
            number = float(value)
        except OverflowError:  # an integer too large for a float fits only an unbounded whole number
            return self.integer and math.isinf(self.high) and value > self.low
        if not math.isfinite(number) or (self.integer and not number.is_integer()):
            return False
        above_low = number > self.low if self.low_open else number >= self.low
        return above_low and number <= self.high


PLANNER_ARGUMENTS: Mapping[str, PlannerArgument] = {
    argument.name: argument
    for argument in (
        # LIAN's largest turn between consecutive sections, degrees
        PlannerArgument("alpha", 30.0, False, 0.0, 180.0, True, "in (0, 180] degrees", "degrees in (0, 180]"),
        # LIAN's section length, cells
        PlannerArgument("delta", 5, True, 1.0, math.inf, False, "an integer >= 1", "an integer >= 1"),
        # the weight of the heuristic in the search's priority
        PlannerArgument("hweight", 2.0, False, 1.0, math.inf, False, "a number >= 1", "a number >= 1"),
        # LIAN's post-smoothing: drop vertices where line of sight, the turn limit and the section
        # length all still hold (grid.smoothing.smooth_kernel keeps the path unchanged otherwise)
        PlannerArgument("smoothing", True, False, 0.0, 0.0, False, "true or false", "true or false", switch=True),
    )
}


@dataclass(frozen=True)
class PathPlanner:
    """A planner a ``path`` operator can name.

    Attributes
    ----------
    name : str
        As written after ``path``.
    arguments : tuple of str
        The :data:`PLANNER_ARGUMENTS` it takes, in the order they are shown.
    runs_protocol : bool
        It runs the paper's protocol (LIAN, with Theta* classifying a failure as ``blocked`` or
        ``angle``) and so has an angle limit; else it runs the named planner alone.

    Examples
    --------
    >>> PATH_PLANNERS["theta"].runs_protocol
    False
    """

    name: str
    arguments: tuple[str, ...]
    runs_protocol: bool


PATH_PLANNERS: Mapping[str, PathPlanner] = {
    planner.name: planner
    for planner in (
        PathPlanner("auto", ("alpha", "delta", "hweight", "smoothing"), True),
        PathPlanner("lian", ("alpha", "delta", "hweight", "smoothing"), True),
        PathPlanner("theta", ("hweight",), False),
        PathPlanner("astar", ("hweight",), False),
    )
}
DEFAULT_PLANNER = "auto"

__all__ = ["DEFAULT_PLANNER", "PATH_PLANNERS", "PLANNER_ARGUMENTS", "PathPlanner", "PlannerArgument"]
