"""Fact costs and mutexes of a STRIPS task, computed once forward from the initial situation.

HSPr (Bonet & Geffner, "Planning as heuristic search", AIJ 2001) searches backward from the goal
and estimates each regressed goal from costs computed *once*, forward from the start: the cost of
a set of atoms is then a table lookup instead of a new relaxed reachability analysis per state.

* :func:`fact_costs` - ``h_add`` (an atom costs one more than the sum of the costs of the cheapest
  achiever's conditions; informative, not admissible) or ``h_max`` (the max; admissible);
* :func:`pair_costs` - ``h^2`` (Haslum & Geffner 2000): the cost of every pair of atoms, an
  admissible estimate stronger than ``h_max``; a pair that cannot be reached together (infinite
  cost) is a *mutex*, so a regressed goal holding both is impossible and pruned.

The task is the integer form :class:`StripsTask` (atoms numbered, one cost per action);
negative conditions are compiled away into complementary atoms first (:func:`compile_task`).

Examples
--------
>>> task = StripsTask(3, frozenset({0}), frozenset({2}),
...                   ((frozenset({0}), frozenset({1}), frozenset({0})),
...                    (frozenset({1}), frozenset({2}), frozenset())))
>>> fact_costs(task, "add"), fact_costs(task, "max")
([0, 1, 2], [0, 1, 2])
>>> mutexes(pair_costs(task))[0]
frozenset({1, 2})
"""

from __future__ import annotations

import heapq
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

INFINITE = np.iinfo(np.int32).max // 4  # h^2 entries at or above this are unreachable pairs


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


def compile_task(size: int, init: frozenset[int], goal: frozenset[int],
                 actions: Sequence[tuple[frozenset[int], frozenset[int], frozenset[int], frozenset[int]]]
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
    return [int(c) if c != float("inf") else c for c in cost]  # type: ignore[misc]


def pair_costs(task: StripsTask) -> np.ndarray:
    """``h^2`` of every pair of atoms (the diagonal is ``h^2`` of single atoms), unit costs.

    Bellman-Ford style, one row update per action and effect until nothing changes: for an
    action with conditions ``P`` (cost ``c = h2(P)``) and an effect ``p``, a pair ``{p, q}`` costs
    at most ``1 + c`` when ``q`` is also an effect, ``1 + h2(P + q)`` when the action leaves ``q``
    alone. Entries ``>= INFINITE`` are mutex pairs.
    """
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


def mutexes(pairs: np.ndarray) -> tuple[frozenset[int], ...]:
    """For every atom reachable alone, the atoms it can never hold together with."""
    reachable = pairs.diagonal() < INFINITE
    result = []
    for atom in range(pairs.shape[0]):
        if not reachable[atom]:
            result.append(frozenset())
            continue
        partners = np.nonzero((pairs[atom] >= INFINITE) & reachable)[0]
        result.append(frozenset(int(q) for q in partners))
    return tuple(result)


__all__ = ["INFINITE", "StripsTask", "compile_task", "fact_costs", "mutexes", "pair_costs"]
