"""PMA on the paper's case study and on small constructed tasks; top-down activation."""

from __future__ import annotations

import random

import pytest

from engine.activation import expand, operator_label, top_down
from engine.ground import GroundAction
from engine.pma import apply, pma
from engine.trace import Trace
from kb import (
    ActionCall,
    CausalMatrix,
    KnowledgeBase,
    Meaning,
    Operator,
    Parameter,
    Sign,
    Significance,
    SignLink,
    Situation,
    Variable,
    World,
    event,
    situation,
)
from kb.graph import SignGraph
from kb.params import CognitiveParameters

AGENTS = frozenset({"A1", "A2"})
GONE_1 = event("obstacle 1", "empty")
GONE_2 = event("obstacle 2", "empty")
# every move of A1 out of its pocket needs the door gone
OUT_OF_X4 = ("move", (("a", "A1"), ("from", "place X4")))


def labels(result) -> list[str]:
    return [step.action.label() for step in result.steps]


def replay(start: Situation, result) -> Situation:
    state = start
    for step in result.steps:
        assert step.action.pre <= state, f"{step.action.label()} is not applicable"
        state = apply(state, step.action)
    return state


def test_a1_moves_straight_to_the_goal_when_nothing_blocks(kb_a1, start) -> None:
    result = pma(kb_a1, start, situation(("A1", "place X1")), agents=AGENTS)
    assert result.found and labels(result) == ['move(A1, "place X4", "place X1")']
    step = result.steps[0]
    assert step.mode == "own" and step.helper is None and step.meaning is not None
    assert step.serves == situation(("A1", "place X1"))


def test_a1_asks_a2_to_destroy_the_door_after_path_feedback(kb_a1, start) -> None:
    """The paper's walkthrough: the blocked move needs "obstacle 1", empty; A1 cannot destroy."""
    goal = situation(("A1", "place X1"))
    trace = Trace()
    result = pma(kb_a1, start, goal, agents=AGENTS, extra_conditions={OUT_OF_X4: frozenset({GONE_1})}, trace=trace)
    assert result.found, result.reason
    assert labels(result) == ['destroy(A2, "obstacle 1", "place X6")', 'move(A1, "place X4", "place X1")']
    destroy, move = result.steps
    assert (destroy.mode, destroy.helper, destroy.meaning) == ("message", "A2", None)
    assert destroy.serves == frozenset({GONE_1})
    assert move.mode == "own" and GONE_1 in move.action.pre and GONE_1 not in move.action.delete
    assert goal <= replay(start, result)
    # trace: one pma record, per regression m_step -> a_step + p_step; trace ids are the p_steps
    (root,) = trace.of_kind("pma")
    assert root.id == result.trace_id and root.agent == "A1"
    m_steps = trace.of_kind("m_step")
    assert [m.parent for m in m_steps] == [root.id, root.id]
    for m in m_steps:
        chosen = m.data["candidates"][m.data["chosen"]]
        assert {r.kind for r in trace.children(m.id)} == {"a_step", "p_step"}
        assert chosen["coverage"] >= 1
    a_destroy = [a for a in trace.of_kind("a_step") if a.data["action"] == "destroy"]
    assert a_destroy[0].data["meaning"] == "message" and a_destroy[0].data["helper"] == "A2"
    assert [s.trace_id for s in result.steps] == [p.id for p in reversed(trace.of_kind("p_step"))]
    assert all(trace[s.trace_id].kind == "p_step" for s in result.steps)


def test_both_obstacles_are_requested_when_both_block(kb_a1, start) -> None:
    needs = frozenset({GONE_1, GONE_2})
    result = pma(kb_a1, start, situation(("A1", "place X1")), agents=AGENTS, extra_conditions={OUT_OF_X4: needs})
    assert result.found
    assert sorted(labels(result)[:2]) == [
        'destroy(A2, "obstacle 1", "place X6")',
        'destroy(A2, "obstacle 2", "place Y3")',
    ]
    assert labels(result)[2] == 'move(A1, "place X4", "place X1")'


def test_without_asking_a1_cannot_get_out_and_says_why(kb_a1, start) -> None:
    result = pma(
        kb_a1,
        start,
        situation(("A1", "place X1")),
        agents=AGENTS,
        params=CognitiveParameters(may_ask=False),
        extra_conditions={OUT_OF_X4: frozenset({GONE_1})},
    )
    assert not result.found and result.steps == ()
    assert 'empty, "obstacle 1"' in result.reason


