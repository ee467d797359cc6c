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
  every request becomes a ``wait`` at the point of the plan that needs it; a networkx DAG with the
  edges sender's message -> message -> receiver's achieving step -> sender's wait. Cyclic waits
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

import copy
import itertools
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace

import networkx as nx
import shapely

from engine.ground import GroundAction, key_matches
from engine.params import CognitiveParameters, parameters_of
from engine.pathops import (
    BlockingObstacle,
    PathOperators,
    PathOutcome,
    PlannerSettings,
    Target,
    destroyable_types,
    gone_event,
    obstacle_facts,
    removal_for,
    target_of,
)
from engine.pma import PlannedStep, Planner, PMAResult, apply, expand, operator_label
from engine.recognition import Recognizer, record_recognition, recognize_obstacle
from engine.result import CoalitionResult, Message, PlanStep
from engine.simulate import SKILL_SECONDS, agent_speed, simulate
from engine.trace import Trace
from engine.worldgrid import workspace_of
from kb import Circle, KnowledgeBase, Point, Polygon, Significance, Variable, World
from kb.gcpause import collector_paused
from kb.graph import SignGraph
from kb.situations import Event, format_event, quote_name

ActionKey = tuple[str, tuple[tuple[str, str], ...]]

# regressed goals a PMA run may expand looking for a plan without requests (see _Agent.ask_tiers)
OWN_PLAN_BUDGET = 100


def _events_text(events: Iterable[Event]) -> str:
    return " and ".join(f"{{{format_event(e)}}}" for e in sorted(events, key=sorted))


def _situation_data(events: Iterable[Event]) -> list[list[str]]:
    return sorted(sorted(e) for e in events)


@dataclass(frozen=True)
class _Executed:
    """One step of an agent's plan after the S-step."""

    planned: PlannedStep
    kind: str                      # move | skill | wait (a request)
    operator: str
    outcome: PathOutcome | None = None
    place: str | None = None
    removes: frozenset[str] = frozenset()


@dataclass(frozen=True)
class _Request:
    """A communication step of a plan: ask ``helper`` for ``effect`` (inverse Xi)."""

    sender: str
    helper: str
    action: GroundAction
    effect: tuple[Event, ...]
    reason: str
    # what the sender knows of the signs in the effect (an obstacle's place): the receiver may
    # never have seen them, and it plans from its own beliefs (the paper's communication: the
    # sender's signs become the receiver's)
    facts: frozenset[Event] = frozenset()

    @property
    def key(self) -> tuple[str, str, ActionKey]:
        return (self.sender, self.helper, self.action.key)


@dataclass
class _MessageState:
    id: int
    request: _Request
    accepted: bool | None = None
    answer: str = ""
    trace_id: int | None = None
    merged: bool = False


@dataclass
class _Agent:
    """Mutable planning state of one member during one run (never shared between runs)."""

    name: str
    kb: KnowledgeBase
    graph: SignGraph
    recognizer: Recognizer
    params: CognitiveParameters
    planner: Planner
    beliefs: set[Event]
    own_goal: frozenset[Event]
    requested: list[tuple[int, tuple[Event, ...]]] = field(default_factory=list)
    extra: dict[ActionKey, frozenset[Event]] = field(default_factory=dict)
    excluded: dict[ActionKey, str] = field(default_factory=dict)
    causes: dict[Event, str] = field(default_factory=dict)
    plan: tuple[_Executed, ...] | None = None
    requests: tuple[_Request, ...] = ()
    failure: str = ""
    runs: int = 0
    # The A-step's own meaning first: requests are left out in tiers, each dropped only when
    # planning without it fails: first every request, then those for what the agent can do itself.
    ask_tiers: tuple[frozenset[ActionKey], ...] = ()
    # obstacle ids other members remove anyway: a blocked move prefers them to new removals
    prefer: frozenset[int] = frozenset()

    def goal(self) -> frozenset[Event]:
        events = set(self.own_goal)
        for _, effect in self.requested:
            events.update(effect)
        return frozenset(events)

    def require(self, key: ActionKey, events: frozenset[Event]) -> None:
        """Path feedback: the ground action ``key`` (or every one it matches) needs ``events``."""
        known = self.extra.get(key)
        self.extra[key] = events if known is None else known | events

    def achiever(self, fact: Event) -> int | None:
        """The index of the first step of its plan (not a wait) that makes ``fact`` true."""
        return next((i for i, step in enumerate(self.plan or ())
                     if step.kind != "wait" and fact in step.planned.action.add), None)

    def achieves(self, fact: Event) -> bool:
        return self.achiever(fact) is not None


