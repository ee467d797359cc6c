"""Fact costs and mutexes of a STRIPS task, computed once forward from the initial situation.

HSPr (Bonet & Geffner, "Planning as heuristic search", AIJ 2001) searches backward from the goal
and estimates each regressed goal from costs computed *once*, forward from the start: the cost of
a set of atoms is then a table lookup instead of a new relaxed reachability analysis per state.

* :func:`fact_costs` - ``h_add`` (an atom costs one more than the sum of the costs of the cheapest
  achiever's conditions; informative, not admissible) or ``h_max`` (the max; admissible);
* :func:`pair_costs` - ``h^2`` (Haslum & Geffner 2000): the cost of every pair of atoms, an
  admissible estimate stronger than ``h_max``; a pair that cannot be reached together (infinite
  cost) is a *mutex*, so a regressed goal holding both is impossible and pruned;
* :func:`mutexes` - the same mutexes without the costs, as bitsets (plain Python integers: bit
  ``q`` of ``mutexes(task)[p]`` is set when ``p`` and ``q`` are never true together), much
  cheaper than the cost table;
* :func:`relaxed_plans` - for every atom, the actions of its relaxed plan through the cheapest
  achievers by ``h_add`` (a bitset): a goal's FF-style estimate is the number of distinct actions
  in the union of its atoms' plans, a few integer operations per regressed goal.

The task is the integer form :class:`StripsTask` (atoms numbered, one cost per action);
negative conditions are compiled away into complementary atoms first (:func:`compile_task`).

Examples
--------
>>> task = StripsTask(3, frozenset({0}), frozenset({2}),
...                   ((frozenset({0}), frozenset({1}), frozenset({0})),
...                    (frozenset({1}), frozenset({2}), frozenset())))
>>> fact_costs(task, "add"), fact_costs(task, "max")
([0, 1, 2], [0, 1, 2])
>>> bin(mutexes(task)[0])  # atom 0 is never true with atom 1 or atom 2
'0b110'
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np  # only h^2 and LM-cut need numpy: imported when they are computed

INFINITE = (2**31 - 1) // 4  # h^2 entries (int32) at or above this are unreachable pairs


@dataclass(frozen=True)
class StripsTask:
    """Atoms ``0 .. size-1``; ``actions[i] = (pre, add, delete)`` as frozensets of atom numbers."""

    size: int
    init: frozenset[int]
    goal: frozenset[int]
    actions: tuple[tuple[frozenset[int], frozenset[int], frozenset[int]], ...]
    achievers: tuple[tuple[int, ...], ...] = field(default=(), compare=False)

    def __post_init__(self) -> None:
        if not self.achievers:
            table: list[list[int]] = [[] for _ in range(self.size)]
            for number, (_, add, _) in enumerate(self.actions):
                for atom in add:
                    table[atom].append(number)
            object.__setattr__(self, "achievers", tuple(tuple(a) for a in table))


def compile_task(
    size: int,
    init: frozenset[int],
    goal: frozenset[int],
    actions: Sequence[tuple[frozenset[int], frozenset[int], frozenset[int], frozenset[int]]],
) -> tuple[StripsTask, dict[int, int]]:
    """The task with negative conditions replaced by complementary atoms.

    ``actions[i] = (pre, absent, add, delete)``. An atom ``p`` some action needs absent gets a
    complement ``not p`` (numbered from ``size`` on): true at the start iff ``p`` is not, deleted
    by every action that adds ``p``, added by every action that deletes ``p`` without adding it.
    Returns the task and ``{p: not p}``.

    Examples
    --------
    >>> task, negated = compile_task(2, frozenset(), frozenset({1}),
    ...     [(frozenset(), frozenset({0}), frozenset({1}), frozenset())])
    >>> negated, task.init, task.actions[0][0]
    ({0: 2}, frozenset({2}), frozenset({2}))
    """
    negated: dict[int, int] = {}
    for _, absent, _, _ in actions:
        for atom in sorted(absent):
            if atom not in negated:
                negated[atom] = size + len(negated)
    compiled = []
    for pre, absent, add, delete in actions:
        new_pre = pre | {negated[a] for a in absent}
        new_add = add | {negated[a] for a in delete if a in negated and a not in add}
        new_delete = delete | {negated[a] for a in add if a in negated}
        compiled.append((frozenset(new_pre), frozenset(new_add), frozenset(new_delete - new_add)))
    start = init | {n for a, n in negated.items() if a not in init}
    return StripsTask(size + len(negated), frozenset(start), goal, tuple(compiled)), negated


def fact_costs(task: StripsTask, kind: str = "add") -> list[float]:
    """``h_add`` or ``h_max`` cost of every atom from the start (unit action costs; inf if never).

    A generalised Dijkstra: atoms are settled cheapest first; an action fires once all its
    conditions are settled, offering its effects ``1 + sum`` (or ``max``) of their costs.
    """
    combine_max = kind == "max"
    if kind not in ("add", "max"):
        raise ValueError(f"fact costs: kind {kind!r} is not 'add' or 'max'")
    cost = [float("inf")] * task.size
    waiting = [len(pre) for pre, _, _ in task.actions]
    partial = [0.0] * len(task.actions)
    users: list[list[int]] = [[] for _ in range(task.size)]
    queue: list[tuple[float, int]] = []
    for number, (pre, add, _) in enumerate(task.actions):
        for atom in pre:
            users[atom].append(number)
        if not pre:
            for atom in add:
                queue.append((1.0, atom))
    for atom in task.init:
        queue.append((0.0, atom))
    heapq.heapify(queue)
    settled = [False] * task.size
    while queue:
        value, atom = heapq.heappop(queue)
        if settled[atom]:
            continue
        settled[atom] = True
        cost[atom] = value
        for number in users[atom]:
            partial[number] = max(partial[number], value) if combine_max else partial[number] + value
            waiting[number] -= 1
            if waiting[number] == 0:
                offered = partial[number] + 1.0
                for effect in task.actions[number][1]:
                    if not settled[effect] and offered < cost[effect]:
                        cost[effect] = offered
                        heapq.heappush(queue, (offered, effect))
    return [int(c) if c != float("inf") else c for c in cost]


def pair_costs(task: StripsTask) -> np.ndarray:
    """``h^2`` of every pair of atoms (the diagonal is ``h^2`` of single atoms), unit costs.

    Bellman-Ford style, one row update per action and effect until nothing changes: for an
    action with conditions ``P`` (cost ``c = h2(P)``) and an effect ``p``, a pair ``{p, q}`` costs
    at most ``1 + c`` when ``q`` is also an effect, ``1 + h2(P + q)`` when the action leaves ``q``
    alone. Entries ``>= INFINITE`` are mutex pairs.
    """
    import numpy as np

    n = task.size
    table = np.full((n, n), INFINITE, dtype=np.int32)
    init = np.fromiter(sorted(task.init), dtype=np.intp, count=len(task.init))
    table[np.ix_(init, init)] = 0
    prepared = []
    for pre, add, delete in task.actions:
        p = np.fromiter(sorted(pre), dtype=np.intp, count=len(pre))
        a = np.fromiter(sorted(add), dtype=np.intp, count=len(add))
        touched = np.fromiter(sorted(add | delete), dtype=np.intp, count=len(add | delete))
        prepared.append((p, a, touched))
    changed = True
    while changed:
        changed = False
        diagonal = table.diagonal().copy()
        for p, a, touched in prepared:
            if len(p):
                c = int(table[np.ix_(p, p)].max())
                if c >= INFINITE:
                    continue
                others = table[p].max(axis=0)
                np.maximum(others, c, out=others)
            else:
                c = 0
                others = np.zeros(n, dtype=np.int32)
            np.maximum(others, diagonal, out=others)
            others += 1
            others[touched] = INFINITE
            others[a] = c + 1
            for atom in a:
                row = table[atom]
                better = others < row
                if better.any():
                    np.minimum(row, others, out=row)
                    table[:, atom] = row
                    changed = True
            if changed:
                diagonal = table.diagonal().copy()
    return table


class LandmarkCut:
    """LM-cut (Helmert & Domshlak 2009): an admissible estimate of the actions needed from the
    start to make a set of atoms true, much closer to the truth than ``h_max``.

    Repeatedly: ``h_max`` with the current action costs; the actions that lead from the part of
    the justification graph reached from the start into the zone from which the goal is reached
    at no cost form a disjunctive landmark (every plan uses one of them); their least cost is
    added to the estimate and taken off each of them. Only the actions relevant to the goal
    (backward from it) take part. Ties: an action's precondition choice is its costliest
    condition, the highest-numbered among equals; the goal's is the first costliest atom in the
    goal's iteration order. The loops run compiled over the task's arrays
    (:mod:`engine.lmcut_kernel`, which imports numba: only when an estimator is made).

    Examples
    --------
    >>> f = frozenset
    >>> task = StripsTask(4, f({0}), f({3}), ((f({0}), f({1}), f()), (f({0}), f({2}), f()),
    ...                                      (f({1, 2}), f({3}), f())))
    >>> LandmarkCut(task)(f({3})), fact_costs(task, "max")[3]
    (3, 2)
    """

    def __init__(self, task: StripsTask) -> None:
        import numpy as np

        from engine.lmcut_kernel import flatten, landmark_cut

        self.init = task.init
        self._kernel: Callable[..., int] = landmark_cut  # goal, the task's arrays, the start
        *self._arrays, self._start = flatten(task.size, task.init, [(pre, add) for pre, add, _ in task.actions])
        self._size = task.size
        self._goal = np.fromiter(task.goal, dtype=np.int64, count=len(task.goal))
        self._goal_mask = mask_of(task.goal)

    def __call__(self, goal: frozenset[int]) -> float:
        """LM-cut of ``goal`` from the start."""
        import numpy as np

        if goal <= self.init:
            return 0
        value = self._kernel(np.fromiter(goal, dtype=np.int64, count=len(goal)), *self._arrays, self._start)
        return math.inf if value < 0 else value

    def from_state(self, state: int) -> float:
        """LM-cut of the task's goal from the situation ``state`` (a bitset of atoms).

        Examples
        --------
        >>> f = frozenset
        >>> task = StripsTask(3, f({0}), f({2}), ((f({0}), f({1}), f({0})), (f({1}), f({2}), f())))
        >>> estimate = LandmarkCut(task)
        >>> estimate.from_state(0b001), estimate.from_state(0b010), estimate.from_state(0b100)
        (2, 1, 0)
        """
        import numpy as np

        if state & self._goal_mask == self._goal_mask:
            return 0
        packed = np.frombuffer(state.to_bytes((self._size + 7) // 8, "little"), dtype=np.uint8)
        holds = np.unpackbits(packed, count=self._size, bitorder="little").view(np.bool_)
        value = self._kernel(self._goal, *self._arrays, holds)
        return math.inf if value < 0 else value


def bits(mask: int) -> Iterator[int]:
    """The atom numbers of a bitset, lowest first.

    Examples
    --------
    >>> list(bits(0b10110))
    [1, 2, 4]
    """
    while mask:
        low = mask & -mask
        yield low.bit_length() - 1
        mask ^= low


def mask_of(atoms: Iterable[int]) -> int:
    """The bitset of some atom numbers.

    Examples
    --------
    >>> bin(mask_of([0, 2]))
    '0b101'
    """
    mask = 0
    for atom in atoms:
        mask |= 1 << atom
    return mask


def mutexes(task: StripsTask) -> tuple[int, ...]:
    """For every atom reachable alone, the bitset of the atoms it is never true together with.

    The fixpoint of :func:`pair_costs` without the costs: a set of pairs reached so far (one
    bitset of partners per atom; bit ``p`` of row ``p``: ``p`` reached alone), grown by every
    action whose conditions are pairwise reached, until nothing changes. An unreachable atom has
    no partners (it is pruned by its infinite cost instead).
    """
    reach = [0] * task.size
    init = mask_of(task.init)
    for atom in task.init:
        reach[atom] = init
    prepared = [
        (tuple(pre), mask_of(pre), tuple(add), mask_of(add), ~mask_of(add | delete))
        for pre, add, delete in task.actions
    ]
    alone = init  # the atoms reached alone: the diagonal
    changed = True
    while changed:
        changed = False
        for pre, pre_mask, add, add_mask, untouched in prepared:
            others = alone
            for atom in pre:
                row = reach[atom]
                if row & pre_mask != pre_mask:
                    break
                others &= row
            else:
                others = (others & untouched) | add_mask
                for atom in add:
                    new = others & ~reach[atom]
                    if new:
                        changed = True
                        reach[atom] |= new
                        bit = 1 << atom
                        for partner in bits(new & ~bit):
                            reach[partner] |= bit
                alone |= add_mask
    return tuple(alone & ~reach[atom] if alone >> atom & 1 else 0 for atom in range(task.size))


def relaxed_plans(task: StripsTask, costs: Sequence[float]) -> tuple[int, ...]:
    """For every atom, the bitset of the actions of its relaxed plan (0 at the start or never).

    The plan of an atom is its cheapest achiever by ``costs`` (``h_add``; ties: the lower action
    number) with the plans of that achiever's conditions; the achiever's conditions are cheaper
    than the atom, so the atoms are taken cheapest first. A regressed goal's estimate is the
    number of actions in the union of its atoms' plans: FF's count of distinct actions, with the
    relaxed plan computed once from the start as HSPr computes its costs.

    Examples
    --------
    >>> f = frozenset
    >>> task = StripsTask(3, f(), f({2}), ((f(), f({0, 1}), f()), (f({0, 1}), f({2}), f())))
    >>> [bin(m) for m in relaxed_plans(task, fact_costs(task, "add"))]  # h_add of 2 is 3, FF 2
    ['0b1', '0b1', '0b11']
    """
    plans = [0] * task.size
    for atom in sorted(range(task.size), key=lambda a: costs[a]):
        if atom in task.init or math.isinf(costs[atom]):
            continue
        supporter = min(task.achievers[atom], key=lambda n: (sum(costs[q] for q in task.actions[n][0]), n))
        plan = 1 << supporter
        for condition in task.actions[supporter][0]:
            plan |= plans[condition]
        plans[atom] = plan
    return tuple(plans)


__all__ = [
    "INFINITE",
    "LandmarkCut",
    "StripsTask",
    "bits",
    "compile_task",
    "fact_costs",
    "mask_of",
    "mutexes",
    "pair_costs",
    "relaxed_plans",
]
