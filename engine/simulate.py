"""The simulator: executes a common plan on its timeline, as a state machine, and checks it.

It is an independent check of what the coalition planned: it rebuilds the grid and the ground
actions from the world and trusts neither the planner's flags nor its recorded effects.

**State.** The symbolic situation starts as the world's initial situation: ``{agent, start place}``
for every member, every ``fact``, and where each named obstacle of the workspace stands (its sign
with every image link that is a place: ``"obstacle 1", "place X6"``). Each agent has a pose (its
start point), and the set of removed obstacles is empty.

**Steps** run in timeline order. A move or skill is grounded from the performer's own knowledge
base exactly as :mod:`engine.ground` does (the significance, or the performer's own meaning with
its own matrix, whose ``where`` clauses hold for the step's bindings, with the performer as actor):
its conditions ``pre`` must hold when it starts, and when it ends ``del = pre - add`` is removed
from the situation and ``add`` added. Besides:

* a move starts where its agent is; every point of its path is reached at its time (constant
  ``speed`` along each segment, a repeated point is a wait in place); every segment is free against
  the grid *and* the true polygons of the obstacles still standing when the move starts
  (:func:`grid.validate.validate_path`);
* a skill that removes an obstacle (a fact about it consumed, another produced) is performed by an
  agent capable of it (a personal meaning of its own whose ``where`` constraints hold: ``can``
  lines say only what the others know of it), next to an obstacle that
  still stands; from its end the obstacle's cells are free for everyone;
* a wait ends only once every awaited event holds; a message takes no time;
* an agent's steps do not overlap in time.

A step whose check fails is **not executed**: it has no effect, its agent stays where it is, and the
agent's later steps are never executable either (:attr:`SimulationReport.not_executed`). Steps
starting at the same instant are tried until none more can start, so the order of simultaneous
steps does not matter.

**The goal** is checked at the end: an event of a member and a place with a geometry holds when the
member's final pose is in the place (inside a circle, on a point's cell, next to a polygon); every
other event holds when it is in the final situation (true from the start and never deleted, or
produced and not deleted since).

**Robot–robot conflicts** (``conflicts=True``, the default; :func:`engine.coalition.plan_coalition`
checks the members' own plan without them, then the conflict-free schedule of
:func:`engine.schedule.schedule` with them, and that report is the one its result carries): every robot is a disc of the
workspace's agent radius that stands at its start until its first move, moves along its paths at
the times of their points, stands during waits and skills, and stands at its final pose after its
last step. Two discs overlapping at some time is a conflict; it is found exactly, per pair of
concurrent straight pieces, by minimising the squared distance (a quadratic in time), not by
sampling (:mod:`engine.conflicts`).

Examples
--------
>>> from engine.result import CoalitionResult
>>> simulate.__name__
'simulate'
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import shapely

from engine.conflicts import find_conflicts
from engine.ground import Grounder, Template
from engine.result import CoalitionResult, Conflict, Message, PlanStep, SimulationReport, json_number
from engine.worldgrid import workspace_of
from grid.raster import Grid, rasterize
from grid.validate import validate_path
from grid.workspace import Workspace
from kb import Circle, Meaning, Point, Polygon, World
from kb.graph import SignGraph
from kb.params import parameters_of
from kb.situations import Event, format_event, quote_name

_EPS = 1e-6
# the tolerance of a step's claimed times against its path length and the agent's speed
_TIME_TOLERANCE = 1e-3
SKILL_SECONDS = 1.0
# how close (in cells, beyond the agent radius) an agent must be to act on or reach a polygon
NEXT_TO = 2.0 * math.sqrt(2.0)

Pose = tuple[float, float]


def agent_speed(world: World, agent: str) -> float:
    """The agent's ``speed`` parameter in world units per second (default 1).

    Examples
    --------
    >>> from kb import AgentSpec
    >>> agent_speed(World((), agents=(AgentSpec("A1", "X", (0.0, 0.0), parameters=(("speed", 2),)),)), "A1")
    2.0
    """
    return float(parameters_of(world.agent(agent)).speed)


def initial_situation(world: World) -> frozenset[Event]:
    """The situation the world starts in: members at their start places, the ``fact`` events, and
    each named workspace obstacle at the places of its image.

    Examples
    --------
    >>> from kb import AgentSpec
    >>> sorted(sorted(e) for e in initial_situation(World((), agents=(AgentSpec("A1", "X", (0.0, 0.0)),))))
    [['A1', 'X']]
    """
    events: set[Event] = set(world.start_situation())
    if world.workspace is not None:
        for obstacle in world.workspace.obstacles:
            sign = world.by_name.get(obstacle.name) if obstacle.name is not None else None
            if sign is None:
                continue
            for link in sign.image_links():
                place = world.by_name.get(link)
                if place is not None and place.geometry() is not None:
                    events.add(frozenset((sign.name, link)))
    return frozenset(events)


@dataclass(frozen=True)
class GroundStep:
    """A step's action as the world's signs ground it: conditions, effects and consumed events."""

    pre: frozenset[Event]
    add: frozenset[Event]

    @property
    def delete(self) -> frozenset[Event]:
        return self.pre - self.add


class _Actions:
    """Grounds steps with the performer's templates (one :class:`engine.ground.Grounder` each)."""

    def __init__(self, world: World) -> None:
        self.world = world
        self._grounders: dict[str, Grounder] = {}

    def _grounder(self, agent: str) -> Grounder:
        grounder = self._grounders.get(agent)
        if grounder is None:
            kb = self.world.knowledge_base(agent)
            grounder = Grounder(kb, self.world.agent_names, types=SignGraph.of_kb(kb))
            self._grounders[agent] = grounder
        return grounder

    def meanings(self, agent: str, action: str) -> tuple[Meaning, ...]:
        """The performer's own meanings of ``action``: what it can really do (its ``can`` lines
        are only what the others know of it)."""
        return self._grounder(agent).kb.own_meanings(action)

    def options(self, step: PlanStep) -> list[GroundStep]:
        """Every way the performer can do the step's action with its bindings (own meanings with
        their own matrix first, as grounded), deduplicated; empty when it has none."""
        if step.agent not in self.world.agent_names:
            return []
        grounder = self._grounder(step.agent)
        binding = dict(step.args)
        found: dict[GroundStep, int] = {}
        for template in grounder.templates:
            if template.action != step.action or not _binds(template, binding):
                continue
            if grounder.actor_of(template, binding) != step.agent:
                continue
            if grounder.own_meaning(template, binding) is None:
                continue
            ground = GroundStep(
                frozenset(c.ground(binding) for c in template.conditions),
                frozenset(c.ground(binding) for c in template.effects),
            )
            # the performer acts by its own matrix when it has one, else by the common significance
            found.setdefault(ground, 0 if template.meaning is not None else 1)
        return sorted(found, key=found.__getitem__)