class _Run:
    """One coalition run: the agents, the path operators, the messages, the trace."""

    def __init__(self, world: World, trace: Trace) -> None:
        self.world = world
        self.trace = trace
        self.workspace = workspace_of(world)
        self.ops = PathOperators(self.workspace)
        self.names = frozenset(world.agent_names)
        self.order = {name: i for i, name in enumerate(world.agent_names)}
        self.messages: list[_MessageState] = []
        self.queue: list[_MessageState] = []
        self.pma_calls = 0
        self.pma_expansions = 0
        self.rounds = 0
        observed = {frozenset((spec.name, spec.start)) for spec in world.agents}
        observed.update(world.facts)
        self.observed = frozenset(observed)
        self.agents: dict[str, _Agent] = {}
        for spec in world.agents:
            kb = world.knowledge_base(spec.name)
            graph = SignGraph.of_kb(kb)
            params = parameters_of(spec)
            nowhere = _moves_to_nowhere(kb, graph, spec.name)
            self.agents[spec.name] = _Agent(
                name=spec.name,
                kb=kb,
                graph=graph,
                recognizer=Recognizer(kb, types=_AgentTypes(graph, spec.name)),
                params=params,
                planner=Planner(kb, agents=self.names, params=params, types=graph, never=nowhere),
                beliefs=set(self.observed),
                own_goal=self._own_goal(spec.name),
                excluded=dict.fromkeys(nowhere, ""),
                ask_tiers=_ask_tiers(kb, graph, spec.name, world.agent_names),
            )
        self.destroyable = {name: destroyable_types(a.kb, a.graph, self.workspace) for name, a in self.agents.items()}
        self.replan_limit = 2 * len(self.workspace.obstacles) + 8
        self._targets: dict[tuple[str, object], Target] = {}
        self._under: dict[Polygon, frozenset[int]] = {}
        self._pocketed: set[tuple[str, str, tuple[tuple[str, str], ...]]] = set()
        self._regions: dict[str, dict[str, frozenset[int]]] = {}
        self._opens: dict[tuple[object, ...], bool] = {}
        self._reused: set[tuple[str, ActionKey]] = set()

    def _own_goal(self, agent: str) -> frozenset[Event]:
        mine = set()
        first = self.world.agent_names[0] if self.world.agents else None
        for fact in self.world.goal:
            members = [n for n in self.world.agent_names if n in fact]
            owner = members[0] if members else first
            if owner == agent:
                mine.add(fact)
        return frozenset(mine)

    # ---- planning one agent ----------------------------------------------------------------

    def plan_agent(self, agent: _Agent, parent: int | None) -> bool:
        """PMA + S-step until the plan survives its path operators; False with ``failure`` set."""
        record = self.trace.add(
            "agent", f"{agent.name} plans for {_events_text(agent.goal())}", parent=parent,
            agent=agent.name, start=_situation_data(agent.beliefs), goal=_situation_data(agent.goal()),
        )
        for _ in range(self.replan_limit):
            result = self._pma(agent, record)
            while not result.found and agent.ask_tiers:
                allowed = "what it cannot do" if len(agent.ask_tiers) > 1 else "what it could also do itself"
                agent.ask_tiers = agent.ask_tiers[1:]
                self.trace.add("failure", f"{agent.name} finds no plan on its own ({result.reason}): it may ask "
                                          f"others for {allowed}", parent=record, agent=agent.name,
                               reason=result.reason)
                result = self._pma(agent, record)
            if not result.found:
                reasons = [result.reason, *dict.fromkeys(r for r in agent.excluded.values() if r)]
                agent.failure = "; ".join(r for r in reasons if r)
                self.trace.add("failure", f"{agent.name} finds no plan: {agent.failure}", parent=record,
                               agent=agent.name, reason=agent.failure)
                return False
            outcome = self._s_step(agent, result.steps, result.trace_id if result.trace_id is not None else record)
            if outcome is not None:
                agent.plan, agent.requests = outcome
                agent.failure = ""
                return True
        agent.failure = f"{agent.name} gave up after {self.replan_limit} re-plans after path feedback"
        self.trace.add("failure", agent.failure, parent=record, agent=agent.name, reason=agent.failure)
        return False

    def _pma_run(self, agent: _Agent, start: frozenset[Event], goal: frozenset[Event], record: int) -> PMAResult:
        agent.runs += 1
        excluded = frozenset(agent.excluded).union(*agent.ask_tiers[:1])
        planner = agent.planner
        if agent.ask_tiers:
            # an own plan is looked for within a small budget: beyond it, asking is the way (a
            # search that must fail to prove no own plan exists can cost 100x a plan with help)
            planner = copy.copy(planner)
            planner.params = replace(agent.params, max_expansions=min(OWN_PLAN_BUDGET, agent.params.max_expansions))
        result = planner.plan(
            start, goal, extra_conditions=agent.extra, excluded=excluded, trace=self.trace,
            parent=record, iteration=agent.runs,
        )
        self.pma_calls += 1
        self.pma_expansions += result.expansions
        return result

    def _pma(self, agent: _Agent, record: int) -> PMAResult:
        """The agent's plan for its goal: PMA on the whole goal, or, when members asked it for
        effects, one PMA run per request (in the order they came) and then its own goal, each from
        where the plan so far leaves it and keeping what the plan achieved so far.

        Requests are independent in general (obstacles in different places), and one search over
        all their orders costs exponentially many regressed goals; served one after the other they
        cost a short search each. When that fails (a request needs another to come later), the
        whole goal is planned in one search.
        """
        start = frozenset(agent.beliefs)
        effects = [frozenset(effect) - agent.own_goal for _, effect in agent.requested]
        segments = [e for e in dict.fromkeys(effects) if e]
        if not segments:
            return self._pma_run(agent, start, agent.goal(), record)
        state, kept = start, frozenset()
        steps: list[PlannedStep] = []
        expansions = 0
        result: PMAResult | None = None
        for events in [*segments, agent.own_goal]:
            kept |= events
            result = self._pma_run(agent, state, kept, record)
            expansions += result.expansions
            if not result.found:
                return self._pma_run(agent, start, agent.goal(), record)
            steps.extend(result.steps)
            for step in result.steps:
                state = apply(state, step.action)
        assert result is not None
        return PMAResult(True, tuple(steps), f"{agent.name} has a plan of {len(steps)} step(s), one request at a "
                                             f"time ({expansions} regressed goals expanded)", expansions,
                         result.trace_id)

    def _s_step(self, agent: _Agent, steps: tuple[PlannedStep, ...],
                parent: int) -> tuple[tuple[_Executed, ...], tuple[_Request, ...]] | None:
        """Execute the plan mentally; None when path feedback changed what the agent knows."""
        pose = self.world.agent(agent.name).position
        removed: set[str] = set()
        executed: list[_Executed] = []
        requests: list[_Request] = []
        revised = False
        for planned in steps:
            action = planned.action
            try:
                levels = expand(agent.kb, action, planned.meaning, types=agent.graph)
            except ValueError as error:
                agent.excluded[action.key] = str(error)
                return None
            record = self.trace.add(
                "s_step", f"{agent.name} executes {action.label()}", parent=parent, agent=agent.name,
                action=action.action, args=dict(action.bindings),
                activation_path=[level.label for level in levels],
            )
            if planned.mode == "message":
                action = self._soonest_helper(agent, action, planned.helper or action.actor)
                helper = action.actor
                effect = tuple(sorted((e for e in action.add if helper not in e), key=sorted)) or tuple(
                    sorted(action.add, key=sorted))
                requests.append(_Request(agent.name, helper, action, effect, self._why(agent, effect),
                                         self._known_about(agent, effect, helper)))
                executed.append(_Executed(planned, "wait", "wait"))
                removed |= self._gone(agent, effect)
                continue
            operators = [level.operator for level in levels if level.operator is not None]
            paths = [op for op in operators if op.kind == "path"]
            if not paths:
                label = operator_label(operators[0]) if operators else f"skill {action.action}"
                gone = self._removed_by(action)
                removed |= gone
                executed.append(_Executed(planned, "skill", label, removes=frozenset(gone)))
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
            outcome = self.ops.plan(pose, target, settings, removed=removed_ids, ladder=agent.params.angle_ladder,
                                    destroyable_types=self.destroyable[agent.name])
            op_record = self.trace.add(
                "operator", f"{outcome.settings.label()} to {quote_name(place)}: {outcome.status}",
                parent=record, agent=agent.name, **outcome.trace_data(),
            )
            if outcome.ok:
                executed.append(_Executed(planned, "move", outcome.settings.label(), outcome, place))
                pose = outcome.points[-1]
                continue
            if outcome.status == "blocked" and agent.prefer:
                outcome = self._prefer_removed_anyway(agent, outcome, pose, removed_ids, target)
            self._feedback(agent, action, outcome, place, target, pose, removed_ids, op_record)
            revised = True
            if outcome.status == "blocked" and action.key not in agent.excluded:
                # go on as if the blocking obstacles were gone (the next plan makes sure they are),
                # so that one S-step gathers the feedback of every later move too
                opened = removed_ids | {b.id for b in outcome.blocking}
                retry = self.ops.plan(pose, target, settings, removed=opened, ladder=agent.params.angle_ladder,
                                      destroyable_types=self.destroyable[agent.name])
                if retry.ok:
                    removed |= {b.name for b in outcome.blocking if b.name is not None}
                    pose = retry.points[-1]
                    continue
            return None
        if revised:
            return None
        return tuple(executed), tuple(requests)

    def _prefer_removed_anyway(self, agent: _Agent, outcome: PathOutcome, pose: tuple[float, float],
                               removed_ids: frozenset[int], target: Target) -> PathOutcome:
        """A blocked move's blocking set replaced by the smallest set of obstacles other members
        remove anyway that opens the way too (when one of at most three does): no new removal."""
        anyway = sorted(agent.prefer - removed_ids)
        opened = self.ops.component(pose, None, removed_ids | frozenset(anyway))
        if opened is None or not self.ops.touches_component(opened, target):
            return outcome
        for size in range(1, min(3, len(anyway)) + 1):
            for subset in itertools.combinations(anyway, size):
                region = self.ops.component(pose, None, removed_ids | frozenset(subset))
                if region is not None and self.ops.touches_component(region, target):
                    return replace(outcome, blocking=tuple(self._seen(i) for i in subset))
        return outcome

    def _seen(self, obstacle_id: int) -> BlockingObstacle:
        """A workspace obstacle as a path operator reports it: its cells and their centres."""
        grid = self.ops.grid()
        width = grid.blocked.shape[1]
        obstacle = next(o for o in self.workspace.obstacles if o.id == obstacle_id)
        cells = tuple((int(c % width), int(c // width)) for c in sorted(grid.obstacle_cells[obstacle_id]))
        return BlockingObstacle(obstacle_id, obstacle.name, obstacle.type, cells,
                                tuple(self.workspace.center_of(c) for c in cells))

    def _target_place(self, agent: _Agent, action: GroundAction) -> str | None:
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

    def _gone(self, agent: _Agent, events: Iterable[Event]) -> set[str]:
        names = {o.name for o in self.workspace.obstacles if o.name is not None and o.type is not None}
        gone = set()
        for fact in events:
            for name in fact & names:
                removal = removal_for(agent.kb, agent.graph, name) if name in agent.kb else None
                if removal is not None and gone_event(removal, name) == fact:
                    gone.add(name)
        return gone

    def _known_about(self, agent: _Agent, effect: Iterable[Event], helper: str) -> frozenset[Event]:
        """The agent's beliefs about the non-member signs of ``effect`` (where an obstacle stands),
        without the effect itself: what a request carries to its receiver."""
        effect = frozenset(effect)
        names = {name for fact in effect for name in fact} - self.names
        return frozenset(fact for fact in agent.beliefs
                         if fact not in effect and fact & names and not fact & self.names)

    def _why(self, agent: _Agent, effect: Iterable[Event]) -> str:
        causes = [agent.causes[e] for e in effect if e in agent.causes]
        if causes:
            return "; ".join(dict.fromkeys(causes))
        return f"{agent.name} needs {_events_text(effect)} for its goal"

    def _recognise(self, agent: _Agent, blocking: object, parent: int) -> str | None:
        recognition = recognize_obstacle(agent.recognizer, blocking.points, blocking.type,  # type: ignore[attr-defined]
                                         threshold=agent.params.recognition_threshold)
        record_recognition(self.trace, recognition, parent=parent, agent=agent.name)
        for name in recognition.names():
            if removal_for(agent.kb, agent.graph, name) is not None:
                return name
        return None

    def _feedback(self, agent: _Agent, action: GroundAction, outcome: PathOutcome, place: str, target: Target,
                  pose: tuple[float, float], removed_ids: frozenset[int], parent: int) -> None:
        where = quote_name(place)
        if outcome.status == "blocked":
            learned = False
            names = []
            gone_of: dict[int, Event] = {}
            for blocking in outcome.blocking:
                sign = self._recognise(agent, blocking, parent)
                label = quote_name(sign or blocking.name or f"#{blocking.id}")
                names.append(label)
                if sign is None:
                    agent.excluded[action.key] = (f"{agent.name}'s path to {where} is blocked by {label}, which it "
                                                  "does not recognise as an obstacle anyone can remove")
                    learned = True
                    continue
                removal = removal_for(agent.kb, agent.graph, sign)
                assert removal is not None
                facts = obstacle_facts(agent.kb, agent.graph, removal, sign)
                gone = gone_event(removal, sign)
                gone_of[blocking.id] = gone
                conditions = agent.extra.get(action.key, frozenset())
                if gone not in conditions or not facts <= agent.beliefs:
                    agent.beliefs |= facts
                    agent.extra[action.key] = conditions | {gone}
                    agent.causes.setdefault(gone, f"{agent.name}'s path to {where} is blocked by {quote_name(sign)}")
                    learned = True
            if not learned:
                agent.excluded[action.key] = f"{agent.name}'s path to {where} stays blocked by {', '.join(names)}"
            elif action.key in agent.extra:
                self._pocket_conditions(agent, action, place, parent)
                self._share_feedback(agent, action, pose, removed_ids, target, parent)
                self._share_targets(agent, action, place, pose, removed_ids, gone_of)
            return
        if outcome.status == "unreachable":
            detail = self.ops.plan(pose, target, outcome.settings, removed=removed_ids, destroyable_types=None)
            allowed = self.destroyable[agent.name]
            stuck = [b for b in detail.blocking if allowed is not None and b.type not in allowed]
            if detail.status == "blocked" and stuck:
                named = [quote_name(self._recognise(agent, b, parent) or b.name or f"#{b.id}") for b in stuck]
                types = sorted({str(b.type) for b in stuck})
                agent.excluded[action.key] = (
                    f"{agent.name} cannot reach {where}: {', '.join(named)} (type {', '.join(types)}) "
                    f"{'blocks' if len(named) == 1 else 'block'} the way and no member can remove "
                    f"{'that type' if len(types) == 1 else 'those types'}")
            else:
                agent.excluded[action.key] = (f"{agent.name} cannot reach {where} even if every destroyable obstacle "
                                              "were removed")
            self._exclude_unreachable(agent, action, place, pose)
            return
        if outcome.status == "angle":
            tried = ", ".join(f"{a:g}" for a in outcome.tried_alphas)
            agent.excluded[action.key] = (f"{agent.name} cannot make the turns to reach {where}: no path within "
                                          f"the angle limit (tried alpha {tried} deg)")
            return
        agent.excluded[action.key] = f"{agent.name} finds no path to {where}: {outcome.status} ({outcome.message})"

    def _place_target(self, name: str, geometry: Point | Circle | Polygon) -> Target:
        """The move target of a place sign (cached: building a polygon's target costs a centroid)."""
        target = self._targets.get((name, geometry))
        if target is None:
            target = Target.of_geometry(name, geometry)
            self._targets[(name, geometry)] = target
        return target

    def _obstacles_under(self, geometry: Polygon) -> frozenset[int]:
        """Typed obstacles standing on a polygon place (static for a run, so cached)."""
        there = self._under.get(geometry)
        if there is None:
            area = shapely.Polygon(geometry.vertices)
            there = frozenset(o.id for o in self.workspace.obstacles
                              if o.type is not None and o.polygon.intersection(area).area > 0)
            self._under[geometry] = there
        return there

    def _opens_way(self, geometry: Polygon, pose: tuple[float, float], removed_ids: frozenset[int],
                   target: Target) -> bool:
        there = self._obstacles_under(geometry)
        if not there:
            return False
        # removing more obstacles only merges free regions: the answer depends on the region the
        # pose is in, not on the pose
        here = self.ops.component(pose, None, removed_ids)
        key = (geometry, removed_ids, here[1] if here is not None else None, target)
        opens = self._opens.get(key)
        if opens is None:
            region = self.ops.component(pose, None, removed_ids | there)
            opens = self._opens[key] = region is not None and self.ops.touches_component(region, target)
        return opens

    def _learn_obstacle(self, agent: _Agent, obstacle_id: int, parent: int) -> tuple[str, Event] | None:
        """Recognise a workspace obstacle from its cells as the agent would see it; when it is a sign
        some action removes, its facts join the agent's beliefs. Returns the sign and its "gone"
        event, or None."""
        sign = self._recognise(agent, self._seen(obstacle_id), parent)
        if sign is None:
            return None
        removal = removal_for(agent.kb, agent.graph, sign)
        assert removal is not None
        agent.beliefs |= obstacle_facts(agent.kb, agent.graph, removal, sign)
        return sign, gone_event(removal, sign)

    def _pocket_regions(self, agent: _Agent) -> dict[str, frozenset[int]]:
        """The free regions of :meth:`PathOperators.pockets` each place sign of the agent touches
        (static for a run, so cached per agent)."""
        cached = self._regions.get(agent.name)
        if cached is not None:
            return cached
        labels, _ = self.ops.pockets()
        regions: dict[str, frozenset[int]] = {}
        self._regions[agent.name] = regions
        for name in sorted(agent.kb.by_name):
            geometry = agent.kb.sign(name).geometry()
            if geometry is None:
                continue
            if isinstance(geometry, (Point, Circle)):
                if not self.workspace.contains_point(geometry.x, geometry.y):
                    continue
                x, y = self.workspace.cell_of(geometry.x, geometry.y)
                if isinstance(geometry, Point):
                    regions[name] = frozenset({int(labels[y, x])}) - {0}
                    continue
            regions[name] = self.ops.touched_labels(labels, self._place_target(name, geometry))
        return regions

    def _pocket_conditions(self, agent: _Agent, action: GroundAction, place: str, parent: int) -> None:
        """After the first blocked move of a kind, make every move into or out of a pocket (a free
        region with a single obstacle as its way out, :meth:`PathOperators.pockets`) need that
        obstacle gone: a necessary condition, so PMA stops trying detours through other pockets
        one at a time. Done once per agent and move bindings other than the two places."""
        own = _source_variables(action)
        target_var = next((v for v, value in action.bindings if value == place), None)
        if len(own) != 1 or target_var is None or target_var == own[0]:
            return
        variable = own[0]
        rest = tuple((v, value) for v, value in action.bindings if v not in (variable, target_var))
        if (agent.name, action.action, rest) in self._pocketed:
            return
        self._pocketed.add((agent.name, action.action, rest))
        _, single = self.ops.pockets()
        if not single:
            return
        regions = self._pocket_regions(agent)
        for label, obstacle_id in sorted(single.items()):
            recognised = self._learn_obstacle(agent, obstacle_id, parent)
            if recognised is None:
                continue
            sign, gone = recognised
            inside = [n for n, r in regions.items() if r == {label}]
            outside = [n for n, r in regions.items() if r and label not in r]
            if not inside or not outside:
                continue
            agent.causes.setdefault(gone, f"{quote_name(sign)} closes the only way into or out of "
                                          f"{', '.join(quote_name(n) for n in inside)}")
            needs = frozenset({gone})
            for start, end in [*((a, b) for a in inside for b in outside), *((a, b) for a in outside for b in inside)]:
                agent.require(_rebound(action, {variable: start, target_var: end}), needs)

    def _share_feedback(self, agent: _Agent, action: GroundAction, pose: tuple[float, float],
                        removed_ids: frozenset[int], target: Target, parent: int) -> None:
        """Give the blocked move's new conditions to the same move from every other place in the
        agent's free region, to the blocked target and to every other target on its side.

        The blocking obstacles depend on the region the move starts in and on the free regions
        around the target, not on the exact places: a target whose surroundings lie in the free
        regions around the blocked target (none of them the start's) is reached through the same
        obstacles (the goal circle and a place next to it). PMA need not rediscover them one
        ground move at a time; a path is still planned, and fed back, for each move it chooses.
        A polygon place of the region where obstacles stand whose removal alone opens the way (a
        gap in a barrier) gives its moves to those targets the condition that these are gone
        instead: from there, that is the way through.
        """
        own = _source_variables(action)
        component = self.ops.component(pose, None, removed_ids)
        if len(own) != 1 or component is None:
            return
        variable, conditions = own[0], agent.extra[action.key]
        labels, label = component
        # feedback found with obstacles already (mentally) removed holds for starts that are in
        # the pose's region without those removals too: others only share that state by chance
        base = self.ops.component(pose, None, ()) if removed_ids else component
        if base is None:
            return
        base_labels, base_label = base
        target_var = next((v for v, value in action.bindings if value == target.place and v != variable), None)
        side = self.ops.touched(target, removed_ids) - {label}
        starts = [dict(action.bindings)[variable]]
        ends = [target.place]
        doors: dict[str, frozenset[int]] = {}
        for name in sorted(agent.kb.by_name):
            geometry = agent.kb.sign(name).geometry()
            if geometry is None:
                continue
            if isinstance(geometry, (Point, Circle)) and not self.workspace.contains_point(geometry.x, geometry.y):
                continue
            place = self._place_target(name, geometry)
            touched = self.ops.touched(place, removed_ids)
            # (a target next to several free regions, e.g. between two obstacles, says nothing
            # about which of them the blocking set opens: its feedback stays its own)
            if target_var is not None and name != target.place and touched and label not in touched \
                    and len(side) == 1 and touched <= side:
                ends.append(name)
            if isinstance(geometry, (Point, Circle)):
                x, y = self.workspace.cell_of(geometry.x, geometry.y)
                if labels[y, x] != label or base_labels[y, x] != base_label:
                    continue
            elif label not in touched or (removed_ids and base_label not in self.ops.touched(place, ())):
                # a polygon place is reached from next to it: from this region if it borders it
                continue
            elif self._opens_way(geometry, pose, removed_ids, target):
                # it is where an obstacle stands whose removal alone opens the way: a move from
                # there comes after that removal, and must not inherit this feedback
                doors[name] = self._obstacles_under(geometry) - removed_ids
                continue
            if name not in starts:
                starts.append(name)
        for start in starts:
            for end in ends:
                key = _rebound(action, {variable: start, target_var: end} if target_var else {variable: start})
                if key != action.key:
                    agent.require(key, conditions)
        for start, ids in sorted(doors.items()):
            learned = [self._learn_obstacle(agent, i, parent) for i in sorted(ids)]
            if not ids or any(item is None for item in learned):
                continue
            gone = frozenset(item[1] for item in learned if item is not None)
            for end in ends:
                key = _rebound(action, {variable: start, target_var: end} if target_var else {variable: start})
                if key != action.key:
                    agent.require(key, gone)

    def _share_targets(self, agent: _Agent, action: GroundAction, place: str, pose: tuple[float, float],
                       removed_ids: frozenset[int], gone_of: Mapping[int, Event]) -> None:
        """The other side of :meth:`_share_feedback`: the same move to every other place outside the
        agent's free region gets, as conditions, the smallest subset of the blocking obstacles whose
        removal lets the region reach it (an agent in a pocket needs its door gone whatever the
        destination). Conditions stay sound: a path is still planned, and fed back, for each move."""
        target_var = next((v for v, value in action.bindings if value == place), None)
        here = self.ops.component(pose, None, removed_ids)
        if target_var is None or here is None or not gone_of:
            return
        ids = sorted(gone_of)
        subsets = [frozenset(c) for size in range(1, len(ids) + 1) for c in itertools.combinations(ids, size)]
        for name in sorted(agent.kb.by_name):
            if name == place:
                continue
            geometry = agent.kb.sign(name).geometry()
            if geometry is None:
                continue
            target = self._place_target(name, geometry)
            if self.ops.touches_component(here, target):
                continue
            for subset in subsets:
                region = self.ops.component(pose, None, removed_ids | subset)
                if region is not None and self.ops.touches_component(region, target):
                    agent.require(_rebound(action, {target_var: name}), frozenset(gone_of[i] for i in subset))
                    break

    def _exclude_unreachable(self, agent: _Agent, action: GroundAction, place: str,
                             pose: tuple[float, float]) -> None:
        """After one ``unreachable`` move, exclude the sibling moves (same bindings but the target)
        whose targets lie outside the region the agent could reach with every obstacle it may get
        removed gone, so that PMA does not try them one by one."""
        variable = next((v for v, value in action.bindings if value == place), None)
        if variable is None:
            return
        component = self.ops.component(pose, self.destroyable[agent.name])
        if component is None:
            return
        reason = agent.excluded[action.key]
        for name in sorted(n for n in agent.kb.by_name if n != place):
            geometry = agent.kb.sign(name).geometry()
            if geometry is None:
                continue
            if self.ops.touches_component(component, self._place_target(name, geometry)):
                continue
            agent.excluded.setdefault(_rebound(action, {variable: name}), reason.replace(quote_name(place), quote_name(name)))

    # ---- messages --------------------------------------------------------------------------

    def send_requests(self, agent: _Agent, parent: int | None) -> None:
        """Queue the messages of ``agent``'s plan that were not sent before."""
        known = {m.request.key for m in self.messages if m.accepted is not False}
        for request in agent.requests:
            if request.key in known:
                continue
            message = _MessageState(len(self.messages), request)
            message.trace_id = self.trace.add(
                "message",
                f"{request.sender} asks {request.helper} to {request.action.label()}: {request.reason}",
                parent=parent, agent=request.sender, id=message.id, **{"from": request.sender},
                to=request.helper, action=request.action.action, args=dict(request.action.bindings),
                reason=request.reason, accepted=None,
            )
            self.messages.append(message)
            self.queue.append(message)
            known.add(request.key)

    def _answer(self, message: _MessageState, accepted: bool, answer: str, agent: str) -> None:
        message.accepted, message.answer = accepted, answer
        request = message.request
        self.trace.add(
            "message", f"{agent} answers message {message.id}: {answer}", parent=message.trace_id, agent=agent,
            id=message.id, **{"from": request.sender}, to=request.helper, action=request.action.action,
            args=dict(request.action.bindings), reason=request.reason, accepted=accepted, answer=answer,
        )

    def _take(self, receiver: _Agent, messages: list[_MessageState],
              parent: int | None) -> tuple[bool, list[str] | None]:
        """Add the requested effects to the receiver's goal and re-plan; undo it all on failure.
        Returns whether it took them and, when its plan would make members wait for each other,
        the members on that cycle."""
        saved = (list(receiver.requested), receiver.plan, receiver.requests, dict(receiver.excluded))
        for message in messages:
            request = message.request
            self._learn_from(receiver, request, message.trace_id)
            receiver.requested.append((message.id, request.effect))
            # a member asked to act does it itself or refuses: it never passes the same request on
            # (that is how delegation ping-pong, A -> B -> A, would start)
            actor = next(v for v, value in request.action.bindings if value == receiver.name)
            rest = tuple((v, value) for v, value in request.action.bindings if v != actor)
            for other in self.world.agent_names:
                if other != receiver.name:
                    receiver.excluded.setdefault((request.action.action, ((actor, other), *rest)), "")
        cycle = None
        if self.plan_agent(receiver, parent):
            cycle = self._cyclic_waits(messages)
            if cycle is None:
                return True, None
            receiver.failure = (f"cyclic dependency: {receiver.name} would wait for help that waits for it "
                                f"(cycle {' -> '.join([*cycle, cycle[0]])})")
        receiver.requested, receiver.plan, receiver.requests, receiver.excluded = saved
        return False, cycle

    def _learn_from(self, receiver: _Agent, request: _Request, parent: int | None) -> None:
        """The receiver adds the signs a request carries to its beliefs (kept even if it refuses:
        they are what the sender saw of the world)."""
        new = request.facts - receiver.beliefs
        if not new:
            return
        receiver.beliefs |= new
        self.trace.add("belief", f"{receiver.name} learns {_events_text(new)} from {request.sender}",
                       parent=parent, agent=receiver.name, events=_situation_data(new), source=request.sender)

    def _cyclic_waits(self, taken: Iterable[_MessageState]) -> list[str] | None:
        """The members on a cycle of waits if the messages ``taken`` were accepted too (a wait
        needs the step that achieves the awaited event, which comes after that member's own
        waits), else None. Checked when a member would accept, so that a request it can only
        serve after help from its sender is refused at once instead of withdrawn later."""
        keys = {m.request.key for m in self.messages if m.accepted} | {m.request.key for m in taken}
        graph = nx.DiGraph()
        for agent in self.agents.values():
            steps = agent.plan or ()
            graph.add_nodes_from((agent.name, i) for i in range(len(steps)))
            graph.add_edges_from(((agent.name, i - 1), (agent.name, i)) for i in range(1, len(steps)))
        for agent in self.agents.values():
            requests = iter(agent.requests)
            for i, step in enumerate(agent.plan or ()):
                if step.kind != "wait":
                    continue
                request = next(requests)
                helper = self.agents[request.helper]
                if request.key not in keys or helper.plan is None:
                    continue
                for fact in request.effect:
                    achiever = helper.achiever(fact)
                    if achiever is not None:
                        graph.add_edge((helper.name, achiever), (agent.name, i))
        try:
            cycle = nx.find_cycle(graph)
        except nx.NetworkXNoCycle:
            return None
        return list(dict.fromkeys(node[0] for node, _ in cycle))

    def _accept_all(self, receiver: _Agent, messages: list[_MessageState]) -> None:
        """Answer requests the receiver re-planned for; a later one asking for the same effect
        as an earlier one of the group only waits for it (merged)."""
        served: set[tuple[Event, ...]] = set()
        for message in messages:
            if message.request.effect in served:
                self._merge(message, receiver)
                continue
            served.add(message.request.effect)
            self._answer(message, True, f"{receiver.name} re-planned to achieve "
                                        f"{_events_text(message.request.effect)}", receiver.name)

    def _merge(self, message: _MessageState, receiver: _Agent) -> None:
        message.merged = True
        self._answer(message, True, f"merged: {receiver.name} already plans {_events_text(message.request.effect)}",
                     receiver.name)

    def deliver(self, group: list[_MessageState], parent: int | None) -> None:
        """Deliver the messages of one round to one receiver, in id order.

        The requests it must re-plan for are first tried together (one re-planning); when that
        would make members wait for each other, again without those of the senders on the cycle;
        then one by one, so that only the requests it cannot take are refused.
        """
        receiver = self.agents[group[0].request.helper]
        todo: list[_MessageState] = []
        refused: list[_MessageState] = []
        for message in group:
            request = message.request
            sender = self.agents[request.sender]
            if request.key not in {r.key for r in sender.requests}:
                # the sender re-planned meanwhile and no longer needs it
                self._answer(message, False, f"cancelled: {sender.name} no longer needs it", sender.name)
            elif receiver.plan is None:
                self._answer(message, False, f"{receiver.name} has no plan of its own: {receiver.failure}",
                             receiver.name)
                refused.append(message)
            elif all(e in receiver.beliefs or receiver.achieves(e) for e in request.effect):
                self._merge(message, receiver)
            else:
                todo.append(message)
        if len(todo) > 1:
            taken, cycle = self._take(receiver, todo, todo[0].trace_id)
            if not taken and cycle:
                # the senders on the cycle wait, through others, for what the receiver would do
                # only after them: take the other requests together, try these one by one
                later = [m for m in todo if m.request.sender in cycle]
                first = [m for m in todo if m.request.sender not in cycle]
                if later and len(first) > 1 and self._take(receiver, first, first[0].trace_id)[0]:
                    self._accept_all(receiver, first)
                    todo = later
            elif taken:
                self._accept_all(receiver, todo)
                todo = []
        for message in todo:
            effect = message.request.effect
            if all(e in receiver.beliefs or receiver.achieves(e) for e in effect):
                self._merge(message, receiver)
            elif self._take(receiver, [message], message.trace_id)[0]:
                self._accept_all(receiver, [message])
            else:
                self._answer(message, False, receiver.failure, receiver.name)
                receiver.failure = ""
                refused.append(message)
        self.send_requests(receiver, parent)
        for message in refused:
            request = message.request
            sender = self.agents[request.sender]
            sender.excluded[request.action.key] = f"{receiver.name} refused to {request.action.label()} ({message.answer})"
            if self.plan_agent(sender, message.trace_id):
                self.send_requests(sender, message.trace_id)
            else:
                sender.plan = None

    def cancel_obsolete(self, parent: int | None) -> None:
        """Accepted requests that their sender's current plan no longer makes are taken back."""
        for message in self.messages:
            request = message.request
            sender = self.agents[request.sender]
            if not message.accepted or request.key in {r.key for r in sender.requests}:
                continue
            message.accepted = False
            message.answer = f"cancelled: {sender.name} re-planned and no longer needs it"
            self.trace.add("message", f"message {message.id} is cancelled", parent=parent,
                           agent=sender.name, id=message.id, **{"from": request.sender}, to=request.helper,
                           action=request.action.action, args=dict(request.action.bindings),
                           reason=request.reason, accepted=False, answer=message.answer)
            receiver = self.agents[request.helper]
            before = len(receiver.requested)
            receiver.requested = [(mid, effect) for mid, effect in receiver.requested if mid != message.id]
            if len(receiver.requested) != before:
                if self.plan_agent(receiver, parent):
                    self.send_requests(receiver, parent)
                else:
                    receiver.plan = None

    def share_removals(self, parent: int | None) -> bool:
        """One obstacle removed by the plans of several members: the one asked for it by the most
        members (then the first in declaration order) keeps the removal. Each other one excludes
        removing it, refuses the requests for it it had accepted, and re-plans; its senders ask
        again (the keeper, whose plan merges the request). A member that finds no plan then keeps
        its former one. True when someone re-planned."""
        owners: dict[str, list[str]] = {}
        steps: dict[tuple[str, str], GroundAction] = {}
        for name in self.world.agent_names:
            agent = self.agents[name]
            for step in agent.plan or ():
                if step.kind == "skill":
                    for obstacle in sorted(step.removes):
                        if name not in owners.setdefault(obstacle, []):
                            owners[obstacle].append(name)
                            steps[(obstacle, name)] = step.planned.action
        changed = False
        for obstacle, names in sorted(owners.items()):
            if len(names) < 2:
                continue

            def asked_for(name: str) -> list[int]:
                agent = self.agents[name]
                removal = steps[(obstacle, name)].add
                return [mid for mid, effect in agent.requested if removal & set(effect)]

            keeper = min(names, key=lambda n: (-len(asked_for(n)), self.order[n]))
            for name in names:
                if name == keeper:
                    continue
                agent = self.agents[name]
                action = steps[(obstacle, name)]
                actor = next((v for v, value in action.bindings if value == name), None)
                if actor is None:
                    continue
                saved = (agent.plan, agent.requests, dict(agent.excluded), list(agent.requested), agent.ask_tiers)
                reason = f"{keeper} removes {quote_name(obstacle)} already"
                for other in self.world.agent_names:
                    if other != keeper:
                        agent.excluded.setdefault(_rebound(action, {actor: other}), reason)
                dropped = set(asked_for(name))
                agent.requested = [(mid, effect) for mid, effect in agent.requested if mid not in dropped]
                # asking the keeper is the way now, even if a request it once took from the keeper
                # forbade passing that removal on (see _take)
                ask_keeper = _rebound(action, {actor: keeper})
                if agent.excluded.get(ask_keeper) == "":
                    del agent.excluded[ask_keeper]
                # and the A-step's own-meaning-first tiers allow exactly that request: planning
                # without any request is over for it, asking for the rest of what it can do is not
                if agent.ask_tiers:
                    others = [n for n in self.world.agent_names if n != name]
                    own = frozenset(k for k in _asks_for_own(agent.kb, agent.graph, name, others)
                                    if not key_matches(k, ask_keeper))
                    agent.ask_tiers = (own,) if own else ()
                if not self.plan_agent(agent, parent):
                    agent.plan, agent.requests, agent.excluded, agent.requested, agent.ask_tiers = saved
                    agent.failure = ""
                    continue
                self.send_requests(agent, parent)
                changed = True
                for mid in sorted(dropped):
                    message = self.messages[mid]
                    self._answer(message, False, reason, name)
                    sender = self.agents[message.request.sender]
                    sender.excluded[message.request.action.key] = f"{name} left it to {keeper}: {reason}"
                    if self.plan_agent(sender, message.trace_id):
                        self.send_requests(sender, message.trace_id)
                    else:
                        sender.plan = None
        return changed

    def reuse_removals(self, parent: int | None) -> bool:
        """A member that removes an obstacle only for itself tries to do without: with that
        removal excluded it re-plans, and keeps the new plan only if it removes nothing new and
        every new request is for an effect its receiver achieves anyway (the ways others open
        are enough). The first member in declaration order that succeeds changes its plan; True
        then (its requests are queued, and the next call tries the others)."""
        removers: dict[str, set[str]] = {}
        for name, agent in self.agents.items():
            for step in agent.plan or ():
                if step.kind == "skill":
                    for obstacle in step.removes:
                        removers.setdefault(obstacle, set()).add(name)
        for name in self.world.agent_names:
            agent = self.agents[name]
            if agent.plan is None:
                continue
            asked = {obstacle for m in self.messages if m.accepted and m.request.helper == name
                     for obstacle in self._gone(agent, m.request.effect)}
            mine = {o for step in agent.plan if step.kind == "skill" for o in step.removes}
            for step in agent.plan:
                if step.kind != "skill" or not step.removes or step.removes & asked:
                    continue
                if not any(removers[o] != {name} or len(removers) > 1 for o in step.removes):
                    continue
                if (name, step.planned.action.key) in self._reused:
                    continue
                self._reused.add((name, step.planned.action.key))
                if not self._reachable_without(agent, step.removes, removers):
                    continue
                if self._do_without(agent, step, mine, parent):
                    return True
        return False

    def _reachable_without(self, agent: _Agent, dropped: frozenset[str], removers: Mapping[str, set[str]]) -> bool:
        """Whether every place the agent's plan moves to stays in its free region when every
        obstacle some plan removes is gone but ``dropped``: the cheap test before re-planning."""
        removed = self.ops.ids_of(set(removers) - dropped)
        region = self.ops.component(self.world.agent(agent.name).position, None, removed)
        if region is None:
            return False
        return all(self.ops.touches_component(region, self._place_target(s.place, agent.kb.sign(s.place).geometry()))
                   for s in agent.plan or () if s.kind == "move" and s.place is not None)

    def _do_without(self, agent: _Agent, step: _Executed, mine: set[str], parent: int | None) -> bool:
        action = step.planned.action
        actor = next(v for v, value in action.bindings if value == agent.name)
        saved = (agent.plan, agent.requests, dict(agent.excluded), list(agent.requested), agent.ask_tiers,
                 dict(agent.extra))
        # the path feedback generalised so far named the blocking sets of the old plan's ways:
        # it is gathered anew, preferring what the others remove anyway
        agent.extra = {}
        pocketed = {entry for entry in self._pocketed if entry[0] == agent.name}
        self._pocketed -= pocketed
        reason = f"{agent.name} can use the ways the others open instead of removing {', '.join(sorted(step.removes))}"
        for member in self.world.agent_names:
            agent.excluded.setdefault(_rebound(action, {actor: member}), reason)
        old_requests = {r.key for r in agent.requests}
        agent.prefer = self.ops.ids_of(o for name, other in self.agents.items() if name != agent.name
                                       for s in other.plan or () if s.kind == "skill" for o in s.removes)
        planned = self.plan_agent(agent, parent)
        agent.prefer = frozenset()
        if planned:
            removes = {o for s in agent.plan or () if s.kind == "skill" for o in s.removes}
            new = [r for r in agent.requests if r.key not in old_requests]
            if removes <= mine - step.removes and all(
                    all(e in self.agents[r.helper].beliefs or self.agents[r.helper].achieves(e) for e in r.effect)
                    for r in new):
                self.trace.add("failure", reason, parent=parent, agent=agent.name, reason=reason)
                self.send_requests(agent, parent)
                return True
        agent.plan, agent.requests, agent.excluded, agent.requested, agent.ask_tiers, agent.extra = saved
        self._pocketed |= pocketed
        agent.failure = ""
        return False

    def withdraw(self, cycle: list[str], ids: list[int], parent: int | None) -> bool:
        """Break cyclic waits: withdraw the newest message on the cycle and let both re-plan.

        The receiver drops the requested effect from its goal; the sender excludes that helper for
        that request (it may find another one). False when the cycle holds no message.
        """
        if not ids:
            return False
        # withdraw the request whose sender has the most other members left to ask (newest first
        # among equals): that is the one most likely to be re-planned without a cycle
        message = self.messages[max(ids, key=lambda i: (self._alternatives(self.messages[i].request), i))]
        request = message.request
        receiver, sender = self.agents[request.helper], self.agents[request.sender]
        message.accepted = False
        message.answer = "withdrawn: it made the members wait for each other (" + " -> ".join([*cycle, cycle[0]]) + ")"
        self.trace.add("message", f"message {message.id} is withdrawn: cyclic waits", parent=parent,
                       agent=request.sender, id=message.id, **{"from": request.sender}, to=request.helper,
                       action=request.action.action, args=dict(request.action.bindings), reason=request.reason,
                       accepted=False, answer=message.answer)
        receiver.requested = [(mid, effect) for mid, effect in receiver.requested if mid != message.id]
        if self.plan_agent(receiver, parent):
            self.send_requests(receiver, parent)
        else:
            receiver.plan = None
        sender.excluded[request.action.key] = f"asking {receiver.name} to {request.action.label()} made them wait for each other"
        if self.plan_agent(sender, parent):
            self.send_requests(sender, parent)
        else:
            sender.plan = None
        return True

    def _alternatives(self, request: _Request) -> int:
        """How many other members the sender could still ask for the same action and bindings."""
        return len(self._capable(self.agents[request.sender], request.action)) - 1

    def _capable(self, sender: _Agent, action: GroundAction) -> list[str]:
        """The members (``action``'s actor first, then in declaration order) the sender may ask for
        ``action`` with the actor rebound to them: capable, with the ``where`` constraints holding
        for the bindings, and not excluded for it."""
        actor = next(v for v, value in action.bindings if value == action.actor)
        bindings = dict(action.bindings)
        found = [action.actor]
        for member in sender.kb.members:
            if member.name in (action.actor, sender.name):
                continue
            if _rebound(action, {actor: member.name}) in sender.excluded:
                continue
            if any(c.action == action.action and all(
                    c2.variable in bindings and sender.graph.has_type(bindings[c2.variable], c2.type, agent=sender.name)
                    for c2 in c.constraints) for c in member.capabilities):
                found.append(member.name)
        return found

    def _soonest_helper(self, sender: _Agent, action: GroundAction, helper: str) -> GroundAction:
        """``action`` asked of the capable member that can achieve it soonest.

        Estimated from the grid: a member whose free region (obstacles as they stand at the start)
        touches the places the action names comes first, then the nearer one (straight distance to
        those places), then declaration order. So a member shut in behind another obstacle is not
        asked while a free one with the same capability stands idle.
        """
        if helper != action.actor:
            action = _with_actor(action, helper)
        members = self._capable(sender, action)
        if len(members) == 1:
            return action
        places = [target_of(sender.kb, v) for _, v in action.bindings
                  if v not in self.names and v in sender.kb and sender.kb.sign(v).geometry() is not None]
        if not places:
            return action

        def estimate(member: str) -> tuple[int, float, int]:
            pose = self.world.agent(member).position
            region = self.ops.component(pose, None, ())
            reaches = region is not None and any(self.ops.touches_component(region, t) for t in places)
            distance = min(math.dist(pose, (t.x, t.y)) for t in places)
            return (0 if reaches else 1, round(distance, 9), self.order[member])

        best = min(members, key=estimate)
        return action if best == action.actor else _with_actor(action, best)

    # ---- the common plan -------------------------------------------------------------------

    def message_for(self, request: _Request) -> _MessageState:
        for message in reversed(self.messages):
            if message.request.key == request.key and message.accepted:
                return message
        raise LookupError(f"no accepted message for {request.action.label()}")


def _rebound(action: GroundAction, values: Mapping[str, str]) -> ActionKey:
    """The key of ``action`` with some variables bound to other signs (the same move from
    another place, the same request to another member)."""
    return (action.action, tuple((v, values.get(v, value)) for v, value in action.bindings))


def _with_actor(action: GroundAction, member: str) -> GroundAction:
    """The same requested action with another member as its actor (its events renamed)."""
    old = action.actor

    def renamed(events: frozenset[Event]) -> frozenset[Event]:
        return frozenset(frozenset(member if n == old else n for n in e) if old in e else e for e in events)

    bindings = tuple((v, member if value == old else value) for v, value in action.bindings)
    return replace(action, bindings=bindings, actor=member, pre=renamed(action.pre), add=renamed(action.add))


def _ask_tiers(kb: KnowledgeBase, graph: SignGraph, agent: str,
               members: Iterable[str]) -> tuple[frozenset[ActionKey], ...]:
    """The requests ``agent`` leaves out while it can plan without them, as partial keys: every
    request to another member, then the requests for what it can do itself (see
    :func:`_asks_for_own`). Empty tiers are dropped."""
    others = [m for m in members if m != agent]
    every: set[ActionKey] = set()
    for sign in kb.signs:
        for significance in sign.significance:
            actor = _actor_variable(significance, graph, agent, others)
            if actor is not None:
                every.update((significance.action, ((actor, other),)) for other in others)
    own = _asks_for_own(kb, graph, agent, others)
    return tuple(tier for tier in (frozenset(every), own) if tier)


def _actor_variable(significance: Significance, graph: SignGraph, agent: str, others: Iterable[str]) -> str | None:
    """The variable that names the actor: the first parameter of a type some other member has."""
    return next((p.name for p in significance.parameters
                 if p.type is not None and any(graph.has_type(m, p.type, agent=agent) for m in others)), None)


def _asks_for_own(kb: KnowledgeBase, graph: SignGraph, agent: str, others: list[str]) -> frozenset[ActionKey]:
    """Partial keys of the requests ``agent`` would make for actions it can perform itself: the
    action with another member as actor and the variables its own meaning constrains bound to
    values that satisfy them (every binding when the meaning constrains nothing)."""
    keys: set[ActionKey] = set()
    for sign in kb.signs:
        for significance in sign.significance:
            meanings = [m for m in kb.own_meanings(significance.action) if m.matrix is None]
            if not meanings or not others:
                continue
            actor = _actor_variable(significance, graph, agent, others)
            if actor is None:
                continue
            for meaning in meanings:
                constrained = [(c.variable, c.type) for c in meaning.constraints if c.variable != actor]
                constrained += [(p.name, p.type) for p in meaning.parameters
                                if p.type is not None and p.name != actor]
                variables = sorted({v for v, _ in constrained})
                domains = []
                for variable in variables:
                    types = [t for v, t in constrained if v == variable]
                    candidates = set(graph.instances_of(types[0], agent=agent))
                    domains.append(sorted(n for n in candidates
                                          if all(graph.has_type(n, t, agent=agent) for t in types)))
                for values in itertools.product(*domains):
                    for other in others:
                        keys.add((significance.action, ((actor, other), *zip(variables, values))))
    return frozenset(keys)


def _source_variables(action: GroundAction) -> list[str]:
    """The variables bound to where the actor is before a move: in a fact with the actor that
    the action consumes."""
    return [v for v, value in action.bindings
            if value != action.actor and any(value in fact and action.actor in fact for fact in action.delete)]


def _moves_to_nowhere(kb: KnowledgeBase, graph: SignGraph, agent: str) -> tuple[ActionKey, ...]:
    """Moves to signs that have no geometry to plan a path to, as partial ground-action keys.

    The type test lets an obstacle sign be a ``place`` (its image links to its place), so the
    grounder would offer ``move(A1, X4, "obstacle 1")``; no path operator can go there. The target
    variable of a move-like action (one with a ``path`` meaning) is one its effects introduce
    (absent from its conditions).
    """
    found = []
    for sign in kb.signs:
        if not any(m.operator is not None and m.operator.kind == "path" for m in kb.own_meanings(sign.name)):
            continue
        for significance in sign.significance:
            before = {f.name for c in significance.matrix.conditions for f in c if isinstance(f, Variable)}
            after = {f.name for c in significance.matrix.effects for f in c if isinstance(f, Variable)}
            for parameter in significance.parameters:
                if parameter.name not in after - before or parameter.type is None:
                    continue
                for name in graph.instances_of(parameter.type, agent=agent):
                    if name in kb and kb.sign(name).geometry() is None:
                        found.append((significance.action, ((parameter.name, name),)))
    return tuple(dict.fromkeys(found))


class _AgentTypes:
    """Type queries of one agent's view of a :class:`SignGraph` (the interface ground expects)."""

    def __init__(self, graph: SignGraph, agent: str) -> None:
        self.graph = graph
        self.agent = agent

    def has_type(self, name: str, type_name: str) -> bool:
        return self.graph.has_type(name, type_name, agent=self.agent)

    def instances_of(self, type_name: str) -> tuple[str, ...]:
        return self.graph.instances_of(type_name, agent=self.agent)

    def image_ancestors(self, name: str) -> frozenset[str]:
        return self.graph.image_ancestors(name, agent=self.agent)


def plan_coalition(world: World, *, trace: Trace | None = None) -> CoalitionResult:
    """Plan the coalition's behaviour for ``world`` and simulate the common plan.

    Parameters
    ----------
    world : World
        The loaded ``.sign`` model (agents, workspace, goal).
    trace : Trace, optional
        Where the records go (a new one when None).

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
    with collector_paused():
        return _plan_coalition(world, trace if trace is not None else Trace())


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
            record = trace.add("round", f"round {run.rounds}: {len(batch)} message(s) delivered", parent=root,
                               number=run.rounds)
            groups: dict[str, list[_MessageState]] = {}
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
        common = _common_plan(run)
        if overflow or not common.cycle or len(run.messages) > limit or not run.withdraw(common.cycle, common.cycle_messages, record):
            break
    return _assemble(run, root, "the members kept asking each other (message limit reached)" if overflow else "",
                     common)


@dataclass(frozen=True)
class _Item:
    """One step of the common plan before timing: what it is and where it comes from."""

    id: str
    agent: str
    kind: str                             # move | skill | message | wait
    action: GroundAction
    planned: PlannedStep | None = None
    executed: _Executed | None = None
    message: _MessageState | None = None  # sent (message) or awaited (wait)


@dataclass
class _Common:
    """The common plan before timing: per-agent items, the DAG, who answers which message."""

    items: dict[str, list[_Item]]
    graph: nx.DiGraph
    answers: dict[str, int]
    failure: str
    cycle: list[str]
    cycle_messages: list[int]


def _items_of(run: _Run, agent: _Agent) -> list[_Item]:
    """The agent's steps: its messages first (sent at time 0), then its plan with a wait for each."""
    if agent.plan is None:
        return []
    requests = iter(agent.requests)
    sent = [run.message_for(next(requests)) for step in agent.plan if step.kind == "wait"]
    kinds: list[tuple[str, GroundAction, PlannedStep | None, _Executed | None, _MessageState | None]]
    kinds = [("message", m.request.action, None, None, m) for m in sent]
    awaited = iter(sent)
    for step in agent.plan:
        if step.kind == "wait":
            message = next(awaited)
            kinds.append(("wait", message.request.action, step.planned, None, message))
        else:
            kinds.append((step.kind, step.planned.action, step.planned, step, None))
    return [_Item(f"{agent.name}.{i + 1}", agent.name, kind, action, planned, executed, message)
            for i, (kind, action, planned, executed, message) in enumerate(kinds)]


def _common_plan(run: _Run) -> _Common:
    failed = [a for a in run.agents.values() if a.plan is None]
    failure = "; ".join(f"{a.name}: {a.failure}" if not a.failure.startswith(a.name) else a.failure
                        for a in failed)
    items = {name: _items_of(run, agent) for name, agent in run.agents.items()}
    graph = nx.DiGraph()
    for steps in items.values():
        for index, item in enumerate(steps):
            graph.add_node(item.id, agent=item.agent, kind=item.kind)
            if index:
                graph.add_edge(steps[index - 1].id, item.id)
    answers: dict[str, int] = {}
    if not failure:
        # sender's message step -> message -> the achieving step -> the sender's wait
        for item in (i for steps in items.values() for i in steps):
            if item.kind == "message" and item.message is not None:
                graph.add_node(f"m{item.message.id}", kind="message")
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
                    failure = (f"message {message.id}: nobody's plan achieves {{{format_event(fact)}}} that "
                               f"{item.agent} waits for")
                    break
                graph.add_edge(f"m{message.id}", achiever)
                graph.add_edge(achiever, item.id)
                answers.setdefault(achiever, message.id)
    nodes: list[str] = []
    if not failure:
        try:
            nodes = [str(u) for u, _ in nx.find_cycle(graph)]
        except nx.NetworkXNoCycle:
            nodes = []
        if nodes:
            failure = "cyclic waits: " + " -> ".join([*nodes, nodes[0]])
    waiting = {i.id: i.message.id for steps in items.values() for i in steps
               if i.kind == "wait" and i.message is not None}
    on_cycle = sorted({waiting[n] for n in nodes if n in waiting} |
                      {int(n[1:]) for n in nodes if n.startswith("m") and n[1:].isdigit()})
    return _Common(items, graph, answers, failure, nodes, on_cycle)


def _assemble(run: _Run, root: int, failure: str, common: _Common) -> CoalitionResult:
    world, trace, graph = run.world, run.trace, common.graph
    failure = failure or common.failure

    # the timeline: a step starts when everything before it in the DAG has ended
    durations: dict[str, float] = {}
    for name, steps in common.items.items():
        speed = agent_speed(world, name)
        for item in steps:
            if item.kind == "move" and item.executed is not None and item.executed.outcome is not None:
                durations[item.id] = item.executed.outcome.length / speed
            elif item.kind == "skill":
                durations[item.id] = SKILL_SECONDS
    times: dict[str, tuple[float, float]] = {}
    if nx.is_directed_acyclic_graph(graph):
        for node in nx.lexicographical_topological_sort(graph, key=str):
            begin = max((times[p][1] for p in graph.predecessors(node)), default=0.0)
            times[node] = (begin, begin + durations.get(node, 0.0))

    steps = {
        name: tuple(_plan_step(run, item, *times.get(item.id, (0.0, 0.0)), common.answers.get(item.id))
                    for item in items)
        for name, items in common.items.items()
    }
    messages = tuple(
        Message(
            id=m.id, sender=m.request.sender, receiver=m.request.helper, action=m.request.action.action,
            args=m.request.action.bindings, effect=m.request.effect, reason=m.request.reason,
            accepted=bool(m.accepted), answer=m.answer, trace_id=m.trace_id, merged=bool(m.accepted and m.merged),
        )
        for m in run.messages
    )
    removals = sorted(
        (times.get(item.id, (0.0, 0.0))[1], run.order[item.agent], item.id, name)
        for items in common.items.values() for item in items if item.executed is not None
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
        success=False, reason=failure, steps=steps, messages=messages, destroyed=destroyed,
        plan_graph=graph, trace=trace, simulation=None, world=world, stats=stats,
    )
    if failure:
        trace.add("failure", failure, parent=root, reason=failure)
        return result
    report = simulate(world, result)
    trace.add("simulation", "the common plan passes the simulation" if report.ok else
              f"the simulation finds {len(report.problems)} problem(s)", parent=root, ok=report.ok,
              problems=list(report.problems), makespan=round(report.makespan, 6))
    reason = "" if report.ok else "the simulation rejects the plan: " + "; ".join(report.problems[:5])
    return replace(result, success=report.ok, reason=reason, simulation=report)


def _achiever(run: _Run, items: Mapping[str, list[_Item]], helper: str, fact: Event) -> str | None:
    """The first own step that makes ``fact`` true: the helper's, else any member's (a merge)."""
    for name in [helper, *[n for n in run.world.agent_names if n != helper]]:
        for item in items.get(name, ()):
            if item.kind in ("move", "skill") and fact in item.action.add:
                return item.id
    return None


def _plan_step(run: _Run, item: _Item, begin: float, end: float, answers: int | None) -> PlanStep:
    agent, action, planned = item.agent, item.action, item.planned
    serves = tuple(sorted(planned.serves, key=sorted)) if planned is not None else ()
    trace_id = planned.trace_id if planned is not None else None
    common = dict(id=item.id, agent=agent, args=action.bindings, start=begin, end=end)
    if item.kind in ("message", "wait"):
        assert item.message is not None
        request = item.message.request
        if item.kind == "message":
            return PlanStep(action=action.action, kind="message", operator="message",
                            reason=request.reason,
                            message_id=item.message.id, trace_id=item.message.trace_id, **common)
        return PlanStep(action="wait", kind="wait", operator="wait", serves=serves,
                        reason=(f"{agent} needs {_events_text(request.effect)}, which {request.helper} achieves "
                                f"(message {item.message.id})"),
                        message_id=item.message.id, trace_id=trace_id, effects=request.effect, **common)
    executed = item.executed
    assert executed is not None
    goal_text = _events_text(serves) if serves else "what its next step needs"
    effects = tuple(sorted(action.add, key=sorted))
    if item.kind == "move":
        outcome = executed.outcome
        assert outcome is not None
        return PlanStep(action=action.action, kind="move", operator=executed.operator, path=outcome.points,
                        length=outcome.length, max_turn_deg=outcome.max_turn_deg, serves=serves,
                        reason=f"to achieve {goal_text}",
                        message_id=answers, trace_id=trace_id, effects=effects, **common)
    requested_by = ""
    if answers is not None:
        message = run.messages[answers]
        also = "also " if message.answer.startswith("merged") else ""
        requested_by = f", {also}requested by {message.request.sender} (message {answers})"
    return PlanStep(action=action.action, kind="skill", operator=executed.operator, serves=serves,
                    reason=f"to achieve {goal_text}{requested_by}",
                    message_id=answers, trace_id=trace_id, effects=effects, **common)


__all__ = ["plan_coalition"]