def test_a2_plans_its_own_destroy_and_moves(kb_a2, start) -> None:
    goal = situation(("A2", "place X1"), ("obstacle 1", "empty"))
    result = pma(kb_a2, start, goal, agents=AGENTS)
    assert result.found and len(result.steps) == 3
    assert all(step.mode == "own" for step in result.steps)
    assert 'destroy(A2, "obstacle 1", "place X6")' in labels(result)
    assert goal <= replay(start, result)


def test_excluded_actions_are_never_used(kb_a1, start) -> None:
    direct = ("move", (("a", "A1"), ("from", "place X4"), ("to", "place X1")))
    result = pma(kb_a1, start, situation(("A1", "place X1")), agents=AGENTS, excluded=frozenset({direct}))
    assert result.found and len(result.steps) == 2
    assert all(step.action.key != direct for step in result.steps)
    everything = pma(
        kb_a1, start, situation(("A1", "place X1")), agents=AGENTS, excluded=frozenset({("move", (("a", "A1"),))})
    )
    assert not everything.found


def test_a_goal_that_already_holds_needs_no_steps(kb_a1, start) -> None:
    result = pma(kb_a1, start, situation(("A1", "place X4")), agents=AGENTS)
    assert result.found and result.steps == () and result.expansions == 0


def test_an_unachievable_goal_event_is_named(kb_a1, start) -> None:
    result = pma(kb_a1, start, situation(("A1", "nowhere")), agents=AGENTS)
    assert not result.found and "nowhere" in result.reason


def test_results_are_deterministic_and_independent_of_sign_order(kb_a1, start) -> None:
    extra = {OUT_OF_X4: frozenset({GONE_1, GONE_2})}
    goal = situation(("A1", "place X1"))
    first = pma(kb_a1, start, goal, agents=AGENTS, extra_conditions=extra)
    rng = random.Random(3)
    for _ in range(4):
        signs = list(kb_a1.signs)
        rng.shuffle(signs)
        kb = KnowledgeBase("A1", tuple(signs), kb_a1.members)
        assert pma(kb, start, goal, agents=AGENTS, extra_conditions=extra) == first


# ---- constructed tasks -----------------------------------------------------------------------


def _task(
    actions: dict[str, tuple[list[list[object]], list[list[object]]]], constants: tuple[str, ...]
) -> KnowledgeBase:
    """One agent A1 (parameter ?a: agent) and actions with the given columns, all its own."""
    signs = [Sign("agent"), Sign("A1", isa=("agent",)), Sign("I", isa=("A1",))]
    signs += [Sign(name) for name in constants]
    for name, (conditions, effects) in actions.items():
        matrix = CausalMatrix(tuple(tuple(c) for c in conditions), tuple(tuple(c) for c in effects), procedural=True)
        significance = Significance(name, (Parameter("a", "agent"),), matrix)
        meaning = Meaning("A1", name, operator=Operator("skill", name))
        signs.append(Sign(name, significance=(significance,), meanings=(meaning,)))
    return KnowledgeBase("A1", tuple(signs), ())


A = Variable("a")


def _trap_task() -> KnowledgeBase:
    """``big`` covers both goal events but needs a trap that leads nowhere; two smalls work."""
    link = SignLink
    return _task(
        {
            "big": ([[A, link("trap")]], [[A, link("g1")], [A, link("g2")]]),
            "set_trap": ([[A, link("key")]], [[A, link("trap")]]),
            "small1": ([[A, link("home")]], [[A, link("g1")], [A, link("home")]]),
            "small2": ([[A, link("home")]], [[A, link("g2")], [A, link("home")]]),
        },
        ("trap", "key", "home", "g1", "g2"),
    )


def test_greedy_misses_a_plan_the_complete_search_finds() -> None:
    kb = _trap_task()
    start = situation(("A1", "home"))
    goal = situation(("A1", "g1"), ("A1", "g2"))
    complete = pma(kb, start, goal, agents=frozenset({"A1"}))
    assert complete.found and sorted(labels(complete)) == ["small1(A1)", "small2(A1)"]
    assert goal <= replay(start, complete)
    greedy = pma(kb, start, goal, agents=frozenset({"A1"}), params=CognitiveParameters(search="greedy"))
    assert not greedy.found and "greedy" in greedy.reason


