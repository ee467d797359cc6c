"""What a coalition run produces: per-agent steps, messages, the common plan and its simulation.

Everything here is plain immutable data, built by :mod:`engine.coalition` and checked by
:mod:`engine.simulate`; the viewer, the explainer and ``signworld plan --json`` read it.

Times are in seconds on the common timeline (agents move at 1 world unit per second unless their
``speed`` parameter says otherwise; a skill takes one second; a message takes no time).

Examples
--------
>>> step = PlanStep("A1.1", "A1", "move", (("a", "A1"), ("from", "place X4"), ("to", "place X1")),
...                 "move", "path lian(alpha=30, delta=4)", path=((5.0, 8.0), (52.0, 20.0)))
>>> step.label()
'move(A1, "place X4", "place X1")'
>>> step.arg("to")
'place X1'
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from engine.dependency_graph import DependencyGraph
from engine.trace import Trace
from grid.result import Detour
from kb import World
from kb.situations import Event, event_data, format_call

STEP_KINDS = ("move", "skill", "message", "wait")


def json_number(value: float) -> float:
    """A measurement as the JSON outputs give it: rounded to 6 decimal places, so that the output
    is short and does not depend on the last ulp of a sum (docs/engine.md, "Numbers").

    >>> json_number(0.1 + 0.2), json_number(2)
    (0.3, 2.0)
    """
    return round(float(value), 6)


def _args_json(args: tuple[tuple[str, str], ...]) -> dict[str, str]:
    return {key: value for key, value in args}


@dataclass(frozen=True)
class PlanStep:
    """One step of one agent's plan, in execution order.

    Attributes
    ----------
    id : str
        ``"A1.1"``, ``"A1.2"``, ...: the agent's name and a 1-based position.
    agent : str
        Who performs it.
    action : str
        The action sign (``move``, ``destroy``) or ``"wait"`` / ``"message"``.
    args : tuple of (variable, sign name)
        The bindings of the action's parameters, in parameter order.
    kind : str
        ``"move"`` (a path operator), ``"skill"``, ``"message"`` or ``"wait"``.
    operator : str
        The operator that performs it: ``"path lian(alpha=30, delta=4)"``, ``"skill destroy"``,
        ``"message"``, ``"wait"``.
    path : tuple of (x, y)
        World points of the path, start first (move steps only).
    length, max_turn_deg : float
        Length of the path in world units and its sharpest turn.
    detour : Detour or None
        A move whose path is a loop the turn limit forces (more than 1.5 times as long as the
        any-angle path between the same cells, :func:`grid.protocol.find_detour`).
    serves : tuple of Event
        The goal events (of this agent or requested from it) that this step achieves.
    reason : str
        One sentence: why the step is in the plan.
    message_id : int or None
        The message this step sends (message), answers (the requested step) or waits for (wait).
    trace_id : int or None
        The trace record of the decision that produced the step.
    start, end : float
        Its interval on the common timeline.
    effects : tuple of Event
        The events the step makes true (its ground action's effects; for a wait, the awaited event).
    times : tuple of float
        For a move, the time at which the agent is at each point of ``path`` (same length). Empty
        means constant speed from ``start`` to ``end``. The same point twice in a row at two times
        is a wait in place (a scheduled move that gives way to another robot).
    """

    id: str
    agent: str
    action: str
    args: tuple[tuple[str, str], ...]
    kind: str
    operator: str
    path: tuple[tuple[float, float], ...] = ()
    length: float = 0.0
    max_turn_deg: float = 0.0
    serves: tuple[Event, ...] = ()
    reason: str = ""
    message_id: int | None = None
    trace_id: int | None = None
    start: float = 0.0
    end: float = 0.0
    effects: tuple[Event, ...] = ()
    times: tuple[float, ...] = ()
    detour: Detour | None = None

    def __post_init__(self) -> None:
        if self.kind not in STEP_KINDS:
            raise ValueError(f"kind: {self.kind!r} is not one of {', '.join(STEP_KINDS)}")
        if self.times and len(self.times) != len(self.path):
            raise ValueError(f"times: {len(self.times)} times for {len(self.path)} path points")

    def point_times(self) -> tuple[float, ...]:
        """When the agent is at each point of :attr:`path`: :attr:`times`, else constant speed.

        Examples
        --------
        >>> PlanStep("A1.1", "A1", "move", (), "move", "path", path=((0.0, 0.0), (3.0, 0.0), (3.0, 1.0)),
        ...          length=4.0, start=1.0, end=5.0).point_times()
        (1.0, 4.0, 5.0)
        """
        if self.times or not self.path:
            return self.times
        total = sum(math.dist(a, b) for a, b in zip(self.path, self.path[1:]))
        if total <= 0.0:
            return (self.start,) * (len(self.path) - 1) + (self.end,)
        times, walked = [self.start], 0.0
        for a, b in zip(self.path, self.path[1:]):
            walked += math.dist(a, b)
            times.append(self.start + (self.end - self.start) * walked / total)
        return tuple(times)

    def arg(self, variable: str) -> str:
        """The sign bound to ``variable``.

        Examples
        --------
        >>> PlanStep("A2.2", "A2", "destroy", (("o", "obstacle 2"),), "skill", "skill destroy").arg("o")
        'obstacle 2'
        """
        for key, value in self.args:
            if key == variable:
                return value
        raise KeyError(f"step {self.id} binds no variable ?{variable}")

    def label(self) -> str:
        """``action(arg, ...)`` with sign names quoted as in ``.sign`` text.

        Examples
        --------
        >>> PlanStep("A1.2", "A1", "wait", (), "wait", "wait").label()
        'wait()'
        """
        return format_call(self.action, self.args)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (``path`` only for move steps).

        Examples
        --------
        >>> PlanStep("A1.1", "A1", "wait", (), "wait", "wait", end=2.5).to_dict()["end"]
        2.5
        """
        data: dict[str, Any] = {
            "id": self.id,
            "action": self.action,
            "args": _args_json(self.args),
            "kind": self.kind,
            "operator": self.operator,
        }
        if self.kind == "move":
            data["path"] = [[json_number(x), json_number(y)] for x, y in self.path]
            data["times"] = [json_number(t) for t in self.point_times()]
            data["length"] = json_number(self.length)
            data["max_turn_deg"] = json_number(self.max_turn_deg)
            if self.detour is not None:
                data["detour"] = self.detour.to_dict()
        data["start"] = json_number(self.start)
        data["end"] = json_number(self.end)
        data["serves"] = [event_data(fact) for fact in self.serves]
        data["effects"] = [event_data(fact) for fact in self.effects]
        data["reason"] = self.reason
        data["message"] = self.message_id
        data["trace"] = self.trace_id
        return data


@dataclass(frozen=True)
class Message:
    """A request from one member to another: perform ``action`` with ``args`` (inverse Xi).

    Examples
    --------
    >>> m = Message(0, "A1", "A2", "destroy", (("o", "obstacle 1"),), (frozenset({"obstacle 1", "empty"}),),
    ...             'A1\\'s path to "place X1" is blocked by "obstacle 1"', True, "accepted")
    >>> m.to_dict()["effect"]
    [['empty', 'obstacle 1']]
    """

    id: int
    sender: str
    receiver: str
    action: str
    args: tuple[tuple[str, str], ...]
    effect: tuple[Event, ...]
    reason: str
    accepted: bool
    answer: str
    trace_id: int | None = None
    # accepted because the receiver achieves the effect for its own sake (or for an earlier
    # request): the sender only waits for it; no work was asked of the receiver
    merged: bool = False

    def label(self) -> str:
        """``destroy(A2, "obstacle 1", "place X6")``.

        Examples
        --------
        >>> Message(1, "A1", "A2", "destroy", (("a", "A2"),), (), "", False, "").label()
        'destroy(A2)'
        """
        return format_call(self.action, self.args)

    def to_dict(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "from": self.sender,
            "to": self.receiver,
            "action": self.action,
            "args": _args_json(self.args),
            "effect": [event_data(fact) for fact in self.effect],
            "reason": self.reason,
            "accepted": self.accepted,
            "answer": self.answer,
            "merged": self.merged,
            "trace": self.trace_id,
        }


@dataclass(frozen=True)
class Conflict:
    """Two robots whose discs overlap: when it starts, where, and how close their centres come.

    Examples
    --------
    >>> Conflict("A1", "A2", 3.5, (10.0, 4.0), 0.3).describe()
    'A1 and A2 collide at (10.00, 4.00) at 3.500 s (centres 0.300 apart)'
    """

    first: str
    second: str
    time: float
    place: tuple[float, float]
    distance: float

    def describe(self) -> str:
        x, y = self.place
        return (
            f"{self.first} and {self.second} collide at ({x:.2f}, {y:.2f}) at {self.time:.3f} s "
            f"(centres {self.distance:.3f} apart)"
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "agents": [self.first, self.second],
            "time": json_number(self.time),
            "place": [json_number(self.place[0]), json_number(self.place[1])],
            "distance": json_number(self.distance),
        }


@dataclass(frozen=True)
class SimulationReport:
    """The simulator's verdict on a common plan.

    Attributes
    ----------
    ok : bool
        True when no check failed.
    problems : tuple of str
        One sentence per failed check.
    makespan : float
        When the last step ends.
    timeline : tuple of dict
        One entry per executed step in time order: ``{"t0", "t1", "agent", "step", "what"}``.
    final_positions : mapping agent -> (x, y)
    in_goal : mapping agent -> bool
    not_executed : mapping step id -> str
        The steps that could never be executed, with why (its own failed check, or the earlier
        step of the same agent that failed), in plan order.
    conflicts : tuple of Conflict
        Robot pairs whose discs overlap, the first overlap of each pair (empty when not checked).
    """

    ok: bool
    problems: tuple[str, ...]
    makespan: float
    timeline: tuple[dict[str, Any], ...] = ()
    final_positions: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    in_goal: Mapping[str, bool] = field(default_factory=dict)
    not_executed: Mapping[str, str] = field(default_factory=dict)
    conflicts: tuple[Conflict, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {
            "ok": self.ok,
            "problems": list(self.problems),
            "makespan": json_number(self.makespan),
            "timeline": [dict(entry) for entry in self.timeline],
            "final": {name: [json_number(x), json_number(y)] for name, (x, y) in self.final_positions.items()},
            "in_goal": dict(self.in_goal),
            "not_executed": dict(self.not_executed),
            "conflicts": [conflict.to_dict() for conflict in self.conflicts],
        }


@dataclass(frozen=True)
class CoalitionResult:
    """The outcome of :func:`engine.coalition.plan_coalition`.

    Attributes
    ----------
    success : bool
        Every agent has a plan, the common plan is acyclic and the simulation passed.
    reason : str
        Why it failed (empty on success).
    steps : mapping agent -> tuple of PlanStep
        Each agent's steps in execution order (every agent of the world has an entry).
    messages : tuple of Message
        Every message sent, accepted or not, by id.
    destroyed : tuple of str
        Obstacle sign names in the order they are destroyed on the timeline.
    plan_graph : DependencyGraph
        The common plan: nodes are step ids and ``"m<id>"`` for messages; edges are "must happen
        before" (an agent's steps in order, sender's message step -> message -> the receiver's
        achieving step -> the sender's wait). ``plan_graph.to_networkx()`` is a networkx copy.
    trace : Trace
        Every record of the run.
    simulation : SimulationReport or None
        None when planning failed before a common plan existed.
    world : World
        The input.
    stats : mapping str -> int
        ``path_calls`` (planner calls really run), ``path_cache_hits``, ``pma_calls``,
        ``pma_expansions``, ``rounds``.
    """

    success: bool
    reason: str
    steps: Mapping[str, tuple[PlanStep, ...]]
    messages: tuple[Message, ...]
    destroyed: tuple[str, ...]
    plan_graph: DependencyGraph[str]
    trace: Trace
    simulation: SimulationReport | None
    world: World
    stats: Mapping[str, int] = field(default_factory=dict)

    def step(self, step_id: str) -> PlanStep:
        """The step called ``step_id`` (``"A1.2"``).

        Raises
        ------
        KeyError
            When no agent has that step.
        """
        for steps in self.steps.values():
            for step in steps:
                if step.id == step_id:
                    return step
        raise KeyError(f"no step {step_id!r}")

    def all_steps(self) -> tuple[PlanStep, ...]:
        """Every step, agents in declaration order."""
        return tuple(step for steps in self.steps.values() for step in steps)

    def message(self, message_id: int) -> Message:
        for message in self.messages:
            if message.id == message_id:
                return message
        raise KeyError(f"no message {message_id}")

    @property
    def makespan(self) -> float:
        if self.simulation is not None:
            return self.simulation.makespan
        return max((step.end for step in self.all_steps()), default=0.0)

    def final_position(self, agent: str) -> tuple[float, float]:
        """Where ``agent`` is at the end: the simulator's answer, else the end of its last path."""
        if self.simulation is not None and agent in self.simulation.final_positions:
            return self.simulation.final_positions[agent]
        for step in reversed(self.steps.get(agent, ())):
            if step.path:
                return step.path[-1]
        return self.world.agent(agent).position

    def _step_dict(self, step: PlanStep) -> dict[str, Any]:
        data = step.to_dict()
        if self.simulation is not None:
            data["executed"] = step.id not in self.simulation.not_executed
        return data

    def to_dict(self) -> dict[str, Any]:
        """The object printed by ``signworld plan --json`` (deterministic key order)."""
        in_goal = self.simulation.in_goal if self.simulation is not None else {}
        agents: dict[str, Any] = {}
        for spec in self.world.agents:
            x, y = self.final_position(spec.name)
            agents[spec.name] = {
                "start": [json_number(spec.position[0]), json_number(spec.position[1])],
                "steps": [self._step_dict(step) for step in self.steps.get(spec.name, ())],
                "final": [json_number(x), json_number(y)],
                "in_goal": bool(in_goal.get(spec.name, False)),
            }
        return {
            "success": self.success,
            "reason": self.reason,
            "agents": agents,
            "messages": [message.to_dict() for message in self.messages],
            "destroyed": list(self.destroyed),
            "makespan": json_number(self.makespan),
            "simulation": None if self.simulation is None else self.simulation.to_dict(),
            "stats": dict(self.stats),
        }


__all__ = ["CoalitionResult", "Conflict", "Message", "PlanStep", "STEP_KINDS", "SimulationReport", "json_number"]
