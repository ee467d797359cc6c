"""Symbolic PMA planning on growing smart-relocation tasks: wall time and regressed goals expanded.

Each task has N agents, M obstacles of K types, a goal place and a few free places. Agent A1 can
destroy nothing (as in the paper); agent ``Ai`` destroys type ``ot(i mod K)``. Two planning
problems per task, both as the coalition poses them after path feedback:

* **ask**: A1's moves out of its start need ``k`` obstacles gone (``k = min(4, M)``): the plan
  asks helpers to destroy them, then moves (``k + 1`` steps, ``k`` of them messages);
* **own**: A2 must reach the goal and make ``k`` obstacles gone itself where it can, asking for
  the others (own moves to each obstacle, own destroys, messages).

A last table re-plans the **ask** problem ten times, one more detour excluded each time (as path
feedback does), with one-shot :func:`engine.pma.pma` calls and with one reused
:class:`engine.pma.Planner`, and prints both totals and their ratio.

Run: ``python bench/bench_pma.py [--repeat 5]``. Prints one line per size with median time,
median expansions and plan lengths, and the ratio of time to the smallest size.
"""

from __future__ import annotations

import argparse
import random
import statistics
import time

from engine.pma import Planner, pma
from kb import (
    AgentSpec,
    Capability,
    CausalMatrix,
    Constraint,
    Meaning,
    Operator,
    Parameter,
    Point,
    Sign,
    Significance,
    SignLink,
    Variable,
    World,
    situation,
)
from kb.params import CognitiveParameters

SIZES = ((2, 5), (5, 10), (10, 30), (20, 50), (50, 100))
TYPES = 3
FREE_PLACES = 5


def _significances() -> tuple[Significance, Significance]:
    v = Variable
    move = Significance(
        "move",
        (Parameter("a", "agent"), Parameter("from", "place"), Parameter("to", "place")),
        CausalMatrix(((v("a"), v("from")),), ((v("a"), v("to")),), procedural=True),
    )
    destroy = Significance(
        "destroy",
        (Parameter("a", "agent"), Parameter("o", "obstacle"), Parameter("p", "place")),
        CausalMatrix(
            ((v("a"), v("p")), (v("o"), v("p"))),
            ((v("a"), v("p")), (v("o"), SignLink("empty"))),
            procedural=True,
        ),
    )
    return move, destroy


def build(agents: int, obstacles: int, seed: int) -> World:
    """A symbolic task (no workspace): signs, members with their meanings and capabilities."""
    rng = random.Random(seed)
    move, destroy = _significances()
    types = [f"ot{t}" for t in range(TYPES)]
    signs = [Sign(n) for n in ("agent", "place", "obstacle", "empty", "obstacle_type")]
    signs += [Sign(t, isa=("obstacle_type",)) for t in types]
    places = ["place goal"] + [f"place S{i}" for i in range(1, agents + 1)]
    places += [f"place F{i}" for i in range(FREE_PLACES)]
    places += [f"place D{i}" for i in range(1, obstacles + 1)]
    signs += [Sign(p, isa=("place",), image=(CausalMatrix(((Point(float(i), 0.0),),)),)) for i, p in enumerate(places)]
    destroyable = sorted({types[i % TYPES] for i in range(2, agents + 1)})
    for i in range(1, obstacles + 1):
        kind = rng.choice(destroyable)  # solvable: some member can destroy each obstacle
        signs.append(
            Sign(
                f"obstacle {i}",
                isa=("obstacle",),
                image=(CausalMatrix(((SignLink(f"place D{i}"),), (SignLink(kind),))),),
            )
        )
    signs += [Sign(f"A{i}", isa=("agent",)) for i in range(1, agents + 1)]
    signs += [Sign("move", significance=(move,)), Sign("destroy", significance=(destroy,))]
    path = Operator("path", "lian", (("alpha", 30), ("delta", 4)))
    specs, specific = [], []
    for i in range(1, agents + 1):
        name = f"A{i}"
        kind = None if i == 1 else types[i % TYPES]
        mine = [
            Sign("I", isa=(name,)),
            Sign("move", significance=(move,), meanings=(Meaning(name, "move", operator=path),)),
        ]
        capabilities = [Capability("move")]
        if kind is not None:
            where = (Constraint("o", kind),)
            mine.append(
                Sign(
                    "destroy",
                    significance=(destroy,),
                    meanings=(Meaning(name, "destroy", constraints=where, operator=Operator("skill", "destroy")),),
                )
            )
            capabilities.append(Capability("destroy", where))
        specific.append((name, tuple(mine)))
        specs.append(AgentSpec(name, f"place S{i}", (float(i), 0.0), tuple(capabilities)))
    return World(signs=tuple(signs), agents=tuple(specs), specific=tuple(specific))


