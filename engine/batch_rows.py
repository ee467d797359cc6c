"""What one run of a ``signworld batch`` sweep computes, kind by kind, and the row it fills.

:func:`execute` calls what ``signworld plan --json`` and ``signworld path --json`` compute: the
coalition planner (whose result carries its run of the simulator, :func:`engine.simulate.simulate`)
for ``.sign`` and generated worlds, the ``signworld plan`` command itself for PDDL tasks, and
:func:`grid.plan.plan_path` followed by the exact check :func:`grid.validate.validate_path` for
``.scen`` queries. :func:`warm_up` imports and compiles what runs of some kinds need, once, before
the runs are forked (:mod:`engine.batch_run` runs each in its own process, within its limits).
"""

from __future__ import annotations

import io
import json
import time
from collections.abc import Iterable, Mapping, Sequence
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import replace
from typing import Any

from engine.batch_spec import PATH_OPTIONS, Job

COLUMNS = (
    "task",
    "config",
    "kind",
    "outcome",
    "exit_code",
    "time_wall",
    "time_planning",
    "time_cpu",
    "expansions",
    "plan_length",
    "makespan",
    "messages",
    "destroyed",
    "path_length",
    "reference_length",
    "validation",
    "memory_mb",
    "reason",
)
OUTCOMES = ("solved", "unsolved", "invalid", "error", "timeout", "memout", "crash")
SOLVED = "solved"


def empty_row(job: Job) -> dict[str, Any]:
    """A row of ``job`` with every measurement missing."""
    row: dict[str, Any] = dict.fromkeys(COLUMNS)
    row.update(task=job.task.id, config=job.config.name, kind=job.task.kind)
    return row


def rounded(value: float | None, digits: int = 6) -> float | None:
    """A measurement as a row holds it: ``digits`` decimals (short rows that do not change with
    the last bits of a sum), None kept."""
    return None if value is None else round(float(value), digits)


def _first_line(text: str) -> str:
    return next((line.strip() for line in text.splitlines() if line.strip()), "")


# ---- what the child computes ----------------------------------------------------------------


def _with_params(world: Any, params: Sequence[tuple[str, Any]]) -> Any:
    """``world`` with the configuration's cognitive parameters replacing every agent's settings."""
    if not params:
        return world
    names = {name for name, _ in params}
    agents = tuple(
        replace(agent, parameters=tuple((k, v) for k, v in agent.parameters if k not in names) + tuple(params))
        for agent in world.agents
    )
    return replace(world, agents=agents)


def _coalition_row(job: Job, row: dict[str, Any]) -> None:
    import signlang
    from engine.coalition import plan_coalition

    try:
        if job.task.kind == "generate":
            from engine.generate import generate_task

            assert job.task.generate is not None
            world = signlang.load_text(generate_task(job.task.generate), "generated.sign")
        else:
            world = signlang.load(list(job.task.files))
    except signlang.SignError as error:
        row.update(outcome="error", exit_code=1, reason=_first_line(error.render()))
        return
    world = _with_params(world, job.config.params)
    started = time.perf_counter()
    try:
        result = plan_coalition(world)
    except ValueError as error:  # invalid cognitive parameters and the like, as `signworld plan` says
        row.update(outcome="error", exit_code=1, reason=str(error))
        return
    row["time_planning"] = rounded(time.perf_counter() - started)
    steps = result.all_steps()
    simulation = result.simulation
    row.update(
        exit_code=0 if result.success else 2,
        outcome=SOLVED if result.success else "unsolved",
        expansions=result.stats.get("pma_expansions"),
        plan_length=sum(1 for step in steps if step.kind in ("move", "skill")),
        makespan=rounded(result.makespan),
        messages=len(result.messages),
        destroyed=len(result.destroyed),
        path_length=rounded(sum(step.length for step in steps if step.kind == "move")),
        reason=result.reason,
        stats=dict(result.stats),
    )
    if simulation is None:
        row["validation"] = "no plan"
    else:
        row["validation"] = "ok" if simulation.ok else "failed: " + "; ".join(simulation.problems[:3])


