"""The common plan: every member's steps, the messages and the waits, on one timeline.

Each agent's steps in order (its messages first: they are sent at time 0); every request becomes a
``wait`` at the point of the plan that needs it; a DAG (:class:`engine.dependency_graph.DependencyGraph`)
with the edges sender's message -> message -> receiver's achieving step -> sender's wait. A step
starts when everything before it in the DAG has ended: a move takes ``length / speed``, a skill one
second, messages and waits none. Cyclic waits are reported with the cycle. The assembled result is
simulated independently (:func:`engine.simulate.simulate`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import TypedDict

from engine.dependency_graph import DependencyGraph
from engine.ground import GroundAction
from engine.members import Executed, Member, MessageState, events_text
from engine.pma import PlannedStep
from engine.result import CoalitionResult, Message, PlanStep, json_number
from engine.run_state import RunState
from engine.simulate import SKILL_SECONDS, agent_speed, simulate
from kb.situations import Event, format_event


@dataclass(frozen=True)
class _Item:
    """One step of the common plan before timing: what it is and where it comes from."""

    id: str
    agent: str
    kind: str  # move | skill | message | wait
    action: GroundAction
    planned: PlannedStep | None = None
    executed: Executed | None = None
    message: MessageState | None = None  # sent (message) or awaited (wait)


@dataclass
class _Common:
    """The common plan before timing: per-agent items, the DAG, who answers which message."""

    items: dict[str, list[_Item]]
    graph: DependencyGraph[str]
    answers: dict[str, int]
    failure: str
    cycle: list[str]
    cycle_messages: list[int]


def _items_of(run: RunState, agent: Member) -> list[_Item]:
    """The agent's steps: its messages first (sent at time 0), then its plan with a wait for each."""
    if agent.plan is None:
        return []
    requests = iter(agent.requests)
    sent = [run.message_for(next(requests)) for step in agent.plan if step.kind == "wait"]
    kinds: list[tuple[str, GroundAction, PlannedStep | None, Executed | None, MessageState | None]]
    kinds = [("message", m.request.action, None, None, m) for m in sent]
    awaited = iter(sent)
    for step in agent.plan:
        if step.kind == "wait":
            message = next(awaited)
            kinds.append(("wait", message.request.action, step.planned, None, message))
        else:
            kinds.append((step.kind, step.planned.action, step.planned, step, None))
    return [
        _Item(f"{agent.name}.{i + 1}", agent.name, kind, action, planned, executed, message)
        for i, (kind, action, planned, executed, message) in enumerate(kinds)
    ]


def common_plan(run: RunState) -> _Common:
    failed = [a for a in run.agents.values() if a.plan is None]
    failure = "; ".join(f"{a.name}: {a.failure}" if not a.failure.startswith(a.name) else a.failure for a in failed)
    items = {name: _items_of(run, agent) for name, agent in run.agents.items()}
    graph: DependencyGraph[str] = DependencyGraph()
    for steps in items.values():
        for index, item in enumerate(steps):
            graph.add_node(item.id)
            if index:
                graph.add_edge(steps[index - 1].id, item.id)
    answers: dict[str, int] = {}
    if not failure:
        # sender's message step -> message -> the achieving step -> the sender's wait
        for item in (i for steps in items.values() for i in steps):
            if item.kind == "message" and item.message is not None:
                graph.add_edge(item.id, f"m{item.message.id}")
        for item in (i for steps in items.values() for i in steps):
            if item.kind != "wait" or item.message is None:
                continue
            message = item.message
            for fact in message.request.effect:
                achiever = _achiever(run, items, message.request.helper, fact)
                if achiever is None:
                    if fact in run.observed:
                        continue
                    failure = (
                        f"message {message.id}: nobody's plan achieves {{{format_event(fact)}}} that "
                        f"{item.agent} waits for"
                    )
                    break
                graph.add_edge(f"m{message.id}", achiever)
                graph.add_edge(achiever, item.id)
                answers.setdefault(achiever, message.id)
    nodes: list[str] = []
    if not failure:
        nodes = graph.find_cycle() or []
        if nodes:
            failure = "cyclic waits: " + " -> ".join([*nodes, nodes[0]])
    waiting = {
        i.id: i.message.id for steps in items.values() for i in steps if i.kind == "wait" and i.message is not None
    }
    on_cycle = sorted(
        {waiting[n] for n in nodes if n in waiting}
        | {int(n[1:]) for n in nodes if n.startswith("m") and n[1:].isdigit()}
    )
    return _Common(items, graph, answers, failure, nodes, on_cycle)


