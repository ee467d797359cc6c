"""What a ``signworld batch`` sweep runs: the TOML spec, its tasks, configurations and limits.

A spec names **tasks** (tables ``[[sign]]``, ``[[pddl]]``, ``[[scen]]``, ``[[generate]]``), the
**configurations** to run on each (``[[config]]``) and the per-run **limits** (``[limits]``); every
(task, configuration) pair is one :class:`Job`, the unit a row of the results describes. Paths and
globs are relative to the spec's folder. Everything is validated before anything runs: a TOML
syntax error is ``SPEC:LINE:COL: error: ...``, any other problem names the key
(``SPEC: error: generate[1].agents: ...``, tables counted from 1).

Examples
--------
>>> spec = parse_spec('[[generate]]\\nagents = [2, 3]\\nobstacles = 5\\nseeds = [1]\\n', "s.toml")
>>> [task.id for task in spec.tasks]
['generate:agents=2,obstacles=5,types=2,size=60x40,seed=1', 'generate:agents=3,obstacles=5,types=2,size=60x40,seed=1']
>>> [config.name for config in spec.configs], spec.limits.time
(['default'], 300.0)
"""

from __future__ import annotations

import argparse
import glob
import itertools
import math
import os
import re
import tomllib
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from engine.generate import TaskSpec, check_spec
from kb.pathvocab import DEFAULT_PLANNER, PLANNER_ARGUMENTS

TASK_KINDS = ("sign", "pddl", "path", "generate")
DEFAULT_TIME = 300.0  # seconds of wall time per run
DEFAULT_MEMORY = 4096  # MiB of address space per run (a warm planner process maps ~1 GiB)
_TOML_POSITION = re.compile(r"\s*\(at line (\d+), column (\d+)\)$")


class SpecError(ValueError):
    """A spec or a batch argument is wrong; its text is the whole diagnostic line."""


@dataclass(frozen=True)
class Limits:
    """Per-run limits: wall-clock seconds and MiB of address space (``RLIMIT_AS``).

    Examples
    --------
    >>> Limits(10.0, 2048).memory_bytes
    2147483648
    """

    time: float = DEFAULT_TIME
    memory: int = DEFAULT_MEMORY

    @property
    def memory_bytes(self) -> int:
        return self.memory * 1024 * 1024


@dataclass(frozen=True)
class Task:
    """One planning problem.

    ``kind`` is ``sign`` (``files`` one ``.sign`` world), ``pddl`` (``files`` domain, problem),
    ``path`` (``files`` the ``.map``; ``start``/``goal`` cells, ``reference`` the scenario's
    optimal length) or ``generate`` (``generate`` the parameters of :func:`engine.generate.generate_task`).
    ``id`` is unique in a sweep and stable across runs: ``--resume`` matches rows by it.
    """

    id: str
    kind: str
    files: tuple[str, ...] = ()
    generate: TaskSpec | None = None
    start: tuple[int, int] | None = None
    goal: tuple[int, int] | None = None
    reference: float | None = None


@dataclass(frozen=True)
class Config:
    """A configuration: cognitive parameters for every agent, and path planner options.

    ``params`` override every agent's ``param`` settings of ``.sign`` and generated worlds (for a
    PDDL task only ``search`` applies, as ``signworld plan --search``); ``path`` holds the
    ``signworld path`` options (``algo``, ``alpha``, ``delta``, ``hweight``, ``goal_radius``) for
    ``.scen`` tasks, meaning what they mean on that command line (``algo = "lian"`` runs the paper's
    protocol, as ``--algo lian`` does: :func:`engine.cli.path.grid_algorithm`).
    """

    name: str
    params: tuple[tuple[str, Any], ...] = ()
    path: tuple[tuple[str, Any], ...] = ()


@dataclass(frozen=True)
class Job:
    """One run: a task under a configuration, within limits."""

    task: Task
    config: Config
    limits: Limits

    @property
    def key(self) -> tuple[str, str]:
        return self.task.id, self.config.name


