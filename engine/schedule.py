"""Conflict-free common plans: goal spots and safe-interval timing for every move.

:func:`engine.coalition.plan_coalition` plans each member's moves against the obstacles only: two
robots may meet in a doorway or stop on the same point of the goal area. :func:`schedule` takes such
a common plan and returns one in which no two robots' discs (the workspace's agent radius) ever
overlap, keeping every dependency of the plan.

**Goal spots.** The paper's goal area is shared, its cells are not. Every robot whose last move ends
in a circle of its goal gets a spot of its own there: free cell centres inside the circle, at least
two radii apart and away from robots that stand still elsewhere, packed from the rim inwards; the
robots take them in the order they arrive (their last move's end in the common plan), each the
free spot farthest from where its path enters the area, so that the first ones in go deepest and
do not stand in the way of the later ones. A robot alone in its area keeps the end of its path.

**Timing: prioritised planning on the shared timeline** (in the spirit of AA-SIPP, Yakovlev &
Andreychuk, ICAPS 2017; :mod:`grid.sipp`). Steps are taken in the common plan's order (a
topological order of its DAG, by start time, then the agents' rank, then step order): that order
is the priority. A step starts once its agent's previous step and everything it depends on (the
message it waits for, the destroy it needs) have ended. Skills, messages and waits keep their
durations.

A move is planned against the timed paths of the moves planned before it and the places where
every robot stands (its start until it first moves, its last pose after its last planned step).
Its geometric path is, in this order: its own path (it keeps its shape and turn limits); when the
move now starts or ends elsewhere (a goal spot, another free end), the path its own planner finds
(Theta* when that fails); a Theta* path round the robots that stand still for now; for a robot with
a turn limit, its own planner's path round them from its heading. The first that can be timed safely
is taken: the robot follows it vertex to vertex (every cell centre the path passes exactly through
is a vertex), waits at vertices as long as needed, and may step aside into a free cell next to a
vertex (a niche) to let another robot pass (:func:`grid.sipp.retime`). When none can, an any-angle
SIPP search on the grid of the obstacles standing then (:func:`grid.sipp.sipp_grid`) plans the move.
Grid paths and side steps join cell centres with line of sight. A robot with a turn limit (a
``lian`` or ``auto`` operator: the protocol's planners, with the vocabulary's default limit when the
operator gives none) drives only candidates whose every turn, the first one from the heading its
previous move left it with included, keeps the limit, and steps aside only if it can turn in place;
when no candidate keeps it, the schedule fails naming the robot in its way.

Every robot's last pose is safe forever with respect to the robots planned before it, and every
robot planned later avoids it, so the result is conflict-free by construction; the simulator
checks it independently.

Why one module of this size: the order of the steps, the choice of each move's path and ends, and
the retries with another order are one loop over one timeline; the goal spots are
:mod:`engine.goal_spots`, the timed searches :mod:`grid.sipp`.

**When a robot is in the way.** If another robot stands for good where a move must end, or a robot
cannot reach its goal spot, the move takes another free end that reaches the same place (a circle,
the surroundings of a polygon), nearest first. If
the robot in the way moves on later, the move waits until that later move has ended (unless that
move depends on this one). If it never moves again, it is ranked first (the rank is otherwise the
declaration order) and the plan is scheduled again, each order at most once. Otherwise the result
fails, naming the robot and the robot in its way (the one standing there, or the one that most
often made its search wait), within the bound of ``max_expansions`` per search.

Examples
--------
>>> import signlang
>>> from engine.coalition import plan_coalition
>>> result = schedule(world := signlang.load(["examples/relocation.sign"]), plan_coalition(world))  # doctest: +SKIP
>>> result.success, result.simulation.conflicts  # doctest: +SKIP
(True, ())
"""

from __future__ import annotations

import heapq
import math
import re
from collections.abc import Callable, Iterator, Mapping
from dataclasses import replace
from functools import cache
from typing import Any

import numpy as np