def assemble(run: RunState, root: int, failure: str, common: _Common) -> CoalitionResult:
    world, trace, graph = run.world, run.trace, common.graph
    failure = failure or common.failure

    # the timeline: a step starts when everything before it in the DAG has ended
    durations: dict[str, float] = {}
    for name, agent_items in common.items.items():
        speed = agent_speed(world, name)
        for item in agent_items:
            if item.kind == "move" and item.executed is not None and item.executed.outcome is not None:
                durations[item.id] = item.executed.outcome.length / speed
            elif item.kind == "skill":
                durations[item.id] = SKILL_SECONDS
    times: dict[str, tuple[float, float]] = {}
    if graph.is_acyclic():
        for node in graph.topological_order():  # any order that respects the edges gives the same times
            begin = max((times[p][1] for p in graph.predecessors(node)), default=0.0)
            times[node] = (begin, begin + durations.get(node, 0.0))

    steps: dict[str, tuple[PlanStep, ...]] = {
        name: tuple(
            _plan_step(run, item, *times.get(item.id, (0.0, 0.0)), common.answers.get(item.id)) for item in items
        )
        for name, items in common.items.items()
    }
    messages = tuple(
        Message(
            id=m.id,
            sender=m.request.sender,
            receiver=m.request.helper,
            action=m.request.action.action,
            args=m.request.action.bindings,
            effect=m.request.effect,
            reason=m.request.reason,
            accepted=bool(m.accepted),
            answer=m.answer,
            trace_id=m.trace_id,
            merged=bool(m.accepted and m.merged),
        )
        for m in run.messages
    )
    removals = sorted(
        (times.get(item.id, (0.0, 0.0))[1], run.order[item.agent], item.id, name)
        for items in common.items.values()
        for item in items
        if item.executed is not None
        for name in sorted(item.executed.removes)
    )
    destroyed = tuple(dict.fromkeys(entry[3] for entry in removals))
    stats = {
        "rounds": run.rounds,
        "pma_calls": run.pma_calls,
        "pma_expansions": run.pma_expansions,
        "path_calls": run.ops.calls,
        "path_cache_hits": run.ops.cache_hits,
    }
    result = CoalitionResult(
        success=False,
        reason=failure,
        steps=steps,
        messages=messages,
        destroyed=destroyed,
        plan_graph=graph,
        trace=trace,
        simulation=None,
        world=world,
        stats=stats,
    )
    if failure:
        trace.add("failure", failure, parent=root, reason=failure)
        return result
    # the members' own plan, against the obstacles: robot-robot conflicts are the schedule's to solve
    report = simulate(world, result, conflicts=False)
    trace.add(
        "simulation",
        "the common plan passes the simulation"
        if report.ok
        else f"the simulation finds {len(report.problems)} problem(s)",
        parent=root,
        ok=report.ok,
        problems=list(report.problems),
        makespan=json_number(report.makespan),
    )
    reason = "" if report.ok else "the simulation rejects the plan: " + "; ".join(report.problems[:5])
    return replace(result, success=report.ok, reason=reason, simulation=report)


def _achiever(run: RunState, items: Mapping[str, list[_Item]], helper: str, fact: Event) -> str | None:
    """The first own step that makes ``fact`` true: the helper's, else any member's (a merge)."""
    for name in [helper, *[n for n in run.world.agent_names if n != helper]]:
        for item in items.get(name, ()):
            if item.kind in ("move", "skill") and fact in item.action.add:
                return item.id
    return None


class _StepBase(TypedDict):
    """The fields every step of the common plan has."""

    id: str
    agent: str
    args: tuple[tuple[str, str], ...]
    start: float
    end: float


def _plan_step(run: RunState, item: _Item, begin: float, end: float, answers: int | None) -> PlanStep:
    agent, action, planned = item.agent, item.action, item.planned
    serves = tuple(sorted(planned.serves, key=sorted)) if planned is not None else ()
    trace_id = planned.trace_id if planned is not None else None
    common = _StepBase(id=item.id, agent=agent, args=action.bindings, start=begin, end=end)
    if item.kind in ("message", "wait"):
        assert item.message is not None
        request = item.message.request
        if item.kind == "message":
            return PlanStep(
                action=action.action,
                kind="message",
                operator="message",
                reason=request.reason,
                message_id=item.message.id,
                trace_id=item.message.trace_id,
                **common,
            )
        return PlanStep(
            action="wait",
            kind="wait",
            operator="wait",
            serves=serves,
            reason=(
                f"{agent} needs {events_text(request.effect)}, which {request.helper} achieves "
                f"(message {item.message.id})"
            ),
            message_id=item.message.id,
            trace_id=trace_id,
            effects=request.effect,
            **common,
        )
    executed = item.executed
    assert executed is not None
    goal_text = events_text(serves) if serves else "what its next step needs"
    effects = tuple(sorted(action.add, key=sorted))
    if item.kind == "move":
        outcome = executed.outcome
        assert outcome is not None
        return PlanStep(
            action=action.action,
            kind="move",
            operator=executed.operator,
            path=outcome.points,
            length=outcome.length,
            max_turn_deg=outcome.max_turn_deg,
            detour=outcome.detour,
            serves=serves,
            reason=f"to achieve {goal_text}",
            message_id=answers,
            trace_id=trace_id,
            effects=effects,
            **common,
        )
    requested_by = ""
    if answers is not None:
        message = run.messages[answers]
        also = "also " if message.answer.startswith("merged") else ""
        requested_by = f", {also}requested by {message.request.sender} (message {answers})"
    return PlanStep(
        action=action.action,
        kind="skill",
        operator=executed.operator,
        serves=serves,
        reason=f"to achieve {goal_text}{requested_by}",
        message_id=answers,
        trace_id=trace_id,
        effects=effects,
        **common,
    )
