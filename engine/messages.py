"""The message protocol of the coalition: requests, answers, merges, cycles and shared removals.

A communication step of a plan becomes a message (sender, receiver, the requested action with its
bindings, the effect, the reason, and the sender's signs the receiver needs to act on it). Messages
are delivered in rounds, by id, grouped by receiver: the receiver adds the carried signs to its
beliefs and the requested effects to its goal and re-plans; it accepts when it finds a plan (a
request it already plans to achieve is *merged*: accepted, nothing done twice), refuses otherwise
(its reason kept, a request that would close a cycle of waits at once), and a refused sender
re-plans (another capable member, or a failure that explains why). A removal planned by several
members stays with the one asked most; a removal one member plans only for itself is given up when
the ways others open are enough.

:class:`MessageProtocol` is a part of the coalition run (:class:`engine.coalition._Run` inherits it).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

from engine.dependency_graph import DependencyGraph
from engine.goal_search import ConditionTable
from engine.ground import GroundAction, key_matches
from engine.members import (
    Executed,
    Member,
    MessageState,
    Request,
    asks_for_own,
    events_text,
    rebound,
    root_cause,
    with_actor,
)
from engine.pathops import (
    Target,
    target_of,
)
from engine.run_state import RunState
from kb.situations import Event, quote_name, situation_data


class MessageProtocol(RunState):
    """The message part of a coalition run (see the module docstring)."""

    def send_requests(self, agent: Member, parent: int | None) -> None:
        """Queue the messages of ``agent``'s plan that were not sent before."""
        known = {m.request.key for m in self.messages if m.accepted is not False}
        for request in agent.requests:
            if request.key in known:
                continue
            message = MessageState(len(self.messages), request)
            message.trace_id = self._record(
                message,
                f"{request.sender} asks {request.helper} to {request.action.label()}: {request.reason}",
                parent,
                request.sender,
            )
            self.messages.append(message)
            self.queue.append(message)
            known.add(request.key)

    def _record(self, message: MessageState, text: str, parent: int | None, agent: str) -> int:
        """The trace record of a message as it stands: sent (no answer yet), answered or called off."""
        request = message.request
        answer = {"answer": message.answer} if message.accepted is not None else {}
        return self.trace.add(
            "message",
            text,
            parent=parent,
            agent=agent,
            id=message.id,
            **{"from": request.sender},
            to=request.helper,
            action=request.action.action,
            args=dict(request.action.bindings),
            reason=request.reason,
            accepted=message.accepted,
            **answer,
        )

    def _answer(self, message: MessageState, accepted: bool, answer: str, agent: str) -> None:
        message.accepted, message.answer = accepted, answer
        self._record(message, f"{agent} answers message {message.id}: {answer}", message.trace_id, agent)

    def _take(
        self, receiver: Member, messages: list[MessageState], parent: int | None
    ) -> tuple[bool, list[str] | None]:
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
            receiver.failure = (
                f"cyclic dependency: {receiver.name} would wait for help that waits for it "
                f"(cycle {' -> '.join([*cycle, cycle[0]])})"
            )
        receiver.requested, receiver.plan, receiver.requests, receiver.excluded = saved
        return False, cycle

    def _learn_from(self, receiver: Member, request: Request, parent: int | None) -> None:
        """The receiver adds the signs a request carries to its beliefs (kept even if it refuses:
        they are what the sender saw of the world)."""
        new = request.facts - receiver.beliefs
        if not new:
            return
        receiver.beliefs |= new
        self.trace.add(
            "belief",
            f"{receiver.name} learns {events_text(new)} from {request.sender}",
            parent=parent,
            agent=receiver.name,
            events=situation_data(new),
            source=request.sender,
        )

    def _cyclic_waits(self, taken: Iterable[MessageState]) -> list[str] | None:
        """The members on a cycle of waits if the messages ``taken`` were accepted too (a wait
        needs the step that achieves the awaited event, which comes after that member's own
        waits), else None. Checked when a member would accept, so that a request it can only
        serve after help from its sender is refused at once instead of withdrawn later."""
        keys = {m.request.key for m in self.messages if m.accepted} | {m.request.key for m in taken}
        graph: DependencyGraph[tuple[str, int]] = DependencyGraph()
        for agent in self.agents.values():
            steps = agent.plan or ()
            for i in range(len(steps)):
                graph.add_node((agent.name, i))
                if i:
                    graph.add_edge((agent.name, i - 1), (agent.name, i))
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
        cycle = graph.find_cycle()
        if cycle is None:
            return None
        return list(dict.fromkeys(name for name, _ in cycle))

    def _accept_all(self, receiver: Member, messages: list[MessageState]) -> None:
        """Answer requests the receiver re-planned for; a later one asking for the same effect
        as an earlier one of the group only waits for it (merged)."""
        served: set[tuple[Event, ...]] = set()
        for message in messages:
            if message.request.effect in served:
                self._merge(message, receiver)
                continue
            served.add(message.request.effect)
            self._answer(
                message,
                True,
                f"{receiver.name} re-planned to achieve {events_text(message.request.effect)}",
                receiver.name,
            )

    def _merge(self, message: MessageState, receiver: Member) -> None:
        message.merged = True
        # a commitment like any accepted request: were the receiver to re-plan later (for another
        # request), a removal it made only for its own way could go, and the sender wait forever
        if all(mid != message.id for mid, _ in receiver.requested):
            receiver.requested.append((message.id, message.request.effect))
            receiver.merged.add(message.id)
        self._answer(
            message, True, f"merged: {receiver.name} already plans {events_text(message.request.effect)}", receiver.name
        )

    def deliver(self, group: list[MessageState], parent: int | None) -> None:
        """Deliver the messages of one round to one receiver, in id order.

        The requests it must re-plan for are first tried together (one re-planning); when that
        would make members wait for each other, again without those of the senders on the cycle;
        then one by one, so that only the requests it cannot take are refused.
        """
        receiver = self.agents[group[0].request.helper]
        todo: list[MessageState] = []
        refused: list[MessageState] = []
        for message in group:
            request = message.request
            sender = self.agents[request.sender]
            if request.key not in {r.key for r in sender.requests}:
                # the sender re-planned meanwhile and no longer needs it
                self._answer(message, False, f"cancelled: {sender.name} no longer needs it", sender.name)
            elif receiver.plan is None:
                self._answer(
                    message,
                    False,
                    f"{receiver.name} has no plan of its own: {root_cause(receiver.failure)}",
                    receiver.name,
                )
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
                self._answer(message, False, root_cause(receiver.failure), receiver.name)
                receiver.failure = ""
                refused.append(message)
        self.send_requests(receiver, parent)
        for message in refused:
            request = message.request
            sender = self.agents[request.sender]
            sender.excluded[request.action.key] = (
                f"{receiver.name} refused to {request.action.label()} ({root_cause(message.answer)})"
            )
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
            self._record(message, f"message {message.id} is cancelled", parent, sender.name)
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

            places = self._places_of(self.agents[names[0]], steps[(obstacle, names[0])])
            keeper = min(names, key=lambda n: (-len(asked_for(n)), *self._soonest(n, places)))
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
                        agent.excluded.setdefault(rebound(action, {actor: other}), reason)
                dropped = set(asked_for(name))
                agent.requested = [(mid, effect) for mid, effect in agent.requested if mid not in dropped]
                # asking the keeper is the way now, even if a request it once took from the keeper
                # forbade passing that removal on (see _take)
                ask_keeper = rebound(action, {actor: keeper})
                if agent.excluded.get(ask_keeper) == "":
                    del agent.excluded[ask_keeper]
                # and the A-step's own-meaning-first tiers allow exactly that request: planning
                # without any request is over for it, asking for the rest of what it can do is not
                if agent.ask_tiers:
                    others = [n for n in self.world.agent_names if n != name]
                    own = frozenset(
                        k for k in asks_for_own(agent.kb, agent.graph, name, others) if not key_matches(k, ask_keeper)
                    )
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
            asked = {
                obstacle
                for m in self.messages
                if m.accepted and m.request.helper == name
                for obstacle in self._gone(agent, m.request.effect)
            }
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

    def _reachable_without(self, agent: Member, dropped: frozenset[str], removers: Mapping[str, set[str]]) -> bool:
        """Whether every place the agent's plan moves to stays in its free region when every
        obstacle some plan removes is gone but ``dropped``: the cheap test before re-planning."""
        removed = self.ops.ids_of(set(removers) - dropped)
        region = self.ops.component(self.world.agent(agent.name).position, None, removed)
        if region is None:
            return False
        targets = []
        for step in agent.plan or ():
            if step.kind == "move" and step.place is not None:
                geometry = agent.kb.sign(step.place).geometry()
                if geometry is not None:
                    targets.append(self._place_target(step.place, geometry))
        return all(self.ops.touches_component(region, target) for target in targets)

    def _do_without(self, agent: Member, step: Executed, mine: set[str], parent: int | None) -> bool:
        action = step.planned.action
        actor = next(v for v, value in action.bindings if value == agent.name)
        saved = (
            agent.plan,
            agent.requests,
            dict(agent.excluded),
            list(agent.requested),
            agent.ask_tiers,
            ConditionTable(agent.extra_conditions),
        )
        # the path feedback generalised so far named the blocking sets of the old plan's ways:
        # it is gathered anew, preferring what the others remove anyway
        agent.extra_conditions = ConditionTable()
        pocketed = {entry for entry in self._pocketed if entry[0] == agent.name}
        self._pocketed -= pocketed
        reason = f"{agent.name} can use the ways the others open instead of removing {', '.join(sorted(step.removes))}"
        for member in self.world.agent_names:
            agent.excluded.setdefault(rebound(action, {actor: member}), reason)
        old_requests = {r.key for r in agent.requests}
        agent.prefer = self.ops.ids_of(
            o
            for name, other in self.agents.items()
            if name != agent.name
            for s in other.plan or ()
            if s.kind == "skill"
            for o in s.removes
        )
        planned = self.plan_agent(agent, parent)
        agent.prefer = frozenset()
        if planned:
            removes = {o for s in agent.plan or () if s.kind == "skill" for o in s.removes}
            new = [r for r in agent.requests if r.key not in old_requests]
            if removes <= mine - step.removes and all(
                all(e in self.agents[r.helper].beliefs or self.agents[r.helper].achieves(e) for e in r.effect)
                for r in new
            ):
                self.trace.add("failure", reason, parent=parent, agent=agent.name, reason=reason)
                self.send_requests(agent, parent)
                return True
        agent.plan, agent.requests, agent.excluded, agent.requested, agent.ask_tiers, agent.extra_conditions = saved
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
        self._record(message, f"message {message.id} is withdrawn: cyclic waits", parent, request.sender)
        receiver.requested = [(mid, effect) for mid, effect in receiver.requested if mid != message.id]
        if self.plan_agent(receiver, parent):
            self.send_requests(receiver, parent)
        else:
            receiver.plan = None
        sender.excluded[request.action.key] = (
            f"asking {receiver.name} to {request.action.label()} made them wait for each other"
        )
        if self.plan_agent(sender, parent):
            self.send_requests(sender, parent)
        else:
            sender.plan = None
        return True

    def _alternatives(self, request: Request) -> int:
        """How many other members the sender could still ask for the same action and bindings."""
        return len(self._capable(self.agents[request.sender], request.action)) - 1

    def _capable(self, sender: Member, action: GroundAction) -> list[str]:
        """The members (``action``'s actor first, then in declaration order) the sender may ask for
        ``action`` with the actor rebound to them: capable, with the ``where`` constraints holding
        for the bindings, and not excluded for it."""
        actor = next(v for v, value in action.bindings if value == action.actor)
        bindings = dict(action.bindings)
        found = [action.actor]
        for member in sender.kb.members:
            if member.name in (action.actor, sender.name):
                continue
            if rebound(action, {actor: member.name}) in sender.excluded:
                continue
            if any(
                c.action == action.action
                and all(
                    c2.variable in bindings and sender.graph.has_type(bindings[c2.variable], c2.type, agent=sender.name)
                    for c2 in c.constraints
                )
                for c in member.capabilities
            ):
                found.append(member.name)
        return found

    def _soonest_helper(self, sender: Member, action: GroundAction, helper: str) -> GroundAction:
        """``action`` asked of the capable member that can achieve it soonest.

        Estimated from the grid: a member whose free region (obstacles as they stand at the start)
        touches the places the action names comes first, then the nearer one (straight distance to
        those places), then declaration order. So a member shut in behind another obstacle is not
        asked while a free one with the same capability stands idle.
        """
        if helper != action.actor:
            action = with_actor(action, helper)
        members = self._capable(sender, action)
        if len(members) == 1:
            return action
        places = self._places_of(sender, action)
        if not places:
            return action

        best = min(members, key=lambda member: self._soonest(member, places))
        return action if best == action.actor else with_actor(action, best)

    def _places_of(self, kb_of: Member, action: GroundAction) -> list[Target]:
        """The targets of the places ``action`` names (its bindings with a geometry)."""
        return [
            target_of(kb_of.kb, v)
            for _, v in action.bindings
            if v not in self.names and v in kb_of.kb and kb_of.kb.sign(v).geometry() is not None
        ]

    def _soonest(self, member: str, places: list[Target]) -> tuple[int, float, int]:
        """How soon ``member`` can act at ``places``, as a sort key: whether its free region at the
        start touches one of them, the straight distance, its declaration order."""
        pose = self.world.agent(member).position
        region = self.ops.component(pose, None, ())
        reaches = region is not None and any(self.ops.touches_component(region, t) for t in places)
        distance = min((math.dist(pose, (t.x, t.y)) for t in places), default=0.0)
        return (0 if reaches else 1, round(distance, 9), self.order[member])

    def message_for(self, request: Request) -> MessageState:
        for message in reversed(self.messages):
            if message.request.key == request.key and message.accepted:
                return message
        raise LookupError(f"no accepted message for {request.action.label()}")