from engine.dependency_graph import DependencyGraph
from engine.goal_spots import MARGIN, goal_spots, obstacle_ids
from engine.result import CoalitionResult, PlanStep
from engine.simulate import agent_speed, ground_effects, place_reached, simulate
from engine.worldgrid import workspace_of
from grid.los import los_kernel
from grid.plan import plan_path
from grid.planners import theta_star
from grid.protocol import DETOUR_RATIO
from grid.query import GridPlanner
from grid.raster import Grid, rasterize
from grid.result import Detour, PathResult
from grid.sipp import Piece, Reservations, TimedPath, retime, sipp_grid
from grid.workspace import Workspace
from kb import World
from kb.params import parameters_of
from kb.pathvocab import PATH_PLANNERS, PLANNER_ARGUMENTS

Pose = tuple[float, float]
# a robot held to its turn limit may need many safe-interval expansions to wait its way through
# a crowd (50 robots on 256²: 5000 were too few, 50000 schedule it in about 11 s)
MAX_EXPANSIONS = 50_000


class ScheduleError(ValueError):
    """No conflict-free plan within the bounds; the message names the two robots (``taken``: the
    second stands where the first must end its move)."""

    def __init__(self, message: str, agents: tuple[str, str | None], taken: bool = False) -> None:
        super().__init__(message)
        self.agents = agents
        self.taken = taken


class _Timeline:
    """Each robot's planned pieces so far; the last one stands at its pose forever."""

    def __init__(self, world: World, clearance: float) -> None:
        self.reservations = Reservations(clearance)
        self.pieces: dict[str, list[Piece]] = {}
        self.pose: dict[str, Pose] = {}
        # where each robot faces after its last move (None: free, it has not moved or it turned in place)
        self.heading: dict[str, float | None] = {}
        self.since: dict[str, float] = {}
        for spec in world.agents:
            self.pose[spec.name] = spec.position
            self.since[spec.name] = 0.0
            self.pieces[spec.name] = []
            self._publish(spec.name)

    def _publish(self, name: str) -> None:
        pose = self.pose[name]
        self.reservations.set(name, [*self.pieces[name], (self.since[name], math.inf, pose, pose)])

    def commit(self, name: str, timed: tuple[tuple[Pose, float], ...]) -> None:
        pose, since = self.pose[name], self.since[name]
        start = timed[0][1]
        if start > since:
            self.pieces[name].append((since, start, pose, pose))
        self.pieces[name].extend((t0, t1, p0, p1) for (p0, t0), (p1, t1) in zip(timed, timed[1:]))
        self.pose[name], self.since[name] = timed[-1][0], timed[-1][1]
        sections = [(a, b) for (a, _), (b, _) in zip(timed, timed[1:]) if a != b]
        if sections:
            (x0, y0), (x1, y1) = sections[-1]
            self.heading[name] = math.degrees(math.atan2(y1 - y0, x1 - x0))
        self._publish(name)


def schedule(world: World, result: CoalitionResult, *, max_expansions: int = MAX_EXPANSIONS) -> CoalitionResult:
    """The same common plan without robot–robot conflicts (see the module documentation).

    Parameters
    ----------
    world : World
        The input world.
    result : CoalitionResult
        A common plan as :func:`engine.coalition.plan_coalition` returns it. A failed one is returned
        as it is, unless robot–robot conflicts are its only problems.
    max_expansions : int
        Bound of each safe-interval search.

    Returns
    -------
    CoalitionResult
        Moves with new paths and point times (waits in place are repeated points), every step
        re-timed, ``simulation`` the simulator's report with conflict checking. On failure
        ``success`` is False and ``reason`` names the two robots.
    """
    if world.workspace is None or not (result.success or _only_conflicts(result)):
        return result
    ranks = list(world.agent_names)
    tried: set[tuple[str, ...]] = set()
    while True:
        tried.add(tuple(ranks))
        try:
            steps = _scheduled_steps(world, result, max_expansions, {name: i for i, name in enumerate(ranks)})
            break
        except ScheduleError as error:
            # the robot in the way goes first next time, else the robot that failed: the first of
            # those orders that is new
            orders = (
                [name] + [other for other in ranks if other != name] for name in reversed(error.agents) if name in ranks
            )
            new_order = next((order for order in orders if tuple(order) not in tried), None)
            if new_order is None:
                return replace(result, success=False, reason=f"no conflict-free plan: {error}")
            ranks = new_order
    scheduled = replace(result, steps=steps, destroyed=_destroy_order(result.destroyed, steps))
    report = simulate(world, scheduled, conflicts=True)
    reason = "" if report.ok else "the simulation rejects the scheduled plan: " + "; ".join(report.problems[:5])
    return replace(scheduled, success=report.ok, reason=reason, simulation=report)


