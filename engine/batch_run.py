"""One run of a ``signworld batch`` sweep, in its own process, within its limits.

:func:`start` forks a child from the current process (warmed by :func:`warm_up`, so the child
starts with the planners compiled and imported), lowers its address space to the memory limit
(``RLIMIT_AS``) and runs :func:`execute` there; the parent reads the child's row from a pipe and
kills it at the wall-clock limit (:func:`poll`). One runaway run is one ``timeout`` / ``memout`` row,
never the sweep's end. Forking needs a single-threaded parent: the local executors fork from the
``batch`` process itself (its progress bar refreshes from the same thread); a Dask worker, which
has threads, forks from a host process (``python -m engine.batch_run``, :func:`host_main`).

:func:`execute` calls what ``signworld plan --json`` and ``signworld path --json`` compute: the
coalition planner (whose result carries its run of the simulator, :func:`engine.simulate.simulate`)
for ``.sign`` and generated worlds, the ``signworld plan`` command itself for PDDL tasks, and
:func:`grid.plan.plan_path` followed by the exact check :func:`grid.validate.validate_path` for
``.scen`` queries.
"""

from __future__ import annotations

import io
import json
import math
import os
import pickle
import select
import signal
import struct
import sys
import time
from collections.abc import Iterable, Mapping, Sequence
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import dataclass, field, replace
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


def _rounded(value: float | None, digits: int = 6) -> float | None:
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
    row["time_planning"] = _rounded(time.perf_counter() - started)
    steps = result.all_steps()
    simulation = result.simulation
    row.update(
        exit_code=0 if result.success else 2,
        outcome=SOLVED if result.success else "unsolved",
        expansions=result.stats.get("pma_expansions"),
        plan_length=sum(1 for step in steps if step.kind in ("move", "skill")),
        makespan=_rounded(result.makespan),
        messages=len(result.messages),
        destroyed=len(result.destroyed),
        path_length=_rounded(sum(step.length for step in steps if step.kind == "move")),
        reason=result.reason,
        stats=dict(result.stats),
    )
    if simulation is None:
        row["validation"] = "no plan"
    else:
        row["validation"] = "ok" if simulation.ok else "failed: " + "; ".join(simulation.problems[:3])


