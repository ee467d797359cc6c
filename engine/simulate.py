"""The simulator: executes a common plan on its timeline in the workspace and checks it.

It is an independent check of what the coalition planned: it rebuilds the grid from the world,
and trusts neither the planner's flags nor its effects. What it checks, in time order:

* every move starts where its agent is, takes ``length / speed`` seconds, and every segment of its
  path is free at the time the agent starts traversing it (:func:`grid.validate.validate_path`
  against the grid *and* the true polygons of the obstacles still present at that time);
* a skill that removes an obstacle (``destroy``) is performed by an agent capable of it (a
  capability for that action whose ``where`` constraints hold for the bound signs), next to the
  obstacle, on an obstacle that exists (a typed obstacle, not yet removed); from its end the
  obstacle's cells are free for every agent;
* a wait ends no earlier than the awaited event happens, and that event does happen;
* an agent's steps do not overlap in time;
* every agent ends inside its goal area, and every other goal event holds at the end.

Events that are not geometric (a request such as "A2 is at X6") are tracked symbolically from the
significances of the executed actions, with the step's bindings substituted.

Examples
--------
>>> from engine.result import CoalitionResult
>>> simulate.__name__
'simulate'
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import shapely

from engine.params import parameters_of
from engine.result import CoalitionResult, PlanStep, SimulationReport
from engine.worldgrid import workspace_of
from grid.raster import Grid, rasterize
from grid.validate import validate_path
from grid.workspace import Workspace
from kb import Circle, Point, Polygon, SignLink, Variable, World
from kb.graph import SignGraph
from kb.situations import Event, format_event, quote_name

_EPS = 1e-6
SKILL_SECONDS = 1.0
# how close (in cells, beyond the agent radius) an agent must be to act on or reach a polygon
NEXT_TO = 2.0 * math.sqrt(2.0)


def agent_speed(world: World, agent: str) -> float:
    """The agent's ``speed`` parameter in world units per second (default 1).

    Examples
    --------
    >>> from kb import AgentSpec
    >>> agent_speed(World((), agents=(AgentSpec("A1", "X", (0.0, 0.0), parameters=(("speed", 2),)),)), "A1")
    2.0
    """
    return float(parameters_of(world.agent(agent)).speed)


def ground_effects(world: World, step: PlanStep) -> tuple[frozenset[Event], frozenset[Event]]:
    """``(conditions, effects)`` of the step's action with its bindings substituted.

    From the significance of the action (the one whose parameters are the step's variables);
    empty for waits, messages and unknown actions.
    """
    if step.kind in ("wait", "message"):
        return frozenset(), frozenset()
    kb = world.knowledge_base(step.agent)
    if step.action not in kb:
        return frozenset(), frozenset()
    bindings = dict(step.args)
    for significance in kb.sign(step.action).significance:
        if {p.name for p in significance.parameters} != set(bindings):
            continue

        def ground(column: tuple[Any, ...]) -> Event:
            names = [bindings[f.name] if isinstance(f, Variable) else f.name
                     for f in column if isinstance(f, (Variable, SignLink))]
            return frozenset(names)

        conditions = frozenset(ground(c) for c in significance.matrix.conditions)
        effects = frozenset(ground(c) for c in significance.matrix.effects)
        return conditions, effects
    return frozenset(), frozenset()


def _place_reached(world: World, workspace: Workspace, place: str, xy: tuple[float, float]) -> bool:
    sign = world.by_name.get(place)
    geometry = sign.geometry() if sign is not None else None
    res = workspace.resolution
    if isinstance(geometry, Circle):
        return math.dist(xy, (geometry.x, geometry.y)) <= geometry.radius + _EPS
    if isinstance(geometry, Point):
        # a point place is its cell: the path ends at that cell's centre
        return math.dist(xy, (geometry.x, geometry.y)) <= res * math.sqrt(0.5) + _EPS
    if isinstance(geometry, Polygon):
        reach = workspace.agent_radius + NEXT_TO * res
        return shapely.Polygon(geometry.vertices).distance(shapely.Point(xy)) <= reach + _EPS
    return False


class _Grids:
    """The grid of every obstacle state the simulation meets, built incrementally."""

    def __init__(self, workspace: Workspace) -> None:
        self.base = rasterize(workspace)
        self._cache: dict[frozenset[int], Grid] = {frozenset(): self.base}

    def at(self, removed: frozenset[int]) -> Grid:
        grid = self._cache.get(removed)
        if grid is None:
            grid = self.base.without(removed)
            self._cache[removed] = grid
        return grid


def simulate(world: World, result: CoalitionResult) -> SimulationReport:
    """Execute ``result``'s common plan on its timeline in ``world``'s workspace and check it.

    Parameters
    ----------
    world : World
        The input world (the truth: workspace, agents, capabilities, goal).
    result : CoalitionResult
        The steps with their start and end times, the messages.

    Returns
    -------
    SimulationReport
        ``ok`` when no check failed; ``problems`` says what failed, one sentence each.

    Examples
    --------
    >>> import networkx as nx
    >>> from engine.trace import Trace
    >>> from kb import AgentSpec, WorkspaceSpec
    >>> world = World((), agents=(AgentSpec("A1", "X", (1.5, 1.5)),), workspace=WorkspaceSpec((0, 0, 4, 4)))
    >>> empty = CoalitionResult(True, "", {"A1": ()}, (), (), nx.DiGraph(), Trace(), None, world)
    >>> report = simulate(world, empty)
    >>> report.ok, report.final_positions["A1"]
    (True, (1.5, 1.5))
    """
    workspace = workspace_of(world)
    grids = _Grids(workspace)
    graph = SignGraph.of_world(world)
    problems: list[str] = []
    by_name = {o.name: o for o in workspace.obstacles if o.name is not None}
    order = {name: index for index, name in enumerate(world.agent_names)}

    steps = [step for name in world.agent_names for step in result.steps.get(name, ())]
    unknown = sorted(set(result.steps) - set(order))
    problems.extend(f"the plan has steps for {a}, who is not a member of the coalition" for a in unknown)

    # 1. what happens when: obstacle removals (skills) and symbolic effects, each at a step's end
    removed_at: dict[int, float] = {}
    happened: dict[Event, float] = {}
    poses: dict[str, tuple[float, float]] = {}
    timeline: list[dict[str, Any]] = []
    # steps are processed in time order so that a skill sees where its agent is at that time
    sequence = sorted(steps, key=lambda s: (s.start, s.end, order[s.agent], s.id))
    per_agent_end: dict[str, float] = {}
    position: dict[str, tuple[float, float]] = {spec.name: spec.position for spec in world.agents}

    def present_at(t: float) -> frozenset[int]:
        return frozenset(i for i, when in removed_at.items() if when <= t + _EPS)

    for step in sequence:
        previous_end = per_agent_end.get(step.agent, 0.0)
        if step.start < previous_end - _EPS:
            problems.append(f"{step.id} starts at {step.start:.3f} s, before {step.agent}'s previous step ends "
                            f"({previous_end:.3f} s)")
        if step.end < step.start - _EPS:
            problems.append(f"{step.id} ends before it starts")
        per_agent_end[step.agent] = max(previous_end, step.end)
        timeline.append({"t0": round(step.start, 6), "t1": round(step.end, 6), "agent": step.agent,
                         "step": step.id, "what": f"{step.kind} {step.label()}"})
        if step.kind == "move":
            _check_move(world, workspace, grids, step, position, removed_at, problems)
        elif step.kind == "skill":
            _check_skill(world, workspace, graph, by_name, step, position, removed_at, problems)
        _, effects = ground_effects(world, step)
        for fact in effects:
            happened.setdefault(fact, step.end)
    poses.update(position)

    def when_happens(fact: Event) -> float | None:
        return happened.get(fact)

    # 2. waits end after the awaited event happens
    messages = {m.id: m for m in result.messages}
    for step in steps:
        if step.kind != "wait":
            continue
        message = messages.get(step.message_id) if step.message_id is not None else None
        awaited = step.effects or (message.effect if message is not None else ())
        if not awaited:
            problems.append(f"{step.id} waits for nothing (no message, no event)")
        for fact in awaited:
            when = when_happens(fact)
            if when is None:
                problems.append(f"{step.id} waits for {format_event(fact)}, which never happens")
            elif when > step.end + _EPS:
                problems.append(f"{step.id} ends at {step.end:.3f} s but {format_event(fact)} only happens at "
                                f"{when:.3f} s")

    # 3. the goal holds at the end
    in_goal = {name: True for name in world.agent_names}
    for fact in world.goal:
        agents = [n for n in fact if n in order]
        places = [n for n in fact if n not in order]
        if agents and places:
            for agent in agents:
                for place in places:
                    if not _place_reached(world, workspace, place, poses[agent]):
                        in_goal[agent] = False
                        x, y = poses[agent]
                        problems.append(f"{agent} ends at ({x:.2f}, {y:.2f}), outside its goal area "
                                        f"{quote_name(place)}")
        elif when_happens(fact) is None:
            problems.append(f"the goal event {format_event(fact)} does not hold at the end")

    makespan = max((s.end for s in steps), default=0.0)
    return SimulationReport(
        ok=not problems,
        problems=tuple(problems),
        makespan=makespan,
        timeline=tuple(timeline),
        final_positions={name: poses[name] for name in world.agent_names},
        in_goal=in_goal,
    )


def _check_move(world: World, workspace: Workspace, grids: _Grids, step: PlanStep,
                position: dict[str, tuple[float, float]], removed_at: Mapping[int, float],
                problems: list[str]) -> None:
    if len(step.path) < 1:
        problems.append(f"{step.id} is a move without a path")
        return
    here = position[step.agent]
    # the agent stands in a cell; a path starts at that cell's centre
    if math.dist(here, step.path[0]) > workspace.resolution * math.sqrt(0.5) + _EPS:
        problems.append(f"{step.id} starts at ({step.path[0][0]:.2f}, {step.path[0][1]:.2f}) but "
                        f"{step.agent} is at ({here[0]:.2f}, {here[1]:.2f})")
    speed = agent_speed(world, step.agent)
    length = sum(math.dist(a, b) for a, b in zip(step.path, step.path[1:]))
    if abs(length - step.length) > 1e-3:
        problems.append(f"{step.id} claims length {step.length:.3f} but its path is {length:.3f} long")
    if abs(step.start + length / speed - step.end) > 1e-3:
        problems.append(f"{step.id} takes {step.end - step.start:.3f} s; at speed {speed:g} its path takes "
                        f"{length / speed:.3f} s")
    t = step.start
    for index, (a, b) in enumerate(zip(step.path, step.path[1:])):
        removed = frozenset(i for i, when in removed_at.items() if when <= t + _EPS)
        try:
            cells = [workspace.cell_of(*a), workspace.cell_of(*b)]
        except ValueError as error:
            problems.append(f"{step.id} segment {index}: {error}")
            return
        for problem in validate_path(grids.at(removed), cells):
            problems.append(f"{step.id} at {t:.3f} s, segment {index} ({a[0]:.2f}, {a[1]:.2f}) -> "
                            f"({b[0]:.2f}, {b[1]:.2f}): {problem}")
        t += math.dist(a, b) / speed
    position[step.agent] = step.path[-1]


def _check_skill(world: World, workspace: Workspace, graph: SignGraph, by_name: Mapping[str, Any],
                 step: PlanStep, position: Mapping[str, tuple[float, float]],
                 removed_at: dict[int, float], problems: list[str]) -> None:
    spec = world.agent(step.agent)
    capabilities = [c for c in spec.capabilities if c.action == step.action]
    bindings = dict(step.args)
    if not capabilities:
        problems.append(f"{step.id}: {step.agent} cannot {step.action} at all")
    elif not any(all(c.variable in bindings and graph.has_type(bindings[c.variable], c.type)
                     for c in capability.constraints) for capability in capabilities):
        problems.append(f"{step.id}: {step.agent} may not {step.label()} (its where constraints do not hold)")
    conditions, effects = ground_effects(world, step)
    for name in dict.fromkeys(bindings.values()):
        obstacle = by_name.get(name)
        # the skill removes an obstacle when a fact about it is consumed and a new one produced
        consumed = any(name in fact for fact in conditions - effects)
        produced = any(name in fact for fact in effects - conditions)
        if obstacle is None or not (consumed and produced):
            continue
        if obstacle.type is None:
            problems.append(f"{step.id}: {quote_name(name)} is a wall, it cannot be removed")
            continue
        if obstacle.id in removed_at:
            problems.append(f"{step.id}: {quote_name(name)} was already removed at {removed_at[obstacle.id]:.3f} s")
            continue
        here = position[step.agent]
        reach = NEXT_TO * workspace.resolution + workspace.agent_radius
        distance = obstacle.polygon.distance(shapely.Point(here))
        if distance > reach + _EPS:
            problems.append(f"{step.id}: {step.agent} is {distance:.2f} away from {quote_name(name)}, too far to "
                            f"{step.action} it")
        removed_at[obstacle.id] = step.end


__all__ = ["SKILL_SECONDS", "agent_speed", "ground_effects", "simulate"]
