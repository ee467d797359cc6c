"""The coalition: per-agent planning with path feedback, messages between members, the common plan.

How a run goes (every choice is deterministic: agents in declaration order, messages by id):

* **Beliefs and goals.** Every agent starts from the same observed situation: where each member
  is (``{agent, place}`` events) plus the world's facts. It plans for the goal events *about
  itself* (the coalition goal ``{A1, X1}, {A2, X1}``: A1 plans ``{A1, X1}``, A2 plans
  ``{A2, X1}``; a goal event naming no member goes to the first agent) plus the effects other
  members requested from it (A2 also plans ``{"obstacle 1", empty}`` once A1 asked for it).
* **Planning an agent** = PMA, then the S-step: its plan is executed mentally in order from the
  agent's pose on the grid as the plan leaves it (obstacles it destroys, or waits for, removed).
  A move runs its path operator (:mod:`engine.pathops`): ``ok`` gives the path; ``blocked`` gives
  the blocking obstacles, which are recognised bottom-up (:mod:`engine.recognition`), join the
  beliefs with their place, and make "obstacle gone" a condition of that ground move; PMA runs
  again. ``angle`` after the agent's angle ladder, ``unreachable`` (even with every destroyable
  obstacle removed) or another failure exclude that ground move, with the reason kept for the
  explanation. A skill that removes an obstacle removes it from the agent's grid.
  The S-step goes on past a blocked move as if its obstacles were gone, so one pass collects the
  feedback of every move; the feedback is also given to the same move from the other places of
  the agent's free region, and to moves to places outside it (with the smallest subset of the
  blocking obstacles that opens them), so PMA does not rediscover it one ground move at a time.
* **Round 1**: every member plans. **Later rounds** deliver the messages of the previous one, by
  id, grouped by receiver: the receiver adds the requested effects to its goal and re-plans once
  (one by one if that fails); its plan serves the requests one PMA run at a time, then its own
  goal (:meth:`_Run._pma`). It accepts when it finds a plan (a request it already plans to
  achieve is *merged*: accepted without re-planning, nothing is done twice); it never passes a
  request on to another member; otherwise it refuses with its reason, keeps its former plan, and
  the sender excludes that request and re-plans (another capable member, or a failure that
  explains why). A request its sender no longer makes after re-planning is *cancelled*.
* **The common plan**: each agent's steps in order (its messages first: they are sent at time 0),
  every request becomes a ``wait`` at the point of the plan that needs it; a DAG
  (:class:`engine.dependency_graph.DependencyGraph`) with the edges sender's message -> message
  -> receiver's achieving step -> sender's wait. Cyclic waits
  are broken by withdrawing the request on the cycle whose sender has the most other members to
  ask (both re-plan); a cycle that cannot be broken is the failure, reported with the cycle.
  Times: a move takes ``length / speed`` (``speed`` agent parameter, 1 unit/s by default), a
  skill one second, messages and waits none (a wait ends when its events are achieved).
* **Simulation** (:func:`engine.simulate.simulate`) checks the result independently.

Examples
--------
>>> import signlang
>>> result = plan_coalition(signlang.load(["examples/relocation.sign"]))  # doctest: +SKIP
>>> [(m.sender, m.receiver, m.label()) for m in result.messages if m.answer.startswith("A2 re-planned")]  # doctest: +SKIP
[('A1', 'A2', 'destroy(A2, "obstacle 1", "place X6")')]
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from engine.activation import expand, operator_label
from engine.common_plan import assemble, common_plan
from engine.feedback import PathFeedback
from engine.ground import GroundAction
from engine.members import (
    ActionKey,
    AgentTypes,
    Executed,
    Member,
    MessageState,
    Request,
    ask_tiers_of,
    events_text,
    failure_text,
    moves_to_nowhere,
)
from engine.messages import MessageProtocol
from engine.pathops import (
    PathOperators,
    PathOutcome,
    PlannerSettings,
    Target,
    target_of,
)
from engine.pma import PlannedStep, Planner, PMAResult, apply
from engine.recognition import Recognizer
from engine.removal import destroyable_types, gone_event, removal_for
from engine.result import CoalitionResult, json_number
from engine.schedule import schedule
from engine.simulate import SKILL_SECONDS
from engine.trace import Trace
from engine.worldgrid import workspace_of
from kb import Polygon, World
from kb.gcpause import collector_paused
from kb.graph import SignGraph
from kb.params import parameters_of
from kb.situations import Event, counted, quote_name, situation_data

# regressed goals a PMA run may expand looking for a plan without requests (see Member.ask_tiers)
OWN_PLAN_BUDGET = 100


class _Run(PathFeedback, MessageProtocol):
    """One coalition run: the agents, the path operators, the messages, the trace."""

    def __init__(self, world: World, trace: Trace) -> None:
        self.world = world
        self.trace = trace
        self.workspace = workspace_of(world)
        self.ops = PathOperators(self.workspace)
        self.names = frozenset(world.agent_names)
        self.order = {name: i for i, name in enumerate(world.agent_names)}
        self.messages: list[MessageState] = []
        self.queue: list[MessageState] = []
        self.pma_calls = 0
        self.pma_expansions = 0
        self.rounds = 0
        self.observed = world.start_situation()
        self.agents: dict[str, Member] = {}
        for spec in world.agents:
            kb = world.knowledge_base(spec.name)
            graph = SignGraph.of_kb(kb)
            params = parameters_of(spec)
            nowhere = moves_to_nowhere(kb, graph, spec.name)
            self.agents[spec.name] = Member(
                name=spec.name,
                kb=kb,
                graph=graph,
                recognizer=Recognizer(kb, types=AgentTypes(graph, spec.name)),
                params=params,
                planner=Planner(kb, agents=self.names, params=params, types=graph, never=nowhere),
                beliefs=set(self.observed),
                own_goal=world.own_goal(spec.name),
                excluded=dict.fromkeys(nowhere, ""),
                ask_tiers=ask_tiers_of(kb, graph, spec.name, world.agent_names),
            )
        self.destroyable = {name: destroyable_types(a.kb, a.graph, self.workspace) for name, a in self.agents.items()}
        self.replan_limit = 2 * len(self.workspace.obstacles) + 8
        self._targets: dict[tuple[str, object], Target] = {}
        self._under: dict[Polygon, frozenset[int]] = {}
        self._recognised: dict[tuple[str, int], str | None] = {}
        self._pocketed: set[tuple[str, str, tuple[tuple[str, str], ...]]] = set()
        self._regions: dict[str, dict[str, frozenset[int]]] = {}
        self._opens: dict[tuple[object, ...], bool] = {}
        self._relaxed: set[tuple[str, ActionKey, frozenset[Event]]] = set()
        for agent in self.agents.values():
            if agent.ask_tiers and not self._may_do_alone(agent):
                agent.ask_tiers = agent.ask_tiers[1:]
        self._reused: set[tuple[str, ActionKey]] = set()

    def _may_do_alone(self, agent: Member) -> bool:
        """False when the agent surely needs a request: the places of its own goal lie outside
        its free region even with every obstacle it can remove itself gone (the signs its own
        meanings may act on, read off its requests-for-what-it-can-do tier). Then planning
        without any request is not tried."""
        own = (
            {value for _, bindings in agent.ask_tiers[-1] for _, value in bindings} - self.names
            if len(agent.ask_tiers) == 2
            else set()
        )
        region = self.ops.component(self.world.agent(agent.name).position, None, self.ops.ids_of(own))
        if region is None:
            return True
        for fact in agent.own_goal:
            for name in sorted(fact - self.names):
                geometry = agent.kb.sign(name).geometry() if name in agent.kb else None
                if geometry is not None and not self.ops.touches_component(region, self._place_target(name, geometry)):
                    return False
        return True

    # ---- planning one agent ----------------------------------------------------------------

    def plan_agent(self, agent: Member, parent: int | None) -> bool:
        """PMA + S-step until the plan survives its path operators; False with ``failure`` set.

        With ``ask_when_faster``, an agent that found a plan of its own also plans with requests
        allowed and takes that plan when its estimated makespan (:meth:`_eta`) is shorter."""
        record = self.trace.add(
            "agent",
            f"{agent.name} plans for {events_text(agent.goal())}",
            parent=parent,
            agent=agent.name,
            start=situation_data(agent.beliefs),
            goal=situation_data(agent.goal()),
        )
        found = self._plan_with_feedback(agent, record)
        if found is not None and agent.ask_tiers and agent.params.ask_when_faster:
            tiers, agent.ask_tiers = agent.ask_tiers, ()
            helped = self._plan_with_feedback(agent, record)
            agent.ask_tiers = tiers
            if helped is not None and helped[1] and self._eta(agent, helped) < self._eta(agent, found) - 1e-9:
                reason = (
                    f"asking is faster: about {self._eta(agent, helped):.1f} s with help against "
                    f"{self._eta(agent, found):.1f} s alone"
                )
                self.trace.add(
                    "a_step",
                    f"{agent.name}: {reason}",
                    parent=record,
                    agent=agent.name,
                    meaning="message",
                    reason=reason,
                )
                found = helped
        if found is None:
            return False
        agent.plan, agent.requests = found
        agent.failure = ""
        return True

    def _plan_with_feedback(
        self, agent: Member, record: int
    ) -> tuple[tuple[Executed, ...], tuple[Request, ...]] | None:
        for _ in range(self.replan_limit):
            result = self._pma(agent, record)
            while not result.found and agent.ask_tiers:
                allowed = "what it cannot do" if len(agent.ask_tiers) > 1 else "what it could also do itself"
                agent.ask_tiers = agent.ask_tiers[1:]
                self.trace.add(
                    "failure",
                    f"{agent.name} finds no plan on its own ({result.reason}): it may ask others for {allowed}",
                    parent=record,
                    agent=agent.name,
                    reason=result.reason,
                )
                result = self._pma(agent, record)
            if not result.found:
                agent.failure = failure_text(result.reason, agent.excluded.values())
                self.trace.add(
                    "failure",
                    f"{agent.name} finds no plan: {agent.failure}",
                    parent=record,
                    agent=agent.name,
                    reason=agent.failure,
                )
                return None
            outcome = self._s_step(agent, result.steps, result.trace_id if result.trace_id is not None else record)
            if outcome is not None:
                return outcome
        agent.failure = f"{agent.name} gave up after {self.replan_limit} re-plans after path feedback"
        self.trace.add("failure", agent.failure, parent=record, agent=agent.name, reason=agent.failure)
        return None

    def _eta(self, agent: Member, found: tuple[tuple[Executed, ...], tuple[Request, ...]]) -> float:
        """When the agent's plan ends, estimated: its moves at its speed, a second per skill, and
        each wait until the asked member could have acted (straight-line travel at its speed to the
        place the action names, then the skill)."""
        plan, requests = found
        waits = iter(requests)
        clock = 0.0
        for step in plan:
            if step.kind == "move" and step.outcome is not None:
                clock += step.outcome.length / agent.params.speed
            elif step.kind == "skill":
                clock += SKILL_SECONDS
            elif step.kind == "wait":
                request = next(waits)
                helper = self.agents[request.helper]
                places = self._places_of(agent, request.action)
                pose = self.world.agent(request.helper).position
                travel = min((math.dist(pose, (t.x, t.y)) for t in places), default=0.0)
                clock = max(clock, travel / helper.params.speed + SKILL_SECONDS)
        return clock

    def _pma_run(self, agent: Member, start: frozenset[Event], goal: frozenset[Event], record: int) -> PMAResult:
        agent.runs += 1
        excluded = frozenset(agent.excluded).union(*agent.ask_tiers[:1])
        # an own plan is looked for within a small budget: beyond it, asking is the way (a
        # search that must fail to prove no own plan exists can cost 100x a plan with help)
        budget = OWN_PLAN_BUDGET if agent.ask_tiers else None
        result = agent.planner.plan(
            start,
            goal,
            extra_conditions=agent.extra_conditions,
            excluded=excluded,
            trace=self.trace,
            parent=record,
            iteration=agent.runs,
            max_expansions=budget,
        )
        self.pma_calls += 1
        self.pma_expansions += result.expansions
        return result

    def _pma(self, agent: Member, record: int) -> PMAResult:
        """The agent's plan for its goal: PMA on the whole goal, or, when members asked it for
        effects, one PMA run per request (in the order they came) and then its own goal with the
        requests it merged, each from where the plan so far leaves it and keeping what the plan
        achieved so far.

        Requests are independent in general (obstacles in different places), and one search over
        all their orders costs exponentially many regressed goals; served one after the other they
        cost a short search each. When that fails (a request needs another to come later), the
        whole goal is planned in one search.
        """
        start = frozenset(agent.beliefs)
        # a merged request was achieved on the way to the agent's own goal: it stays with it
        own = agent.own_goal.union(*(effect for mid, effect in agent.requested if mid in agent.merged))
        effects = [frozenset(effect) - own for mid, effect in agent.requested if mid not in agent.merged]
        segments = [e for e in dict.fromkeys(effects) if e]
        if not segments:
            return self._pma_run(agent, start, agent.goal(), record)
        state, kept = start, frozenset[Event]()
        steps: list[PlannedStep] = []
        expansions = 0
        result: PMAResult | None = None
        for events in [*segments, own]:
            kept |= events
            result = self._pma_run(agent, state, kept, record)
            expansions += result.expansions
            if not result.found:
                return self._pma_run(agent, start, agent.goal(), record)
            steps.extend(result.steps)
            for step in result.steps:
                state = apply(state, step.action)
        assert result is not None
        return PMAResult(
            True,
            tuple(steps),
            f"{agent.name} has a plan of {counted(len(steps), 'step')}, one request at a "
            f"time ({counted(expansions, 'regressed goal')} expanded)",
            expansions,
            result.trace_id,
        )

    def _s_step(
        self, agent: Member, steps: tuple[PlannedStep, ...], parent: int
    ) -> tuple[tuple[Executed, ...], tuple[Request, ...]] | None:
        """Execute the plan mentally; None when path feedback changed what the agent knows."""
        pose = self.world.agent(agent.name).position
        # where the agent faces: it carries from one move to the next, and is free again only
        # after a stop (a skill or a wait) by an agent that can turn in place
        heading: float | None = None
        removed: set[str] = set()
        executed: list[Executed] = []
        requests: list[Request] = []
        revised = False
        for planned in steps:
            action = planned.action
            try:
                levels = expand(agent.kb, action, planned.meaning, types=agent.graph)
            except ValueError as error:
                agent.excluded[action.key] = str(error)
                return None
            record = self.trace.add(
                "s_step",
                f"{agent.name} executes {action.label()}",
                parent=parent,
                agent=agent.name,
                action=action.action,
                args=dict(action.bindings),
                activation_path=[level.label for level in levels],
            )
            if planned.mode == "message":
                action = self._soonest_helper(agent, action, planned.helper or action.actor)
                helper = action.actor
                effect = tuple(sorted((e for e in action.add if helper not in e), key=sorted)) or tuple(
                    sorted(action.add, key=sorted)
                )
                requests.append(
                    Request(
                        agent.name,
                        helper,
                        action,
                        effect,
                        self._why(agent, effect),
                        self._known_about(agent, effect, helper),
                    )
                )
                executed.append(Executed(planned, "wait", "wait"))
                removed |= self._gone(agent, effect)
                if agent.params.turn_in_place:
                    heading = None
                continue
            operators = [level.operator for level in levels if level.operator is not None]
            paths = [op for op in operators if op.kind == "path"]
            if not paths:
                label = operator_label(operators[0]) if operators else f"skill {action.action}"
                gone = self._removed_by(action)
                removed |= gone
                executed.append(Executed(planned, "skill", label, removes=frozenset(gone)))
                if agent.params.turn_in_place:
                    heading = None
                continue
            place = self._target_place(agent, action)
            if place is None:
                agent.excluded[action.key] = f"{action.label()} names no place {agent.name} could move to"
                return None
            try:
                target = target_of(agent.kb, place)
            except ValueError as error:
                agent.excluded[action.key] = str(error)
                return None
            settings = PlannerSettings.from_operator(paths[0])
            removed_ids = self.ops.ids_of(removed)
            outcome = self._move(agent, pose, target, settings, removed_ids, heading)
            op_record = self.trace.add(
                "operator",
                f"{outcome.settings.label()} to {quote_name(place)}: {outcome.status}",
                parent=record,
                agent=agent.name,
                **outcome.trace_data(),
            )
            if outcome.ok:
                if self._relax_conditions(agent, action, pose, removed_ids, target):
                    revised = True  # the next plan does without the removals this move never needed
                executed.append(Executed(planned, "move", outcome.settings.label(), outcome, place))
                pose = outcome.points[-1]
                heading = _final_heading(outcome.points, heading)
                continue
            if outcome.status == "blocked" and agent.prefer:
                outcome = self._prefer_removed_anyway(agent, outcome, pose, removed_ids, target)
            self._feedback(agent, action, outcome, place, target, pose, removed_ids, op_record, heading)
            revised = True
            if outcome.status == "blocked" and action.key not in agent.excluded:
                # go on as if the blocking obstacles were gone (the next plan makes sure they are),
                # so that one S-step gathers the feedback of every later move too
                opened = removed_ids | {b.id for b in outcome.blocking}
                retry = self._move(agent, pose, target, settings, opened, heading)
                if retry.ok:
                    removed |= {b.name for b in outcome.blocking if b.name is not None}
                    pose = retry.points[-1]
                    heading = _final_heading(retry.points, heading)
                    continue
            return None
        if revised:
            return None
        return tuple(executed), tuple(requests)

    def _move(
        self,
        agent: Member,
        pose: tuple[float, float],
        target: Target,
        settings: PlannerSettings,
        removed: frozenset[int],
        heading: float | None,
    ) -> PathOutcome:
        """The path operator run for the agent: its angle ladder, the obstacle types it may be
        told are in the way, and where it faces."""
        return self.ops.plan(
            pose,
            target,
            settings,
            removed=removed,
            ladder=agent.params.angle_ladder,
            destroyable_types=self.destroyable[agent.name],
            start_heading=heading,
        )

    def _target_place(self, agent: Member, action: GroundAction) -> str | None:
        """Where a move takes its actor: the new event with the actor and a place."""
        for fact in sorted(action.add - action.pre, key=sorted):
            if action.actor in fact:
                for name in sorted(fact - {action.actor}):
                    if name in agent.kb and agent.kb.sign(name).geometry() is not None:
                        return name
        return None

    def _removed_by(self, action: GroundAction) -> set[str]:
        """Obstacles a skill removes: a fact about the obstacle is consumed, a new one produced."""
        names = {o.name for o in self.workspace.obstacles if o.name is not None and o.type is not None}
        consumed = {n for fact in action.delete for n in fact if n in names}
        produced = {n for fact in action.add - action.pre for n in fact if n in names}
        return consumed & produced

    def _gone(self, agent: Member, events: Iterable[Event]) -> set[str]:
        names = {o.name for o in self.workspace.obstacles if o.name is not None and o.type is not None}
        gone = set()
        for fact in events:
            for name in fact & names:
                removal = removal_for(agent.kb, agent.graph, name) if name in agent.kb else None
                if removal is not None and gone_event(removal, name) == fact:
                    gone.add(name)
        return gone

    def _known_about(self, agent: Member, effect: Iterable[Event], helper: str) -> frozenset[Event]:
        """The agent's beliefs about the non-member signs of ``effect`` (where an obstacle stands),
        without the effect itself: what a request carries to its receiver."""
        effect = frozenset(effect)
        names = {name for fact in effect for name in fact} - self.names
        return frozenset(
            fact for fact in agent.beliefs if fact not in effect and fact & names and not fact & self.names
        )

    def _why(self, agent: Member, effect: Iterable[Event]) -> str:
        causes = [agent.causes[e] for e in effect if e in agent.causes]
        if causes:
            return "; ".join(dict.fromkeys(causes))
        return f"{agent.name} needs {events_text(effect)} for its goal"


def _final_heading(points: tuple[tuple[float, float], ...], before: float | None) -> float | None:
    """The direction (degrees) of a path's last section; ``before`` when the path does not move."""
    for (x0, y0), (x1, y1) in zip(reversed(points[:-1]), reversed(points[1:])):
        if (x0, y0) != (x1, y1):
            return math.degrees(math.atan2(y1 - y0, x1 - x0))
    return before


