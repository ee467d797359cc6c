"""An animated replay of the common plan on its timeline: ``plan --animate OUT.gif|OUT.mp4|OUT.html``.

The workspace is drawn as in :mod:`engine.ui.picture`; then, frame by frame along the common
timeline, each robot moves along its path at the times the plan gives its points (so at its own
speed, waiting where it waits), leaving a trail; an obstacle vanishes when the skill that
destroys it ends; a message flashes as an arrow from the sender to the receiver while it is
sent; a clock shows the time.

Writers: GIF through matplotlib's Pillow writer; MP4 through matplotlib's ffmpeg writer (only
when ffmpeg is installed: a clear error otherwise); HTML as one self-contained page with the
frames embedded as PNG and a small player (play, pause, a slider), written here because
matplotlib's HTML writer names its elements with a random id. The same plan gives the same
frames, and the same bytes for GIF and HTML.

Examples
--------
>>> frame_times(90.0)[:3], len(frame_times(90.0))
((0.0, 1.0, 2.0), 101)
"""

from __future__ import annotations

import base64
import io
import math
import os
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import FancyArrowPatch, Patch
from matplotlib.patches import Polygon as PolygonPatch

from engine.ui.picture import (
    AGENT_COLOURS,
    DPI,
    GOAL_COLOUR,
    MESSAGE_COLOUR,
    WALL_COLOUR,
    _draw_geometry,
    _figure,
    _legend,
    _type_colours,
    _umask,
    check_dpi,
    goal_places,
)
from engine.ui.text import measure

if TYPE_CHECKING:
    from engine.result import CoalitionResult, PlanStep

SUFFIXES = (".gif", ".mp4", ".html")
FPS = 10
MIN_FRAMES, MAX_FRAMES = 40, 200
HOLD_FRAMES = 10  # the last frame stays a second before a GIF loops
FFMPEG_ARGS = ("-fflags", "+bitexact", "-flags:v", "+bitexact", "-map_metadata", "-1")


def frame_times(makespan: float) -> tuple[float, ...]:
    """The times of the frames: one per time unit, within [40, 200] frames, then a hold.

    Examples
    --------
    >>> len(frame_times(5.0)), frame_times(5.0)[-1]
    (50, 5.0)
    """
    span = max(float(makespan), 0.0)
    count = int(min(max(math.ceil(span) + 1, MIN_FRAMES), MAX_FRAMES))
    times = np.linspace(0.0, span, count) if span > 0 else np.zeros(count)
    return tuple(round(float(t), 9) for t in times) + (round(span, 9),) * HOLD_FRAMES


@dataclass(frozen=True)
class Track:
    """Where one robot is over time: sample times (non-decreasing) and the points there."""

    times: np.ndarray
    points: np.ndarray

    def at(self, time: float) -> tuple[float, float]:
        """The position at ``time`` (linear between samples, constant before and after).

        Examples
        --------
        >>> Track(np.array([0.0, 2.0]), np.array([[0.0, 0.0], [4.0, 0.0]])).at(1.0)
        (2.0, 0.0)
        """
        x = float(np.interp(time, self.times, self.points[:, 0]))
        y = float(np.interp(time, self.times, self.points[:, 1]))
        return x, y

    def trail(self, time: float) -> np.ndarray:
        """The points passed by ``time``, ending at the current position."""
        passed = self.points[self.times <= time]
        return np.vstack([passed, np.asarray([self.at(time)])]) if len(passed) else np.asarray([self.at(time)])


def track_of(steps: Sequence[PlanStep], start: tuple[float, float]) -> Track:
    """The robot's :class:`Track` from its steps (moves give points and their times)."""
    times, points = [0.0], [(float(start[0]), float(start[1]))]
    for step in steps:
        if not step.path:
            continue
        for when, point in zip(step.point_times(), step.path):
            when, xy = max(float(when), times[-1]), (float(point[0]), float(point[1]))  # never back in time
            if xy == points[-1] and when == times[-1]:
                continue  # a path starts where the robot stands
            times.append(when)
            points.append(xy)
    return Track(np.asarray(times), np.asarray(points))


def destruction_times(result: CoalitionResult) -> dict[str, float]:
    """When each destroyed obstacle goes: the end of the skill step that names it."""
    gone: dict[str, float] = {}
    destroyed = set(result.destroyed)
    for steps in result.steps.values():
        for step in steps:
            if step.kind != "skill":
                continue
            for _, value in step.args:
                if value in destroyed:
                    gone[value] = min(gone.get(value, math.inf), float(step.end))
    return gone


def message_times(result: CoalitionResult, span: float) -> dict[int, tuple[float, float]]:
    """When each message is shown: while its sender's message step runs, at least 5% of the run."""
    flash = max(span * 0.05, 1e-9)
    shown: dict[int, tuple[float, float]] = {}
    for steps in result.steps.values():
        for step in steps:
            if step.kind == "message" and step.message_id is not None:
                begin = float(step.start)
                shown[step.message_id] = (begin, max(float(step.end), begin + flash))
    return shown