def problems(world: World, obstacles: int) -> dict[str, tuple]:
    k = min(4, obstacles)
    start = situation(
        *[(spec.name, spec.start) for spec in world.agents],
        *[(f"obstacle {i}", f"place D{i}") for i in range(1, obstacles + 1)],
    )
    gone = frozenset(situation(*[(f"obstacle {i}", "empty") for i in range(1, k + 1)]))
    ask = (
        world.knowledge_base("A1"),
        start,
        situation(("A1", "place goal")),
        {("move", (("a", "A1"), ("from", "place S1"))): gone},
    )
    own = (
        world.knowledge_base("A2"),
        start,
        situation(("A2", "place goal")) | gone,
        {("move", (("a", "A2"), ("from", "place S2"), ("to", "place goal"))): gone},
    )
    return {"ask": ask, "own": own}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="tasks (seeds) per size")
    args = parser.parse_args()
    params = CognitiveParameters(max_depth=16, max_expansions=200_000)
    base: dict[str, float] = {}
    print(
        f"{'agents':>6} {'obst':>5} {'problem':>7} {'median s':>9} {'expansions':>10} {'steps':>5} {'x smallest':>10}"
    )
    for agents, obstacles in SIZES:
        for name in ("ask", "own"):
            times, expansions, steps = [], [], []
            for seed in range(args.repeat):
                world = build(agents, obstacles, seed)
                kb, start, goal, extra = problems(world, obstacles)[name]
                began = time.perf_counter()
                result = pma(
                    kb, start, goal, agents=frozenset(world.agent_names), params=params, extra_conditions=extra
                )
                times.append(time.perf_counter() - began)
                expansions.append(result.expansions)
                steps.append(len(result.steps) if result.found else -1)
            median = statistics.median(times)
            base.setdefault(name, median)
            print(
                f"{agents:>6} {obstacles:>5} {name:>7} {median:>9.4f} "
                f"{statistics.median(expansions):>10.0f} {statistics.median(steps):>5.0f} "
                f"{median / base[name]:>10.1f}"
            )
    print(f"\n{'agents':>6} {'obst':>5} {'10 re-plans one-shot s':>22} {'reused planner s':>16} {'ratio':>6}")
    for agents, obstacles in SIZES[1:4]:
        once, reused = replans(agents, obstacles)
        print(f"{agents:>6} {obstacles:>5} {once:>22.3f} {reused:>16.3f} {once / reused:>6.1f}")


def replans(agents: int, obstacles: int, rounds: int = 10) -> tuple[float, float]:
    """Total time of ``rounds`` re-plans, one-shot and with a reused planner."""
    world = build(agents, obstacles, 0)
    kb, start, goal, extra = problems(world, obstacles)["ask"]
    names = frozenset(world.agent_names)
    detours = [("move", (("a", "A1"), ("to", f"place F{i}"))) for i in range(FREE_PLACES)]
    detours += [("move", (("a", "A1"), ("to", f"place S{i}"))) for i in range(2, agents + 1)]
    totals = []
    for reuse in (False, True):
        planner = Planner(kb, agents=names) if reuse else None
        began = time.perf_counter()
        for round_ in range(rounds):
            excluded = frozenset(detours[:round_])
            if planner is None:
                pma(kb, start, goal, agents=names, extra_conditions=extra, excluded=excluded)
            else:
                planner.plan(start, goal, extra_conditions=extra, excluded=excluded)
        totals.append(time.perf_counter() - began)
    return totals[0], totals[1]


if __name__ == "__main__":
    main()
