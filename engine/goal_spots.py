"""Where robots stop in a shared goal area: one free spot each, clear of the others.

Several members may end their last moves in the same goal place. :func:`goal_spots` gives each
a spot of its own inside the place, as close to where its planned path ends as the others allow
(the scheduler, :func:`engine.schedule.schedule`, then plans the last moves to these spots).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from engine.result import CoalitionResult
from engine.worldgrid import workspace_of
from grid.raster import Grid, rasterize
from grid.workspace import Workspace
from kb import Circle, World

Pose = tuple[float, float]
# planned centres keep this much more than two radii apart, so that the simulator's exact check,
# which allows touching discs, never fails on rounding
MARGIN = 1e-3


@dataclass(frozen=True)
class _Area:
    place: str
    circle: Circle


def _goal_areas(world: World) -> dict[str, list[_Area]]:
    """The circles of each member's goal events."""
    names = set(world.agent_names)
    areas: dict[str, list[_Area]] = {}
    for fact in sorted(world.goal, key=sorted):
        members = sorted(n for n in fact if n in names)
        for place in sorted(n for n in fact if n not in names):
            sign = world.by_name.get(place)
            geometry = sign.geometry() if sign is not None else None
            if isinstance(geometry, Circle):
                for member in members:
                    areas.setdefault(member, []).append(_Area(place, geometry))
    return areas


def _inside(area: _Area, xy: Pose) -> bool:
    c = area.circle
    return math.dist(xy, (c.x, c.y)) <= c.radius + 1e-6


def _entry(path: tuple[Pose, ...], area: _Area) -> Pose:
    """The last point of ``path`` before it enters ``area`` for good (its start when all inside)."""
    entry = path[0]
    for point in path:
        if not _inside(area, point):
            entry = point
    return entry


def goal_spots(
    world: World, result: CoalitionResult, clearance: float | None = None, base: Grid | None = None
) -> dict[str, Pose]:
    """A spot of its own for every robot whose last move ends in a circle of its goal.

    Returns agent -> spot (a free cell centre inside the circle, spots at least ``clearance`` apart,
    two radii plus :data:`MARGIN` by default, and as far from robots that stand elsewhere).
    ``base`` is the workspace's grid when the caller has it.

    Raises
    ------
    ScheduleError
        When a goal area has fewer such spots than robots to stand in it.
    """
    workspace = workspace_of(world)
    if clearance is None:
        clearance = 2.0 * workspace.agent_radius + MARGIN
    areas = _goal_areas(world)
    final_grid = (base if base is not None else rasterize(workspace)).without(obstacle_ids(workspace, result.destroyed))
    last_moves = {
        name: next((s for s in reversed(result.steps.get(name, ())) if s.kind == "move" and s.path), None)
        for name in world.agent_names
    }
    groups: dict[str, list[tuple[float, int, str, Pose]]] = {}
    fixed: list[Pose] = []
    by_place: dict[str, _Area] = {}
    for order, name in enumerate(world.agent_names):
        move = last_moves[name]
        end = move.path[-1] if move is not None else world.agent(name).position
        area = next((a for a in areas.get(name, ()) if _inside(a, end)), None)
        if move is None or area is None:
            fixed.append(end)
            continue
        by_place[area.place] = area
        groups.setdefault(area.place, []).append((move.end, order, name, _entry(move.path, area)))
    spots: dict[str, Pose] = {}
    for place in sorted(groups):
        area, robots = by_place[place], sorted(groups[place])
        room = _pack(workspace, final_grid, area, clearance, fixed)
        if len(room) < len(robots):
            from engine.schedule import ScheduleError  # the scheduler's error (it imports this module)

            raise ScheduleError(
                f"the goal area {place!r} has room for {len(room)} robot(s) at least {clearance:.3f} "
                f"apart, but {len(robots)} must stand in it",
                (robots[0][2], None),
            )
        if len(robots) == 1:
            # alone in the area: the end of its own path is its spot
            _, _, name, _ = robots[0]
            end = last_moves[name].path[-1]  # type: ignore[union-attr]
            spots[name] = min(room, key=lambda p: (math.dist(p, end), p[1], p[0]))
            continue
        for _, _, name, entry in robots:
            spot = max(room, key=lambda p: (math.dist(p, entry), -p[1], -p[0]))
            room.remove(spot)
            spots[name] = spot
    return spots


def _pack(workspace: Workspace, grid: Grid, area: _Area, clearance: float, fixed: list[Pose]) -> list[Pose]:
    """Free cell centres inside ``area``, greedily packed from the rim in, ``clearance`` apart."""
    c = area.circle
    res = workspace.resolution
    x0, y0, x1, y1 = workspace.bounds
    cells = []
    for cy in range(
        max(0, math.floor((c.y - c.radius - y0) / res)),
        min(workspace.height, math.ceil((c.y + c.radius - y0) / res) + 1),
    ):
        for cx in range(
            max(0, math.floor((c.x - c.radius - x0) / res)),
            min(workspace.width, math.ceil((c.x + c.radius - x0) / res) + 1),
        ):
            centre = workspace.center_of((cx, cy))
            if (
                not grid.blocked[cy, cx]
                and _inside(area, centre)
                and all(math.dist(centre, f) >= clearance for f in fixed)
            ):
                cells.append(centre)
    cells.sort(key=lambda p: (-math.dist(p, (c.x, c.y)), p[1], p[0]))
    chosen: list[Pose] = []
    for centre in cells:
        if all(math.dist(centre, other) >= clearance for other in chosen):
            chosen.append(centre)
    return chosen


def obstacle_ids(workspace: Workspace, names: tuple[str, ...] | list[str]) -> frozenset[int]:
    wanted = set(names)
    return frozenset(o.id for o in workspace.obstacles if o.name is not None and o.name in wanted)


__all__ = ["MARGIN", "goal_spots", "obstacle_ids"]
