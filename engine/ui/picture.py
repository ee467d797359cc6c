"""Pictures of a coalition plan and of one path query (matplotlib, headless, deterministic).

A plan picture shows the workspace with its axes in workspace units, walls (dark), typed
obstacles coloured by type (the destroyed ones pale and dashed), the goal area, each agent's path
in its own colour with its start (circle) and end (square) and the number of each step where the
step ends, and a diamond where messages were sent. A path picture shows the occupancy grid, the
path, start and goal, and the obstacles that blocked the query; for a MovingAI ``.map`` the axes
are the column and the row, row 0 at the top as the file (and MovingAI's own pictures) read.

Every picture has a legend beside the workspace and a title that says what happened. Labels are
placed by :class:`engine.ui.labels.LabelPlacer`: each tries positions around its anchor, nearest first, and takes
the first that covers no path, no marker and no other label, joined to its anchor by a thin
leader line when it had to move away.

The same input gives the same bytes: fixed sizes, a fixed SVG hash salt, text kept as text, no
dates, no software metadata in PNG. Files are written through a temporary file and renamed, so a
failure never leaves half a picture, and get the mode the umask gives a new file.

Why one module of this size: the plan picture and the path picture share the figure, its
style, legend and saving; label placement is :mod:`engine.ui.labels`'s.

Examples
--------
>>> picture_size((0, 0, 60, 40))
(1040, 533)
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
from matplotlib.lines import Line2D
from matplotlib.patches import Circle as CirclePatch
from matplotlib.patches import Patch
from matplotlib.patches import Polygon as PolygonPatch

from engine.ui.labels import LabelPlacer
from engine.ui.text import measure
from kb.model import Circle, Point, Polygon, World
from kb.situations import counted

if TYPE_CHECKING:
    from matplotlib.typing import RcKeyType

    from engine.result import CoalitionResult, PlanStep

WIDTH_PX = 800  # the workspace panel at the default dpi
LEGEND_PX = 240  # the legend panel to its right
DPI = 100
MIN_DPI, MAX_DPI = 30, 600
MIN_HEIGHT_PX, MAX_HEIGHT_PX = 200, 1600
SUFFIXES = (".png", ".svg")

WALL_COLOUR = "#2f2f2f"
GOAL_COLOUR = "#4caf50"
MESSAGE_COLOUR = "#ffd600"
BLOCKING_COLOUR = "#d32f2f"
# Colour-blind-friendly palettes (Okabe-Ito for agents, tab10 tail for obstacle types).
AGENT_COLOURS = ("#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00", "#56b4e9", "#000000", "#f0e442")
TYPE_COLOURS = ("#8c564b", "#9467bd", "#bcbd22", "#17becf", "#7f7f7f", "#e377c2")

_RC: dict[RcKeyType, Any] = {
    "svg.hashsalt": "signworld",
    "svg.fonttype": "none",
    "font.size": 8.0,
    "font.family": "DejaVu Sans",
    "axes.titlesize": 9.0,
}


def picture_size(bounds: Sequence[float], dpi: int = DPI) -> tuple[int, int]:
    """Pixel size (width, height) of a picture of a workspace with these bounds.

    The workspace panel has a fixed width and the legend panel beside it too; the height follows
    the workspace's aspect ratio, within limits. Both scale with ``dpi``.

    Examples
    --------
    >>> picture_size((0, 0, 512, 512))
    (1040, 800)
    >>> picture_size((0, 0, 512, 512), dpi=200)
    (2080, 1600)
    """
    xmin, ymin, xmax, ymax = (float(v) for v in bounds)
    height = round(WIDTH_PX * (ymax - ymin) / (xmax - xmin))
    height = int(min(max(height, MIN_HEIGHT_PX), MAX_HEIGHT_PX))
    return round((WIDTH_PX + LEGEND_PX) * dpi / DPI), round(height * dpi / DPI)


def check_dpi(dpi: int) -> int:
    """``dpi`` when it is an integer in [30, 600], else ValueError (the message names the rule).

    Examples
    --------
    >>> check_dpi(300)
    300
    """
    if isinstance(dpi, bool) or not isinstance(dpi, int) or not MIN_DPI <= dpi <= MAX_DPI:
        raise ValueError(f"dpi must be an integer in [{MIN_DPI}, {MAX_DPI}], got {dpi!r}")
    return dpi


def _check_suffix(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(f"{path}: unsupported picture format {suffix or '(none)'!r}; use .png or .svg")
    return suffix[1:]


@contextmanager
def _figure(bounds: Sequence[float], dpi: int = DPI) -> Iterator[tuple[Figure, Axes]]:
    width, height = picture_size(bounds)  # at the default dpi: the layout does not depend on dpi
    with matplotlib.rc_context(_RC):
        figure = Figure(figsize=(width / DPI, height / DPI), dpi=dpi)
        FigureCanvasAgg(figure)
        panel = WIDTH_PX / width
        axes = figure.add_axes((0.07 * panel, 0.1, 0.9 * panel, 0.8))
        xmin, ymin, xmax, ymax = (float(v) for v in bounds)
        axes.set_xlim(xmin, xmax)
        axes.set_ylim(ymin, ymax)
        axes.set_aspect("equal", adjustable="box")
        axes.tick_params(labelsize=7)
        yield figure, axes


def _umask() -> int:
    # os.umask can only be read by setting it; put it straight back
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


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
                figure.savefig(stream, format=fmt, dpi=figure.dpi, metadata=metadata)
        os.chmod(temporary, 0o666 & ~_umask())  # mkstemp makes 0600; a picture is a normal file
        os.replace(temporary, path)
    except BaseException:
        os.unlink(temporary)
        raise


def _title(axes: Axes, text: str, detail: str = "") -> None:
    """A bold first line (what happened) and, when given, a second with the figures."""
    short = text if len(text) <= 90 else text[:87] + "…"
    axes.set_title(short, loc="left", fontsize=9, fontweight="bold", pad=16 if detail else 6)
    if detail:
        axes.text(
            0.0,
            1.01,
            detail if len(detail) <= 120 else detail[:117] + "…",
            transform=axes.transAxes,
            fontsize=7.5,
            ha="left",
            va="bottom",
            color="#333333",
        )


def _legend(axes: Axes, handles: Sequence[Any]) -> None:
    """The legend beside the workspace, in the panel kept free for it: it never hides anything."""
    if not handles:
        return
    axes.legend(
        handles=list(handles),
        loc="upper left",
        bbox_to_anchor=(1.02, 1.0),
        fontsize=7,
        frameon=False,
        borderaxespad=0.0,
        handlelength=2.0,
        title="legend",
        title_fontsize=7.5,
        alignment="left",
    )


def _type_colours(types: Sequence[str | None]) -> dict[str, str]:
    named = sorted({t for t in types if t is not None})
    return {t: TYPE_COLOURS[i % len(TYPE_COLOURS)] for i, t in enumerate(named)}


# ---- the plan ---------------------------------------------------------------------------------


def _marker(
    axes: Axes, xy: tuple[float, float], marker: str, size: float, colour: str, edge: str, zorder: float
) -> None:
    """One marker at ``xy`` (a start, an end, a goal, a message) with an edge that sets it off."""
    axes.plot(
        [xy[0]],
        [xy[1]],
        marker=marker,
        markersize=size,
        color=colour,
        markeredgecolor=edge,
        linestyle="none",
        zorder=zorder,
    )


def _key(marker: str, colour: str, size: float, label: str, **style: Any) -> Line2D:
    """A legend entry for a marker drawn without a line (a start, an end, a goal, a message)."""
    return Line2D([], [], marker=marker, color=colour, markersize=size, linestyle="none", label=label, **style)


def _draw_geometry(axes: Axes, geometry: Point | Circle | Polygon, **style: Any) -> None:
    if isinstance(geometry, Point):
        axes.plot(
            [geometry.x],
            [geometry.y],
            marker="*",
            markersize=10,
            linestyle="none",
            color=style.get("edgecolor", GOAL_COLOUR),
            zorder=style.get("zorder", 2),
        )
    elif isinstance(geometry, Circle):
        axes.add_patch(CirclePatch((geometry.x, geometry.y), geometry.radius, **style))
    else:
        axes.add_patch(PolygonPatch(np.asarray(geometry.vertices, dtype=float), closed=True, **style))


def _anchor(geometry: Point | Circle | Polygon) -> tuple[float, float]:
    """Where a label about the geometry points: its top (a circle's, a polygon's top vertex)."""
    if isinstance(geometry, Point):
        return geometry.x, geometry.y
    if isinstance(geometry, Circle):
        return geometry.x, geometry.y + geometry.radius
    top = max(geometry.vertices, key=lambda v: (v[1], -v[0]))
    return float(top[0]), float(top[1])


def goal_places(world: World) -> tuple[str, ...]:
    """Names in the goal events whose sign has a geometry: the goal area(s), sorted.

    Examples
    --------
    >>> goal_places(World(()))
    ()
    """
    names = {name for fact in world.goal for name in fact}
    return tuple(sorted(n for n in names if n in world.by_name and world.by_name[n].geometry() is not None))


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


def _step_places(steps: Sequence[PlanStep], start: tuple[float, float]) -> list[tuple[str, tuple[float, float]]]:
    """(step number, where the agent is when the step ends) for every move and skill step."""
    places = []
    here = (float(start[0]), float(start[1]))
    for step in steps:
        if step.path:
            here = (float(step.path[-1][0]), float(step.path[-1][1]))
        if step.kind in ("move", "skill"):
            places.append((step.id.rsplit(".", 1)[-1], here))
    return places


def plan_title(result: CoalitionResult) -> tuple[str, str]:
    """The picture's title: what happened, then the figures.

    Examples
    --------
    ``('plan found for 2 agents', '9 steps, 1 message, 2 obstacles destroyed, makespan 52.3')``
    """
    agents = counted(len(result.world.agent_names), "agent")
    if not result.success:  # the reason is the second line: it is long, the first says what happened
        return f"no plan for {agents}", result.reason
    head = f"plan found for {agents}"
    steps = sum(1 for steps in result.steps.values() for s in steps if s.kind in ("move", "skill"))
    figures = [
        counted(steps, "step"),
        counted(len(result.messages), "message"),
        f"{counted(len(result.destroyed), 'obstacle')} destroyed",
    ]
    if result.simulation is not None:
        figures.append(f"makespan {measure(result.makespan, 'clock')}")
    return head, ", ".join(figures)


def draw_plan(figure: Figure, axes: Axes, result: CoalitionResult) -> None:
    """Draw the coalition plan of ``result`` onto ``axes`` (see :func:`save_plan_picture`)."""
    world = result.world
    spec = world.workspace
    assert spec is not None
    destroyed = set(result.destroyed)
    colours = _type_colours([o.type for o in spec.obstacles])
    axes.set_xlabel("x (workspace units)")
    axes.set_ylabel("y (workspace units)")
    handles: list[Any] = []
    labels: list[tuple[str, tuple[float, float], dict[str, Any]]] = []  # placed after every path

    goals = goal_places(world)
    for name in goals:
        geometry = world.by_name[name].geometry()
        assert geometry is not None
        _draw_geometry(
            axes, geometry, facecolor=GOAL_COLOUR, edgecolor=GOAL_COLOUR, alpha=0.25, linewidth=1.0, zorder=1
        )
        labels.append((f"goal: {name}", _anchor(geometry), {"colour": "#1b5e20"}))
    if goals:
        handles.append(Patch(facecolor=GOAL_COLOUR, edgecolor=GOAL_COLOUR, alpha=0.35, label="goal area"))

    walls = False
    for obstacle in spec.obstacles:
        vertices = np.asarray(obstacle.polygon.vertices, dtype=float)
        if obstacle.type is None:
            walls = True
            axes.add_patch(
                PolygonPatch(
                    vertices, closed=True, facecolor=WALL_COLOUR, edgecolor=WALL_COLOUR, linewidth=0.5, zorder=3
                )
            )
            continue
        colour = colours[obstacle.type]
        gone = obstacle.name in destroyed
        axes.add_patch(
            PolygonPatch(
                vertices,
                closed=True,
                facecolor=colour,
                edgecolor=colour,
                linewidth=1.2,
                alpha=0.25 if gone else 0.75,
                linestyle="--" if gone else "-",
                hatch="//" if not gone else None,
                zorder=3,
            )
        )
        top = max(obstacle.polygon.vertices, key=lambda v: (v[1], v[0]))
        name = (obstacle.name or obstacle.type) + (" (destroyed)" if gone else "")  # legible in grey print too
        labels.append((name, (float(top[0]), float(top[1])), {"colour": colour}))
    if walls:
        handles.append(Patch(facecolor=WALL_COLOUR, edgecolor=WALL_COLOUR, label="wall"))
    for kind, colour in colours.items():
        handles.append(
            Patch(facecolor=colour, edgecolor=colour, alpha=0.75, hatch="//", label=f"obstacle of type {kind}")
        )
    if destroyed:
        handles.append(
            Patch(facecolor="#bbbbbb", edgecolor="#666666", alpha=0.5, linestyle="--", label="destroyed obstacle")
        )

    placer = LabelPlacer(figure, axes)
    numbers: list[tuple[str, tuple[float, float], str]] = []
    for index, agent in enumerate(world.agent_names):
        colour = AGENT_COLOURS[index % len(AGENT_COLOURS)]
        start = world.agent(agent).position
        steps = result.steps.get(agent, ())
        points = _agent_points(steps) or [(float(start[0]), float(start[1]))]
        xs, ys = zip(*points)
        axes.plot(xs, ys, color=colour, linewidth=1.6, zorder=4)
        placer.avoid_path(points)
        _marker(axes, start, "o", 8, colour, "white", 5)
        end = result.final_position(agent)
        _marker(axes, end, "s", 7, colour, "black", 5)
        placer.avoid_point(start)
        placer.avoid_point(end)
        labels.append((f"{agent} start", (float(start[0]), float(start[1])), {"colour": colour}))
        numbers.extend((number, where, colour) for number, where in _step_places(steps, start))
        handles.append(Line2D([], [], color=colour, linewidth=1.6, label=f"{agent}'s path"))
    if world.agent_names:
        handles.append(_key("o", "#777777", 7, "start", markeredgecolor="white"))
        handles.append(_key("s", "#777777", 6, "end", markeredgecolor="black"))
        handles.append(_key("$1$", "#444444", 6, "step number (where it ends)"))

    # Messages sent from the same place share one marker and one label.
    groups: dict[tuple[float, float], dict[tuple[str, str, str], list[int]]] = {}
    for message in result.messages:
        where = _message_position(result, message.id, message.sender)
        objects = ", ".join(value for _, value in message.args if value not in world.agent_names)
        key = (message.sender, message.receiver, f"{message.action}({objects})")
        groups.setdefault(where, {}).setdefault(key, []).append(message.id)
    for x, y in groups:
        _marker(axes, (x, y), "D", 6, MESSAGE_COLOUR, "black", 7)
        placer.avoid_point((x, y))
    if groups:
        handles.append(_key("D", MESSAGE_COLOUR, 6, "message sent (where the sender is)", markeredgecolor="black"))

    # Step numbers first (they must stay by their point), then the names, then the messages.
    for number, where, colour in numbers:
        placer.place(number, where, colour=colour, fontsize=6.5, near=True)
    for text, anchor, style in labels:
        placer.place(text, anchor, **style)
    for (x, y), by_request in groups.items():
        lines = [
            f"{', '.join(f'm{i}' for i in ids)}: {sender} asks {receiver}: {action}"
            for (sender, receiver, action), ids in by_request.items()
        ]
        placer.place(
            "\n".join(lines),
            (x, y),
            box={"boxstyle": "round,pad=0.25", "facecolor": "#fffde7", "edgecolor": "#999999", "linewidth": 0.6},
        )
    _legend(axes, handles)
    _title(axes, *plan_title(result))


def save_plan_picture(result: CoalitionResult, path: str | os.PathLike[str], *, dpi: int = DPI) -> None:
    """Draw the coalition plan into ``path`` (PNG or SVG, chosen by the suffix).

    Raises
    ------
    ValueError
        For another suffix, a dpi outside [30, 600], or a world without a workspace.

    Examples
    --------
    ``save_plan_picture(plan_coalition(world), "plan.svg")``
    """
    target = Path(path)
    _check_suffix(target)
    check_dpi(dpi)
    spec = result.world.workspace
    if spec is None:
        raise ValueError("the world declares no workspace to draw")
    with _figure(spec.bounds, dpi) as (figure, axes):
        draw_plan(figure, axes, result)
        _save(figure, target)


# ---- one path query ---------------------------------------------------------------------------


def path_title(world_path: Any, unit: str) -> tuple[str, str]:
    """What the query found, then its figures (``unit``: ``"cells"`` or ``"units"``)."""
    result = getattr(world_path, "result", None)
    if result is None:
        return "path", ""
    if not result.found:
        return f"no path ({result.status})", result.reason
    return (
        f"{result.algorithm} path found",
        f"length {measure(world_path.length, 'length')} {unit}, {counted(int(result.sections), 'section')}, "
        f"max turn {measure(result.max_turn_deg, 'angle')}°, {result.expansions:,} expansions",
    )


def save_path_picture(
    grid: Any,
    world_path: Any,
    path: str | os.PathLike[str],
    *,
    start: tuple[float, float],
    goal: tuple[float, float],
    goal_radius: float = 0.0,
    y_down: bool = False,
    dpi: int = DPI,
    source: str = "",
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
        A MovingAI map: row 0 at the top as the file reads, the axes in columns and rows of cells
        (default: y grows upwards, the axes in workspace units).
    dpi
        Resolution of a PNG (the layout does not change).
    source
        The input's file name, for the title.

    Examples
    --------
    ``save_path_picture(grid, plan_path(grid, (1, 1), (9, 9)), "path.png", start=(1, 1), goal=(9, 9))``
    """
    target = Path(path)
    _check_suffix(target)
    check_dpi(dpi)
    workspace = grid.workspace
    xmin, ymin, _, _ = workspace.bounds
    res = workspace.resolution
    height, width = grid.blocked.shape
    extent = (xmin, xmin + width * res, ymin, ymin + height * res)
    with _figure(workspace.bounds, dpi) as (figure, axes):
        if y_down:
            axes.invert_yaxis()
            axes.set_xlabel("x = column (cells)")
            axes.set_ylabel("y = row (cells, row 0 at the top)")
        else:
            axes.set_xlabel("x (workspace units)")
            axes.set_ylabel("y (workspace units)")
        handles: list[Any] = [
            Patch(facecolor="white", edgecolor="#999999", label="free cell"),
            Patch(facecolor="#bfbfbf", edgecolor="#999999", label="blocked cell"),
        ]
        shade = np.where(np.asarray(grid.blocked), 0.75, 1.0)
        axes.imshow(
            shade, cmap="gray", vmin=0.0, vmax=1.0, origin="lower", extent=extent, interpolation="nearest", zorder=0
        )
        colours = _type_colours([o.type for o in workspace.obstacles])
        removed = set(getattr(grid, "removed", ()))
        for obstacle in workspace.obstacles:
            if obstacle.type is None:
                continue
            gone = obstacle.id in removed
            for polygon in getattr(obstacle.polygon, "geoms", (obstacle.polygon,)):
                axes.add_patch(
                    PolygonPatch(
                        np.asarray(polygon.exterior.coords, dtype=float),
                        closed=True,
                        facecolor=colours[obstacle.type],
                        alpha=0.3 if gone else 0.7,
                        linestyle="--" if gone else "-",
                        edgecolor=colours[obstacle.type],
                        zorder=2,
                    )
                )
        for kind, colour in colours.items():
            handles.append(Patch(facecolor=colour, edgecolor=colour, alpha=0.7, label=f"obstacle of type {kind}"))
        placer = LabelPlacer(figure, axes)
        points = [(float(x), float(y)) for x, y in (getattr(world_path, "points", ()) or ())]
        if points:
            xs, ys = zip(*points)
            axes.plot(xs, ys, color=AGENT_COLOURS[0], linewidth=1.6, marker=".", markersize=3, zorder=4)
            placer.avoid_path(points)
            handles.append(
                Line2D([], [], color=AGENT_COLOURS[0], linewidth=1.6, marker=".", markersize=3, label="path")
            )
        if goal_radius > 0:
            axes.add_patch(
                CirclePatch(goal, goal_radius, facecolor=GOAL_COLOUR, alpha=0.3, edgecolor=GOAL_COLOUR, zorder=1)
            )
            handles.append(Patch(facecolor=GOAL_COLOUR, edgecolor=GOAL_COLOUR, alpha=0.35, label="goal area"))
        _marker(axes, start, "o", 8, AGENT_COLOURS[1], "white", 5)
        _marker(axes, goal, "*", 11, GOAL_COLOUR, "black", 5)
        placer.avoid_point(start)
        placer.avoid_point(goal, 11)
        handles.append(_key("o", AGENT_COLOURS[1], 7, "start", markeredgecolor="white"))
        handles.append(_key("*", GOAL_COLOUR, 9, "goal", markeredgecolor="black"))
        blocking = getattr(world_path, "blocking", None)
        if blocking is not None and blocking.obstacles:
            for obstacle in blocking.obstacles:
                centres = np.asarray([workspace.center_of(tuple(cell)) for cell in obstacle.cells])
                if len(centres):
                    axes.plot(
                        centres[:, 0],
                        centres[:, 1],
                        linestyle="none",
                        marker="s",
                        markersize=max(1.0, 300.0 / max(width, height)),
                        color=BLOCKING_COLOUR,
                        alpha=0.6,
                        zorder=3,
                    )
                    half = res / 2
                    placer.avoid_box(tuple(centres.min(axis=0) - half), tuple(centres.max(axis=0) + half))
            for obstacle in blocking.obstacles:
                label = obstacle.name or f"obstacle #{obstacle.id}"
                placer.place(f"blocked by {label}", tuple(obstacle.centroid), colour="#b71c1c")
            handles.append(_key("s", BLOCKING_COLOUR, 5, "cells of a blocking obstacle", alpha=0.6))
        _legend(axes, handles)
        head, detail = path_title(world_path, "cells" if y_down else "units")
        _title(axes, f"{source}: {head}" if source else head, detail)
        _save(figure, target)


__all__ = [
    "check_dpi",
    "draw_plan",
    "goal_places",
    "path_title",
    "picture_size",
    "plan_title",
    "save_path_picture",
    "save_plan_picture",
]