def _pddl_row(job: Job, row: dict[str, Any]) -> None:
    """Through ``signworld plan DOMAIN PROBLEM --json`` itself: PDDL has one entry point."""
    from engine.cli.program import main

    domain, problem = job.task.files
    argv = ["plan", domain, problem, "--json"]
    for name, value in job.config.params:
        if name == "search":
            argv += ["--search", str(value)]
    out, err = io.StringIO(), io.StringIO()
    started = time.perf_counter()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exit_:  # argparse rejecting an option
            code = exit_.code if isinstance(exit_.code, int) else 1
    row["time_planning"] = rounded(time.perf_counter() - started)
    row["exit_code"] = code
    try:
        data = json.loads(out.getvalue()) if code in (0, 2) else None
    except json.JSONDecodeError:
        data = None
    if not isinstance(data, dict):
        row.update(outcome="error", reason=_first_line(err.getvalue()) or f"signworld plan exited {code}")
        row["time_planning"] = None
        return
    simulation = data.get("simulation") or None
    plan = data.get("pddl_plan")
    steps = [step for agent in data.get("agents", {}).values() for step in agent.get("steps", ())]
    row.update(
        outcome=SOLVED if code == 0 else "unsolved",
        # a coalition's object counts in "stats"; a symbolic world's planner says "expansions"
        expansions=data.get("stats", {}).get("pma_expansions", data.get("expansions")),
        plan_length=len(plan)
        if isinstance(plan, list)
        else sum(1 for step in steps if step.get("kind") in ("move", "skill")),
        makespan=data.get("makespan"),
        messages=len(data["messages"]) if "messages" in data else None,
        destroyed=len(data["destroyed"]) if "destroyed" in data else None,
        reason=data.get("reason", "") or _first_line(err.getvalue()),
        stats=data.get("stats", {}),
    )
    if simulation is not None:
        row["validation"] = "ok" if simulation.get("ok") else "failed: " + "; ".join(simulation.get("problems", [])[:3])
    elif code or not isinstance(plan, list):
        row["validation"] = "no plan"
    else:
        row["validation"] = _validate_pddl(domain, problem, plan)
        if row["validation"].startswith("failed"):
            row["outcome"] = "invalid"


def _validate_pddl(domain: str, problem: str, plan: list[str]) -> str:
    """A PDDL plan has no workspace to be simulated in: unified-planning's sequential plan
    validator (the test extra's independent checker) judges it when it is installed."""
    try:
        from unified_planning.io import PDDLReader
        from unified_planning.shortcuts import PlanValidator, get_environment
    except ImportError:
        return "not validated (unified-planning is not installed)"
    get_environment().credits_stream = None
    reader = PDDLReader()
    task = reader.parse_problem(domain, problem)
    with PlanValidator(name="sequential_plan_validator") as validator:
        result = validator.validate(task, reader.parse_plan_string(task, "\n".join(plan) + "\n"))
    status = result.status.name
    return "ok" if status == "VALID" else f"failed: unified-planning says {status.lower()}"


def _path_row(job: Job, row: dict[str, Any]) -> None:
    """What ``signworld path MAP --start --goal --json`` computes, then the exact path check."""
    from engine.cli.path import _check_point, _output, grid_algorithm
    from engine.cli.program import UsageError
    from grid.mapio import MapFormatError, read_map_grid
    from grid.plan import plan_path
    from grid.validate import validate_path

    options = {**PATH_OPTIONS, **dict(job.config.path)}
    assert job.task.start is not None and job.task.goal is not None
    row["reference_length"] = job.task.reference
    try:
        grid = read_map_grid(job.task.files[0])
    except (MapFormatError, OSError) as error:
        row.update(outcome="error", exit_code=1, reason=str(error))
        return
    # a map's cell (x, y) is the square [x, x + 1] x [y, y + 1]: plan between centres, as `path` does
    start = (job.task.start[0] + 0.5, job.task.start[1] + 0.5)
    goal = (job.task.goal[0] + 0.5, job.task.goal[1] + 0.5)
    workspace = grid.workspace
    where = f"the {workspace.width}x{workspace.height} map"
    try:
        _check_point(grid, start, "--start", "{},{}".format(*job.task.start), where, must_be_free=True)
        _check_point(grid, goal, "--goal", "{},{}".format(*job.task.goal), where, must_be_free=False)
    except UsageError as error:
        row.update(outcome="error", exit_code=1, reason=str(error))
        return
    started = time.perf_counter()
    world_path = plan_path(
        grid,
        start,
        goal,
        goal_radius=options["goal_radius"],
        algorithm=grid_algorithm(options["algo"]),  # `lian` runs the protocol, as `path --algo lian` does
        alpha=options["alpha"],
        delta=options["delta"],
        hweight=options["hweight"],
        smoothing=options["smoothing"],
    )
    row["time_planning"] = rounded(time.perf_counter() - started)
    data = _output(world_path, is_map=True)
    row.update(expansions=data["expansions"], reason=data.get("reason", "") or "")
    if not world_path.found:
        row.update(outcome="unsolved", exit_code=2, validation="no path")
        return
    problems = validate_path(grid, world_path.result.path)
    row.update(
        path_length=rounded(data["length"]),
        plan_length=len(data["path"]),
        validation="ok" if not problems else "failed: " + "; ".join(problems[:3]),
        outcome=SOLVED if not problems else "invalid",
        exit_code=0,
    )