def test_greedy_finds_plans_along_maximal_coverage() -> None:
    kb = _trap_task()
    start = situation(("A1", "home"))
    goal = situation(("A1", "g1"))
    greedy = pma(kb, start, goal, agents=frozenset({"A1"}), params=CognitiveParameters(search="greedy"))
    assert greedy.found and labels(greedy) == ["small1(A1)"]


def _chain_task(length: int) -> KnowledgeBase:
    steps = {f"step{i}": ([[A, SignLink(f"s{i}")]], [[A, SignLink(f"s{i + 1}")]]) for i in range(length)}
    return _task(steps, tuple(f"s{i}" for i in range(length + 1)))


def test_max_depth_bounds_the_plan_length() -> None:
    kb = _chain_task(4)
    start, goal = situation(("A1", "s0")), situation(("A1", "s4"))
    assert len(pma(kb, start, goal, agents=frozenset({"A1"})).steps) == 4
    for search in ("complete", "greedy"):
        short = pma(kb, start, goal, agents=frozenset({"A1"}), params=CognitiveParameters(max_depth=3, search=search))
        assert not short.found and "max_depth" in short.reason


def test_max_expansions_bounds_the_work() -> None:
    kb = _chain_task(6)
    result = pma(
        kb,
        situation(("A1", "s0")),
        situation(("A1", "s6")),
        agents=frozenset({"A1"}),
        params=CognitiveParameters(max_expansions=3),
    )
    assert not result.found and result.expansions == 3 and "max_expansions" in result.reason


def test_a_failure_is_recorded_in_the_trace() -> None:
    kb = _chain_task(2)
    trace = Trace()
    result = pma(
        kb,
        situation(("A1", "s1")),
        situation(("A1", "s0")),
        agents=frozenset({"A1"}),
        trace=trace,
        parent=None,
        iteration=3,
    )
    assert not result.found
    (root,) = trace.of_kind("pma")
    assert root.data["iteration"] == 3
    (failure,) = trace.children(root.id)
    assert failure.kind == "failure" and failure.data["reason"] == result.reason


# ---- top-down activation -------------------------------------------------------------------


def _decomposed_kb() -> KnowledgeBase:
    """The paper's Table 1: "move 1" is "move 3" then "move 3" (via a middle place)."""
    params = (Parameter("a", "agent"), Parameter("from", "place"), Parameter("to", "place"))
    matrix = CausalMatrix(((Variable("a"), Variable("from")),), ((Variable("a"), Variable("to")),), procedural=True)
    move1 = Significance("move 1", params, matrix)
    move3 = Significance("move 3", params, matrix)
    path = Operator("path", "theta", (("hweight", 1.5),))
    meaning3 = Meaning("A1", "move 3", operator=path)
    meaning1 = Meaning(
        "A1",
        "move 1",
        steps=(
            ActionCall("move 3", (Variable("a"), Variable("from"), SignLink("middle"))),
            ActionCall("move 3", (Variable("a"), SignLink("middle"), Variable("to"))),
        ),
    )
    signs = (
        Sign("agent"),
        Sign("place"),
        Sign("A1", isa=("agent",)),
        Sign("middle", isa=("place",)),
        Sign("X1", isa=("place",)),
        Sign("X4", isa=("place",)),
        Sign("move 1", significance=(move1,), meanings=(meaning1,)),
        Sign("move 3", significance=(move3,), meanings=(meaning3,)),
    )
    return KnowledgeBase("A1", signs, ())


def test_top_down_walks_a_decomposition_down_to_its_operators() -> None:
    kb = _decomposed_kb()
    (step,) = pma(kb, situation(("A1", "X4")), situation(("A1", "X1")), agents={"A1"}).steps
    assert step.action.label() == "move 1(A1, X4, X1)"
    path = top_down(kb, step.action, step.meaning)
    assert [label for label, _ in path] == [
        "I move 1",
        "I move 3",
        "path theta(hweight=1.5)",
        "I move 3",
        "path theta(hweight=1.5)",
    ]
    levels = expand(kb, step.action, step.meaning)
    operators = [level for level in levels if level.operator is not None]
    assert [dict(level.bindings) for level in operators] == [
        {"a": "A1", "from": "X4", "to": "middle"},
        {"a": "A1", "from": "middle", "to": "X1"},
    ]
    assert [level.depth for level in levels] == [0, 1, 2, 1, 2]