def _only_conflicts(result: CoalitionResult) -> bool:
    """Whether the plan failed only because robots collide (what scheduling resolves)."""
    report = result.simulation
    return (
        report is not None
        and bool(report.conflicts)
        and set(report.problems) == {c.describe() for c in report.conflicts}
    )


def _destroy_order(destroyed: tuple[str, ...], steps: Mapping[str, tuple[PlanStep, ...]]) -> tuple[str, ...]:
    ends: dict[str, float] = {}
    for step in (s for agent_steps in steps.values() for s in agent_steps if s.kind == "skill"):
        for _, value in step.args:
            if value in destroyed:
                ends.setdefault(value, step.end)
    return tuple(sorted(destroyed, key=lambda name: (ends.get(name, math.inf), destroyed.index(name))))


def _scheduled_steps(
    world: World, result: CoalitionResult, max_expansions: int, order: Mapping[str, int]
) -> dict[str, tuple[PlanStep, ...]]:
    workspace = workspace_of(world)
    clearance = 2.0 * workspace.agent_radius + MARGIN
    base = rasterize(workspace)
    spots = goal_spots(world, result, clearance, base)
    timeline = _Timeline(world, clearance)
    grids: dict[frozenset[int], Grid] = {frozenset(): base}
    by_id = {step.id: step for step in result.all_steps()}
    position = {step.id: (name, index) for name, steps in result.steps.items() for index, step in enumerate(steps)}
    last_move = {
        name: max((i for i, s in enumerate(steps) if s.kind == "move" and s.path), default=None)
        for name, steps in result.steps.items()
    }

    graph: DependencyGraph[str] = result.plan_graph.copy()
    for steps in result.steps.values():
        ids = [s.id for s in steps]
        for step_id in ids:
            graph.add_node(step_id)
        for before, after in zip(ids, ids[1:]):
            graph.add_edge(before, after)

    def key(node: str) -> tuple[float, float, int, int, str]:
        step = by_id.get(str(node))
        if step is None:
            before = [by_id[str(p)].start for p in graph.predecessors(node) if str(p) in by_id]
            return (max(before, default=0.0), 0.0, -1, 0, str(node))
        return (step.start, 0.0, order.get(step.agent, len(order)), position[step.id][1], step.id)

    ends: dict[str, float] = {}
    removals: list[tuple[float, int]] = []
    agent_end = {name: 0.0 for name in world.agent_names}
    new: dict[str, PlanStep] = {}
    # Kahn's algorithm by key, so that a move can be put back behind another robot's next move
    waiting = {node: graph.in_degree(node) for node in graph}
    heap = [(key(node), str(node)) for node, count in waiting.items() if count == 0]
    heapq.heapify(heap)
    while heap:
        _, node = heapq.heappop(heap)
        ready = max((ends[str(p)] for p in graph.predecessors(node)), default=0.0)
        step = by_id.get(node)
        if step is not None:
            ready = max(ready, agent_end[step.agent])
        if step is None:
            ends[node] = ready
        elif step.kind == "move" and step.path:
            removed = frozenset(i for t, i in removals if t <= ready + 1e-9)
            grid = grids.get(removed)
            if grid is None:
                grid = grids[removed] = base.without(removed)
            goal = spots.get(step.agent) if position[step.id][1] == last_move[step.agent] else None
            try:
                timed = _plan_move(world, workspace, grid, timeline, step, goal, ready, max_expansions)
            except ScheduleError as error:
                # another free spot of the same place, when the robot in the way stands on its end
                # or the robot cannot reach its own goal spot in time
                timed = None
                if error.taken or goal is not None:
                    for other in _other_ends(world, workspace, grid, timeline, step, goal):
                        try:
                            timed = _plan_move(world, workspace, grid, timeline, step, other, ready, max_expansions)
                            break
                        except ScheduleError:
                            continue
                if timed is None:
                    later = _leaving_move(result, error.agents[1], new)
                    if later is None or graph.has_path(node, later):
                        raise
                    # the robot in the way leaves later: this move waits until that move has ended
                    graph.add_edge(later, node)
                    waiting[node] = 1
                    continue
            assert timed is not None  # planned in the try, or on another end of the place
            timeline.commit(step.agent, timed)
            path = tuple(p for p, _ in timed)
            times = tuple(t for _, t in timed)
            length = sum(math.dist(a, b) for a, b in zip(path, path[1:]))
            max_turn, detour = _driven(step, path, length, workspace, grid)
            new[step.id] = replace(
                step,
                path=path,
                times=times,
                length=length,
                start=times[0],
                end=times[-1],
                max_turn_deg=max_turn,
                detour=detour,
            )
        else:
            new[step.id] = replace(step, start=ready, end=ready + (step.end - step.start))
            if step.kind in ("skill", "wait") and parameters_of(world.agent(step.agent)).turn_in_place:
                timeline.heading[step.agent] = None
            if step.kind == "skill":
                names = [value for _, value in step.args if value in result.destroyed]
                removals.extend((new[step.id].end, i) for i in obstacle_ids(workspace, names))
        if step is not None:
            ends[step.id] = new[step.id].end
            agent_end[step.agent] = new[step.id].end
        for successor in graph.successors(node):
            waiting[successor] -= 1
            if waiting[successor] == 0:
                heapq.heappush(heap, (key(successor), str(successor)))
    return {name: tuple(new[s.id] for s in steps) for name, steps in result.steps.items()}


