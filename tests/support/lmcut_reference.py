"""The pure-Python LM-cut that ran before the compiled one (engine.lmcut_kernel), kept as the
reference its values are compared with: lists and sets of atom numbers, ``h_max`` updated
incrementally after each cut with a heap."""

from __future__ import annotations

import heapq
import math

from engine.heuristic import StripsTask


class ReferenceLandmarkCut:
    """LM-cut (Helmert & Domshlak 2009): an admissible estimate of the actions needed from the
    start to make a set of atoms true, much closer to the truth than ``h_max``.

    Repeatedly: ``h_max`` with the current action costs; the actions that lead from the part of
    the justification graph reached from the start into the zone from which the goal is reached
    at no cost form a disjunctive landmark (every plan uses one of them); their least cost is
    added to the estimate and taken off each of them. Only the actions relevant to the goal
    (backward from it) take part. Unit costs to begin with, so every cost is 0 or 1 and ``h_max``
    is a breadth-first sweep over two buckets (this level, the next) rather than a heap.
    """

    def __init__(self, task: StripsTask) -> None:
        self.size = task.size
        self.init = tuple(sorted(task.init))
        self.init_set = task.init
        self.pre = [tuple(sorted(pre)) for pre, _, _ in task.actions]
        self.add = [tuple(sorted(add)) for _, add, _ in task.actions]
        self.achievers = task.achievers
        users: list[list[int]] = [[] for _ in range(task.size)]
        for number, conditions in enumerate(self.pre):
            for atom in conditions:
                users[atom].append(number)
        self.users = users
        self.free = [number for number, conditions in enumerate(self.pre) if not conditions]

    def __call__(self, goal: frozenset[int]) -> float:
        init = self.init_set
        if goal <= init:
            return 0
        pre, add, users, achievers = self.pre, self.add, self.users, self.achievers
        # only the actions that can contribute to the goal (backward relevance) take part: the
        # others keep the cost -1 and are skipped
        cost = [-1] * len(pre)
        seen_atoms = bytearray(self.size)
        stack = list(goal)
        for atom in stack:
            seen_atoms[atom] = 1
        while stack:
            atom = stack.pop()
            if atom in init:
                continue
            for number in achievers[atom]:
                if cost[number] < 0:
                    cost[number] = 1
                    for p in pre[number]:
                        if not seen_atoms[p]:
                            seen_atoms[p] = 1
                            stack.append(p)
        starts = [a for a in self.init if seen_atoms[a]]
        free = [n for n in self.free if cost[n] >= 0]
        waiting_start = [len(p) for p in pre]
        target = tuple(goal)
        total = 0
        level, pcf = self._hmax(cost, waiting_start, starts, free)
        # each enabled action's h_max (the level of its costliest condition), kept up to date
        enabled = [0 if pcf[n] < 0 else level[pcf[n]] for n in range(len(pre))]
        while True:
            levels = [level[g] for g in target]
            if min(levels) < 0:
                return math.inf
            value = max(levels)
            if value == 0:
                return total
            # the goal zone: atoms from which the goal is reached through zero-cost actions
            zone = bytearray(self.size)
            goal_pcf = max(target, key=lambda g: level[g])  # the artificial goal action's
            zone[goal_pcf] = 1
            stack = [goal_pcf]
            while stack:
                atom = stack.pop()
                for number in achievers[atom]:
                    if cost[number] == 0:
                        condition = pcf[number]
                        if condition >= 0 and not zone[condition]:
                            zone[condition] = 1
                            stack.append(condition)
            # forward from the start over the justification graph (an action hangs below its
            # precondition choice), stopping at the zone
            below: list[list[int]] = [[] for _ in range(self.size)]
            for number, condition in enumerate(pcf):
                if condition >= 0 and cost[number] >= 0:
                    below[condition].append(number)
            reached = bytearray(self.size)
            for atom in starts:
                reached[atom] = 1
            cut: set[int] = set()
            frontier = list(starts)
            sources: list[int] = free
            while True:
                for number in sources:
                    for q in add[number]:
                        if zone[q]:
                            cut.add(number)
                        elif not reached[q]:
                            reached[q] = 1
                            frontier.append(q)
                if not frontier:
                    break
                sources = below[frontier.pop()]
            if not cut:
                return math.inf  # cannot happen for a finite h_max; never a wrong estimate
            total += 1  # every cost is 0 or 1 and those in the cut are 1
            # h_max again, incrementally: the cut's actions now cost 0, so levels only fall,
            # and only downstream of them (cheapest first; the others keep theirs)
            queue: list[tuple[int, int]] = []
            for number in cut:
                cost[number] = 0
                for q in add[number]:
                    if enabled[number] < level[q]:
                        queue.append((enabled[number], q))
            heapq.heapify(queue)
            while queue:
                value, atom = heapq.heappop(queue)
                if value >= level[atom]:
                    continue
                level[atom] = value
                for number in users[atom]:
                    c = cost[number]
                    if c < 0 or pcf[number] < 0:
                        continue  # irrelevant, or never enabled (a fall enables nothing)
                    if pcf[number] != atom:
                        continue  # its costliest condition is another one: its h_max stays
                    costliest = max(reversed(pre[number]), key=level.__getitem__)  # as _hmax
                    pcf[number] = costliest
                    new = level[costliest]
                    if new < enabled[number]:
                        enabled[number] = new
                        offered = new + c
                        for effect in add[number]:
                            if offered < level[effect]:
                                heapq.heappush(queue, (offered, effect))

    def _hmax(
        self, cost: list[int], waiting_start: list[int], starts: list[int], free: list[int]
    ) -> tuple[list[int], list[int]]:
        """``h_max`` of every atom (-1: unreached) with costs 0 or 1 over the relevant actions
        (cost >= 0), and each action's precondition choice (its costliest condition, the
        highest-numbered among equals: the one a heap ordered by level and number settles last;
        -1 when it has none or is never enabled)."""
        pre, pre_add, users = self.pre, self.add, self.users
        level = [-1] * self.size
        waiting = waiting_start.copy()
        pcf = [-1] * len(cost)
        now = list(starts)
        later: list[int] = []
        for number in free:
            (now if cost[number] == 0 else later).extend(pre_add[number])
        depth = 0
        while now or later:
            index = 0
            while index < len(now):
                atom = now[index]
                index += 1
                if level[atom] >= 0:
                    continue
                level[atom] = depth
                for number in users[atom]:
                    c = cost[number]
                    if c < 0:
                        continue
                    waiting[number] -= 1
                    if waiting[number] == 0:
                        # the costliest condition, the highest-numbered one among equals
                        pcf[number] = max(reversed(pre[number]), key=level.__getitem__)
                        queue = now if c == 0 else later
                        for effect in pre_add[number]:
                            if level[effect] < 0:
                                queue.append(effect)
            now, later = later, []
            depth += 1
        return level, pcf