def test_top_down_of_a_message_ends_in_the_message_operator(kb_a1, start) -> None:
    result = pma(
        kb_a1, start, situation(("A1", "place X1")), agents=AGENTS, extra_conditions={OUT_OF_X4: frozenset({GONE_1})}
    )
    destroy = result.steps[0]
    path = top_down(kb_a1, destroy.action, destroy.meaning)
    assert [label for label, _ in path] == ["A2 destroy", "message"]
    assert path[-1][1] is not None and path[-1][1].kind == "message"
    move = result.steps[1]
    assert [label for label, _ in top_down(kb_a1, move.action, move.meaning)] == [
        "I move",
        "path lian(alpha=30, delta=4)",
    ]


def test_cyclic_decompositions_are_reported() -> None:
    kb = _decomposed_kb()
    loop = Meaning("A1", "move 3", steps=(ActionCall("move 1", (Variable("a"), Variable("from"), Variable("to"))),))
    signs = tuple(Sign(s.name, s.isa, s.image, s.significance, (loop,)) if s.name == "move 3" else s for s in kb.signs)
    cyclic = KnowledgeBase("A1", signs, ())
    (step,) = pma(cyclic, situation(("A1", "X4")), situation(("A1", "X1")), agents={"A1"}).steps
    with pytest.raises(ValueError, match="cycle"):
        top_down(cyclic, step.action, step.meaning)


def test_operator_labels() -> None:
    assert operator_label(Operator("skill", "destroy")) == "skill destroy"
    assert operator_label(Operator("path", "lian", (("alpha", 30.0), ("delta", 4)))) == ("path lian(alpha=30, delta=4)")


def test_an_activated_operator_reads_as_the_sign_file_wrote_it() -> None:
    # the activation's label was formatted with {:g} (12.3456789 read 12.3457) while the sign
    # graph's showed the number as written: both are now kb.hierarchy.operator_label
    operator = Operator("path", "lian", (("alpha", 12.3456789), ("delta", 4)))
    meaning = Meaning("A1", "move", operator=operator)
    kb = KnowledgeBase("A1", (Sign("move", meanings=(meaning,)),), ())
    action = GroundAction("move", (), "A1", frozenset(), frozenset())
    (_, activated) = expand(kb, action, meaning)
    assert activated.label == "path lian(alpha=12.3456789, delta=4)"
    tree = SignGraph.of_kb(kb).action_hierarchy("A1", "move")
    assert activated.label == tree.nodes[("operator", "move", 0)]["label"]


def test_the_loaded_example_plans_like_the_fixture(relocation: World, start) -> None:
    signlang = pytest.importorskip("signlang")
    from pathlib import Path

    example = Path(__file__).resolve().parents[2] / "examples" / "relocation.sign"
    if not example.exists():
        pytest.skip("examples/relocation.sign is not there")
    loaded = signlang.load([example])
    extra = {OUT_OF_X4: frozenset({GONE_1})}
    goal = situation(("A1", "place X1"))
    ours = pma(relocation.knowledge_base("A1"), start, goal, agents=AGENTS, extra_conditions=extra)
    theirs = pma(loaded.knowledge_base("A1"), start, goal, agents=AGENTS, extra_conditions=extra)
    assert labels(theirs) == labels(ours)
    assert [s.mode for s in theirs.steps] == ["message", "own"]
    assert loaded.agents == relocation.agents  # the same members and capabilities


def test_a_planner_reused_across_runs_gives_the_same_plans(kb_a1, start) -> None:
    from engine.pma import Planner

    planner = Planner(kb_a1, agents=AGENTS)
    goal = situation(("A1", "place X1"))
    extras = [{}, {OUT_OF_X4: frozenset({GONE_1})}, {OUT_OF_X4: frozenset({GONE_1, GONE_2})}]
    for extra in extras + extras[::-1]:
        assert planner.plan(start, goal, extra_conditions=extra) == pma(
            kb_a1, start, goal, agents=AGENTS, extra_conditions=extra
        )
    moved = start - situation(("A1", "place X4")) | situation(("A1", "place X5"))
    assert labels(planner.plan(moved, goal)) == ['move(A1, "place X5", "place X1")']


def test_the_position_invariant_is_found_in_the_significances(kb_a1) -> None:
    from engine.ground import Grounder

    places = Grounder(kb_a1, AGENTS).single_valued()
    assert places is not None and {"place X1", "place X4", "place X6"} <= places
    assert not places & AGENTS