def plan_coalition(world: World, *, trace: Trace | None = None, conflict_free: bool = True) -> CoalitionResult:
    """Plan the coalition's behaviour for ``world`` and simulate the common plan.

    Parameters
    ----------
    world : World
        The loaded ``.sign`` model (agents, workspace, goal).
    trace : Trace, optional
        Where the records go (a new one when None).
    conflict_free : bool
        Schedule the common plan so that no two robots' discs ever overlap (own goal spots,
        safe-interval timing: :func:`engine.schedule.schedule`), and simulate it with robot-robot
        conflicts checked. False keeps the plan as the members planned it, checked against the
        obstacles only.

    Returns
    -------
    CoalitionResult
        ``success`` with every agent's steps, the messages, the common plan DAG and the
        simulation report; or ``success`` False with the ``reason`` (no plan, cyclic waits, a
        failed simulation check).

    Raises
    ------
    ValueError
        When the world has no workspace or an agent's cognitive parameter is invalid.

    Examples
    --------
    >>> import signlang
    >>> result = plan_coalition(signlang.load(["examples/relocation.sign"]))  # doctest: +SKIP
    >>> result.success, result.destroyed  # doctest: +SKIP
    (True, ('obstacle 2', 'obstacle 1'))
    """
    trace = trace if trace is not None else Trace()
    with collector_paused():
        result = _plan_coalition(world, trace)
        if not conflict_free or not result.success:
            return result
        scheduled = schedule(world, result)
        report = scheduled.simulation
        trace.add(
            "simulation",
            "the conflict-free schedule passes the simulation"
            if scheduled.success
            else f"no conflict-free schedule: {scheduled.reason}",
            ok=scheduled.success,
            problems=list(report.problems) if report is not None else [],
            makespan=json_number(report.makespan) if report is not None else 0.0,
        )
        return scheduled