@dataclass(frozen=True)
class Spec:
    """A validated sweep. ``baseline`` names the configuration the summary compares against."""

    tasks: tuple[Task, ...]
    configs: tuple[Config, ...]
    limits: Limits = Limits()
    baseline: str = "default"
    path: str = "<arguments>"

    def jobs(self) -> list[Job]:
        """Every (task, configuration) pair, tasks outermost, in spec order."""
        return [Job(task, config, self.limits) for task in self.tasks for config in self.configs]

    @property
    def kinds(self) -> frozenset[str]:
        return frozenset(task.kind for task in self.tasks)


# ---- reading values ---------------------------------------------------------------------------


@dataclass
class _Reader:
    """Reads one spec's values, every diagnostic prefixed with the spec's name and the key."""

    spec: str
    base: Path
    seen: set[str] = field(default_factory=set)

    def fail(self, key: str, problem: str) -> SpecError:
        return SpecError(f"{self.spec}: error: {key}: {problem}")

    def table(self, value: Any, key: str, allowed: Sequence[str]) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(key, f"expected a table, got {_shown(value)}")
        for name in value:
            if name not in allowed:
                raise self.fail(f"{key}.{name}" if key else name, f"unknown key (expected one of {', '.join(allowed)})")
        return value

    def tables(self, data: Mapping[str, Any], key: str) -> list[dict[str, Any]]:
        value = data.get(key, [])
        if isinstance(value, dict):
            raise self.fail(key, f"write [[{key}]] (an array of tables), not [{key}]")
        if not isinstance(value, list) or not all(isinstance(item, dict) for item in value):
            raise self.fail(key, f"expected [[{key}]] tables, got {_shown(value)}")
        return value

    def number(self, value: Any, key: str, positive: bool = True) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.fail(key, f"expected a number, got {_shown(value)}")
        if positive and value <= 0:
            raise self.fail(key, f"expected a number > 0, got {value!r}")
        return float(value)

    def integer(self, value: Any, key: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(key, f"expected an integer, got {_shown(value)}")
        return value

    def strings(self, value: Any, key: str) -> list[str]:
        items = [value] if isinstance(value, str) else value
        if not isinstance(items, list) or not items or not all(isinstance(v, str) for v in items):
            raise self.fail(key, f"expected a string or a non-empty list of strings, got {_shown(value)}")
        return items

    def files(self, value: Any, key: str, suffixes: tuple[str, ...]) -> list[Path]:
        """The files matched by one glob or a list of globs, each glob sorted, duplicates dropped."""
        found: list[Path] = []
        for pattern in self.strings(value, key):
            full = pattern if os.path.isabs(pattern) else str(self.base / pattern)
            matches = sorted(glob.glob(full, recursive=True))
            if not matches:
                raise self.fail(key, f"{pattern!r} matches no file")
            for match in matches:
                path = Path(match)
                if not path.is_file():
                    raise self.fail(key, f"{pattern!r}: {match} is not a file")
                if path.suffix.lower() not in suffixes:
                    raise self.fail(key, f"{match}: expected a {' or '.join(suffixes)} file")
                found.append(path)
        return list(dict.fromkeys(found))

    def task_id(self, path: Path) -> str:
        """The path relative to the spec's folder, or absolute outside it (``--resume`` matches
        rows by it)."""
        try:
            return path.resolve().relative_to(self.base.resolve()).as_posix()
        except ValueError:
            return path.resolve().as_posix()


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _choices(reader: _Reader, value: Any, key: str, one: Callable[[Any, str], Any]) -> list[Any]:
    """A parameter range: one value or a non-empty list of values."""
    items = value if isinstance(value, list) else [value]
    if not items:
        raise reader.fail(key, "expected a value or a non-empty list of values")
    return [one(item, f"{key}[{index + 1}]" if isinstance(value, list) else key) for index, item in enumerate(items)]


# ---- tasks -------------------------------------------------------------------------------------


def _sign_tasks(reader: _Reader, table: dict[str, Any], key: str) -> list[Task]:
    reader.table(table, key, ("files",))
    if "files" not in table:
        raise reader.fail(key, "missing key 'files' (globs of .sign files)")
    return [
        Task(reader.task_id(path), "sign", (str(path.resolve()),))
        for path in reader.files(table["files"], f"{key}.files", (".sign",))
    ]


def _pddl_tasks(reader: _Reader, table: dict[str, Any], key: str) -> list[Task]:
    reader.table(table, key, ("domain", "problems"))
    for name in ("domain", "problems"):
        if name not in table:
            raise reader.fail(key, f"missing key {name!r}")
    domains = reader.files(table["domain"], f"{key}.domain", (".pddl",))
    if len(domains) != 1:
        raise reader.fail(f"{key}.domain", f"expected one domain file, the glob matches {len(domains)}")
    domain = str(domains[0].resolve())
    return [
        Task(reader.task_id(path), "pddl", (domain, str(path.resolve())))
        for path in reader.files(table["problems"], f"{key}.problems", (".pddl",))
        if str(path.resolve()) != domain
    ]


def _scen_tasks(reader: _Reader, table: dict[str, Any], key: str) -> list[Task]:
    from grid.mapio import MapFormatError, read_scen

    reader.table(table, key, ("files", "map", "first"))
    if "files" not in table:
        raise reader.fail(key, "missing key 'files' (globs of .scen files)")
    first = None
    if "first" in table:
        first = reader.integer(table["first"], f"{key}.first")
        if first < 1:
            raise reader.fail(f"{key}.first", f"expected an integer >= 1, got {first}")
    given_map = None
    if "map" in table:
        maps = reader.files(table["map"], f"{key}.map", (".map",))
        if len(maps) != 1:
            raise reader.fail(f"{key}.map", f"expected one map file, the glob matches {len(maps)}")
        given_map = maps[0]
    tasks: list[Task] = []
    for scen in reader.files(table["files"], f"{key}.files", (".scen",)):
        try:
            entries = read_scen(scen)
        except MapFormatError as error:
            raise SpecError(f"{error}") from None
        except OSError as error:
            raise reader.fail(f"{key}.files", f"cannot read {scen}: {error.strerror or error}") from None
        for index, entry in enumerate(entries[:first]):
            map_path = given_map if given_map is not None else scen.parent / entry.map
            if given_map is None and not map_path.is_file():
                map_path = scen.parent / Path(entry.map).name  # scenarios often name the map with a folder
            if not map_path.is_file():
                raise reader.fail(
                    f"{key}.files",
                    f"{scen}: line {index + 2} names the map {entry.map!r}, not found beside it (set {key}.map)",
                )
            tasks.append(
                Task(
                    f"{reader.task_id(scen)}#{index + 1}",
                    "path",
                    (str(map_path.resolve()),),
                    start=entry.start,
                    goal=entry.goal,
                    reference=entry.optimal,
                )
            )
    return tasks


def _seeds(reader: _Reader, value: Any, key: str) -> list[int]:
    if isinstance(value, dict):
        reader.table(value, key, ("first", "count"))
        first = reader.integer(value.get("first", 1), f"{key}.first")
        if "count" not in value:
            raise reader.fail(key, "missing key 'count'")
        count = reader.integer(value["count"], f"{key}.count")
        if count < 1:
            raise reader.fail(f"{key}.count", f"expected an integer >= 1, got {count}")
        return list(range(first, first + count))
    return _choices(reader, value, key, reader.integer)


def _size(reader: _Reader, value: Any, key: str) -> tuple[int, int]:
    if (
        not isinstance(value, list)
        or len(value) != 2
        or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)
    ):
        raise reader.fail(key, f"expected [W, H] (two integers), got {_shown(value)}")
    return value[0], value[1]