def _makespan(result: CoalitionResult) -> float:
    if result.simulation is not None:
        return float(result.makespan)
    return max((float(s.end) for steps in result.steps.values() for s in steps), default=0.0)


class Replay:
    """The figure of a replay and :meth:`show`, which draws the state at one time."""

    def __init__(self, result: CoalitionResult, figure: Figure, axes: Axes) -> None:
        world = result.world
        spec = world.workspace
        if spec is None:
            raise ValueError("the world declares no workspace to animate")
        self.result = result
        self.figure = figure
        self.axes = axes
        self.span = _makespan(result)
        axes.set_xlabel("x (workspace units)")
        axes.set_ylabel("y (workspace units)")
        handles: list[Any] = []
        for name in goal_places(world):
            geometry = world.by_name[name].geometry()
            assert geometry is not None
            _draw_geometry(
                axes, geometry, facecolor=GOAL_COLOUR, edgecolor=GOAL_COLOUR, alpha=0.25, linewidth=1.0, zorder=1
            )
        if goal_places(world):
            handles.append(Patch(facecolor=GOAL_COLOUR, edgecolor=GOAL_COLOUR, alpha=0.35, label="goal area"))
        colours = _type_colours([o.type for o in spec.obstacles])
        gone = destruction_times(result)
        self.obstacles: list[tuple[Any, float]] = []
        if any(o.type is None for o in spec.obstacles):
            handles.append(Patch(facecolor=WALL_COLOUR, edgecolor=WALL_COLOUR, label="wall"))
        for obstacle in spec.obstacles:
            vertices = np.asarray(obstacle.polygon.vertices, dtype=float)
            if obstacle.type is None:
                axes.add_patch(
                    PolygonPatch(
                        vertices, closed=True, facecolor=WALL_COLOUR, edgecolor=WALL_COLOUR, linewidth=0.5, zorder=3
                    )
                )
                continue
            colour = colours[obstacle.type]
            patch = axes.add_patch(
                PolygonPatch(
                    vertices,
                    closed=True,
                    facecolor=colour,
                    edgecolor=colour,
                    alpha=0.75,
                    hatch="//",
                    linewidth=1.2,
                    zorder=3,
                )
            )
            self.obstacles.append((patch, gone.get(obstacle.name or "", math.inf)))
        for kind, colour in colours.items():
            handles.append(
                Patch(
                    facecolor=colour,
                    edgecolor=colour,
                    alpha=0.75,
                    hatch="//",
                    label=f"obstacle of type {kind} (vanishes when destroyed)",
                )
            )
        self.robots: list[tuple[Track, Any, Any]] = []
        self.tracks: dict[str, Track] = {}
        for index, agent in enumerate(world.agent_names):
            colour = AGENT_COLOURS[index % len(AGENT_COLOURS)]
            track = track_of(result.steps.get(agent, ()), world.agent(agent).position)
            self.tracks[agent] = track
            (trail,) = axes.plot([], [], color=colour, linewidth=1.4, alpha=0.7, zorder=4)
            (robot,) = axes.plot(
                [], [], marker="o", markersize=8, color=colour, markeredgecolor="black", linestyle="none", zorder=6
            )
            self.robots.append((track, trail, robot))
            handles.append(
                Line2D(
                    [],
                    [],
                    marker="o",
                    color=colour,
                    markeredgecolor="black",
                    markersize=7,
                    linestyle="none",
                    label=f"{agent} (its trail behind it)",
                )
            )
        self.labels = {
            agent: axes.text(
                0, 0, agent, fontsize=6.5, ha="left", va="bottom", zorder=7, color=AGENT_COLOURS[i % len(AGENT_COLOURS)]
            )
            for i, agent in enumerate(world.agent_names)
        }
        shown = message_times(result, self.span)
        self.messages: list[tuple[Any, Any, Any, str, str, float, float]] = []
        for message in result.messages:
            begin, end = shown.get(message.id, (math.nan, math.nan))
            arrow = FancyArrowPatch(
                (0, 0),
                (0, 0),
                arrowstyle="-|>",
                mutation_scale=12,
                color="#c49000",
                linewidth=2.0,
                zorder=8,
                visible=False,
            )
            axes.add_patch(arrow)
            note = axes.text(
                0,
                0,
                "",
                fontsize=7,
                zorder=9,
                visible=False,
                ha="center",
                va="bottom",
                bbox={"boxstyle": "round,pad=0.2", "facecolor": "#fffde7", "edgecolor": "#999999"},
            )
            objects = ", ".join(v for _, v in message.args if v not in world.agent_names)
            text = f"m{message.id}: {message.sender} asks {message.receiver}: {message.action}({objects})"
            self.messages.append((arrow, note, text, message.sender, message.receiver, begin, end))
        if result.messages:
            handles.append(
                Line2D(
                    [],
                    [],
                    color=MESSAGE_COLOUR,
                    marker=">",
                    markeredgecolor="#c49000",
                    linewidth=2.0,
                    label="message, sender → receiver",
                )
            )
        self.clock = axes.text(
            0.99,
            0.99,
            "",
            transform=axes.transAxes,
            ha="right",
            va="top",
            fontsize=8,
            family="DejaVu Sans Mono",
            zorder=10,
            bbox={"boxstyle": "round,pad=0.25", "facecolor": "white", "edgecolor": "#999999"},
        )
        _legend(axes, handles)
        outcome = "plan found" if result.success else f"no plan: {result.reason}"
        axes.set_title(f"replay of the common plan ({outcome})", loc="left", fontsize=9, fontweight="bold")

    def show(self, time: float) -> None:
        """Draw the state at ``time``."""
        for patch, gone in self.obstacles:
            patch.set_visible(time < gone)
        for (track, trail, robot), (_agent, label) in zip(self.robots, self.labels.items()):
            x, y = track.at(time)
            passed = track.trail(time)
            trail.set_data(passed[:, 0], passed[:, 1])
            robot.set_data([x], [y])
            label.set_position((x, y))
        for arrow, note, text, sender, receiver, begin, end in self.messages:
            visible = begin <= time <= end
            arrow.set_visible(visible)
            note.set_visible(visible)
            if visible:
                start, finish = self.tracks[sender].at(time), self.tracks[receiver].at(time)
                arrow.set_positions(start, finish)
                note.set_position(((start[0] + finish[0]) / 2, (start[1] + finish[1]) / 2))
                note.set_text(text)
        self.clock.set_text(f"t = {measure(time, 'clock'):>7} / {measure(self.span, 'clock')}")


