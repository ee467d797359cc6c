"""The compiled core of LM-cut (:class:`engine.heuristic.LandmarkCut`) over integer arrays.

The task is flattened once into CSR arrays (``*_start[i] .. *_start[i + 1]`` delimit row ``i``):
each action's conditions and effects (atom numbers, ascending), each atom's achievers and users
(action numbers, ascending). :func:`landmark_cut` then runs one estimate without touching a
Python object: 10 to 70 times faster than the same loops over lists were (miconic tasks 9, 10).

Kept in a module of its own so that only the complete search imports numba (through
:mod:`grid._jit`, which sets the kernels' cache folder first), and so that numba's cache, which
checks the defining file alone, sees every change: the kernel calls nothing of another file.

Examples
--------
>>> import numpy as np
>>> arrays = flatten(3, [0], [((0,), (1,)), ((1,), (2,))])
>>> landmark_cut(np.array([2]), *arrays)
2
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Sequence
from typing import Any, TypeVar, cast

import numpy as np

from grid._jit import numba  # the grid's numba import: the cache folder is set before numba loads

F = TypeVar("F", bound=Callable[..., Any])
UNREACHABLE = -1  # what the kernel answers for a goal the relaxed task cannot reach


def _compiled(func: F) -> F:
    """``numba.njit`` (``nogil``, as the grid kernels), cached on disk only for this module's
    normal import: a run of the file under another name would leave a cache entry that names a
    module the normal import cannot find."""
    keep = func.__module__ == "engine.lmcut_kernel" and os.path.isfile(func.__code__.co_filename)
    return cast(F, numba.njit(nogil=True, cache=keep)(func))


def _rows(rows: Sequence[Sequence[int]]) -> tuple[np.ndarray, np.ndarray]:
    """CSR form of some rows of integers: ``(start, flat)``."""
    start = np.zeros(len(rows) + 1, dtype=np.int64)
    start[1:] = np.cumsum([len(r) for r in rows])
    flat = np.fromiter((x for r in rows for x in r), dtype=np.int64, count=int(start[-1]))
    return start, flat


def flatten(
    size: int, init: Iterable[int], actions: Sequence[tuple[Iterable[int], Iterable[int]]]
) -> tuple[np.ndarray, ...]:
    """The arrays :func:`landmark_cut` takes after the goal, from ``(conditions, effects)`` per action.

    Returns ``(pre_start, pre, add_start, add, achiever_start, achievers, user_start, users,
    is_init)``; every row sorted ascending.
    """
    pre = [sorted(p) for p, _ in actions]
    add = [sorted(a) for _, a in actions]
    achievers: list[list[int]] = [[] for _ in range(size)]
    users: list[list[int]] = [[] for _ in range(size)]
    for number in range(len(actions)):
        for atom in add[number]:
            achievers[atom].append(number)
        for atom in pre[number]:
            users[atom].append(number)
    is_init = np.zeros(size, dtype=np.bool_)
    is_init[list(init)] = True
    return (*_rows(pre), *_rows(add), *_rows(achievers), *_rows(users), is_init)


@_compiled
def _enter(
    number: int,
    add_start: np.ndarray,
    add: np.ndarray,
    zone: np.ndarray,
    reached: np.ndarray,
    stack: np.ndarray,
    top: int,
    in_cut: np.ndarray,
    cut: np.ndarray,
    n_cut: int,
) -> tuple[int, int]:
    """An action reached from the start: it joins the cut if an effect is in the goal zone; its
    other effects not reached yet are pushed. Returns the new ``(n_cut, top)``."""
    for j in range(add_start[number], add_start[number + 1]):
        q = add[j]
        if zone[q]:
            if not in_cut[number]:
                in_cut[number] = True
                cut[n_cut] = number
                n_cut += 1
        elif not reached[q]:
            reached[q] = True
            stack[top] = q
            top += 1
    return n_cut, top


@_compiled
def _choice(number: int, pre_start: np.ndarray, pre: np.ndarray, level: np.ndarray) -> int:
    """An action's precondition choice: its costliest condition, the highest-numbered among equals."""
    choice = pre[pre_start[number]]
    for j in range(pre_start[number] + 1, pre_start[number + 1]):
        if level[pre[j]] >= level[choice]:
            choice = pre[j]
    return int(choice)