def _binds(template: Template, binding: Mapping[str, str]) -> bool:
    names = {p.name for p in template.parameters} | set(template.variables)
    return set(binding) <= names and all(c.bound_in(binding) for c in template.conditions + template.effects)


def ground_effects(world: World, step: PlanStep) -> tuple[frozenset[Event], frozenset[Event]]:
    """``(conditions, effects)`` of the step's action as its performer would ground it.

    The first applicable meaning (see :func:`simulate`); empty for waits, messages and actions the
    performer has no applicable meaning of.
    """
    if step.kind in ("wait", "message"):
        return frozenset(), frozenset()
    options = _Actions(world).options(step)
    if not options:
        return frozenset(), frozenset()
    return options[0].pre, options[0].add


def place_reached(world: World, workspace: Workspace, place: str, xy: Pose) -> bool:
    """Whether a robot at ``xy`` is in (a circle, a point's cell) or next to (a polygon) ``place``."""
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


def _has_geometry(world: World, name: str) -> bool:
    sign = world.by_name.get(name)
    return sign is not None and sign.geometry() is not None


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


@dataclass
class _Agent:
    name: str
    steps: tuple[PlanStep, ...]
    pose: Pose
    speed: float
    index: int = 0  # the next step to start
    running: PlanStep | None = None
    running_effects: GroundStep | None = None
    last_end: float = 0.0
    failed: str | None = None  # the id of the step that failed
    # (t0, t1, p0, p1) pieces of the executed trajectory, in time order
    pieces: list[tuple[float, float, Pose, Pose]] = field(default_factory=list)

    def next_step(self) -> PlanStep | None:
        if self.running is not None or self.failed is not None or self.index >= len(self.steps):
            return None
        return self.steps[self.index]