def _boolean(reader: _Reader, value: Any, key: str) -> bool:
    if not isinstance(value, bool):
        raise reader.fail(key, f"expected true or false, got {_shown(value)}")
    return value


def _generate_tasks(reader: _Reader, table: dict[str, Any], key: str) -> list[Task]:
    reader.table(table, key, ("agents", "obstacles", "types", "size", "seeds", "unsolvable"))
    for name in ("agents", "obstacles"):
        if name not in table:
            raise reader.fail(key, f"missing key {name!r}")
    sizes_value = table.get("size", [60, 40])
    if isinstance(sizes_value, list) and sizes_value and all(isinstance(v, list) for v in sizes_value):
        sizes = [_size(reader, v, f"{key}.size[{i + 1}]") for i, v in enumerate(sizes_value)]
    else:
        sizes = [_size(reader, sizes_value, f"{key}.size")]
    ranges = {
        "agents": _choices(reader, table["agents"], f"{key}.agents", reader.integer),
        "obstacles": _choices(reader, table["obstacles"], f"{key}.obstacles", reader.integer),
        "types": _choices(reader, table.get("types", 2), f"{key}.types", reader.integer),
        "size": sizes,
        "seed": _seeds(reader, table.get("seeds", [0]), f"{key}.seeds"),
        "unsolvable": _choices(
            reader, table.get("unsolvable", False), f"{key}.unsolvable", lambda v, k: _boolean(reader, v, k)
        ),
    }
    tasks: list[Task] = []
    for agents, obstacles, types, size, unsolvable, seed in itertools.product(
        ranges["agents"], ranges["obstacles"], ranges["types"], ranges["size"], ranges["unsolvable"], ranges["seed"]
    ):
        spec = TaskSpec(agents, obstacles, types, size, seed, unsolvable)
        try:
            check_spec(spec)
        except ValueError as error:
            # check_spec names the generate option (--agents: ...); here it is the spec's key
            option, _, problem = str(error).partition(": ")
            raise reader.fail(f"{key}.{option.lstrip('-')}", problem) from None
        tasks.append(Task(generated_id(spec), "generate", generate=spec))
    return tasks