def _temporary(target: Path) -> str:
    handle, name = tempfile.mkstemp(prefix=".animation-", suffix=target.suffix, dir=target.parent or Path("."))
    os.close(handle)
    return name


def _html(frames: Sequence[bytes], fps: int) -> str:
    """One page: the frames as PNG data, a play/pause button, a slider and the frame number."""
    data = ",\n".join(f'"data:image/png;base64,{base64.b64encode(f).decode("ascii")}"' for f in frames)
    interval = round(1000 / fps)
    return f"""<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>signworld replay</title>
<style>body{{font-family:sans-serif;margin:1em}} img{{max-width:100%;display:block}}</style></head>
<body>
<img id="frame" alt="replay of the common plan">
<p><button id="play">pause</button> <input id="slider" type="range" min="0" max="{len(frames) - 1}" value="0">
<span id="number"></span></p>
<script>
const frames = [
{data}
];
const image = document.getElementById("frame"), slider = document.getElementById("slider");
const button = document.getElementById("play"), number = document.getElementById("number");
let index = 0, timer = null;
function show(i) {{ index = i; image.src = frames[i]; slider.value = i; number.textContent = (i + 1) + " / " + frames.length; }}
function step() {{ show((index + 1) % frames.length); }}
function play() {{ timer = setInterval(step, {interval}); button.textContent = "pause"; }}
function pause() {{ clearInterval(timer); timer = null; button.textContent = "play"; }}
button.onclick = () => (timer === null ? play() : pause());
slider.oninput = () => {{ pause(); show(Number(slider.value)); }};
show(0); play();
</script>
</body>
</html>
"""


def save_plan_animation(
    result: CoalitionResult, path: str | os.PathLike[str], *, dpi: int = DPI, fps: int = FPS
) -> None:
    """Write the replay of ``result`` into ``path`` (``.gif``, ``.mp4`` or ``.html``).

    Raises
    ------
    ValueError
        For another suffix, a bad dpi, a world without a workspace, or ``.mp4`` without ffmpeg.

    Examples
    --------
    ``save_plan_animation(plan_coalition(world), "replay.gif")``
    """
    from matplotlib import animation

    target = Path(path)
    suffix = target.suffix.lower()
    if suffix not in SUFFIXES:
        raise ValueError(f"{target}: unsupported animation format {suffix or '(none)'!r}; use .gif, .mp4 or .html")
    check_dpi(dpi)
    if result.world.workspace is None:
        raise ValueError("the world declares no workspace to animate")
    if suffix == ".mp4" and not animation.writers.is_available("ffmpeg"):
        raise ValueError("writing .mp4 needs ffmpeg on the PATH; use .gif or .html instead")
    times = frame_times(_makespan(result))
    temporary = _temporary(target)
    try:
        with _figure(result.world.workspace.bounds, dpi) as (figure, axes):
            replay = Replay(result, figure, axes)
            if suffix == ".html":
                frames = []
                for time in times:
                    replay.show(time)
                    buffer = io.BytesIO()
                    figure.savefig(buffer, format="png", dpi=dpi, metadata={"Software": None})
                    frames.append(buffer.getvalue())
                Path(temporary).write_text(_html(frames, fps), encoding="utf-8")
            else:
                writer: Any
                if suffix == ".gif":
                    writer = animation.PillowWriter(fps=fps)
                else:
                    writer = animation.FFMpegWriter(fps=fps, extra_args=list(FFMPEG_ARGS))
                with writer.saving(figure, temporary, dpi):
                    for time in times:
                        replay.show(time)
                        writer.grab_frame()
        os.chmod(temporary, 0o666 & ~_umask())
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


__all__ = [
    "Replay",
    "SUFFIXES",
    "Track",
    "destruction_times",
    "frame_times",
    "message_times",
    "save_plan_animation",
    "track_of",
]