class _Machine:
    """The state of one simulation: situation, poses, removed obstacles, what ran and what failed."""

    def __init__(self, world: World, result: CoalitionResult) -> None:
        self.world = world
        self.workspace = workspace_of(world)
        self.grids = _Grids(self.workspace)
        self.graph = SignGraph.of_world(world)
        self.actions = _Actions(world)
        self.messages: dict[int, Message] = {m.id: m for m in result.messages}
        self.by_name = {o.name: o for o in self.workspace.obstacles if o.name is not None}
        self.state: set[Event] = set(initial_situation(world))
        self.removed: dict[int, float] = {}
        self.problems: list[str] = []
        self.timeline: list[dict[str, Any]] = []
        self.not_executed: dict[str, str] = {}
        self.agents = [
            _Agent(spec.name, tuple(result.steps.get(spec.name, ())), spec.position, agent_speed(world, spec.name))
            for spec in world.agents
        ]

    # -- the loop ---------------------------------------------------------------------------

    def run(self) -> None:
        while True:
            upcoming = [
                a.running.end if a.running is not None else a.steps[a.index].start
                for a in self.agents
                if a.running is not None or a.next_step() is not None
            ]
            if not upcoming:
                break
            now = min(upcoming)
            # steps that end now take effect first (waits only once their events hold, below)
            for agent in self.agents:
                if agent.running is not None and agent.running.kind != "wait" and agent.running.end <= now + _EPS:
                    self._finish(agent)
            # then whatever can start or end now, until nothing more can: simultaneous steps in any order
            reasons: dict[str, str] = {}
            progress = True
            while progress:
                progress = False
                for agent in self.agents:
                    if agent.running is not None and agent.running.end <= now + _EPS:
                        why = self._unmet_wait(agent.running)
                        if why is None:
                            self._finish(agent)
                            progress = True
                        else:
                            reasons[agent.name] = why
                        continue
                    step = agent.next_step()
                    if step is None or step.start > now + _EPS:
                        continue
                    why = self._start(agent, step)
                    if why is None:
                        reasons.pop(agent.name, None)
                        progress = True
                    else:
                        reasons[agent.name] = why
            for agent in self.agents:
                why = reasons.get(agent.name)
                if why is None:
                    continue
                step = agent.running if agent.running is not None else agent.next_step()
                assert step is not None
                self._fail(agent, step, why)

    def _start(self, agent: _Agent, step: PlanStep) -> str | None:
        """Start ``step`` now; None when it started, else why it cannot (yet)."""
        if step.agent != agent.name:
            return f"{step.id} is in {agent.name}'s plan but names {step.agent} as its performer"
        if step.start < agent.last_end - _EPS:
            return (
                f"{step.id} starts at {step.start:.3f} s, before {agent.name}'s previous step ends "
                f"({agent.last_end:.3f} s)"
            )
        if step.end < step.start - _EPS:
            return f"{step.id} ends before it starts"
        effects: GroundStep | None = None
        if step.kind in ("move", "skill"):
            options = self.actions.options(step)
            if not options:
                return f"{step.id}: {agent.name} has no meaning of {step.action} that applies to {step.label()}"
            holding = [g for g in options if g.pre <= self.state]
            if not holding:
                missing = sorted(format_event(e) for e in options[0].pre - self.state)
                return f"{step.id} cannot start at {step.start:.3f} s: {', '.join(missing)} does not hold"
            effects = holding[0]
            why = self._check_move(agent, step) if step.kind == "move" else self._check_skill(agent, step, effects)
            if why is not None:
                return why
        elif step.kind == "wait" and not self._awaited(step):
            return f"{step.id} waits for nothing (no message, no event)"
        agent.running, agent.running_effects = step, effects
        agent.index += 1
        if step.kind == "move":
            times = step.point_times()
            agent.pieces.extend((t0, t1, p0, p1) for t0, t1, p0, p1 in zip(times, times[1:], step.path, step.path[1:]))
        if step.kind != "wait" and step.end <= step.start + _EPS:
            self._finish(agent)
        return None

    def _finish(self, agent: _Agent) -> None:
        step, effects = agent.running, agent.running_effects
        assert step is not None
        if effects is not None:
            self.state.difference_update(effects.delete)
            self.state.update(effects.add)
        if step.kind == "skill" and effects is not None:
            for obstacle_id in self._removes(step, effects):
                self.removed[obstacle_id] = step.end
        if step.kind == "move" and step.path:
            agent.pose = step.path[-1]
        agent.running, agent.running_effects = None, None
        agent.last_end = max(agent.last_end, step.end)
        self.timeline.append(
            {
                "t0": json_number(step.start),
                "t1": json_number(step.end),
                "agent": agent.name,
                "step": step.id,
                "what": f"{step.kind} {step.label()}",
            }
        )

    def _fail(self, agent: _Agent, step: PlanStep, why: str) -> None:
        self.problems.append(why)
        agent.failed = step.id
        agent.running, agent.running_effects = None, None
        self.not_executed[step.id] = why
        position = next(i for i, s in enumerate(agent.steps) if s.id == step.id)
        later = agent.steps[position + 1 :]
        for other in later:
            self.not_executed[other.id] = f"after {step.id}, which could not be executed"
        if later:
            self.problems.append(
                f"{', '.join(s.id for s in later)} never executed: {agent.name} is stuck after {step.id}"
            )

    # -- waits ------------------------------------------------------------------------------

    def _awaited(self, step: PlanStep) -> tuple[Event, ...]:
        message = self.messages.get(step.message_id) if step.message_id is not None else None
        return message.effect if message is not None else step.effects

    def _unmet_wait(self, step: PlanStep) -> str | None:
        missing = [fact for fact in self._awaited(step) if fact not in self.state]
        if not missing:
            return None
        return (
            f"{step.id} ends at {step.end:.3f} s but {', '.join(format_event(f) for f in missing)} does not hold then"
        )

    # -- moves and skills -------------------------------------------------------------------

    def _check_move(self, agent: _Agent, step: PlanStep) -> str | None:
        workspace = self.workspace
        if not step.path:
            return f"{step.id} is a move without a path"
        here = agent.pose
        # the agent stands in a cell; a path starts at that cell's centre
        if math.dist(here, step.path[0]) > workspace.resolution * math.sqrt(0.5) + _EPS:
            return (
                f"{step.id} starts at ({step.path[0][0]:.2f}, {step.path[0][1]:.2f}) but {agent.name} is at "
                f"({here[0]:.2f}, {here[1]:.2f})"
            )
        length = sum(math.dist(a, b) for a, b in zip(step.path, step.path[1:]))
        if abs(length - step.length) > _TIME_TOLERANCE:
            return f"{step.id} claims length {step.length:.3f} but its path is {length:.3f} long"
        times = step.point_times()
        if abs(times[0] - step.start) > _TIME_TOLERANCE or abs(times[-1] - step.end) > _TIME_TOLERANCE:
            return f"{step.id} runs from {step.start:.3f} s to {step.end:.3f} s but its path's times do not"
        if not step.times and abs(step.start + length / agent.speed - step.end) > _TIME_TOLERANCE:
            return (
                f"{step.id} takes {step.end - step.start:.3f} s; at speed {agent.speed:g} its path takes "
                f"{length / agent.speed:.3f} s"
            )
        for index, (a, b, t0, t1) in enumerate(zip(step.path, step.path[1:], times, times[1:])):
            needed = math.dist(a, b) / agent.speed
            if t1 < t0 - _EPS or (needed > 0 and abs((t1 - t0) - needed) > _TIME_TOLERANCE):
                return (
                    f"{step.id} segment {index} takes {t1 - t0:.3f} s; at speed {agent.speed:g} it takes {needed:.3f} s"
                )
        try:
            cells = [workspace.cell_of(*point) for point in step.path]
        except ValueError as error:
            return f"{step.id}: {error}"
        # a repeated point is a wait in place: nothing to check between the two
        cells = [c for i, c in enumerate(cells) if i == 0 or c != cells[i - 1]]
        grid = self.grids.at(frozenset(self.removed))
        problems = validate_path(grid, cells)
        if problems:
            return f"{step.id} at {step.start:.3f} s: {problems[0]}"
        return None

    def _removes(self, step: PlanStep, effects: GroundStep) -> list[int]:
        """Workspace obstacles the skill removes: a fact about it consumed, a new one produced."""
        removed = []
        for name in dict.fromkeys(value for _, value in step.args):
            obstacle = self.by_name.get(name)
            if obstacle is None or obstacle.type is None:
                continue
            consumed = any(name in fact for fact in effects.delete)
            produced = any(name in fact for fact in effects.add - effects.pre)
            if consumed and produced:
                removed.append(obstacle.id)
        return removed

    def _check_skill(self, agent: _Agent, step: PlanStep, effects: GroundStep) -> str | None:
        meanings = self.actions.meanings(agent.name, step.action)
        bindings = dict(step.args)
        if not meanings:
            return f"{step.id}: {agent.name} cannot {step.action} at all"
        if not any(
            all(
                c.variable in bindings and self.graph.has_type(bindings[c.variable], c.type)
                for c in meaning.constraints
            )
            for meaning in meanings
        ):
            return f"{step.id}: {agent.name} may not {step.label()} (its where constraints do not hold)"
        for name in dict.fromkeys(bindings.values()):
            obstacle = self.by_name.get(name)
            if obstacle is None:
                continue
            consumed = any(name in fact for fact in effects.delete)
            produced = any(name in fact for fact in effects.add - effects.pre)
            if not (consumed and produced):
                continue
            if obstacle.type is None:
                return f"{step.id}: {quote_name(name)} is a wall, it cannot be removed"
            if obstacle.id in self.removed:
                return f"{step.id}: {quote_name(name)} was already removed at {self.removed[obstacle.id]:.3f} s"
            reach = NEXT_TO * self.workspace.resolution + self.workspace.agent_radius
            distance = obstacle.polygon.distance(shapely.Point(agent.pose))
            if distance > reach + _EPS:
                return (
                    f"{step.id}: {agent.name} is {distance:.2f} away from {quote_name(name)}, too far to "
                    f"{step.action} it"
                )
        return None

    # -- the end ----------------------------------------------------------------------------

    def goal_problems(self) -> tuple[list[str], dict[str, bool]]:
        names = set(self.world.agent_names)
        poses = {a.name: a.pose for a in self.agents}
        in_goal = {name: True for name in self.world.agent_names}
        problems: list[str] = []
        for fact in sorted(self.world.goal, key=sorted):
            agents = sorted(n for n in fact if n in names)
            places = sorted(n for n in fact if n not in names)
            if agents and places and all(_has_geometry(self.world, p) for p in places):
                for agent in agents:
                    for place in places:
                        if not place_reached(self.world, self.workspace, place, poses[agent]):
                            in_goal[agent] = False
                            x, y = poses[agent]
                            problems.append(
                                f"{agent} ends at ({x:.2f}, {y:.2f}), outside its goal area {quote_name(place)}"
                            )
            elif fact not in self.state:
                problems.append(f"the goal event {format_event(fact)} does not hold at the end")
                for agent in agents:
                    in_goal[agent] = False
        return problems, in_goal