def execute(job: Job) -> dict[str, Any]:
    """The row of ``job``, computed in the current process (the child of :func:`start`).

    Examples
    --------
    >>> from engine.batch_spec import Config, Limits, Task
    >>> from engine.generate import TaskSpec
    >>> task = Task("t", "generate", generate=TaskSpec(1, 0, 1, (30, 30), 0))
    >>> execute(Job(task, Config("default"), Limits()))["outcome"]  # doctest: +SKIP
    'solved'
    """
    row = empty_row(job)
    try:
        if job.task.kind == "pddl":
            _pddl_row(job, row)
        elif job.task.kind == "path":
            _path_row(job, row)
        else:
            _coalition_row(job, row)
    except MemoryError:
        row.update(outcome="memout", exit_code=1, reason=f"over the memory limit of {job.limits.memory} MiB")
    except RecursionError as error:
        row.update(outcome="error", exit_code=1, reason=f"internal error: RecursionError: {error}")
    except Exception as error:  # a bug of the planner: the sweep goes on and the row says so
        row.update(outcome="error", exit_code=1, reason=f"internal error: {type(error).__name__}: {error}")
    return row


def _warm_plans(algorithms: Iterable[str]) -> None:
    import signlang
    from engine.coalition import plan_coalition
    from engine.generate import TaskSpec, generate_task

    # two agents, one pocket: Theta*, LIAN, the blocking search and recognition all run
    plan_coalition(signlang.load_text(generate_task(TaskSpec(2, 3, 2, (30, 30), 0)), "warm.sign"))


def _warm_paths(algorithms: Iterable[str]) -> None:
    import numpy as np

    from engine.cli.path import grid_algorithm  # also the import every path row needs
    from grid.mapio import grid_from_blocked
    from grid.plan import plan_path
    from grid.validate import validate_path

    blocked = np.zeros((12, 12), dtype=bool)
    blocked[2:10, 5] = True
    grid = grid_from_blocked(blocked)
    for algorithm in sorted({grid_algorithm(algo) for algo in ("auto", *algorithms)}):
        found = plan_path(grid, (1.5, 5.5), (10.5, 5.5), algorithm=algorithm)
        if found.found:
            validate_path(grid, found.result.path)


def _warm_pddl(algorithms: Iterable[str]) -> None:
    import engine.cli.plan  # noqa: F401
    from signlang.pddl import read_domain

    # builds the PDDL parser once, here, rather than in every run
    read_domain(
        "(define (domain warm) (:requirements :strips) (:predicates (p))"
        " (:action a :parameters () :precondition (p) :effect (not (p))))",
        "warm.pddl",
    )
    try:  # the validator's import and engine factory cost seconds: once, here
        from unified_planning.shortcuts import PlanValidator, get_environment
    except ImportError:
        return
    get_environment().credits_stream = None
    with PlanValidator(name="sequential_plan_validator"):
        pass


_WARM_UPS = {"sign": _warm_plans, "generate": _warm_plans, "path": _warm_paths, "pddl": _warm_pddl}


def warm_up(kinds: Iterable[str], algorithms: Iterable[str] = ()) -> None:
    """Import and compile what runs of ``kinds`` need, so that forked children start warm.

    A failure here is ignored: the runs themselves then report it, row by row.
    """
    algorithms = list(algorithms)
    for warm in dict.fromkeys(_WARM_UPS[kind] for kind in sorted(kinds) if kind in _WARM_UPS):
        try:
            warm(algorithms)
        except Exception:  # noqa: BLE001 - see the docstring
            continue


def row_text(row: Mapping[str, Any]) -> str:
    """One JSON line of a row (keys in column order, then the extras such as ``stats``)."""
    ordered = {name: row.get(name) for name in COLUMNS}
    ordered.update({key: value for key, value in row.items() if key not in ordered})
    return json.dumps(ordered, ensure_ascii=False, sort_keys=False)