def _pddl_row(job: Job, row: dict[str, Any]) -> None:
    """Through ``signworld plan DOMAIN PROBLEM --json`` itself: PDDL has one entry point."""
    from engine.cli.main import main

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
    row["time_planning"] = _rounded(time.perf_counter() - started)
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
    from engine.cli.main import UsageError
    from engine.cli.path import _check_point, _output, grid_algorithm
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
    row["time_planning"] = _rounded(time.perf_counter() - started)
    data = _output(world_path, is_map=True)
    row.update(expansions=data["expansions"], reason=data.get("message", "") or "")
    if not world_path.found:
        row.update(outcome="unsolved", exit_code=2, validation="no path")
        return
    problems = validate_path(grid, world_path.result.path)
    row.update(
        path_length=_rounded(data["length"]),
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


# ---- the child process ----------------------------------------------------------------------


def mapped_bytes() -> int | None:
    """The address space this process maps now (Linux ``/proc/self/statm``), None elsewhere."""
    try:
        with open("/proc/self/statm", encoding="ascii") as handle:
            return int(handle.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return None


_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def die_with_parent(parent: int) -> None:
    """Ask Linux to kill this process when its parent dies, however the parent ends (ended by
    ``os._exit`` on Ctrl-C, killed): a run never outlives its sweep. Elsewhere a no-op (the CPU
    limit is the backstop there)."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:  # the parent died before the request: nobody would kill us
        os._exit(0)


def _child(job: Job, read_fd: int, write_fd: int, parent: int) -> None:
    """The forked child: limits, the run, the row to the pipe; it never returns."""
    payload = b""
    try:
        os.close(read_fd)
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # the batch process handles Ctrl-C and kills us
        die_with_parent(parent)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)  # nothing a run prints may garble the progress bar
        os.dup2(devnull, 2)
        import resource

        limit = job.limits.memory_bytes
        _, hard = resource.getrlimit(resource.RLIMIT_AS)
        if hard != resource.RLIM_INFINITY:
            limit = min(limit, hard)
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        # a backstop should the parent die and never kill us: CPU time never exceeds wall time here
        seconds = math.ceil(job.limits.time) + 1
        if resource.getrlimit(resource.RLIMIT_CPU)[1] == resource.RLIM_INFINITY:
            resource.setrlimit(resource.RLIMIT_CPU, (seconds, seconds + 1))
        payload = json.dumps(execute(job)).encode()
    except BaseException:  # noqa: BLE001 - a child must reach os._exit, whatever happened
        payload = b""
    finally:
        try:
            view = memoryview(payload)
            while view:
                view = view[os.write(write_fd, view) :]
        finally:
            os._exit(0)


@dataclass
class Child:
    """A running job: its process, the read end of its pipe, its wall-clock deadline."""

    job: Job
    pid: int
    fd: int
    started: float
    deadline: float
    buffer: bytearray = field(default_factory=bytearray)

    def _reap(self) -> tuple[int, Any]:
        os.close(self.fd)
        _, status, usage = os.wait4(self.pid, 0)
        return status, usage

    def _finish(self, row: dict[str, Any], usage: Any) -> dict[str, Any]:
        row["time_wall"] = _rounded(time.perf_counter() - self.started)
        # CPU time of the run: on a shared machine, what the run cost apart from waiting for a core
        row["time_cpu"] = _rounded(usage.ru_utime + usage.ru_stime)
        row["memory_mb"] = _rounded(usage.ru_maxrss / 1024, 1)  # KiB on Linux
        return row

    def collect(self) -> dict[str, Any]:
        """The row, once the pipe is at its end."""
        status, usage = self._reap()
        try:
            row = json.loads(bytes(self.buffer)) if self.buffer else None
        except json.JSONDecodeError:
            row = None
        if not isinstance(row, dict):
            row = empty_row(self.job)
            if os.WIFSIGNALED(status):
                number = os.WTERMSIG(status)
                row.update(
                    outcome="crash",
                    exit_code=-number,
                    reason=f"the run died of signal {number} ({signal.Signals(number).name})",
                )
            else:
                row.update(
                    outcome="crash",
                    exit_code=os.waitstatus_to_exitcode(status),
                    reason="the run ended without a result",
                )
        return self._finish(row, usage)

    def kill(self) -> dict[str, Any]:
        """Stop the run now; its row says ``timeout``."""
        try:
            os.kill(self.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        _, usage = self._reap()
        row = empty_row(self.job)
        row.update(
            outcome="timeout", exit_code=-signal.SIGKILL, reason=f"over the time limit of {self.job.limits.time:g} s"
        )
        return self._finish(row, usage)


def start(job: Job) -> Child:
    """Fork the child that runs ``job``; call from a single-threaded process only."""
    read_fd, write_fd = os.pipe()
    started = time.perf_counter()
    deadline = time.monotonic() + job.limits.time
    parent = os.getpid()
    # Ctrl-C held back across the fork: one arriving while the interpreter runs its at-fork
    # handlers would be swallowed there ("Exception ignored in _releaseLock") and the sweep would
    # go on; held, it is delivered right after, in ordinary code
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    pid = os.fork()
    signal.pthread_sigmask(signal.SIG_SETMASK, mask)
    if pid == 0:
        _child(job, read_fd, write_fd, parent)
    os.close(write_fd)
    return Child(job, pid, read_fd, started, deadline)


def poll(children: Sequence[Child], timeout: float) -> list[tuple[Child, dict[str, Any]]]:
    """Wait up to ``timeout`` seconds; the children that finished (or ran out of time), with rows."""
    if not children:
        return []
    now = time.monotonic()
    wait = max(0.0, min([timeout, *(child.deadline - now for child in children)]))
    ready, _, _ = select.select([child.fd for child in children], [], [], wait)
    done: list[tuple[Child, dict[str, Any]]] = []
    now = time.monotonic()
    for child in children:
        if child.fd in ready:
            chunk = os.read(child.fd, 1 << 16)
            if chunk:
                child.buffer += chunk
            else:
                done.append((child, child.collect()))
        elif now >= child.deadline:
            done.append((child, child.kill()))
    return done


def run_isolated(job: Job) -> dict[str, Any]:
    """Run ``job`` in a child process and wait for its row (one run at a time)."""
    child = start(job)
    try:
        while True:
            for _, row in poll([child], 1.0):
                return row
    except BaseException:
        child.kill()
        raise


def memory_problem(limits_memory: int) -> str | None:
    """Why a memory limit cannot work here: below what this (warm) process already maps."""
    mapped = mapped_bytes()
    if mapped is not None and mapped >= limits_memory * 1024 * 1024:
        return (
            f"{limits_memory} MiB is less than a warm planner process maps already "
            f"({mapped // (1024 * 1024)} MiB of address space)"
        )
    return None


# ---- the host process of a Dask worker ------------------------------------------------------

_LENGTH = struct.Struct("<I")


def send_job(stream: Any, job: Job) -> None:
    data = pickle.dumps(job)
    stream.write(_LENGTH.pack(len(data)) + data)
    stream.flush()


def _read_exactly(stream: Any, size: int) -> bytes | None:
    data = stream.read(size)
    return data if data is not None and len(data) == size else None


def host_command(kinds: Iterable[str], algorithms: Iterable[str] = ()) -> list[str]:
    """The command line of a host process that warms up for ``kinds`` before serving jobs.

    Examples
    --------
    >>> host_command(["path", "generate"], ["lian"])[1:]
    ['-m', 'engine.batch_run', 'generate,path', 'lian']
    """
    return [sys.executable, "-m", "engine.batch_run", ",".join(sorted(kinds)), ",".join(sorted(algorithms))]


def host_main(argv: Sequence[str] = (), stdin: Any = None, stdout: Any = None) -> int:
    """Serve jobs read from ``stdin`` (length-prefixed pickles) with one row a line on ``stdout``.

    A Dask worker has threads, so it does not fork; its host, a plain single-threaded process,
    does, and keeps the planners warm between runs. ``argv``: the task kinds and path algorithms
    to warm up for at once (comma-separated), as :func:`host_command` writes them; other kinds
    are warmed up by their first job. The host ends at the end of its input.
    """
    source = stdin if stdin is not None else sys.stdin.buffer
    sink = stdout if stdout is not None else os.fdopen(os.dup(1), "wb")
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the worker's client decides when we stop
    # SIGTERM (the worker closing) leaves through run_isolated, which kills the running child
    signal.signal(signal.SIGTERM, lambda number, frame: sys.exit(0))
    os.dup2(2, 1)  # only rows go to the worker: anything else printed goes to stderr
    sys.stdout = sys.stderr
    kinds = [kind for kind in (argv[0].split(",") if argv else ()) if kind]
    warm_up(kinds, [name for name in (argv[1].split(",") if len(argv) > 1 else ()) if name])
    warmed: set[str] = set(kinds)
    while True:
        header = _read_exactly(source, _LENGTH.size)
        if header is None:
            return 0
        data = _read_exactly(source, _LENGTH.unpack(header)[0])
        if data is None:
            return 0
        job: Job = pickle.loads(data)
        if job.task.kind not in warmed:
            warm_up([job.task.kind], [value for name, value in job.config.path if name == "algo"])
            warmed.add(job.task.kind)
        problem = memory_problem(job.limits.memory)
        if problem is not None:
            row = empty_row(job)
            row.update(outcome="error", exit_code=1, reason=f"limits.memory: {problem}")
        else:
            row = run_isolated(job)
        sink.write(json.dumps(row).encode() + b"\n")
        sink.flush()


def row_text(row: Mapping[str, Any]) -> str:
    """One JSON line of a row (keys in column order, then the extras such as ``stats``)."""
    ordered = {name: row.get(name) for name in COLUMNS}
    ordered.update({key: value for key, value in row.items() if key not in ordered})
    return json.dumps(ordered, ensure_ascii=False, sort_keys=False)


if __name__ == "__main__":
    sys.exit(host_main(sys.argv[1:]))
