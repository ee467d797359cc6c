"""Pictures of a coalition plan and of one path query (matplotlib, headless, deterministic).

A plan picture shows the workspace bounds, walls (dark), typed obstacles coloured by type (the
destroyed ones dashed), the goal area, each agent's path in its own colour with its start and end
marked, and where messages were sent. A path picture shows the occupancy grid, the path, start and
goal, and the obstacles that blocked the query.

The figure has a fixed size and dpi; SVG output has a fixed hash salt, text kept as text and no
date, PNG output no software/date metadata, so the same input gives the same bytes. Files are
written through a temporary file and renamed, so a failure never leaves half a picture.

Examples
--------
>>> picture_size((0, 0, 60, 40))
(800, 533)
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle as CirclePatch
from matplotlib.patches import Polygon as PolygonPatch

from kb.model import Circle, Point, Polygon, World

if TYPE_CHECKING:
    from engine.result import CoalitionResult, PlanStep

WIDTH_PX = 800
DPI = 100
MIN_HEIGHT_PX, MAX_HEIGHT_PX = 200, 1600
SUFFIXES = (".png", ".svg")

WALL_COLOUR = "#2f2f2f"
GOAL_COLOUR = "#4caf50"
# Colour-blind-friendly palettes (Okabe-Ito for agents, tab10 tail for obstacle types).
AGENT_COLOURS = ("#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00", "#56b4e9", "#000000", "#f0e442")
TYPE_COLOURS = ("#8c564b", "#9467bd", "#bcbd22", "#17becf", "#7f7f7f", "#e377c2")

_RC = {
    "svg.hashsalt": "signworld",
    "svg.fonttype": "none",
    "font.size": 8.0,
    "font.family": "DejaVu Sans",
    "axes.titlesize": 9.0,
}


def picture_size(bounds: Sequence[float]) -> tuple[int, int]:
    """Pixel size (width, height) of a picture of a workspace with these bounds.

    The width is fixed; the height follows the workspace's aspect ratio, within limits.

    Examples
    --------
    >>> picture_size((0, 0, 512, 512))
    (800, 800)
    """
    xmin, ymin, xmax, ymax = (float(v) for v in bounds)
    height = round(WIDTH_PX * (ymax - ymin) / (xmax - xmin))
    return WIDTH_PX, int(min(max(height, MIN_HEIGHT_PX), MAX_HEIGHT_PX))


def _check_suffix(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(f"{path}: unsupported picture format {suffix or '(none)'!r}; use .png or .svg")
    return suffix[1:]


@contextmanager
def _figure(bounds: Sequence[float]) -> Iterator[tuple[Figure, Axes]]:
    width, height = picture_size(bounds)
    with matplotlib.rc_context(_RC):
        figure = Figure(figsize=(width / DPI, height / DPI), dpi=DPI)
        FigureCanvasAgg(figure)
        axes = figure.add_axes((0.06, 0.07, 0.9, 0.86))
        xmin, ymin, xmax, ymax = (float(v) for v in bounds)
        axes.set_xlim(xmin, xmax)
        axes.set_ylim(ymin, ymax)
        axes.set_aspect("equal", adjustable="box")
        axes.tick_params(labelsize=7)
        yield figure, axes


def _save(figure: Figure, path: Path) -> None:
    fmt = _check_suffix(path)
    metadata: dict[str, Any]
    if fmt == "svg":
        metadata = {"Date": None, "Creator": "signworld"}
    else:
        metadata = {"Software": None}
    directory = path.parent if str(path.parent) else Path(".")
    handle, temporary = tempfile.mkstemp(prefix=".picture-", suffix=path.suffix, dir=directory)
    try:
        with os.fdopen(handle, "wb") as stream:
            with matplotlib.rc_context(_RC):
                figure.savefig(stream, format=fmt, dpi=DPI, metadata=metadata)
        os.replace(temporary, path)
    except BaseException:
        os.unlink(temporary)
        raise


def _legend(axes: Axes) -> None:
    # Above the plot, right-aligned: it never hides the workspace (goals often sit in a corner).
    handles, labels = axes.get_legend_handles_labels()
    axes.legend(handles, labels, loc="lower right", bbox_to_anchor=(1.0, 1.0), ncol=max(1, len(labels)),
                fontsize=7, frameon=False, borderaxespad=0.2, handlelength=1.5)


def _title(axes: Axes, text: str) -> None:
    axes.set_title(text if len(text) <= 70 else text[:67] + "…", loc="left", fontsize=9)


def _type_colours(types: Sequence[str | None]) -> dict[str, str]:
    named = sorted({t for t in types if t is not None})
    return {t: TYPE_COLOURS[i % len(TYPE_COLOURS)] for i, t in enumerate(named)}


def _draw_geometry(axes: Axes, geometry: Point | Circle | Polygon, **style: Any) -> None:
    if isinstance(geometry, Point):
        axes.plot([geometry.x], [geometry.y], marker="*", markersize=10, linestyle="none",
                  color=style.get("edgecolor", GOAL_COLOUR), zorder=style.get("zorder", 2))
    elif isinstance(geometry, Circle):
        axes.add_patch(CirclePatch((geometry.x, geometry.y), geometry.radius, **style))
    else:
        axes.add_patch(PolygonPatch(np.asarray(geometry.vertices, dtype=float), closed=True, **style))


def _centre(geometry: Point | Circle | Polygon) -> tuple[float, float]:
    if isinstance(geometry, (Point, Circle)):
        return geometry.x, geometry.y
    xs, ys = zip(*geometry.vertices)
    return float(np.mean(xs)), float(np.mean(ys))


def goal_places(world: World) -> tuple[str, ...]:
    """Names in the goal events whose sign has a geometry: the goal area(s), sorted.

    Examples
    --------
    >>> goal_places(World(()))
    ()
    """
    names = {name for fact in world.goal for name in fact}
    return tuple(
        sorted(n for n in names if n in world.by_name and world.by_name[n].geometry() is not None)
    )


def _message_position(result: CoalitionResult, message_id: int, sender: str) -> tuple[float, float]:
    """Where the sender is when it sends the message: the end of its last path before that step."""
    position = result.world.agent(sender).position if sender in result.world.agent_names else (0.0, 0.0)
    for step in result.steps.get(sender, ()):
        if step.kind == "message" and step.message_id == message_id:
            break
        if step.path:
            position = step.path[-1]
    return (float(position[0]), float(position[1]))


def _agent_points(steps: Sequence[PlanStep]) -> list[tuple[float, float]]:
    points: list[tuple[float, float]] = []
    for step in steps:
        for point in step.path:
            if not points or points[-1] != tuple(point):
                points.append((float(point[0]), float(point[1])))
    return points


def draw_plan(axes: Axes, result: CoalitionResult) -> None:
    """Draw the coalition plan of ``result`` onto ``axes`` (see :func:`save_plan_picture`)."""
    world = result.world
    spec = world.workspace
    assert spec is not None
    destroyed = set(result.destroyed)
    colours = _type_colours([o.type for o in spec.obstacles])

    for name in goal_places(world):
        geometry = world.by_name[name].geometry()
        assert geometry is not None
        _draw_geometry(axes, geometry, facecolor=GOAL_COLOUR, edgecolor=GOAL_COLOUR, alpha=0.25,
                       linewidth=1.0, zorder=1)
        x, y = _centre(geometry)
        if isinstance(geometry, Circle):
            y += geometry.radius
        elif isinstance(geometry, Polygon):
            y = max(v[1] for v in geometry.vertices)
        axes.annotate(f"goal: {name}", (x, y), xytext=(0, 3), textcoords="offset points",
                      ha="center", va="bottom", fontsize=7, color="#1b5e20", zorder=6)

    for obstacle in spec.obstacles:
        vertices = np.asarray(obstacle.polygon.vertices, dtype=float)
        if obstacle.type is None:
            axes.add_patch(PolygonPatch(vertices, closed=True, facecolor=WALL_COLOUR,
                                        edgecolor=WALL_COLOUR, linewidth=0.5, zorder=3))
            continue
        colour = colours[obstacle.type]
        gone = obstacle.name in destroyed
        axes.add_patch(PolygonPatch(
            vertices, closed=True, facecolor=colour, edgecolor=colour, linewidth=1.2,
            alpha=0.25 if gone else 0.75, linestyle="--" if gone else "-", hatch="//" if not gone else None,
            zorder=3,
        ))
        label = (obstacle.name or obstacle.type) + (" (destroyed)" if gone else "")
        xs, ys = vertices[:, 0], vertices[:, 1]
        axes.annotate(label, (float(xs.max()), float(ys.max())), xytext=(3, 2),
                      textcoords="offset points", fontsize=6.5, color=colour, zorder=6)

    for index, agent in enumerate(world.agent_names):
        colour = AGENT_COLOURS[index % len(AGENT_COLOURS)]
        start = world.agent(agent).position
        points = _agent_points(result.steps.get(agent, ())) or [(float(start[0]), float(start[1]))]
        xs, ys = zip(*points)
        axes.plot(xs, ys, color=colour, linewidth=1.6, marker=".", markersize=4, zorder=4, label=agent)
        axes.plot([start[0]], [start[1]], marker="o", markersize=8, color=colour,
                  markeredgecolor="white", linestyle="none", zorder=5)
        end = result.final_position(agent)
        axes.plot([end[0]], [end[1]], marker="s", markersize=7, color=colour,
                  markeredgecolor="black", linestyle="none", zorder=5)
        axes.annotate(f"{agent} start", (start[0], start[1]), xytext=(5, -9),
                      textcoords="offset points", fontsize=7, color=colour, zorder=6)

    # Messages sent from the same place share one marker; their labels stack upwards.
    groups: dict[tuple[float, float], dict[tuple[str, str, str], list[int]]] = {}
    for message in result.messages:
        where = _message_position(result, message.id, message.sender)
        key = (message.sender, message.receiver, message.action)
        groups.setdefault(where, {}).setdefault(key, []).append(message.id)
    for (x, y), by_request in groups.items():
        axes.plot([x], [y], marker="D", markersize=6, color="#ffd600", markeredgecolor="black",
                  linestyle="none", zorder=7)
        for row, ((sender, receiver, action), ids) in enumerate(by_request.items()):
            names = ", ".join(f"m{i}" for i in ids)
            axes.annotate(f"{names}: {sender}→{receiver} {action}", (x, y), xytext=(6, 6 + 13 * row),
                          textcoords="offset points", fontsize=7, zorder=7,
                          bbox={"boxstyle": "round,pad=0.2", "facecolor": "#fffde7", "edgecolor": "#999999"})

    if world.agent_names:
        _legend(axes)
    outcome = "plan found" if result.success else f"no plan: {result.reason}"
    _title(axes, outcome)


def save_plan_picture(result: CoalitionResult, path: str | os.PathLike[str]) -> None:
    """Draw the coalition plan into ``path`` (PNG or SVG, chosen by the suffix).

    Raises
    ------
    ValueError
        For another suffix, or when the world declares no workspace.

    Examples
    --------
    ``save_plan_picture(plan_coalition(world), "plan.svg")``
    """
    target = Path(path)
    _check_suffix(target)
    spec = result.world.workspace
    if spec is None:
        raise ValueError("the world declares no workspace to draw")
    with _figure(spec.bounds) as (figure, axes):
        draw_plan(axes, result)
        _save(figure, target)


def save_path_picture(
    grid: Any,
    world_path: Any,
    path: str | os.PathLike[str],
    *,
    start: tuple[float, float],
    goal: tuple[float, float],
    goal_radius: float = 0.0,
    y_down: bool = False,
) -> None:
    """Draw one path query: the occupancy grid, the path, start, goal and blocking obstacles.

    Parameters
    ----------
    grid
        The :class:`grid.raster.Grid` the query ran on.
    world_path
        The :func:`grid.plan.plan_path` result (``.points``, ``.result``, ``.blocking``).
    path
        Output file, ``.png`` or ``.svg``.
    start, goal, goal_radius
        The query, in world coordinates.
    y_down
        Draw row 0 at the top, as a MovingAI map file reads (default: y grows upwards).

    Examples
    --------
    ``save_path_picture(grid, plan_path(grid, (1, 1), (9, 9)), "path.png", start=(1, 1), goal=(9, 9))``
    """
    target = Path(path)
    _check_suffix(target)
    workspace = grid.workspace
    xmin, ymin, _, _ = workspace.bounds
    res = workspace.resolution
    height, width = grid.blocked.shape
    extent = (xmin, xmin + width * res, ymin, ymin + height * res)
    with _figure(workspace.bounds) as (figure, axes):
        # Inflated cells light grey, cells of a present obstacle's true geometry dark.
        shade = np.where(np.asarray(grid.blocked), 0.75, 1.0)
        axes.imshow(shade, cmap="gray", vmin=0.0, vmax=1.0, origin="lower", extent=extent,
                    interpolation="nearest", zorder=0)
        colours = _type_colours([o.type for o in workspace.obstacles])
        removed = set(getattr(grid, "removed", ()))
        for obstacle in workspace.obstacles:
            if obstacle.type is None:
                continue
            gone = obstacle.id in removed
            for polygon in getattr(obstacle.polygon, "geoms", (obstacle.polygon,)):
                axes.add_patch(PolygonPatch(
                    np.asarray(polygon.exterior.coords, dtype=float), closed=True,
                    facecolor=colours[obstacle.type], alpha=0.3 if gone else 0.7,
                    linestyle="--" if gone else "-", edgecolor=colours[obstacle.type], zorder=2,
                ))
        blocking = getattr(world_path, "blocking", None)
        if blocking is not None:
            for obstacle in blocking.obstacles:
                centres = np.asarray([workspace.center_of(tuple(cell)) for cell in obstacle.cells])
                if len(centres):
                    axes.plot(centres[:, 0], centres[:, 1], linestyle="none", marker="s",
                              markersize=max(1.0, 300.0 / max(width, height)), color="#d32f2f",
                              alpha=0.6, zorder=3)
                label = obstacle.name or f"obstacle #{obstacle.id}"
                axes.annotate(f"blocked by {label}", obstacle.centroid, xytext=(4, 4),
                              textcoords="offset points", fontsize=7, color="#b71c1c", zorder=6)
        points = list(getattr(world_path, "points", ()) or ())
        if points:
            xs, ys = zip(*points)
            axes.plot(xs, ys, color=AGENT_COLOURS[0], linewidth=1.6, marker=".", markersize=3,
                      zorder=4, label="path")
        if goal_radius > 0:
            axes.add_patch(CirclePatch(goal, goal_radius, facecolor=GOAL_COLOUR, alpha=0.3,
                                       edgecolor=GOAL_COLOUR, zorder=1))
        axes.plot([start[0]], [start[1]], marker="o", markersize=8, color=AGENT_COLOURS[1],
                  markeredgecolor="white", linestyle="none", zorder=5, label="start")
        axes.plot([goal[0]], [goal[1]], marker="*", markersize=11, color=GOAL_COLOUR,
                  markeredgecolor="black", linestyle="none", zorder=5, label="goal")
        _legend(axes)
        result = getattr(world_path, "result", None)
        title = "path"
        if result is not None:
            title = f"{result.algorithm}: {result.status}"
            if result.found:
                title += f", length {float(world_path.length):.2f}, max turn {result.max_turn_deg:.1f}°"
            elif result.message:
                title += f": {result.message}"
        _title(axes, title)
        if y_down:
            axes.invert_yaxis()
        _save(figure, target)


__all__ = ["goal_places", "draw_plan", "picture_size", "save_path_picture", "save_plan_picture"]
