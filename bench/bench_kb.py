"""Benchmark of :mod:`kb.graph` and :mod:`kb.serialize` on generated sign worlds.

The generated world is shaped like the paper's case study, scaled up: a type hierarchy, places
with geometry, obstacles whose image links a place and an obstacle type, action signs with
significances, agents with an ``I`` sign and personal meanings (some decomposed into sub-actions).

For each size it prints the median over ``--repeat`` runs of: building the graph of one agent's
knowledge base and of the whole world; every sign's image ancestors, cold (fresh graph) and warm
(cached); ``instances_of`` for every type; ``mentioned_by`` for every sign; one agent's action
hierarchies; JSON ``dumps`` and ``loads``. The baseline for ancestors is networkx's own
``descendants`` on a plain digraph of the image links, one call per sign; the ratio is baseline
time / our time (above 1: we are faster).

Usage::

    python bench/bench_kb.py [--signs 1000,10000,50000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import random
import statistics
import time
from collections.abc import Callable
from typing import TypeVar

import networkx as nx
from rich.console import Console
from rich.table import Table

from kb.graph import SignGraph
from kb.model import (
    ActionCall,
    AgentSpec,
    Capability,
    CausalMatrix,
    Circle,
    Meaning,
    Operator,
    Parameter,
    Point,
    Sign,
    Significance,
    SignLink,
    Variable,
    World,
)
from kb.serialize import dumps, loads

T = TypeVar("T")


def generate_world(signs: int, *, agents: int = 4, seed: int = 0) -> World:
    """A deterministic world of about ``signs`` common signs."""
    rng = random.Random(seed)
    common: list[Sign] = [Sign(n) for n in ("agent", "place", "obstacle", "obstacle_type", "empty")]
    types = max(2, signs // 200)
    common += [Sign(f"ot{i}", isa=("obstacle_type",) if i < 4 else (f"ot{rng.randrange(i)}",)) for i in range(types)]
    actions = max(2, signs // 500)
    v = Variable
    for i in range(actions):
        significance = Significance(
            f"act {i}",
            (Parameter("a", "agent"), Parameter("from", "place"), Parameter("to", "place")),
            CausalMatrix(((v("a"), v("from")),), ((v("a"), v("to")),), procedural=True),
        )
        common.append(Sign(f"act {i}", significance=(significance,)))
    names = [f"A{i}" for i in range(agents)]
    common += [Sign(name, isa=("agent",)) for name in names]
    remaining = max(0, signs - len(common))
    places = remaining // 2
    for i in range(places):
        geometry = (
            Point(rng.uniform(0, 500), rng.uniform(0, 500))
            if i % 3
            else Circle(rng.uniform(0, 500), rng.uniform(0, 500), rng.uniform(1, 5))
        )
        common.append(Sign(f"place {i}", isa=("place",), image=(CausalMatrix(((geometry,),)),)))
    for i in range(remaining - places):
        image = CausalMatrix(((SignLink(f"place {rng.randrange(places)}"),), (SignLink(f"ot{rng.randrange(types)}"),)))
        common.append(Sign(f"obstacle {i}", isa=("obstacle",), image=(image,)))
    specific = []
    agent_specs = []
    for name in names:
        own = [Sign("I", isa=(name,))]
        for i in range(actions):
            base = common[5 + types + i]
            if i % 3 == 2:
                meaning = Meaning(name, base.name, steps=(ActionCall(f"act {i - 1}"), ActionCall(f"act {i - 2}")))
            else:
                meaning = Meaning(name, base.name, operator=Operator("path", "lian", (("alpha", 30),)))
            own.append(Sign(base.name, significance=base.significance, meanings=(meaning,)))
        specific.append((name, tuple(own)))
        agent_specs.append(
            AgentSpec(name, "place 0", (0.0, 0.0), capabilities=tuple(Capability(f"act {i}") for i in range(actions)))
        )
    return World(signs=tuple(common), agents=tuple(agent_specs), specific=tuple(specific))


def median_seconds(run: Callable[[T], object], repeat: int, setup: Callable[[], T] = lambda: None) -> float:
    """Median wall time of ``run(setup())``; the setup is not timed."""
    times = []
    for _ in range(repeat):
        prepared = setup()
        start = time.perf_counter()
        run(prepared)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--signs", default="1000,10000,50000", help="comma-separated world sizes (default: %(default)s)"
    )
    parser.add_argument("--repeat", type=int, default=5, help="runs per measure (default: %(default)s)")
    args = parser.parse_args()
    sizes = [int(s) for s in args.signs.split(",")]

    rows: dict[str, list[str]] = {}

    def record(measure: str, value: str) -> None:
        rows.setdefault(measure, []).append(value)

    for size in sizes:
        world = generate_world(size)
        kb = world.knowledge_base("A0")
        names = [s.name for s in kb.signs]
        types = [s.name for s in kb.signs if s.name.startswith("ot")] + ["place", "obstacle", "agent"]
        graph = SignGraph.of_kb(kb)
        actions = sorted(graph.performable("A0"))

        def fresh() -> SignGraph:
            return SignGraph.of_kb(kb)

        def ancestors(of: SignGraph) -> None:
            for name in names:
                of.image_ancestors(name)

        def instances(of: SignGraph) -> None:
            for type_name in types:
                of.instances_of(type_name)

        plain = nx.DiGraph((s.name, t) for s in kb.signs for t in s.image_links())
        plain.add_nodes_from(names)

        def baseline(_: None) -> None:
            for name in names:
                nx.descendants(plain, name)

        build_kb = median_seconds(lambda _: SignGraph.of_kb(kb), args.repeat)
        build_world = median_seconds(lambda _: SignGraph.of_world(world), args.repeat)
        networkx_s = median_seconds(lambda of: of.graph, args.repeat, fresh)
        cold_s = median_seconds(ancestors, args.repeat, fresh)
        ancestors(graph)
        warm_s = median_seconds(lambda _: ancestors(graph), args.repeat)
        base_s = median_seconds(baseline, args.repeat)
        instances_s = median_seconds(instances, args.repeat, fresh)
        mentioned_s = median_seconds(lambda _: [graph.mentioned_by(n) for n in names], args.repeat)
        hierarchy_s = median_seconds(lambda _: [graph.action_hierarchy("A0", a) for a in actions], args.repeat)
        text = dumps(world)
        dumps_s = median_seconds(lambda _: dumps(world), args.repeat)
        loads_s = median_seconds(lambda _: loads(text), args.repeat)
        assert loads(text) == world

        record("signs in the knowledge base", f"{len(names):,}")
        record("graph nodes / edges", f"{graph.graph.number_of_nodes():,} / {graph.graph.number_of_edges():,}")
        record("build of_kb (s)", f"{build_kb:.3f}")
        record("build of_world (s)", f"{build_world:.3f}")
        record("first access of .graph (networkx) (s)", f"{networkx_s:.3f}")
        record("image_ancestors, every sign, cold (s)", f"{cold_s:.4f}")
        record("image_ancestors, every sign, cached (s)", f"{warm_s:.4f}")
        record("baseline nx.descendants, every sign (s)", f"{base_s:.4f}")
        record("ratio baseline / cold", f"{base_s / cold_s:.1f}x")
        record("types / actions", f"{len(types)} / {len(actions)}")
        record("instances_of, every type, cold (s)", f"{instances_s:.4f}")
        record("mentioned_by, every sign (s)", f"{mentioned_s:.4f}")
        record("action_hierarchy, every action (s)", f"{hierarchy_s:.4f}")
        record("dumps (s)", f"{dumps_s:.3f}")
        record("loads (s)", f"{loads_s:.3f}")
        record("JSON size (MB)", f"{len(text) / 1e6:.1f}")

    table = Table(title=f"kb.graph / kb.serialize, median of {args.repeat} runs")
    table.add_column("measure")
    for size in sizes:
        table.add_column(f"{size:,} signs", justify="right")
    for measure, values in rows.items():
        table.add_row(measure, *values)
    Console(width=max(100, 50 + 16 * len(sizes))).print(table)


if __name__ == "__main__":
    main()