def _other_ends(
    world: World,
    workspace: Workspace,
    grid: Grid,
    timeline: _Timeline,
    step: PlanStep,
    around: Pose | None = None,
    limit: int = 6,
) -> list[Pose]:
    """Other free cell centres that reach the move's target place as its end does (in a circle,
    next to a polygon; a point has none), nearest to ``around`` (the move's end when None) first,
    where nobody stands for good."""
    pre, add = ground_effects(world, step)
    places = sorted(
        name
        for fact in add - pre
        if step.agent in fact
        for name in fact
        if name != step.agent and world.by_name.get(name) is not None and world.by_name[name].geometry() is not None
    )
    if not places:
        return []
    end = around if around is not None else step.path[-1]
    cx, cy = workspace.cell_of(*end)
    span = 4
    found = []
    for y in range(max(0, cy - span), min(workspace.height, cy + span + 1)):
        for x in range(max(0, cx - span), min(workspace.width, cx + span + 1)):
            centre = workspace.center_of((x, y))
            if (x, y) == (cx, cy) or grid.blocked[y, x] or timeline.reservations.standing(centre, step.agent):
                continue
            if all(place_reached(world, workspace, place, centre) for place in places):
                found.append((math.dist(centre, end), centre[1], centre[0], centre))
    return [entry[3] for entry in sorted(found)[:limit]]


def _leaving_move(result: CoalitionResult, agent: str | None, done: Mapping[str, PlanStep]) -> str | None:
    """The id of ``agent``'s next move not planned yet (the one that takes it away), or None."""
    if agent is None:
        return None
    return next((s.id for s in result.steps.get(agent, ()) if s.id not in done and s.kind == "move" and s.path), None)


