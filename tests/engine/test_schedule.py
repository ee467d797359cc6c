"""Scheduled common plans: no two robots' discs ever overlap (an independent sampler checks it),
every robot has its own spot in the goal area, dependencies hold and the simulator accepts the plan."""

from __future__ import annotations

import math
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import signlang
from engine.coalition import plan_coalition
from engine.generate import TaskSpec, generate_task
from engine.goal_spots import goal_spots
from engine.result import CoalitionResult
from engine.schedule import schedule
from engine.simulate import simulate
from kb import Circle, World
from kb.pathvocab import PLANNER_ARGUMENTS

WORLDS = Path(__file__).resolve().parent / "worlds_schedule"


def _planned(text: str) -> tuple[World, CoalitionResult]:
    world = signlang.load_text(text, "world.sign")
    result = plan_coalition(world, conflict_free=False)
    assert result.success, result.reason
    return world, schedule(world, result)


def _track(world: World, result: CoalitionResult, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times and positions of a robot: at its start from 0, along its moves, standing between."""
    ts, xs, ys = [0.0], [world.agent(name).position[0]], [world.agent(name).position[1]]
    for step in result.steps[name]:
        if step.kind == "move":
            for (x, y), t in zip(step.path, step.point_times()):
                ts.append(t)
                xs.append(x)
                ys.append(y)
    return np.array(ts), np.array(xs), np.array(ys)


def _closest_pair(world: World, result: CoalitionResult, step: float = 0.01) -> tuple[float, str, str, float]:
    """The smallest sampled distance between two robots' centres over the whole plan (by sampling,
    independently of the planner's reservations and of the simulator's exact check)."""
    end = max((s.end for s in result.all_steps()), default=0.0) + 1.0
    samples = np.arange(0.0, end, step)
    where = {}
    for name in world.agent_names:
        ts, xs, ys = _track(world, result, name)
        # just after each time: a jump from the start point to a path's first cell counts at once
        where[name] = (np.interp(samples, ts, xs, right=xs[-1]), np.interp(samples, ts, ys, right=ys[-1]))
    best = (math.inf, "", "", 0.0)
    names = world.agent_names
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            d = np.hypot(where[a][0] - where[b][0], where[a][1] - where[b][1])
            k = int(np.argmin(d))
            if d[k] < best[0]:
                best = (float(d[k]), a, b, float(samples[k]))
    return best


def _check(world: World, result: CoalitionResult) -> None:
    assert result.success, result.reason
    assert result.simulation is not None and result.simulation.ok and result.simulation.conflicts == ()
    assert simulate(world, result, conflicts=True).ok
    radius = world.workspace.agent_radius
    distance, a, b, t = _closest_pair(world, result)
    assert distance >= 2 * radius - 1e-6, f"{a} and {b} are {distance:.3f} apart at {t:.2f} s"
    finals = {name: result.final_position(name) for name in world.agent_names}
    names = world.agent_names
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            assert math.dist(finals[a], finals[b]) >= 2 * radius


def test_two_robots_pass_a_corridor_one_waiting_in_the_niche() -> None:
    world, result = _planned((WORLDS / "corridor.sign").read_text())
    _check(world, result)
    a2 = result.steps["A2"][0]
    # A2 stands in the niche (the free cell column x 17..18 above the corridor row y 4..5) for a while
    niche = [(p, t) for p, t in zip(a2.path, a2.point_times()) if 17 < p[0] < 18 and p[1] > 5]
    assert len(niche) >= 2 and niche[-1][1] - niche[0][1] > 1.0
    ts, xs, _ = _track(world, result, "A1")
    passing = float(np.interp(17.5, xs, ts))  # A1's x grows along the corridor
    assert niche[0][1] < passing < niche[-1][1]


def test_three_robots_pass_a_doorway_in_sequence() -> None:
    world, result = _planned((WORLDS / "doorway.sign").read_text())
    _check(world, result)
    # the door cell (x 11..13, y 8..9): each robot crosses x = 12 at its own time, one at a time
    crossings = []
    for name in world.agent_names:
        ts, xs, _ = _track(world, result, name)
        samples = np.arange(0.0, ts[-1], 0.01)
        at = np.interp(samples, ts, xs)
        crossings.append(float(samples[np.argmax(at >= 12.0)]))
    crossings.sort()
    assert all(b - a >= 0.8 for a, b in zip(crossings, crossings[1:]))


def test_a_goal_area_just_big_enough_for_all_robots() -> None:
    world, result = _planned((WORLDS / "tight_goal.sign").read_text())
    _check(world, result)
    finals = sorted(result.final_position(name) for name in world.agent_names)
    assert finals == [(15.5, 8.5), (16.5, 7.5), (16.5, 8.5), (16.5, 9.5), (17.5, 8.5)]


def test_a_goal_area_too_small_fails_saying_so() -> None:
    text = (WORLDS / "tight_goal.sign").read_text().replace("circle(16.5, 8.5, 1)", "circle(16.5, 8.5, 0.5)")
    world = signlang.load_text(text, "world.sign")
    result = schedule(world, plan_coalition(world, conflict_free=False))
    assert not result.success
    assert "has room for 1 robot(s)" in result.reason and "5 must stand in it" in result.reason


def _car_like(text: str) -> str:
    """The world with every robot unable to turn in place (so it never steps aside either)."""
    return re.sub(r"(agent A\d+ : agent \{)", r"\1\n  param turn_in_place = false", text)


def _largest_turn(path: tuple[tuple[float, float], ...]) -> float:
    """The largest heading change (degrees) at a vertex of ``path``; repeated points are waits."""
    points = [p for i, p in enumerate(path) if i == 0 or p != path[i - 1]]
    headings = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in zip(points, points[1:])]
    turns = [abs(math.degrees((b - a + math.pi) % (2 * math.pi) - math.pi)) for a, b in zip(headings, headings[1:])]
    return max(turns, default=0.0)


def test_a_turn_limited_robot_goes_round_robots_parked_in_the_goal_area() -> None:
    text = (WORLDS / "turn_limited_past_parked.sign").read_text()
    world, result = _planned(text)
    _check(world, result)
    # robots that cannot turn in place never step aside: every turn they drive keeps the limit
    world, result = _planned(_car_like(text))
    _check(world, result)
    for step in (s for s in result.all_steps() if s.kind == "move"):
        assert _largest_turn(step.path) <= 45 + 1e-6, step.id


def test_a_turn_limited_robot_takes_another_spot_when_it_cannot_reach_its_own() -> None:
    world, result = _planned((WORLDS / "tiny_goal_other_spot.sign").read_text())
    _check(world, result)


def test_a_robot_on_the_default_planner_keeps_its_default_turn_limit() -> None:
    # "path auto" names no alpha: the schedule held it to no limit at all (a robot turned 81.9
    # degrees on its way into the goal area); the protocol's default limit is 30 degrees
    text = (WORLDS / "turn_limited_past_parked.sign").read_text()
    text = text.replace("path lian(alpha = 45, delta = 2)", "path auto").replace(
        "circle(10.5, 7.5, 1)", "circle(10.5, 7.5, 2)"
    )
    world, result = _planned(_car_like(text))
    _check(world, result)
    for step in (s for s in result.all_steps() if s.kind == "move"):
        assert step.operator == "path auto"
        assert _largest_turn(step.path) <= PLANNER_ARGUMENTS["alpha"].default + 1e-6, step.id


def test_a_robot_in_the_way_goes_first() -> None:
    # A2 starts in the corridor: A1 (declared first) cannot pass it, so A2 is ranked first
    text = (WORLDS / "corridor.sign").read_text().replace("point(27.5, 4.5)", "point(12.5, 4.5)")
    world, result = _planned(text)
    _check(world, result)


def test_a_robot_standing_in_the_only_way_forever_is_named_with_the_one_it_blocks() -> None:
    # A2 starts in the corridor and stays there (its goal is where it stands)
    text = (WORLDS / "corridor.sign").read_text().replace("point(27.5, 4.5)", "point(12.5, 4.5)")
    text = text.replace('A2, "left room"', 'A2, "right start"')
    world = signlang.load_text(text, "world.sign")
    planned = plan_coalition(world, conflict_free=False)
    assert planned.success and planned.steps["A2"] == ()
    result = schedule(world, planned)
    assert not result.success and result.reason.startswith("no conflict-free plan: A1 (A1.1)")
    assert "meeting A2" in result.reason


def test_dependencies_still_hold_in_the_case_study() -> None:
    world = signlang.load([Path(__file__).resolve().parents[2] / "examples" / "relocation.sign"])
    planned = plan_coalition(world, conflict_free=False)
    result = schedule(world, planned)
    _check(world, result)
    for steps in result.steps.values():
        for before, after in zip(steps, steps[1:]):
            assert before.end <= after.start + 1e-9
    for u, v in result.plan_graph.edges:
        if not (str(u).startswith("m") or str(v).startswith("m")):
            assert result.step(str(u)).end <= result.step(str(v)).start + 1e-9
    assert result.destroyed == planned.destroyed


def test_the_json_gives_each_path_point_its_time() -> None:
    world, result = _planned((WORLDS / "corridor.sign").read_text())
    data = result.to_dict()
    for name in world.agent_names:
        for step in data["agents"][name]["steps"]:
            if step["kind"] == "move":
                assert len(step["times"]) == len(step["path"])
                assert step["times"][0] == step["start"] and step["times"][-1] == step["end"]
                assert step["times"] == sorted(step["times"])
    assert data["simulation"]["conflicts"] == []


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(2, 4), st.integers(1, 4), st.integers(0, 10_000))
def test_scheduled_random_coalitions_are_conflict_free(agents: int, obstacles: int, seed: int) -> None:
    spec = TaskSpec(agents=agents, obstacles=obstacles, types=2, size=(50, 50), seed=seed)
    world = signlang.load_text(generate_task(spec), "generated.sign")
    planned = plan_coalition(world, conflict_free=False)
    if not planned.success:
        return
    spots = goal_spots(world, planned)
    result = schedule(world, planned)
    _check(world, result)
    assert len(set(spots.values())) == len(spots)
    goal_circles = [
        world.by_name[n].geometry()
        for fact in world.goal
        for n in fact
        if n in world.by_name and isinstance(world.by_name[n].geometry(), Circle)
    ]
    for name, spot in spots.items():
        assert result.final_position(name) == spot
        assert any(math.dist(spot, (c.x, c.y)) <= c.radius + 1e-9 for c in goal_circles)


@pytest.mark.parametrize("name", ["chain_of_help.sign", "four_agents.sign", "decomposition.sign"])
def test_the_examples_schedule_conflict_free(name: str) -> None:
    world = signlang.load([Path(__file__).resolve().parents[2] / "examples" / name])
    planned = plan_coalition(world, conflict_free=False)
    if planned.success:
        _check(world, schedule(world, planned))


@pytest.mark.parametrize("name", ["four_agents.sign", "relocation.sign"])
def test_a_rescheduled_move_reports_the_turns_and_detour_of_the_path_it_drives(name: str) -> None:
    # four_agents' A2.3 kept the operator path's detour (60.4) for the 65.6 path it drove
    world = signlang.load([Path(__file__).resolve().parents[2] / "examples" / name])
    result = plan_coalition(world)
    moves = [s for steps in result.steps.values() for s in steps if s.kind == "move" and len(s.path) > 1]
    assert moves
    for step in moves:
        headings = [math.atan2(b[1] - a[1], b[0] - a[0]) for a, b in zip(step.path, step.path[1:]) if a != b]
        turns = [abs(math.degrees((b - a + math.pi) % (2 * math.pi) - math.pi)) for a, b in zip(headings, headings[1:])]
        assert step.max_turn_deg == pytest.approx(max([t for t in turns if t > 1e-6], default=0.0), abs=1e-6)
        if step.detour is not None:
            assert step.detour.length == pytest.approx(step.length)
            assert step.detour.length > 1.5 * step.detour.any_angle


def test_a_plan_rejected_only_for_its_conflicts_is_scheduled() -> None:
    world = signlang.load([WORLDS / "doorway.sign"])
    planned = plan_coalition(world, conflict_free=False)
    report = simulate(world, planned, conflicts=True)
    rejected = replace(planned, success=False, reason="conflicts", simulation=report)
    _check(world, schedule(world, rejected))
    # any other problem is not for the scheduler to solve
    other = replace(rejected, simulation=replace(report, problems=report.problems + ("A1.1 is wrong",)))
    assert schedule(world, other) is other


@pytest.mark.parametrize("name", sorted(p.name for p in (WORLDS.parent / "worlds").glob("*.sign")))
def test_every_world_of_the_suite_that_plans_schedules_conflict_free(name: str) -> None:
    world = signlang.load([WORLDS.parent / "worlds" / name])
    planned = plan_coalition(world, conflict_free=False)
    if planned.success:
        _check(world, schedule(world, planned))