def _plan_coalition(world: World, trace: Trace) -> CoalitionResult:
    run = _Run(world, trace)
    root = trace.add("run", f"plan the coalition {', '.join(world.agent_names)}", agents=list(world.agent_names))
    run.rounds = 1
    first = trace.add("round", "round 1: every member plans", parent=root, number=1)
    for agent in run.agents.values():
        run.plan_agent(agent, first)
    for agent in run.agents.values():
        run.send_requests(agent, first)
    limit = 4 * len(run.agents) * (len(run.workspace.obstacles) + 2)
    overflow = False
    record = first
    sharing = len(run.agents) * (len(run.workspace.obstacles) + 1)
    while True:
        while run.queue and not overflow:
            if len(run.messages) > limit:
                overflow = True
                break
            run.rounds += 1
            batch, run.queue = run.queue, []
            record = trace.add(
                "round",
                f"round {run.rounds}: {counted(len(batch), 'message')} delivered",
                parent=root,
                number=run.rounds,
            )
            groups: dict[str, list[MessageState]] = {}
            for message in batch:
                groups.setdefault(message.request.helper, []).append(message)
            for receiver in world.agent_names:
                if receiver in groups:
                    run.deliver(groups[receiver], record)
            if not run.queue:
                run.cancel_obsolete(record)
        if not overflow and sharing > 0 and (run.share_removals(record) or run.reuse_removals(record)):
            sharing -= 1
            continue
        common = common_plan(run)
        if (
            overflow
            or not common.cycle
            or len(run.messages) > limit
            or not run.withdraw(common.cycle, common.cycle_messages, record)
        ):
            break
    return assemble(run, root, "the members kept asking each other (message limit reached)" if overflow else "", common)


__all__ = ["plan_coalition"]
