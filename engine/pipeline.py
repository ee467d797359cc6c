"""Load → plan → result: the one way every front end (``plan``, ``explain``, the shell) plans a world.

The front ends differ in what they show, never in what counts as wrong input: every way a world
can fail to be planned is a :class:`WorldError` whose text is the message to print as is (a
``file:line:col: error: …`` diagnostic, or ``FILE: error: …``), and the command line turns it
into exit code 1. A world that is fine but has no plan is a result (``success`` False), not an
error. Nothing here prints; the heavy planner modules are imported only when a world is planned.

Examples
--------
>>> try:
...     load_world(["no/such/world.sign"])
... except WorldError as error:
...     print(error)
no/such/world.sign: error: cannot read file: no such file
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from engine.result import CoalitionResult
    from engine.symbolic import SymbolicResult
    from kb import World
    from signlang.diagnostics import Diagnostic


class WorldError(Exception):
    """The world cannot be planned as given; ``str(error)`` is the message for the user."""


class UnreadableWorld(WorldError):
    """The files do not make a world: their diagnostics, or a file that cannot be read."""


class UnplannableWorld(WorldError):
    """The world loads but cannot be planned: no workspace for several agents, or a cognitive
    parameter the planner refuses."""


@dataclass(frozen=True)
class LoadedWorld:
    """A world and the loader's warnings (allowed but rarely meant, see docs/signlang.md)."""

    world: World
    warnings: tuple[Diagnostic, ...]


def is_pddl_task(files: Sequence[str]) -> bool:
    """True when ``files`` are a PDDL domain and problem (``DOMAIN.pddl PROBLEM.pddl``).

    Examples
    --------
    >>> is_pddl_task(["d.pddl", "p.PDDL"]), is_pddl_task(["w.sign"])
    (True, False)
    """
    return len(files) == 2 and all(f.lower().endswith(".pddl") for f in files)


def load_world(files: Sequence[str]) -> LoadedWorld:
    """Load ``files`` as one world: ``.sign`` files, or a PDDL domain and problem.

    Raises
    ------
    UnreadableWorld
        With every diagnostic of the files, or the file that cannot be read.
    """
    import signlang
    from kb.gcpause import collector_paused

    warnings: list[signlang.Diagnostic] = []
    try:
        # the reader's modules are imported here, on first use: their objects all stay alive, so
        # the collections their allocations trigger would only rescan them (as while parsing)
        with collector_paused():
            if is_pddl_task(files):
                from signlang.pddl import load_pddl

                world = load_pddl(files[0], files[1])
            else:
                world = signlang.load(files, warnings=warnings)
    except signlang.SignError as error:
        raise UnreadableWorld(error.render()) from None
    except OSError as error:
        raise UnreadableWorld(f"{error.filename or files[0]}: error: {error.strerror or error}") from None
    return LoadedWorld(world, tuple(warnings))


def is_symbolic(world: World) -> bool:
    """A world without workspace and with one agent, planned by that agent's PMA alone."""
    return world.workspace is None and len(world.agents) == 1


def plan_world(world: World, files: Sequence[str]) -> CoalitionResult | SymbolicResult:
    """Plan ``world`` (loaded from ``files``, which name it in messages).

    A world with a workspace is planned by the coalition and simulated
    (:func:`engine.coalition.plan_coalition`); a symbolic one (:func:`is_symbolic`) by its one
    agent (:func:`engine.symbolic.plan_symbolic`).

    Raises
    ------
    UnplannableWorld
        When there is nothing to plan in, or a cognitive parameter is invalid.
    """
    from kb.gcpause import collector_paused

    if world.workspace is None and not is_symbolic(world):
        raise UnplannableWorld(f"{files[0]}: error: the world declares no workspace, nothing to plan in")
    try:
        if is_symbolic(world):
            with collector_paused():  # the planner's modules, imported on first use (see load_world)
                from engine.symbolic import plan_symbolic

            return plan_symbolic(world)
        # imported only now: a symbolic world does not need it, and it takes a while (numba,
        # networkx and the grid planners)
        with collector_paused():
            from engine.coalition import plan_coalition

        return plan_coalition(world)
    except ValueError as error:
        # invalid cognitive parameters and the like: the input is wrong, not the planner
        raise UnplannableWorld(f"{', '.join(files)}: error: {error}") from None


__all__ = [
    "LoadedWorld",
    "UnplannableWorld",
    "UnreadableWorld",
    "WorldError",
    "is_pddl_task",
    "is_symbolic",
    "load_world",
    "plan_world",
]
