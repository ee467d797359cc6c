"""Path feedback, generalised: what a failed path-planner call teaches an agent (paper, section 6).

A ``blocked`` move gives the blocking obstacles; they are recognised bottom-up as obstacle signs,
join the agent's beliefs with their place, and "obstacle gone" becomes a condition of that ground
move. The feedback is also given to the same move from the other places of the agent's free
region, to moves to places on the same side (with the smallest subset of the blocking obstacles
that opens them), and to the moves into and out of pockets (a free region with a single obstacle
as its way out), so that PMA does not rediscover it one ground move at a time. ``angle``,
``unreachable`` and other failures exclude the move, with the reason kept for the explanation.

:class:`PathFeedback` is a part of the coalition run (:class:`engine.coalition._Run` inherits
it); its caches live for one run.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import replace

import shapely

from engine.ground import GroundAction
from engine.members import Member, rebound, source_variables
from engine.pathops import (
    BlockingObstacle,
    PathOutcome,
    PlannerSettings,
    Target,
)
from engine.recognition import recognize_obstacle, record_recognition
from engine.removal import gone_event, obstacle_facts, removal_for
from engine.run_state import RunState
from kb import Circle, Point, Polygon
from kb.situations import Event, quote_name

# bounds of the search for obstacles whose removal widens a corner too tight to turn through
WIDEN_NEAREST = 6
WIDEN_MAX = 2


def smallest_first(ids: Sequence[int], most: int) -> Iterator[tuple[int, ...]]:
    """The sets of 1 to ``most`` of ``ids``, smaller sets first, each size in combinations' order.

    Examples
    --------
    >>> list(smallest_first([1, 2, 3], 2))
    [(1,), (2,), (3,), (1, 2), (1, 3), (2, 3)]
    """
    sizes = range(1, min(most, len(ids)) + 1)
    return itertools.chain.from_iterable(itertools.combinations(ids, size) for size in sizes)


class PathFeedback(RunState):
    """The path-feedback part of a coalition run (see the module docstring)."""

    def _prefer_removed_anyway(
        self,
        agent: Member,
        outcome: PathOutcome,
        pose: tuple[float, float],
        removed_ids: frozenset[int],
        target: Target,
    ) -> PathOutcome:
        """A blocked move's blocking set replaced by the smallest set of obstacles other members
        remove anyway that opens the way too (when one of at most three does): no new removal."""
        anyway = sorted(agent.prefer - removed_ids)
        if not self._reaches(pose, removed_ids | frozenset(anyway), target):
            return outcome  # removing fewer only splits regions: no part of them opens it either
        subset = self._smallest_opening(pose, removed_ids, anyway, 3, target)
        if subset is None:
            return outcome
        return replace(outcome, blocking=tuple(self._seen(i) for i in subset))

    def _relax_conditions(
        self,
        agent: Member,
        action: GroundAction,
        pose: tuple[float, float],
        removed_ids: frozenset[int],
        target: Target,
    ) -> bool:
        """Drop the obstacle conditions of a move whose path was found that it does not need.

        A move's conditions are the union of what every piece of feedback gave it, and feedback
        shared from one free region to a place bordering two (a gate) joins the blocking sets of
        both sides, where either side's set opens the way. The smallest set of the move's removed
        obstacles that opens the way from where it starts (others' removals anyway first, see
        :meth:`_prefer_removed_anyway`) replaces them. Once per move and set of conditions, so
        feedback that gives them back cannot make the plans alternate. True when some were dropped.
        """
        conditions = agent.extra_conditions.get(action.key)
        if not conditions or (agent.name, action.key, conditions) in self._relaxed:
            return False
        self._relaxed.add((agent.name, action.key, conditions))
        id_of: dict[int, Event] = {}
        for fact in conditions:
            named = self.ops.ids_of(self._gone(agent, [fact])) & removed_ids
            if len(named) == 1:
                id_of[next(iter(named))] = fact
        if len(id_of) < 2:
            return False  # a blocking set of one is smallest already
        ids = sorted(id_of, key=lambda i: (i not in agent.prefer, i))
        subset = self._smallest_opening(pose, removed_ids - id_of.keys(), ids, len(ids) - 1, target)
        if subset is None:
            return False
        needless = frozenset(id_of[i] for i in ids if i not in subset)
        agent.extra_conditions[action.key] = conditions - needless
        return True

    def _reaches(self, pose: tuple[float, float], removed_ids: frozenset[int], target: Target) -> bool:
        """Whether the pose's free region touches ``target`` once ``removed_ids`` are gone."""
        region = self.ops.component(pose, None, removed_ids)
        return region is not None and self.ops.touches_component(region, target)

    def _smallest_opening(
        self, pose: tuple[float, float], removed_ids: frozenset[int], ids: Sequence[int], most: int, target: Target
    ) -> tuple[int, ...] | None:
        """The first of the smallest sets of at most ``most`` of ``ids`` (:func:`smallest_first`)
        whose removal, besides ``removed_ids``, opens the way from the pose to ``target``."""
        return next(
            (
                subset
                for subset in smallest_first(ids, most)
                if self._reaches(pose, removed_ids | frozenset(subset), target)
            ),
            None,
        )

    def _seen(self, obstacle_id: int) -> BlockingObstacle:
        """A workspace obstacle as a path operator reports it: its cells and their centres."""
        grid = self.ops.grid()
        width = grid.blocked.shape[1]
        obstacle = next(o for o in self.workspace.obstacles if o.id == obstacle_id)
        cells = tuple((int(c % width), int(c // width)) for c in sorted(grid.obstacle_cells[obstacle_id]))
        return BlockingObstacle(
            obstacle_id, obstacle.name, obstacle.type, cells, tuple(self.workspace.center_of(c) for c in cells)
        )

    def _recognise(self, agent: Member, blocking: BlockingObstacle, parent: int) -> str | None:
        """The obstacle sign the agent recognises bottom-up from an obstacle's cells and type (one
        that some action removes), or None. Recognised once per agent and obstacle in a run: the
        same cells give the same signs, so later failures reuse it and the trace records it once."""
        key = (agent.name, blocking.id)
        if key in self._recognised:
            return self._recognised[key]
        recognition = recognize_obstacle(
            agent.recognizer, blocking.points, blocking.type, threshold=agent.params.recognition_threshold
        )
        record_recognition(self.trace, recognition, parent=parent, agent=agent.name)
        sign = next(
            (name for name in recognition.names() if removal_for(agent.kb, agent.graph, name) is not None), None
        )
        self._recognised[key] = sign
        return sign

    def _feedback(
        self,
        agent: Member,
        action: GroundAction,
        outcome: PathOutcome,
        place: str,
        target: Target,
        pose: tuple[float, float],
        removed_ids: frozenset[int],
        parent: int,
        heading: float | None = None,
    ) -> None:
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
                    agent.excluded[action.key] = (
                        f"{agent.name}'s path to {where} is blocked by {label}, which it "
                        "does not recognise as an obstacle anyone can remove"
                    )
                    learned = True
                    continue
                removal = removal_for(agent.kb, agent.graph, sign)
                assert removal is not None
                facts = obstacle_facts(agent.kb, agent.graph, removal, sign)
                gone = gone_event(removal, sign)
                gone_of[blocking.id] = gone
                conditions = agent.extra_conditions.get(action.key, frozenset())
                if gone not in conditions or not facts <= agent.beliefs:
                    agent.beliefs |= facts
                    agent.extra_conditions[action.key] = conditions | {gone}
                    agent.causes.setdefault(gone, f"{agent.name}'s path to {where} is blocked by {quote_name(sign)}")
                    learned = True
            if not learned:
                agent.excluded[action.key] = f"{agent.name}'s path to {where} stays blocked by {', '.join(names)}"
            elif action.key in agent.extra_conditions:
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
                    f"{'that type' if len(types) == 1 else 'those types'}"
                )
            else:
                agent.excluded[action.key] = (
                    f"{agent.name} is walled in: it cannot reach {where} even if every destroyable obstacle "
                    "were removed"
                )
            self._exclude_unreachable(agent, action, place, pose)
            return
        if outcome.status == "angle":
            if self._widen(agent, action, outcome.settings, target, pose, removed_ids, parent, heading):
                return
            tried = ", ".join(f"{a:g}" for a in outcome.tried_alphas)
            agent.excluded[action.key] = (
                f"{agent.name} cannot make the turns to reach {where}: no path within "
                f"the angle limit (tried alpha {tried} deg)"
            )
            return
        agent.excluded[action.key] = f"{agent.name} finds no path to {where}: {outcome.status} ({outcome.reason})"

    def _widen(
        self,
        agent: Member,
        action: GroundAction,
        settings: PlannerSettings,
        target: Target,
        pose: tuple[float, float],
        removed_ids: frozenset[int],
        parent: int,
        heading: float | None,
    ) -> bool:
        """An ``angle`` failure fed back like ``blocked``: the smallest set of at most
        :data:`WIDEN_MAX` destroyable obstacles, among the :data:`WIDEN_NEAREST` nearest to the
        straight line from the pose to the target, whose removal lets the angle-limited path exist
        becomes a condition of the move (a tight corner widened). Not a minimum set in general:
        the search is bounded to those candidates (a minimum set under a turn limit would need a
        search over the obstacle subsets with LIAN in the loop). False when none is found."""
        allowed = self.destroyable[agent.name]
        line = shapely.LineString([pose, (target.x, target.y)])
        candidates = sorted(
            (o.polygon.distance(line), o.id)
            for o in self.workspace.obstacles
            if o.type is not None and o.id not in removed_ids and (allowed is None or o.type in allowed)
        )[:WIDEN_NEAREST]
        for subset in smallest_first([i for _, i in candidates], WIDEN_MAX):
            trial = self.ops.plan(
                pose,
                target,
                settings,
                removed=removed_ids | frozenset(subset),
                ladder=agent.params.angle_ladder,
                destroyable_types=allowed,
                start_heading=heading,
            )
            if not trial.ok:
                continue
            gone = set()
            for obstacle_id in subset:
                learned = self._learn_obstacle(agent, obstacle_id, parent)
                if learned is None:
                    break
                sign, event = learned
                gone.add(event)
                agent.causes.setdefault(
                    event,
                    f"{agent.name} cannot make the turns to {quote_name(target.place)} while {quote_name(sign)} stands",
                )
            else:
                known = agent.extra_conditions.get(action.key, frozenset())
                if frozenset(gone) <= known:
                    return False  # already asked for, and still too tight: give up on this move
                agent.add_conditions(action.key, frozenset(gone))
                return True
        return False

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
            there = frozenset(
                o.id for o in self.workspace.obstacles if o.type is not None and o.polygon.intersection(area).area > 0
            )
            self._under[geometry] = there
        return there

    def _opens_way(
        self, geometry: Polygon, pose: tuple[float, float], removed_ids: frozenset[int], target: Target
    ) -> bool:
        there = self._obstacles_under(geometry)
        if not there:
            return False
        # removing more obstacles only merges free regions: the answer depends on the region the
        # pose is in, not on the pose
        here = self.ops.component(pose, None, removed_ids)
        key = (geometry, removed_ids, here[1] if here is not None else None, target)
        opens = self._opens.get(key)
        if opens is None:
            opens = self._opens[key] = self._reaches(pose, removed_ids | there, target)
        return opens

    def _learn_obstacle(self, agent: Member, obstacle_id: int, parent: int) -> tuple[str, Event] | None:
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

    def _pocket_regions(self, agent: Member) -> dict[str, frozenset[int]]:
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

    def _pocket_conditions(self, agent: Member, action: GroundAction, place: str, parent: int) -> None:
        """After the first blocked move of a kind, make every move into or out of a pocket (a free
        region with a single obstacle as its way out, :meth:`PathOperators.pockets`) need that
        obstacle gone: a necessary condition, so PMA stops trying detours through other pockets
        one at a time. Done once per agent and move bindings other than the two places."""
        own = source_variables(action)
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
            agent.causes.setdefault(
                gone,
                f"{quote_name(sign)} closes the only way into or out of {', '.join(quote_name(n) for n in inside)}",
            )
            conditions = frozenset({gone})
            for start, end in [*((a, b) for a in inside for b in outside), *((a, b) for a in outside for b in inside)]:
                agent.add_conditions(rebound(action, {variable: start, target_var: end}), conditions)

    def _share_feedback(
        self,
        agent: Member,
        action: GroundAction,
        pose: tuple[float, float],
        removed_ids: frozenset[int],
        target: Target,
        parent: int,
    ) -> None:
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
        own = source_variables(action)
        component = self.ops.component(pose, None, removed_ids)
        if len(own) != 1 or component is None:
            return
        variable, conditions = own[0], agent.extra_conditions[action.key]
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
            if (
                target_var is not None
                and name != target.place
                and touched
                and label not in touched
                and len(side) == 1
                and touched <= side
            ):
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

        def give(start: str, needs: frozenset[Event]) -> None:
            """``needs`` become conditions of the move from ``start`` to each of the ends."""
            for end in ends:
                key = rebound(action, {variable: start, target_var: end} if target_var else {variable: start})
                if key != action.key:
                    agent.add_conditions(key, needs)

        for start in starts:
            give(start, conditions)
        for start, ids in sorted(doors.items()):
            learned = [self._learn_obstacle(agent, i, parent) for i in sorted(ids)]
            if ids and all(item is not None for item in learned):
                give(start, frozenset(item[1] for item in learned if item is not None))

    def _share_targets(
        self,
        agent: Member,
        action: GroundAction,
        place: str,
        pose: tuple[float, float],
        removed_ids: frozenset[int],
        gone_of: Mapping[int, Event],
    ) -> None:
        """The other side of :meth:`_share_feedback`: the same move to every other place outside the
        agent's free region gets, as conditions, the smallest subset of the blocking obstacles whose
        removal lets the region reach it (an agent in a pocket needs its door gone whatever the
        destination). Conditions stay sound: a path is still planned, and fed back, for each move."""
        target_var = next((v for v, value in action.bindings if value == place), None)
        here = self.ops.component(pose, None, removed_ids)
        if target_var is None or here is None or not gone_of:
            return
        ids = sorted(gone_of)
        for name in sorted(agent.kb.by_name):
            if name == place:
                continue
            geometry = agent.kb.sign(name).geometry()
            if geometry is None:
                continue
            target = self._place_target(name, geometry)
            if self.ops.touches_component(here, target):
                continue
            subset = self._smallest_opening(pose, removed_ids, ids, len(ids), target)
            if subset is not None:
                agent.add_conditions(rebound(action, {target_var: name}), frozenset(gone_of[i] for i in subset))

    def _exclude_unreachable(self, agent: Member, action: GroundAction, place: str, pose: tuple[float, float]) -> None:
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
            agent.excluded.setdefault(
                rebound(action, {variable: name}), reason.replace(quote_name(place), quote_name(name))
            )
