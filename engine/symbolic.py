"""Planning a purely symbolic world: one agent, no workspace (a PDDL task, or its ``.sign`` form).

Without a workspace there is nothing to recognise and no path to plan: the start situation is
the world's facts, the goal its goal, and the one agent's PMA plans the whole task. The plan is
then checked by applying it step by step from the start (every condition holds, no absence is
violated, the goal holds at the end), so a reported plan is a valid one.

Examples
--------
>>> from signlang.pddl import world_from_text
>>> domain = '''(define (domain d) (:predicates (at ?x) (road ?x ?y))
...   (:action go :parameters (?x ?y) :precondition (and (at ?x) (road ?x ?y))
...    :effect (and (at ?y) (not (at ?x)))))'''
>>> problem = '(define (problem p) (:domain d) (:objects a b) (:init (at a) (road a b)) (:goal (at b)))'
>>> result = plan_symbolic(world_from_text(domain, problem))
>>> result.success, result.pddl_plan()
(True, ['(go a b)'])
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import Any

from engine.pma import PlannedStep, Planner, applicable, apply
from engine.trace import Trace
from kb import World, event_key, format_event
from kb.params import CognitiveParameters, parameters_of


@dataclass(frozen=True)
class SymbolicResult:
    """The outcome of :func:`plan_symbolic`: the plan in execution order and whether it is valid."""

    agent: str
    success: bool
    reason: str
    steps: tuple[PlannedStep, ...]
    expansions: int
    seconds: float
    search: str
    trace: Trace

    def pddl_plan(self) -> list[str]:
        """The plan as PDDL action calls, ``"(unstack b a)"``, lower case, in execution order."""
        return [
            "(" + " ".join([step.action.action, *(v for _, v in step.action.bindings)]).lower() + ")"
            for step in self.steps
        ]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: success, reason, the steps and ``pddl_plan`` (no timings: deterministic)."""
        return {
            "success": self.success,
            "reason": self.reason,
            "agent": self.agent,
            "search": self.search,
            "expansions": self.expansions,
            "steps": [
                {
                    "action": step.action.action,
                    "args": dict(step.action.bindings),
                    "label": step.action.label(),
                    "serves": [format_event(e) for e in sorted(step.serves, key=event_key)],
                }
                for step in self.steps
            ],
            "pddl_plan": self.pddl_plan(),
        }

    def report(self) -> str:
        """The plain-text report: one line per step, then the verdict."""
        lines = [
            f"{self.agent}: {len(self.steps)} step(s), {self.search} search, {self.expansions} regressed goals expanded"
        ]
        lines += [f"  {i:>3}. {step.action.label()}" for i, step in enumerate(self.steps, 1)]
        if self.success:
            lines.append(f"plan valid: {self.reason}")
        else:
            lines.append(self.reason if self.reason.startswith("no plan") else f"no plan: {self.reason}")
        return "\n".join(lines)


def with_parameters(world: World, **overrides: Any) -> World:
    """The world with every agent's cognitive parameters overridden (``search``, ``timeout``…)."""
    settings = tuple((k, v) for k, v in overrides.items() if v is not None)
    if not settings:
        return world
    agents = tuple(dataclasses.replace(a, parameters=a.parameters + settings) for a in world.agents)
    return dataclasses.replace(world, agents=agents)


def plan_symbolic(world: World, params: CognitiveParameters | None = None) -> SymbolicResult:
    """Plan a world without workspace for its single agent and check the plan.

    Raises
    ------
    ValueError
        When the world has no agent or more than one, or invalid cognitive parameters.
    """
    if len(world.agents) != 1:
        raise ValueError(f"a world without workspace has exactly one agent, not {len(world.agents)}")
    spec = world.agents[0]
    chosen = params if params is not None else parameters_of(spec, strict=True)
    kb = world.knowledge_base(spec.name)
    start, goal = frozenset(world.facts), frozenset(world.goal)
    trace = Trace()
    began = time.perf_counter()
    result = Planner(kb, agents={spec.name}, params=chosen).plan(start, goal, trace=trace)
    seconds = time.perf_counter() - began
    if not result.found:
        return SymbolicResult(spec.name, False, result.reason, (), result.expansions, seconds, chosen.search, trace)
    state = start
    for number, step in enumerate(result.steps, 1):
        if not applicable(state, step.action):
            missing = sorted(step.action.pre - state, key=event_key)
            blocking = sorted(step.action.absent & state, key=event_key)
            why = f"needs {format_event(missing[0])}" if missing else f"needs {format_event(blocking[0])} absent"
            return SymbolicResult(
                spec.name,
                False,
                f"step {number} {step.action.label()} {why}",
                result.steps,
                result.expansions,
                seconds,
                chosen.search,
                trace,
            )
        state = apply(state, step.action)
    unmet = sorted(goal - state, key=event_key)
    if unmet:
        return SymbolicResult(
            spec.name,
            False,
            f"the goal {format_event(unmet[0])} does not hold after the plan",
            result.steps,
            result.expansions,
            seconds,
            chosen.search,
            trace,
        )
    return SymbolicResult(
        spec.name, True, result.reason, result.steps, result.expansions, seconds, chosen.search, trace
    )


__all__ = ["SymbolicResult", "plan_symbolic", "with_parameters"]