def _plan_move(
    world: World,
    workspace: Workspace,
    grid: Grid,
    timeline: _Timeline,
    step: PlanStep,
    goal: Pose | None,
    ready: float,
    max_expansions: int,
) -> tuple[tuple[Pose, float], ...]:
    """Timed points of the move: the first geometric path that can be timed safely (its own path,
    or with a goal spot its own planner's path to it, then a Theta* path around the robots that
    stand still), possibly bettered by a nearby grid path that waits less; else an any-angle SIPP
    path on the grid."""
    speed = agent_speed(world, step.agent)
    reservations = timeline.reservations
    # an earlier move of the robot may have ended elsewhere than planned (another free end)
    here = workspace.cell_of(*timeline.pose[step.agent])
    start = step.path[0] if here == workspace.cell_of(*step.path[0]) else workspace.center_of(here)
    target = goal if goal is not None else step.path[-1]
    depart = _first_safe(reservations, step.agent, start, ready)
    if depart is None:
        raise ScheduleError(
            f"{step.agent} ({step.id}) can never leave ({start[0]:.2f}, {start[1]:.2f}) after {ready:.3f} s",
            (step.agent, _nearest(world, timeline, step.agent, start)),
        )
    taken = reservations.standing(target, step.agent)
    if taken:
        raise ScheduleError(
            f"{step.agent} ({step.id}) cannot end its move at ({target[0]:.2f}, {target[1]:.2f}): "
            f"{taken[0]} stands there",
            (step.agent, str(taken[0])),
            taken=True,
        )
    tried: list[TimedPath] = []
    limit = _turn_limit(step)
    heading = timeline.heading.get(step.agent)
    sides = limit is None or _turns_in_place(world, step)

    def timed(path: tuple[Pose, ...]) -> tuple[tuple[Pose, float], ...] | None:
        """The path's timed points, stepping aside when that waits less; None if it cannot be timed."""
        nodes = _through_centres(workspace, path)
        plain = retime(reservations, step.agent, nodes, depart, speed, max_expansions)
        alone = sum(math.dist(a, b) for a, b in zip(nodes, nodes[1:])) / speed
        if plain.found and plain.points[-1][1] <= depart + alone + 1e-6:
            return plain.points
        # it waits, or cannot go at all: stepping aside may help (searched only when it does)
        aside = retime(
            reservations,
            step.agent,
            nodes,
            depart,
            speed,
            max_expansions,
            sides=_sides(workspace, grid, nodes) if sides else None,
            bound=plain.points[-1][1] - 1e-6 if plain.found else math.inf,
        )
        if aside.found or plain.found:
            return aside.points if aside.found else plain.points
        tried.append(aside)
        return None

    # round the robots that stand still for now: made once, when a candidate first needs it
    standing = cache(lambda: _round_standing(workspace, grid, timeline, step.agent, target))
    for path in _geometric_paths(workspace, grid, timeline, step, start, target, standing):
        if limit is not None and not _keeps_turns(path, heading, limit):
            continue  # a robot with a turn limit drives only paths that keep it
        points = timed(path)
        if points is not None:
            return points
    if limit is not None:
        # the grid search below knows no turn limit: first the robot's own planner, round the
        # robots that stand still for now, from its heading
        within = _within_limit(workspace, standing(), timeline, step, start, target)
        points = timed(within) if within is not None else None
        if points is not None:
            return points
    found = sipp_grid(
        reservations,
        step.agent,
        grid.blocked,
        workspace.center_of,
        workspace.cell_of(*start),
        workspace.cell_of(*target),
        depart,
        speed,
        max_expansions,
    )
    if found.found and (limit is None or _keeps_turns(tuple(p for p, _ in found.points), heading, limit)):
        return found.points
    tried.append(found)
    reason = found.reason
    if found.found:  # but not within the turn limit
        reason = f"no path within its turn limit of {limit:g} degrees"
    blocker = next((str(t.blocker) for t in reversed(tried) if t.blocker is not None), None)
    if blocker is None:
        blocker = _nearest(world, timeline, step.agent, start)
    raise ScheduleError(
        f"{step.agent} ({step.id}) cannot move to ({target[0]:.2f}, {target[1]:.2f}) without "
        f"meeting {blocker}: {reason}",
        (step.agent, blocker),
    )


def _turns(path: tuple[Pose, ...], heading: float | None = None) -> list[float]:
    """The turns (degrees) at the vertices of ``path``, and from ``heading`` into its first
    section when given; points repeated (where the robot waits) make no vertex."""
    directions = [math.degrees(math.atan2(b[1] - a[1], b[0] - a[0])) for a, b in zip(path, path[1:]) if a != b]
    if heading is not None:
        directions.insert(0, heading)
    return [abs((after - before + 180.0) % 360.0 - 180.0) for before, after in zip(directions, directions[1:])]


def _keeps_turns(path: tuple[Pose, ...], heading: float | None, limit: float) -> bool:
    """Whether every turn of ``path`` (and its first section from ``heading``) is at most ``limit``
    degrees."""
    return all(turn <= limit + 1e-6 for turn in _turns(path, heading))


def _driven(
    step: PlanStep, path: tuple[Pose, ...], length: float, workspace: Workspace, grid: Grid
) -> tuple[float, Detour | None]:
    """The largest turn and the detour of the path a re-planned move drives: the report and the
    explanation describe that path, not the operator's (both measured as the path operators do:
    turns at its vertices, the detour against Theta* between its end cells)."""
    points = _distinct(path)
    max_turn = max(_turns(points), default=0.0)
    alpha = _turn_limit(step)
    if alpha is None:
        if step.detour is None:
            return max_turn, None  # no turn limit: no detour
        alpha = step.detour.alpha
    if length <= DETOUR_RATIO * math.dist(points[0], points[-1]):
        return max_turn, None
    any_angle = theta_star(grid.blocked, workspace.cell_of(*points[0]), workspace.cell_of(*points[-1]))
    shortest = any_angle.length * workspace.resolution
    if not any_angle.found or length <= DETOUR_RATIO * shortest:
        return max_turn, None
    return max_turn, Detour(float(alpha), length, shortest, any_angle.sections == 1)