def generated_id(spec: TaskSpec) -> str:
    """The task id of a generated task.

    Examples
    --------
    >>> generated_id(TaskSpec(5, 10, 2, (100, 100), 7, True))
    'generate:agents=5,obstacles=10,types=2,size=100x100,seed=7,unsolvable'
    """
    text = (
        f"generate:agents={spec.agents},obstacles={spec.obstacles},types={spec.types},"
        f"size={spec.size[0]}x{spec.size[1]},seed={spec.seed}"
    )
    return text + (",unsolvable" if spec.unsolvable else "")


# ---- configurations ---------------------------------------------------------------------------

# `signworld path`'s options a configuration may set, with the command's defaults (the planner and
# its arguments from kb.pathvocab's table)
PATH_OPTIONS: dict[str, Any] = {
    "algo": DEFAULT_PLANNER,
    **{name: argument.default for name, argument in PLANNER_ARGUMENTS.items()},
    "goal_radius": 0.0,
}


def _params(reader: _Reader, value: Any, key: str) -> tuple[tuple[str, Any], ...]:
    from kb import AgentSpec
    from kb.params import parameters_of

    if not isinstance(value, dict):
        raise reader.fail(key, f"expected a table of cognitive parameters, got {_shown(value)}")
    items = tuple((name, tuple(v) if isinstance(v, list) else v) for name, v in value.items())
    probe = AgentSpec("batch", "batch", (0.0, 0.0), parameters=items)
    try:
        parameters_of(probe, strict=True)  # the rules of a .sign file's `param` settings
    except ValueError as error:
        raise reader.fail(key, str(error).removeprefix("agent batch: ")) from None
    return items


