"""Label placement for the pictures: text that never covers a path, a marker or another label.

:class:`LabelPlacer` tries offsets around each anchor, nearest ring first; :func:`segments_hit`
is the clipping test it uses against the paths already drawn.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.transforms import Bbox

# Label offsets in points, nearest ring first; within a ring the upper right first (the common
# reading position), then around the anchor.
_RINGS = (7.0, 14.0, 24.0, 38.0, 56.0)
_DIRECTIONS = tuple(
    (math.cos(math.radians(angle)), math.sin(math.radians(angle)))
    for angle in (45, 0, 90, 135, 315, 180, 270, 225, 22.5, 67.5, 112.5, 157.5, 202.5, 247.5, 292.5, 337.5)
)


def segments_hit(segments: np.ndarray, box: Bbox) -> bool:
    """Whether any segment ``[[x0, y0, x1, y1], ...]`` (display units) crosses the box.

    Liang-Barsky clipping of every segment at once: a segment meets the box iff the parameter
    interval left after clipping against the four sides is not empty.
    """
    if not len(segments):
        return False
    x0, y0, x1, y1 = segments.T
    dx, dy = x1 - x0, y1 - y0
    low = np.zeros(len(segments))
    high = np.ones(len(segments))
    with np.errstate(divide="ignore", invalid="ignore"):
        for p, q in ((-dx, x0 - box.x0), (dx, box.x1 - x0), (-dy, y0 - box.y0), (dy, box.y1 - y0)):
            parallel = p == 0
            outside = parallel & (q < 0)
            ratio = np.where(parallel, 0.0, q / np.where(parallel, 1.0, p))
            entering = ~parallel & (p < 0)
            leaving = ~parallel & (p > 0)
            low = np.where(entering, np.maximum(low, ratio), low)
            high = np.where(leaving, np.minimum(high, ratio), high)
            high = np.where(outside, -1.0, high)
    return bool(np.any(low <= high))


class LabelPlacer:
    """Places text labels so that they never cover a path, a marker or another label.

    Paths and markers are registered first (:meth:`avoid_path`, :meth:`avoid_point`); then each
    :meth:`place` tries offsets around its anchor, nearest first, and keeps the first free one,
    with a leader line to the anchor when the label had to move away. When no position is free
    the label goes where it covers the least (still with its leader line).

    Examples
    --------
    >>> with _figure((0, 0, 10, 10)) as (figure, axes):
    ...     placer = LabelPlacer(figure, axes)
    ...     placer.avoid_path([(0, 5), (10, 5)])
    ...     text = placer.place("a label", (5, 5))
    ...     placer.covers_path(text)
    False
    """

    def __init__(self, figure: Figure, axes: Axes) -> None:
        self.figure = figure
        self.axes = axes
        self.renderer = figure.canvas.get_renderer()  # type: ignore[attr-defined]
        self._segments: list[np.ndarray] = []
        self._boxes: list[Bbox] = []
        self._box_rows: list[tuple[float, float, float, float]] = []
        self._box_stack = np.empty((0, 4))
        self._stacked: np.ndarray | None = None

    def avoid_path(self, points: Sequence[tuple[float, float]]) -> None:
        """A polyline in data coordinates that no label may cover."""
        if len(points) < 2:
            if points:
                self.avoid_point(points[0])
            return
        display = self.axes.transData.transform(np.asarray(points, dtype=float))
        self._segments.append(np.hstack([display[:-1], display[1:]]))
        self._stacked = None

    def avoid_point(self, point: tuple[float, float], size_pt: float = 9.0) -> None:
        """A marker (of ``size_pt`` points across) in data coordinates that no label may cover."""
        x, y = self.axes.transData.transform((float(point[0]), float(point[1])))
        half = size_pt * self.figure.dpi / 72.0 / 2
        self._boxes.append(Bbox.from_extents(x - half, y - half, x + half, y + half))

    def avoid_box(self, low: tuple[float, float], high: tuple[float, float]) -> None:
        """A rectangle in data coordinates (corners ``low`` and ``high``) that no label may cover."""
        corners = self.axes.transData.transform(np.asarray([low, high], dtype=float))
        (x0, y0), (x1, y1) = corners.min(axis=0), corners.max(axis=0)
        self._boxes.append(Bbox.from_extents(x0, y0, x1, y1))

    def _segment_array(self) -> np.ndarray:
        if self._stacked is None:
            self._stacked = np.vstack(self._segments) if self._segments else np.empty((0, 4))
        return self._stacked

    def covers_path(self, text: Any) -> bool:
        """Whether a placed label covers a registered path (for tests and for the fallback)."""
        return segments_hit(self._segment_array(), text.get_window_extent(self.renderer))

    def _box_array(self) -> np.ndarray:
        if len(self._box_rows) != len(self._boxes):
            self._box_rows = [(b.x0, b.y0, b.x1, b.y1) for b in self._boxes]
            self._box_stack = np.asarray(self._box_rows, dtype=float).reshape(-1, 4)
        return self._box_stack

    def _cost(self, box: Bbox, frame: Bbox) -> int:
        cost = 0 if frame.contains(box.x0, box.y0) and frame.contains(box.x1, box.y1) else 4
        cost += 8 * segments_hit(self._segment_array(), box)
        boxes = self._box_array()
        if len(boxes):
            overlapping = (
                (boxes[:, 0] < box.x1) & (box.x0 < boxes[:, 2]) & (boxes[:, 1] < box.y1) & (box.y0 < boxes[:, 3])
            )
            cost += 2 * int(np.count_nonzero(overlapping))
        return cost

    def place(
        self,
        label: str,
        anchor: tuple[float, float],
        *,
        colour: str = "black",
        fontsize: float = 7.0,
        box: dict[str, Any] | None = None,
        near: bool = False,
        zorder: float = 8,
    ) -> Any:
        """Draw ``label`` near ``anchor`` (data coordinates) at the first free position.

        ``near`` keeps to the two nearest rings (step numbers: they must stay by their point).
        The label is measured once; each candidate position is then a shifted box, so only the
        chosen one becomes an artist.
        """
        frame = self.axes.get_window_extent(self.renderer)
        xy = (float(anchor[0]), float(anchor[1]))
        probe = self.axes.annotate(
            label,
            xy,
            xytext=(0, 0),
            textcoords="offset points",
            ha="left",
            va="bottom",
            fontsize=fontsize,
            bbox=box,
            annotation_clip=False,
        )
        size = probe.get_window_extent(self.renderer).padded(1.5)
        probe.remove()
        width, height = size.width, size.height
        ax, ay = self.axes.transData.transform(xy)
        scale = self.figure.dpi / 72.0
        best: tuple[int, float, float, float, Bbox] | None = None
        rings = _RINGS[:2] if near else _RINGS
        for radius in rings:
            for ux, uy in _DIRECTIONS:
                dx, dy = radius * ux, radius * uy
                # the box the annotation below would have: aligned on the side facing the anchor
                x0 = ax + dx * scale - (0.0 if dx > 1 else width if dx < -1 else width / 2)
                y0 = ay + dy * scale - (0.0 if dy > 1 else height if dy < -1 else height / 2)
                extent = Bbox.from_extents(x0, y0, x0 + width, y0 + height)
                cost = self._cost(extent, frame)
                if best is None or cost < best[0]:
                    best = (cost, radius, dx, dy, extent)
                if cost == 0:
                    break
            if best is not None and best[0] == 0:
                break
        assert best is not None
        _, radius, dx, dy, extent = best
        text = self.axes.annotate(
            label,
            xy,
            xytext=(dx, dy),
            textcoords="offset points",
            ha="left" if dx > 1 else "right" if dx < -1 else "center",
            va="bottom" if dy > 1 else "top" if dy < -1 else "center",
            fontsize=fontsize,
            color=colour,
            zorder=zorder,
            bbox=box,
            annotation_clip=False,
        )
        return self._keep(text, extent, radius, colour)

    def _keep(self, text: Any, extent: Bbox, radius: float, colour: str) -> Any:
        self._boxes.append(extent)
        if radius > _RINGS[0]:
            leader = self.axes.annotate(
                "",
                text.xy,
                xytext=text.xyann,
                textcoords="offset points",
                annotation_clip=False,
                arrowprops={"arrowstyle": "-", "color": colour, "linewidth": 0.6, "shrinkA": 0, "shrinkB": 2},
                zorder=text.get_zorder() - 0.5,
            )
            leader.set_alpha(0.8)
        return text


__all__ = ["LabelPlacer", "segments_hit"]