@_compiled
def _push(heap: np.ndarray, size: int, key: int) -> tuple[np.ndarray, int]:
    """Push ``key`` on the binary min-heap ``heap[:size]``, doubling the array when it is full."""
    if size == heap.shape[0]:
        bigger = np.empty(2 * size, dtype=np.int64)
        bigger[:size] = heap
        heap = bigger
    i = size
    heap[i] = key
    while i > 0:
        parent = (i - 1) >> 1
        if heap[parent] <= key:
            break
        heap[i] = heap[parent]
        i = parent
    heap[i] = key
    return heap, size + 1


@_compiled
def _pop(heap: np.ndarray, size: int) -> tuple[int, int]:
    """The least key of ``heap[:size]``, removed; returns it and the new size."""
    least = heap[0]
    size -= 1
    last = heap[size]
    i = 0
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and heap[child + 1] < heap[child]:
            child += 1
        if last <= heap[child]:
            break
        heap[i] = heap[child]
        i = child
    heap[i] = last
    return least, size


@_compiled
def landmark_cut(
    goal: np.ndarray,
    pre_start: np.ndarray,
    pre: np.ndarray,
    add_start: np.ndarray,
    add: np.ndarray,
    achiever_start: np.ndarray,
    achievers: np.ndarray,
    user_start: np.ndarray,
    users: np.ndarray,
    is_init: np.ndarray,
) -> int:
    """LM-cut of the atoms ``goal`` (unit action costs), :data:`UNREACHABLE` if they cannot be
    reached; ``goal`` in the order its ties are broken (the first costliest atom is the goal's
    precondition choice).

    Only the actions relevant to the goal (backward from it, not through atoms true at the start)
    take part. Every cost is 0 or 1 (the cut's actions cost 1 and go to 0). ``h_max`` is computed
    once, breadth first; after a cut, levels can only fall, and only downstream of the cut's
    actions: they are lowered cheapest first from a heap, an action's precondition choice chosen
    again when its own falls. The choice is its costliest condition, the highest-numbered among
    equals; the values are those of a full recomputation after each cut.
    """
    n_atoms = is_init.shape[0]
    n_actions = pre_start.shape[0] - 1
    cost = np.full(n_actions, -1, dtype=np.int64)  # -1: irrelevant to the goal
    seen = np.zeros(n_atoms, dtype=np.bool_)
    stack = np.empty(n_atoms, dtype=np.int64)  # every atom is pushed at most once
    top = 0
    for g in goal:
        if not seen[g]:
            seen[g] = True
            stack[top] = g
            top += 1
    while top > 0:
        top -= 1
        atom = stack[top]
        if is_init[atom]:
            continue
        for k in range(achiever_start[atom], achiever_start[atom + 1]):
            number = achievers[k]
            if cost[number] < 0:
                cost[number] = 1
                for j in range(pre_start[number], pre_start[number + 1]):
                    p = pre[j]
                    if not seen[p]:
                        seen[p] = True
                        stack[top] = p
                        top += 1
    n_starts = 0
    starts = np.empty(n_atoms, dtype=np.int64)
    for atom in range(n_atoms):
        if is_init[atom] and seen[atom]:
            starts[n_starts] = atom
            n_starts += 1
    n_free = 0
    free = np.empty(n_actions, dtype=np.int64)  # relevant actions without conditions
    for number in range(n_actions):
        if cost[number] >= 0 and pre_start[number] == pre_start[number + 1]:
            free[n_free] = number
            n_free += 1

    level = np.empty(n_atoms, dtype=np.int64)
    pcf = np.empty(n_actions, dtype=np.int64)  # precondition choice; -1: none or never enabled
    waiting = np.empty(n_actions, dtype=np.int64)
    capacity = add.shape[0] + n_atoms  # an atom is queued once per start and per enabling
    now = np.empty(capacity, dtype=np.int64)
    later = np.empty(capacity, dtype=np.int64)
    zone = np.zeros(n_atoms, dtype=np.bool_)
    reached = np.zeros(n_atoms, dtype=np.bool_)
    in_cut = np.zeros(n_actions, dtype=np.bool_)
    cut = np.empty(n_actions, dtype=np.int64)
    # h_max of every atom (-1: unreached) while every relevant action costs 1: a breadth-first
    # sweep, level by level; after each cut only the levels downstream of its actions fall
    level[:] = -1
    pcf[:] = -1
    for number in range(n_actions):
        waiting[number] = pre_start[number + 1] - pre_start[number]
    n_now = 0
    n_later = 0
    for i in range(n_starts):
        now[n_now] = starts[i]
        n_now += 1
    for i in range(n_free):
        number = free[i]
        for k in range(add_start[number], add_start[number + 1]):
            later[n_later] = add[k]
            n_later += 1
    depth = 0
    while n_now > 0 or n_later > 0:
        i = 0
        while i < n_now:
            atom = now[i]
            i += 1
            if level[atom] >= 0:
                continue
            level[atom] = depth
            for k in range(user_start[atom], user_start[atom + 1]):
                number = users[k]
                if cost[number] < 0:
                    continue
                waiting[number] -= 1
                if waiting[number] == 0:
                    # its last condition is settled: it is enabled at this level
                    pcf[number] = _choice(number, pre_start, pre, level)
                    for j in range(add_start[number], add_start[number + 1]):
                        if level[add[j]] < 0:
                            later[n_later] = add[j]
                            n_later += 1
        now, later = later, now
        n_now = n_later
        n_later = 0
        depth += 1
    # each enabled action's h_max (the level of its precondition choice), kept up to date
    enabled = np.zeros(n_actions, dtype=np.int64)
    for number in range(n_actions):
        if pcf[number] >= 0:
            enabled[number] = level[pcf[number]]
    heap = np.empty(n_atoms + add.shape[0], dtype=np.int64)  # value * n_atoms + atom
    total = 0
    while True:
        value = -1
        goal_choice = -1
        for g in goal:
            if level[g] < 0:
                return UNREACHABLE
            if level[g] > value:
                value = level[g]
                goal_choice = g
        if value == 0:
            return total

        # the goal zone: atoms from which the goal is reached through zero-cost actions
        zone[:] = False
        zone[goal_choice] = True
        stack[0] = goal_choice
        top = 1
        while top > 0:
            top -= 1
            atom = stack[top]
            for k in range(achiever_start[atom], achiever_start[atom + 1]):
                number = achievers[k]
                if cost[number] == 0:
                    choice = pcf[number]
                    if choice >= 0 and not zone[choice]:
                        zone[choice] = True
                        stack[top] = choice
                        top += 1

        # forward from the start over the justification graph (an action hangs below its
        # precondition choice), stopping at the zone: the actions that enter it form the cut
        reached[:] = False
        in_cut[:] = False
        n_cut = 0
        top = 0
        for i in range(n_starts):
            reached[starts[i]] = True
            stack[top] = starts[i]
            top += 1
        for i in range(n_free):
            n_cut, top = _enter(free[i], add_start, add, zone, reached, stack, top, in_cut, cut, n_cut)
        while top > 0:
            top -= 1
            atom = stack[top]
            for k in range(user_start[atom], user_start[atom + 1]):
                number = users[k]
                if cost[number] >= 0 and pcf[number] == atom:
                    n_cut, top = _enter(number, add_start, add, zone, reached, stack, top, in_cut, cut, n_cut)
        if n_cut == 0:
            return UNREACHABLE  # cannot happen for a finite h_max; never a wrong estimate
        total += 1  # every cost is 0 or 1 and those in the cut are 1
        # the cut's actions now cost 0: their effects may fall to their h_max, and what
        # depends on those through its precondition choice after them, cheapest first
        size = 0
        for i in range(n_cut):
            number = cut[i]
            cost[number] = 0
            for j in range(add_start[number], add_start[number + 1]):
                if enabled[number] < level[add[j]]:
                    heap, size = _push(heap, size, enabled[number] * n_atoms + add[j])
        while size > 0:
            key, size = _pop(heap, size)
            fallen = key // n_atoms
            atom = key - fallen * n_atoms
            if fallen >= level[atom]:
                continue
            level[atom] = fallen
            for k in range(user_start[atom], user_start[atom + 1]):
                number = users[k]
                c = cost[number]
                if c < 0 or pcf[number] != atom:
                    continue  # irrelevant, never enabled, or its costliest condition is another
                choice = _choice(number, pre_start, pre, level)
                pcf[number] = choice
                if level[choice] < enabled[number]:
                    enabled[number] = level[choice]
                    offered = enabled[number] + c
                    for j in range(add_start[number], add_start[number + 1]):
                        if offered < level[add[j]]:
                            heap, size = _push(heap, size, offered * n_atoms + add[j])


__all__ = ["UNREACHABLE", "flatten", "landmark_cut"]