def _path_options(reader: _Reader, value: Any, key: str) -> tuple[tuple[str, Any], ...]:
    from engine.cli.path import ALGORITHMS, _check_numbers
    from engine.cli.program import UsageError

    table = reader.table(value, key, tuple(PATH_OPTIONS))
    options = {**PATH_OPTIONS, **table}
    if options["algo"] not in ALGORITHMS:
        raise reader.fail(f"{key}.algo", f"{options['algo']!r} is not one of {', '.join(ALGORITHMS)}")
    for name in ("alpha", "hweight", "goal_radius"):
        options[name] = reader.number(options[name], f"{key}.{name}", positive=False)
    options["delta"] = reader.integer(options["delta"], f"{key}.delta")
    if not isinstance(options["smoothing"], bool):
        raise reader.fail(f"{key}.smoothing", f"expected true or false, got {_shown(options['smoothing'])}")
    # the rules of `signworld path`'s options, on its own defaults for every option not set here
    from engine.cli.program import build_parser

    namespace = build_parser().parse_args(["path", "batch.map", "--start", "0,0", "--goal", "0,0"])
    try:
        _check_numbers(argparse.Namespace(**{**vars(namespace), **options}))
    except UsageError as error:
        option, _, problem = str(error).partition(": ")
        raise reader.fail(f"{key}.{option.lstrip('-').replace('-', '_')}", problem) from None
    return tuple((name, options[name]) for name in PATH_OPTIONS if name in table)


def _configs(reader: _Reader, data: Mapping[str, Any]) -> list[Config]:
    configs: list[Config] = []
    for index, table in enumerate(reader.tables(data, "config")):
        key = f"config[{index + 1}]"
        reader.table(table, key, ("name", "params", "path"))
        name = table.get("name")
        if not isinstance(name, str) or not name.strip():
            raise reader.fail(f"{key}.name", f"expected a non-empty string, got {_shown(name)}")
        if name in (c.name for c in configs):
            raise reader.fail(f"{key}.name", f"{name!r} is already the name of another configuration")
        params = _params(reader, table.get("params", {}), f"{key}.params")
        path = _path_options(reader, table.get("path", {}), f"{key}.path")
        configs.append(Config(name, params, path))
    return configs or [Config("default")]


def _limits(reader: _Reader, data: Mapping[str, Any]) -> Limits:
    table = reader.table(data.get("limits", {}), "limits", ("time", "memory"))
    time_limit = reader.number(table.get("time", DEFAULT_TIME), "limits.time")
    memory = reader.integer(table.get("memory", DEFAULT_MEMORY), "limits.memory")
    if memory < 1:
        raise reader.fail("limits.memory", f"expected MiB >= 1, got {memory}")
    return Limits(time_limit, memory)


_TASK_READERS: Mapping[str, Callable[[_Reader, dict[str, Any], str], list[Task]]] = {
    "sign": _sign_tasks,
    "pddl": _pddl_tasks,
    "scen": _scen_tasks,
    "generate": _generate_tasks,
}


def _check_pddl_params(reader: _Reader, tasks: Iterable[Task], configs: Iterable[Config]) -> None:
    if not any(task.kind == "pddl" for task in tasks):
        return
    for index, config in enumerate(configs):
        for name, _ in config.params:
            if name != "search":
                raise reader.fail(
                    f"config[{index + 1}].params.{name}", "PDDL tasks take only 'search' (signworld plan --search)"
                )


def _unique(tasks: Iterable[Task]) -> tuple[Task, ...]:
    """The first task of each id, in order (overlapping globs name a file once)."""
    first: dict[str, Task] = {}
    for task in tasks:
        first.setdefault(task.id, task)
    return tuple(first.values())


