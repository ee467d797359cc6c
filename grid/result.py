"""The result object shared by every grid planner, and the detour a LIAN path may make."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

Status = Literal["ok", "blocked", "angle", "no_free_goal_cell", "invalid_start", "step_limit"]
STATUSES: tuple[str, ...] = ("ok", "blocked", "angle", "no_free_goal_cell", "invalid_start", "step_limit")

Cell = tuple[int, int]


@dataclass(frozen=True)
class PathResult:
    """Outcome of one planner call.

    Attributes
    ----------
    found : bool
        True when ``path`` leads from the start into the goal area.
    status : str
        One of :data:`STATUSES`: ``ok``; ``blocked`` (no path exists on the grid / the search space
        was exhausted); ``angle`` (the protocol: an any-angle path exists but none within the turn
        limit); ``no_free_goal_cell``; ``invalid_start``; ``step_limit``.
    path : tuple of (x, y)
        Cell centres, start first; ``()`` when nothing was found.
    length : float
        Euclidean length in cell units.
    sections : int
        Number of straight segments, ``len(path) - 1`` (0 when the path is a single cell).
    max_turn_deg, total_turn_deg : float
        Largest and accumulated heading change between consecutive segments, in degrees.
    expansions, generated : int
        Search statistics.
    time_s : float
        Search time in seconds (input checks excluded).
    algorithm : str
        ``astar``, ``theta`` or ``lian``.
    reason : str
        Why no path was found, in words (empty for a path found).

    Examples
    --------
    >>> r = PathResult(True, "ok", ((0, 0), (3, 4)), 5.0, 1, 0.0, 0.0, 2, 9, 0.001, "theta")
    >>> r.to_dict()["path"]
    [[0, 0], [3, 4]]
    """

    found: bool
    status: str
    path: tuple[Cell, ...]
    length: float
    sections: int
    max_turn_deg: float
    total_turn_deg: float
    expansions: int
    generated: int
    time_s: float
    algorithm: str
    reason: str = ""

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"status: {self.status!r} is not one of {', '.join(STATUSES)}")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary with the fields above (``path`` as ``[[x, y], ...]``).

        Examples
        --------
        >>> PathResult(False, "blocked", (), 0.0, 0, 0.0, 0.0, 5, 7, 0.0, "astar").to_dict()["found"]
        False
        """
        return {
            "found": self.found,
            "status": self.status,
            "path": [[int(x), int(y)] for x, y in self.path],
            "length": float(self.length),
            "sections": int(self.sections),
            "max_turn_deg": float(self.max_turn_deg),
            "total_turn_deg": float(self.total_turn_deg),
            "expansions": int(self.expansions),
            "generated": int(self.generated),
            "time_s": float(self.time_s),
            "algorithm": self.algorithm,
            "reason": self.reason,
        }


@dataclass(frozen=True)
class Detour:
    """A LIAN path much longer than the any-angle path between the same cells
    (:func:`grid.protocol.find_detour` finds them).

    Attributes
    ----------
    alpha : float
        The turn limit the path keeps, degrees.
    length : float
        The LIAN path's length.
    any_angle : float
        Theta*'s length between the same cells, in the same unit.
    straight : bool
        Theta*'s path is one straight section (nothing stands between the two cells).

    Examples
    --------
    >>> Detour(30.0, 97.94, 34.5, True).text()
    'detour: turn limit 30°, 97.9 vs 34.5 straight'
    >>> Detour(30.0, 97.94, 34.5, False).to_dict()["ratio"]
    2.838841
    """

    alpha: float
    length: float
    any_angle: float
    straight: bool

    def text(self) -> str:
        """One line for a report; ``straight`` or ``any-angle`` names what the length compares with."""
        other = "straight" if self.straight else "any-angle"
        return f"detour: turn limit {self.alpha:g}°, {self.length:.1f} vs {self.any_angle:.1f} {other}"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields, ``ratio`` = length / any_angle (6 decimals, as the lengths)."""
        return {
            "alpha": float(self.alpha),
            "length": round(float(self.length), 6),
            "any_angle": round(float(self.any_angle), 6),
            "straight": bool(self.straight),
            "ratio": round(float(self.length / self.any_angle), 6),
        }