def test_no_invariant_when_an_action_adds_a_position_without_consuming_one() -> None:
    from engine.ground import Grounder

    kb = _task({"beam": ([[A, SignLink("pad")]], [[A, SignLink("X1")]])}, ("pad", "X1"))
    place = Significance(
        "go",
        (Parameter("a", "agent"), Parameter("p", "place"), Parameter("q", "place")),
        CausalMatrix(((A, Variable("p")),), ((A, Variable("q")),), procedural=True),
    )
    signs = kb.signs + (
        Sign("place"),
        Sign("X2", isa=("place",)),
        Sign("go", significance=(place,), meanings=(Meaning("A1", "go", operator=Operator("path", "auto")),)),
    )
    with_go = KnowledgeBase("A1", tuple(s for s in signs if s.name != "X1") + (Sign("X1", isa=("place",)),), ())
    assert Grounder(with_go, {"A1"}).single_valued() is None  # "beam" puts A1 at X1 from a pad
    without_beam = KnowledgeBase("A1", tuple(s for s in with_go.signs if s.name != "beam"), ())
    assert Grounder(without_beam, {"A1"}).single_valued() == frozenset({"X1", "X2"})


_TRACE_SCRIPT = """
import importlib.util, io, sys
spec = importlib.util.spec_from_file_location("fixtures", sys.argv[1])
fixtures = importlib.util.module_from_spec(spec); spec.loader.exec_module(fixtures)
from engine.pma import pma
from engine.recognition import recognize_obstacle, record_recognition
from engine.trace import Trace
from kb import event, situation
world, start = fixtures.relocation_world(), fixtures.relocation_start()
gone = frozenset({event("obstacle 1", "empty"), event("obstacle 2", "empty")})
trace = Trace()
for agent, goal in (("A1", situation(("A1", "place X1"))),
                    ("A2", situation(("A2", "place X1"), ("obstacle 1", "empty")))):
    pma(world.knowledge_base(agent), start, goal, agents=frozenset(world.agent_names),
        trace=trace, extra_conditions={("move", (("a", "A1"), ("from", "place X4"))): gone})
cells = [(16.5, y + 0.5) for y in range(5, 11)]
record_recognition(trace, recognize_obstacle(world.knowledge_base("A1"), cells, "ot1"))
out = io.StringIO(); trace.write_jsonl(out); sys.stdout.write(out.getvalue())
"""


def test_plans_and_traces_do_not_depend_on_hash_seeds() -> None:
    import os
    import subprocess
    import sys
    from pathlib import Path

    fixtures = Path(__file__).with_name("conftest.py")
    root = Path(__file__).resolve().parents[2]
    outputs = []
    for seed in ("1", "2"):
        # the conftest imports tests/support/casestudy.py, as pytest's `pythonpath` setting allows
        paths = os.pathsep.join((str(root), str(root / "tests" / "support")))
        env = dict(os.environ, PYTHONHASHSEED=seed, PYTHONPATH=paths)
        done = subprocess.run(
            [sys.executable, "-c", _TRACE_SCRIPT, str(fixtures)],
            env=env,
            capture_output=True,
            text=True,
            check=True,
            cwd=root,
        )
        outputs.append(done.stdout)
    assert outputs[0] == outputs[1] and '"kind": "p_step"' in outputs[0]


TWO_WAYS = """
workspace { bounds (0, 0) (60, 60) }
sign agent
sign place
sign "place S" : place { image { point(1, 1) } }
sign "place G" : place { image { point(21, 1) } }
sign "place B" : place { image { point(11, 55) } }
sign "place Z" : place { image { point(11, 3) } }
sign move {
  significance (?a: agent, ?from: place, ?to: place) {
    ?a, ?from => ?a, ?to
  }
}
agent A1 : agent {
  at "place S"
  meaning move { path theta }
}
goal { A1, "place G" }
"""


@pytest.mark.parametrize("search", ["complete", "satisficing"])
def test_of_two_plans_as_long_the_one_that_travels_less_is_found(search: str) -> None:
    # The direct move excluded, S -> B -> G and S -> Z -> G both take two moves; B comes first in
    # the M-step's order, but Z lies on the way (20.4 in straight lines against 108.2)
    import signlang

    world = signlang.load_text(TWO_WAYS, "two_ways.sign")
    direct = ("move", (("a", "A1"), ("from", "place S"), ("to", "place G")))
    result = pma(
        world.knowledge_base("A1"),
        world.start_situation(),
        situation(("A1", "place G")),
        agents=frozenset({"A1"}),
        params=CognitiveParameters(search=search),
        excluded=frozenset({direct}),
    )
    assert labels(result) == ['move(A1, "place S", "place Z")', 'move(A1, "place Z", "place G")']