def simulate(world: World, result: CoalitionResult, *, conflicts: bool = True) -> SimulationReport:
    """Execute ``result``'s common plan on its timeline in ``world``'s workspace and check it.

    Parameters
    ----------
    world : World
        The input world (the truth: workspace, agents and their meanings, signs, facts, goal).
    result : CoalitionResult
        The steps with their start and end times, the messages.
    conflicts : bool
        Also check that no two robots' discs overlap at any time (see the module documentation);
        on by default. :func:`engine.coalition.plan_coalition` checks the plan as its members made
        it with this off (the obstacles only), then schedules it and checks the schedule with it on.

    Returns
    -------
    SimulationReport
        ``ok`` when no check failed; ``problems`` says what failed, one sentence each;
        ``not_executed`` the steps that could never run; ``conflicts`` the colliding pairs.

    Examples
    --------
    >>> from engine.dependency_graph import DependencyGraph
    >>> from engine.trace import Trace
    >>> from kb import AgentSpec, WorkspaceSpec
    >>> world = World((), agents=(AgentSpec("A1", "X", (1.5, 1.5)),), workspace=WorkspaceSpec((0, 0, 4, 4)))
    >>> empty = CoalitionResult(True, "", {"A1": ()}, (), (), DependencyGraph(), Trace(), None, world)
    >>> report = simulate(world, empty)
    >>> report.ok, report.final_positions["A1"]
    (True, (1.5, 1.5))
    """
    machine = _Machine(world, result)
    unknown = sorted(set(result.steps) - set(world.agent_names))
    machine.problems.extend(f"the plan has steps for {a}, who is not a member of the coalition" for a in unknown)
    machine.run()
    goal_problems, in_goal = machine.goal_problems()
    problems = machine.problems + goal_problems
    found: tuple[Conflict, ...] = ()
    if conflicts:
        pieces = {a.name: a.pieces for a in machine.agents}
        found = find_conflicts(world, result, pieces=pieces)
        problems.extend(conflict.describe() for conflict in found)
    not_executed = {
        s.id: machine.not_executed[s.id] for a in machine.agents for s in a.steps if s.id in machine.not_executed
    }
    steps = [s for a in machine.agents for s in a.steps]
    return SimulationReport(
        ok=not problems,
        problems=tuple(problems),
        makespan=max((s.end for s in steps), default=0.0),
        timeline=tuple(sorted(machine.timeline, key=lambda e: (e["t0"], e["t1"]))),
        final_positions={a.name: a.pose for a in machine.agents},
        in_goal=in_goal,
        not_executed=not_executed,
        conflicts=found,
    )


__all__ = [
    "GroundStep",
    "SKILL_SECONDS",
    "agent_speed",
    "ground_effects",
    "initial_situation",
    "place_reached",
    "simulate",
]