def parse_spec(text: str, path: str, base: Path | None = None) -> Spec:
    """Validate a spec's TOML text; ``path`` names it in diagnostics, globs are relative to ``base``
    (default: the folder of ``path``).

    Raises
    ------
    SpecError
        The first problem found, as one diagnostic line.

    Examples
    --------
    >>> parse_spec("[[sign]]\\nfiles = 3\\n", "s.toml")
    Traceback (most recent call last):
    ...
    engine.batch_spec.SpecError: s.toml: error: sign[1].files: expected a string or a non-empty list of strings, got 3
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        detail = str(error)
        where = _TOML_POSITION.search(detail)
        if where is not None:
            line, column = where.groups()
            raise SpecError(f"{path}:{line}:{column}: error: {detail[: where.start()]}") from None
        if detail.endswith(" (at end of document)"):
            lines = text.split("\n")
            raise SpecError(
                f"{path}:{len(lines)}:{len(lines[-1]) + 1}: error: "
                f"{detail.removesuffix(' (at end of document)')} at the end of the file"
            ) from None
        raise SpecError(f"{path}: error: {detail}") from None
    reader = _Reader(path, base if base is not None else Path(path).parent)
    reader.table(data, "", ("baseline", "limits", "config", *_TASK_READERS))
    limits = _limits(reader, data)
    configs = _configs(reader, data)
    tasks: list[Task] = []
    for kind in data:  # in the spec's order (TOML tables keep it)
        read = _TASK_READERS.get(kind)
        if read is None:
            continue
        for index, table in enumerate(reader.tables(data, kind)):
            tasks.extend(read(reader, table, f"{kind}[{index + 1}]"))
    if not tasks:
        raise reader.fail("tasks", "the spec names no task ([[sign]], [[pddl]], [[scen]] or [[generate]])")
    _check_pddl_params(reader, tasks, configs)
    baseline = data.get("baseline", configs[0].name)
    if baseline not in (c.name for c in configs):
        raise reader.fail(
            "baseline",
            f"{_shown(baseline)} is not a configuration (the configurations are {', '.join(c.name for c in configs)})",
        )
    return Spec(_unique(tasks), tuple(configs), limits, baseline, path)


def load_spec(path: str) -> Spec:
    """Read and validate the spec file ``path`` (see :func:`parse_spec`)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as error:
        raise SpecError(f"signworld batch: error: SPEC: cannot read {path}: {error.strerror or error}") from None
    except UnicodeDecodeError as error:
        raise SpecError(f"{path}:1:1: error: not a UTF-8 text file ({error.reason})") from None
    return parse_spec(text, path)


def files_spec(files: Sequence[str], domain: str | None = None) -> Spec:
    """The spec of files given on the command line, with the default configuration.

    ``.sign`` files are one task each; with ``domain``, ``.pddl`` files are problems of it;
    ``.scen`` files give one path task per scenario line.

    Examples
    --------
    >>> files_spec([])
    Traceback (most recent call last):
    ...
    engine.batch_spec.SpecError: signworld batch: error: FILE: no task file given
    """
    if not files:
        raise SpecError("signworld batch: error: FILE: no task file given")
    reader = _Reader("signworld batch", Path.cwd())
    tasks: list[Task] = []
    for name in files:
        path = Path(name)
        suffix = path.suffix.lower()
        if not path.is_file():
            raise SpecError(f"signworld batch: error: FILE: no such file: {name}")
        if suffix == ".pddl" and domain is None:
            raise SpecError(f"signworld batch: error: --domain: {name} is a PDDL problem; give its domain")
        if suffix == ".sign":
            tasks.append(Task(name, "sign", (str(path.resolve()),)))
        elif suffix == ".pddl":
            assert domain is not None
            if not Path(domain).is_file():
                raise SpecError(f"signworld batch: error: --domain: no such file: {domain}")
            tasks.append(Task(name, "pddl", (str(Path(domain).resolve()), str(path.resolve()))))
        elif suffix == ".scen":
            tasks.extend(_scen_tasks(reader, {"files": name}, "FILE"))
        else:
            raise SpecError(f"signworld batch: error: FILE: {name}: expected .toml, .sign, .pddl or .scen")
    return Spec(_unique(tasks), (Config("default"),))


__all__ = [
    "Config",
    "Job",
    "Limits",
    "Spec",
    "SpecError",
    "Task",
    "TASK_KINDS",
    "files_spec",
    "generated_id",
    "load_spec",
    "parse_spec",
]