def _turns_in_place(world: World, step: PlanStep) -> bool:
    return parameters_of(world.agent(step.agent)).turn_in_place


def _through_centres(workspace: Workspace, path: tuple[Pose, ...]) -> tuple[Pose, ...]:
    """``path`` with the cell centres its segments pass exactly through added as vertices (every cell
    of a straight or diagonal segment), so that the robot may wait there."""
    res = workspace.resolution
    out = [path[0]]
    for a, b in zip(path, path[1:]):
        dx, dy = round((b[0] - a[0]) / res), round((b[1] - a[1]) / res)
        steps = math.gcd(abs(dx), abs(dy))
        out.extend((a[0] + (b[0] - a[0]) * k / steps, a[1] + (b[1] - a[1]) * k / steps) for k in range(1, steps))
        out.append(b)
    return tuple(out)


def _sides(workspace: Workspace, grid: Grid, path: tuple[Pose, ...]) -> list[list[Pose]]:
    """For each vertex of ``path``, the free neighbouring cell centres off the path that it sees:
    where the robot may step aside."""
    on_path = {workspace.cell_of(*p) for p in path}
    blocked = np.ascontiguousarray(grid.blocked, dtype=np.bool_)
    height, width = blocked.shape
    out = []
    for point in path:
        x, y = workspace.cell_of(*point)
        here = []
        for dx, dy in ((0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (-1, 1), (1, -1), (-1, -1)):
            cx, cy = x + dx, y + dy
            if (
                0 <= cx < width
                and 0 <= cy < height
                and (cx, cy) not in on_path
                and not blocked[cy, cx]
                and (dx == 0 or dy == 0 or los_kernel(blocked, x, y, cx, cy, 0, 0.0))
            ):
                here.append(workspace.center_of((cx, cy)))
        out.append(here)
    return out


def _nearest(world: World, timeline: _Timeline, agent: str, point: Pose) -> str | None:
    return min(
        (n for n in world.agent_names if n != agent), key=lambda n: math.dist(timeline.pose[n], point), default=None
    )


def _geometric_paths(
    workspace: Workspace,
    grid: Grid,
    timeline: _Timeline,
    step: PlanStep,
    start: Pose,
    target: Pose,
    standing: Callable[[], np.ndarray],
) -> Iterator[tuple[Pose, ...]]:
    """Candidate paths of the move from ``start`` to ``target``, best first, each computed only
    when the previous ones could not be timed safely; the last one by Theta* on ``standing()``
    (:func:`_round_standing`)."""
    if math.dist(start, step.path[0]) < 1e-9 and math.dist(target, step.path[-1]) < 1e-9:
        yield _distinct(step.path)
    else:
        # from where it is to where it goes with the step's own planner (its turn limit, from the
        # heading its previous move left it with), else Theta*
        own = _planner_options(step.operator)
        heading = timeline.heading.get(step.agent)
        if heading is not None and own.get("algorithm") in ("lian", "auto"):
            own["start_heading"] = heading
        for options in (own, {"algorithm": "theta"}):
            static = plan_path(grid, start, target, **options)
            if static.found and static.points and math.dist(static.points[-1], target) < 1e-6:
                yield _distinct((start, *static.points[1:]))
                break
    around = _path_on(workspace, standing(), start, target, theta_star)
    if around is not None:
        yield around


def _within_limit(
    workspace: Workspace, standing: np.ndarray, timeline: _Timeline, step: PlanStep, start: Pose, target: Pose
) -> tuple[Pose, ...] | None:
    """The move's path by its own planner on ``standing`` (round the robots that stand still for
    now), from the heading its previous move left it with (None when there is none)."""
    options = {**_planner_options(step.operator), "start_heading": timeline.heading.get(step.agent)}
    return _path_on(
        workspace, standing, start, target, lambda blocked, a, b: GridPlanner(blocked, copy=False).plan(a, b, **options)
    )


def _path_on(
    workspace: Workspace,
    blocked: np.ndarray,
    start: Pose,
    target: Pose,
    planner: Callable[[np.ndarray, tuple[int, int], tuple[int, int]], PathResult],
) -> tuple[Pose, ...] | None:
    """The planner's path on ``blocked`` from the pose ``start`` through cell centres to
    ``target``'s cell; None when the start's cell is blocked or there is no path."""
    start_cell = workspace.cell_of(*start)
    if blocked[start_cell[1], start_cell[0]]:
        return None
    found = planner(blocked, start_cell, workspace.cell_of(*target))
    if not found.found:
        return None
    return _distinct((start, *(workspace.center_of(c) for c in found.path[1:])))


def _round_standing(workspace: Workspace, grid: Grid, timeline: _Timeline, agent: str, target: Pose) -> np.ndarray:
    """``grid.blocked`` with the cells whose square comes too close to a robot that stands still
    for now, except next to the target (a goal spot may be next to another robot's)."""
    blocked = np.array(grid.blocked)
    goal_cell = workspace.cell_of(*target)
    res = workspace.resolution
    reach = timeline.reservations.clearance / res
    span = math.ceil(reach) + 1
    for name, pose in timeline.pose.items():
        if name == agent:
            continue
        cx, cy = workspace.cell_of(*pose)
        for y in range(max(0, cy - span), min(blocked.shape[0], cy + span + 1)):
            for x in range(max(0, cx - span), min(blocked.shape[1], cx + span + 1)):
                if max(abs(x - goal_cell[0]), abs(y - goal_cell[1])) <= 1:
                    continue
                centre = workspace.center_of((x, y))
                dx = max(abs(pose[0] - centre[0]) / res - 0.5, 0.0)
                dy = max(abs(pose[1] - centre[1]) / res - 0.5, 0.0)
                if math.hypot(dx, dy) < reach:
                    blocked[y, x] = True
    return blocked


_OPERATOR = re.compile(r"path (\w+)(?:\((.*)\))?$")


def _planner_options(operator: str) -> dict[str, Any]:
    """``plan_path`` options of a step's operator label (``path lian(alpha=30, delta=4)``); a
    planner that runs the paper's protocol always gets its turn limit, the vocabulary's default
    when the label leaves it out (:mod:`kb.pathvocab`).

    Examples
    --------
    >>> _planner_options("path lian(alpha=30, delta=4)")
    {'algorithm': 'lian', 'alpha': 30.0, 'delta': 4}
    >>> _planner_options("path auto")
    {'algorithm': 'auto', 'alpha': 30.0}
    >>> _planner_options("path theta")
    {'algorithm': 'theta'}
    """
    match = _OPERATOR.match(operator)
    if match is None:
        return {"algorithm": "theta"}
    options: dict[str, Any] = {"algorithm": match.group(1)}
    for item in filter(None, (part.strip() for part in (match.group(2) or "").split(","))):
        name, _, value = item.partition("=")
        if name.strip() in ("alpha", "hweight"):
            options[name.strip()] = float(value)
        elif name.strip() == "delta":
            options["delta"] = int(float(value))
    planner = PATH_PLANNERS.get(options["algorithm"])
    if planner is not None and planner.runs_protocol:
        options.setdefault("alpha", float(PLANNER_ARGUMENTS["alpha"].default))
    return options


def _turn_limit(step: PlanStep) -> float | None:
    """The largest turn (degrees) the step's robot may make, None when its planner has none."""
    alpha = _planner_options(step.operator).get("alpha")
    return None if alpha is None else float(alpha)


def _distinct(path: tuple[Pose, ...]) -> tuple[Pose, ...]:
    return tuple(p for i, p in enumerate(path) if i == 0 or p != path[i - 1])


def _first_safe(reservations: Reservations, agent: str, point: Pose, ready: float) -> float | None:
    """The first time from ``ready`` at which the robot may be at ``point`` (it waits where it is
    until then: the place it stands is kept free for it)."""
    for lo, hi in reservations.safe(point, agent):
        if hi > ready:
            return max(lo, ready)
    return None


__all__ = ["MAX_EXPANSIONS", "ScheduleError", "schedule"]
