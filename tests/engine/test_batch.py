"""``signworld batch``: the spec, the runs in their own processes, the results folder, the executors.

The end-to-end sweeps run the command as a subprocess (it forks its runs, and warms itself up
first); the spec, the store and the summary are tested in-process.
"""

from __future__ import annotations

import csv
import importlib.util
import io
import json
import os
import signal
import subprocess
import sys
import time
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path
from typing import Any

import pytest

import engine.cli.program as cli
from engine.batch import ResultStore, parse_executor
from engine.batch_report import summarize
from engine.batch_run import COLUMNS, execute, mapped_bytes, run_isolated
from engine.batch_spec import Config, Job, Limits, SpecError, Task, files_spec, load_spec, parse_spec
from engine.generate import TaskSpec

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).resolve().parent / "batch_data"
MiB = 1024 * 1024


def batch(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "engine.cli", "batch", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


def jsonl_rows(folder: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in (folder / "results.jsonl").read_text().splitlines()]


def csv_rows(folder: Path) -> list[dict[str, str]]:
    with open(folder / "results.csv", newline="") as handle:
        return list(csv.DictReader(handle))


def write_spec(folder: Path, text: str) -> Path:
    path = folder / "spec.toml"
    path.write_text(text)
    return path


# ---- the spec --------------------------------------------------------------------------------


def test_toml_syntax_errors_are_located() -> None:
    with pytest.raises(SpecError) as error:
        parse_spec("[limits]\ntime = 60\nmemory = = 3\n", "s.toml")
    assert str(error.value).startswith("s.toml:3:10: error: Invalid value")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[[sign]]\nfile = 'x'\n", "s.toml: error: sign[1].file: unknown key (expected one of files)"),
        ("[[sign]]\nfiles = 'none/*.sign'\n", "s.toml: error: sign[1].files: 'none/*.sign' matches no file"),
        ("[[generate]]\nagents = [2, 'x']\nobstacles = 1\n", "generate[1].agents[2]: expected an integer, got 'x'"),
        ("[[generate]]\nagents = 0\nobstacles = 1\n", "generate[1].agents: expected an integer >= 1, got 0"),
        ("[[generate]]\nagents = 1\nobstacles = 1\nseeds = { first = 1 }\n", "generate[1].seeds: missing key 'count'"),
        (
            "[[generate]]\nagents = 1\nobstacles = 1\nsize = [10, 10]\n",
            "generate[1].size: the workspace must be at least",
        ),
        ("[generate]\nagents = 1\n", "generate: write [[generate]] (an array of tables), not [generate]"),
        (
            "[[generate]]\nagents = 1\nobstacles = 1\n[[config]]\nname = 'g'\nparams = { search = 'sideways' }\n",
            "config[1].params: cognitive parameter search: 'sideways' is not one of",
        ),
        (
            "[[generate]]\nagents = 1\nobstacles = 1\n[[config]]\nname = 'g'\nparams = { depth = 3 }\n",
            "config[1].params: unknown cognitive parameter 'depth'",
        ),
        (
            "[[generate]]\nagents = 1\nobstacles = 1\n[[config]]\nname = 'g'\npath = { alpha = 200 }\n",
            "config[1].path.alpha: expected degrees in (0, 180], got 200",
        ),
        (
            "[[generate]]\nagents = 1\nobstacles = 1\n[[config]]\nname = 'g'\npath = { smoothing = 'no' }\n",
            "config[1].path.smoothing: expected true or false, got 'no'",
        ),
        (
            "[[generate]]\nagents = 1\nobstacles = 1\n[[config]]\nname = 'a'\n[[config]]\nname = 'a'\n",
            "config[2].name: 'a' is already the name of another configuration",
        ),
        ("baseline = 'b'\n[[generate]]\nagents = 1\nobstacles = 1\n", "baseline: 'b' is not a configuration"),
        ("[limits]\ntime = -1\n[[generate]]\nagents = 1\nobstacles = 1\n", "limits.time: expected a number > 0"),
        ("[limits]\nmem = 1\n", "limits.mem: unknown key"),
        ("jobs = 3\n", "jobs: unknown key"),
        ("", "tasks: the spec names no task"),
    ],
)
def test_spec_errors_name_the_key(text: str, message: str) -> None:
    with pytest.raises(SpecError) as error:
        parse_spec(text, "s.toml", base=DATA)
    assert message in str(error.value)
    assert "\n" not in str(error.value)


def test_pddl_tasks_take_only_the_search_parameter() -> None:
    text = (
        "[[pddl]]\ndomain = 'blocks_domain.pddl'\nproblems = '*.pddl'\n"
        "[[config]]\nname = 'c'\nparams = { max_depth = 3 }\n"
    )
    with pytest.raises(SpecError, match=r"config\[1\]\.params\.max_depth: PDDL tasks take only 'search'"):
        parse_spec(text, "s.toml", base=DATA)
    spec = parse_spec(text.replace("max_depth = 3", "search = 'greedy'"), "s.toml", base=DATA)
    # the domain matched by the problems' glob is not a problem of itself
    assert [task.id for task in spec.tasks] == ["blocks_swap.pddl"]


def test_generate_ranges_expand_in_spec_order() -> None:
    spec = parse_spec(
        "[[scen]]\nfiles = 'door.scen'\nfirst = 2\n"
        "[[generate]]\nagents = [1, 2]\nobstacles = 3\nsize = [[30, 30], [40, 40]]\nseeds = { first = 5, count = 2 }\n"
        "[[generate]]\nagents = 1\nobstacles = 3\nsize = [30, 30]\nseeds = [5]\n",  # a duplicate task
        "s.toml",
        base=DATA,
    )
    ids = [task.id for task in spec.tasks]
    assert ids[:2] == ["door.scen#1", "door.scen#2"]
    assert len(ids) == 2 + 2 * 2 * 2  # the duplicate is one task
    assert ids[2] == "generate:agents=1,obstacles=3,types=2,size=30x30,seed=5"
    assert spec.tasks[0].start == (1, 1) and spec.tasks[0].goal == (20, 2)
    assert spec.tasks[0].files == (str(DATA / "door.map"),)
    assert len(spec.jobs()) == len(ids)


def test_the_test_sweep_spec() -> None:
    spec = load_spec(str(DATA / "sweep.toml"))
    assert [c.name for c in spec.configs] == ["complete", "greedy"]
    assert spec.baseline == "complete"
    assert spec.limits == Limits(60.0, 4096)
    assert dict(spec.configs[1].path) == {"algo": "lian", "alpha": 45, "delta": 3}
    assert len(spec.jobs()) == 2 * (4 + 4)


@pytest.mark.parametrize("name", ["engine_curve", "search_modes", "pddl_suites"])
def test_the_bench_specs_are_valid(name: str) -> None:
    path = ROOT / "bench" / "specs" / f"{name}.toml"
    if name == "pddl_suites" and not (ROOT.parent / "shared" / "pddl").is_dir():
        pytest.skip("the shared PDDL suites are not beside the project")
    spec = load_spec(str(path))
    assert spec.tasks and spec.baseline in [config.name for config in spec.configs]


def test_files_spec() -> None:
    spec = files_spec(["examples/relocation.sign", str(DATA / "door.scen")])
    assert spec.tasks[0].id == "examples/relocation.sign"
    assert [c.name for c in spec.configs] == ["default"]
    assert len(spec.tasks) == 1 + 4
    with pytest.raises(SpecError, match="--domain: .* is a PDDL problem; give its domain"):
        files_spec([str(DATA / "blocks_swap.pddl")])
    pddl = files_spec([str(DATA / "blocks_swap.pddl")], str(DATA / "blocks_domain.pddl"))
    assert pddl.tasks[0].kind == "pddl"
    assert pddl.tasks[0].files == (str(DATA / "blocks_domain.pddl"), str(DATA / "blocks_swap.pddl"))
    with pytest.raises(SpecError, match="FILE: no such file: nothing.sign"):
        files_spec(["nothing.sign"])


def test_parse_executor() -> None:
    assert parse_executor("process") == ("process", os.cpu_count() or 1, None)
    assert parse_executor("dask:tcp://127.0.0.1:8786") == ("dask", 0, "tcp://127.0.0.1:8786")
    for bad in ("threads", "process:x", "serial:2", "dask:"):
        with pytest.raises(SpecError, match="^--executor: "):
            parse_executor(bad)


def test_cli_bad_input_is_one_line_and_exit_1(tmp_path: Path) -> None:
    spec = write_spec(tmp_path, "[[sign]]\nfiles = [\n")
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = cli.main(["batch", str(spec), "--out", str(tmp_path / "r")])
    assert code == 1
    assert err.getvalue().startswith(f"{spec}:3:1: error: ")
    assert len(err.getvalue().splitlines()) == 1
    assert not (tmp_path / "r").exists()  # nothing is written before the spec is valid
    with redirect_stdout(out), redirect_stderr(err):
        assert cli.main(["batch", str(spec), "--out", "r", "--time-limit", "0"]) == 1
        assert cli.main(["batch", str(spec), "x.sign", "--out", "r"]) == 1
        assert cli.main(["batch", "examples/relocation.sign", "--out", "r", "--executor", "pool"]) == 1


# ---- the results folder ------------------------------------------------------------------------


def test_store_keeps_whole_rows_and_refuses_to_overwrite(tmp_path: Path) -> None:
    store = ResultStore(tmp_path, resume=False)
    store.append({"task": "a", "config": "c", "outcome": "solved", "time_wall": 0.5})
    store.append({"task": "b", "config": "c", "outcome": "timeout"})
    store.close()
    with open(tmp_path / "results.jsonl", "a") as handle:
        handle.write('{"task": "c", "config": "c", "outc')  # a write torn by a crash
    with pytest.raises(SpecError, match="--out: .* holds results already; add --resume"):
        ResultStore(tmp_path, resume=False)
    resumed = ResultStore(tmp_path, resume=True)
    assert resumed.done == {("a", "c"), ("b", "c")}
    resumed.close([("b", "c"), ("a", "c")])
    assert [row["task"] for row in jsonl_rows(tmp_path)] == ["b", "a"]
    assert [row["task"] for row in csv_rows(tmp_path)] == ["b", "a"]
    assert list(csv_rows(tmp_path)[0]) == list(COLUMNS)


def test_summary_ratios_use_tasks_both_solved() -> None:
    rows = [
        {"task": "t1", "config": "a", "outcome": "solved", "time_planning": 1.0, "expansions": 10},
        {"task": "t1", "config": "b", "outcome": "solved", "time_planning": 3.0, "expansions": 10},
        {"task": "t2", "config": "a", "outcome": "timeout"},
        {"task": "t2", "config": "b", "outcome": "solved", "time_planning": 100.0, "expansions": 99},
    ]
    a, b = summarize(rows, ["a", "b"], "a")
    assert (a.solved, a.outcomes, a.time_ratio) == (1, {"solved": 1, "timeout": 1}, 1.0)
    assert (b.solved, b.time_ratio, b.expansion_ratio, b.common) == (2, 3.0, 1.0, 1)
    assert b.median_planning == pytest.approx(51.5)


# ---- runs in their own processes ---------------------------------------------------------------


def test_algo_lian_runs_the_protocol_as_path_algo_lian_does() -> None:
    # a turn limit too tight for the door: LIAN alone says only that it found nothing; the
    # protocol (what `signworld path --algo lian` runs) has Theta* say that the angle is the reason
    task = Task("door.scen#2", "path", files=(str(DATA / "door.map"),), start=(2, 14), goal=(22, 4))
    options = ("--algo", "lian", "--alpha", "5", "--delta", "3")
    out = io.StringIO()
    with redirect_stdout(out):
        code = cli.main(["path", str(DATA / "door.map"), "--start", "2,14", "--goal", "22,4", *options, "--json"])
    expected = json.loads(out.getvalue())
    assert (code, expected["status"]) == (2, "angle")
    for algo in ("lian", "auto"):
        config = Config(algo, path=(("algo", algo), ("alpha", 5.0), ("delta", 3)))
        row = execute(Job(task, config, Limits()))
        assert (row["outcome"], row["exit_code"]) == ("unsolved", 2)
        assert (row["reason"], row["expansions"]) == (expected["reason"], expected["expansions"])


def test_a_run_over_its_limits_is_a_row() -> None:
    # limits relative to this process, which the children are forked from
    mapped = (mapped_bytes() or 0) // MiB
    slow = Task("slow", "generate", generate=TaskSpec(20, 50, 2, (256, 256), 1))
    big = Task("big", "generate", generate=TaskSpec(1, 0, 1, (4000, 4000), 0))
    started = time.monotonic()
    row = run_isolated(Job(slow, Config("c"), Limits(1.0, mapped + 4096)))
    assert time.monotonic() - started < 10
    assert (row["outcome"], row["exit_code"], row["reason"]) == ("timeout", -9, "over the time limit of 1 s")
    assert row["time_wall"] >= 1.0
    row = run_isolated(Job(big, Config("c"), Limits(120.0, mapped + 300)))
    assert row["outcome"] == "memout"
    assert row["reason"] == f"over the memory limit of {mapped + 300} MiB"


def test_direct_files_on_a_process_pool_then_resume(tmp_path: Path) -> None:
    out = tmp_path / "r"
    files = ["examples/relocation.sign", "examples/decomposition.sign"]
    done = batch(*files, "--executor", "process:2", "--out", str(out))
    assert done.returncode == 0, done.stderr
    rows = jsonl_rows(out)
    assert [row["task"] for row in rows] == files  # rewritten in job order at the end
    assert [row["task"] for row in csv_rows(out)] == files
    for row in rows:
        assert (row["outcome"], row["exit_code"], row["validation"]) == ("solved", 0, "ok")
        assert row["time_wall"] >= row["time_planning"] > 0
    # the row holds what `signworld plan --json` computes
    plan = json.loads(
        subprocess.run(
            [sys.executable, "-m", "engine.cli", "plan", files[0], "--json"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=True,
        ).stdout
    )
    assert rows[0]["makespan"] == plan["makespan"]
    assert rows[0]["messages"] == len(plan["messages"])
    assert rows[0]["destroyed"] == len(plan["destroyed"])
    assert rows[0]["expansions"] == plan["stats"]["pma_expansions"]
    assert rows[0]["plan_length"] == sum(
        1 for agent in plan["agents"].values() for step in agent["steps"] if step["kind"] in ("move", "skill")
    )
    assert "default *" in done.stdout and "2/2" in done.stdout

    again = batch(*files, "--out", str(out))
    assert again.returncode == 1 and "holds results already" in again.stderr
    # lose the second row, as if the sweep had died before it: --resume runs that job only
    text = (out / "results.jsonl").read_text().splitlines()
    (out / "results.jsonl").write_text(text[0] + "\n" + text[1][:20])
    resumed = batch(*files, "--executor", "serial", "--out", str(out), "--resume")
    assert resumed.returncode == 0, resumed.stderr
    assert "2 of 2 runs" in resumed.stdout and "(1 run now)" in resumed.stdout
    assert [row["task"] for row in jsonl_rows(out)] == files
    assert jsonl_rows(out)[0] == rows[0]
    assert [row["task"] for row in csv_rows(out)] == files


def test_a_spec_sweep_with_paths_limits_and_a_plot(tmp_path: Path) -> None:
    out, picture = tmp_path / "r", tmp_path / "cactus.png"
    done = batch(str(DATA / "sweep.toml"), "--executor", "process:2", "--out", str(out), "--plot", str(picture))
    assert done.returncode == 0, done.stderr
    rows = {(row["task"], row["config"]): row for row in jsonl_rows(out)}
    assert len(rows) == 16
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "complete *" in done.stdout and "* baseline: complete" in done.stdout
    # the path rows hold what `signworld path --json` computes, validated
    query = subprocess.run(
        [
            sys.executable,
            "-m",
            "engine.cli",
            "path",
            str(DATA / "door.map"),
            "--start",
            "2,14",
            "--goal",
            "22,4",
            "--algo",
            "lian",
            "--alpha",
            "45",
            "--delta",
            "3",
            "--json",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    expected = json.loads(query.stdout)
    row = rows[("door.scen#2", "greedy")]
    assert (row["outcome"], row["validation"], row["kind"]) == ("solved", "ok", "path")
    assert row["path_length"] == pytest.approx(expected["length"], abs=1e-6)
    assert row["expansions"] == expected["expansions"]
    assert row["reference_length"] == pytest.approx(24.14213562)
    walled = rows[("door.scen#4", "complete")]
    assert (walled["outcome"], walled["exit_code"], walled["validation"]) == ("unsolved", 2, "no path")
    for (task, config), row in rows.items():
        if task.startswith("generate"):
            assert (row["outcome"], row["validation"]) == ("solved", "ok"), (task, config)
    # the configurations really differ: the greedy search plans longer
    task = "generate:agents=2,obstacles=3,types=2,size=40x40,seed=1"
    assert rows[(task, "greedy")]["plan_length"] > rows[(task, "complete")]["plan_length"]


def test_time_limit_option_and_ctrl_c(tmp_path: Path) -> None:
    spec = write_spec(tmp_path, "[[generate]]\nagents = [1, 20]\nobstacles = [0, 50]\nsize = [256, 256]\nseeds = [1]\n")
    out = tmp_path / "r"
    done = batch(str(spec), "--executor", "process:2", "--out", str(out), "--time-limit", "1")
    assert done.returncode == 0, done.stderr
    outcomes = {row["task"]: row["outcome"] for row in jsonl_rows(out)}
    assert outcomes["generate:agents=1,obstacles=0,types=2,size=256x256,seed=1"] == "solved"
    assert outcomes["generate:agents=20,obstacles=50,types=2,size=256x256,seed=1"] == "timeout"

    # Ctrl-C: the finished rows stay, whole; exit 130
    interrupted = tmp_path / "i"
    process = subprocess.Popen(
        [sys.executable, "-m", "engine.cli", "batch", str(spec), "--executor", "serial", "--out", str(interrupted)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        jsonl = interrupted / "results.jsonl"
        if jsonl.exists() and jsonl.read_text().count("\n") >= 1:
            break
        time.sleep(0.05)
    time.sleep(0.3)  # the next run (the slow task comes third) has started
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    rows = jsonl_rows(interrupted)
    assert 1 <= len(rows) < 4
    assert all(row["outcome"] in ("solved", "unsolved") for row in rows)
    assert len(csv_rows(interrupted)) == len(rows)
    assert not _processes_naming(str(interrupted))  # the run that was going has gone too


def _processes_naming(text: str, wait: float = 5.0) -> list[int]:
    """The processes whose command line holds ``text``, once those ending have ended."""
    deadline = time.monotonic() + wait
    while True:
        found = []
        for entry in Path("/proc").iterdir():
            try:
                if entry.name.isdigit() and text in (entry / "cmdline").read_bytes().decode(errors="replace"):
                    found.append(int(entry.name))
            except OSError:
                continue
        if not found or time.monotonic() > deadline:
            return found
        time.sleep(0.1)


def _plan_reads_pddl() -> bool:
    """Whether `signworld plan DOMAIN PROBLEM` plans PDDL (issue 11) in this tree."""
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            code = cli.main(["plan", str(DATA / "blocks_domain.pddl"), str(DATA / "blocks_swap.pddl"), "--json"])
        except SystemExit as exit_:
            code = exit_.code
    return code in (0, 2)


@pytest.mark.skipif(not _plan_reads_pddl(), reason="signworld plan does not read PDDL yet (issue 11)")
def test_pddl_problems_through_signworld_plan(tmp_path: Path) -> None:
    out = tmp_path / "r"
    done = batch(str(DATA / "blocks_swap.pddl"), "--domain", str(DATA / "blocks_domain.pddl"), "--out", str(out))
    assert done.returncode == 0, done.stderr
    (row,) = jsonl_rows(out)
    assert (row["kind"], row["outcome"], row["exit_code"]) == ("pddl", "solved", 0)
    assert row["plan_length"] == 4  # unstack a b, put-down a, pick-up b, stack b a
    if importlib.util.find_spec("unified_planning") is not None:
        assert row["validation"] == "ok"
    else:
        assert row["validation"].startswith("not validated")


@pytest.mark.skipif(
    importlib.util.find_spec("distributed") is None, reason="distributed is not installed (the signworld[dask] extra)"
)
def test_a_sweep_on_a_local_dask_cluster(tmp_path: Path) -> None:
    from engine.batch_dask import dask_rows

    tasks = [Task(f"t{seed}", "generate", generate=TaskSpec(2, 3, 2, (40, 40), seed)) for seed in (1, 2)]
    jobs = [Job(task, Config("default"), Limits(60.0, 4096)) for task in tasks]
    # the same job twice: with pure=False it runs twice (Dask would otherwise hand back one result)
    rows = [row for row in dask_rows([*jobs, jobs[0]], None) if row is not None]
    assert sorted(row["task"] for row in rows) == ["t1", "t1", "t2"]
    for row in rows:
        assert (row["outcome"], row["validation"]) == ("solved", "ok"), row
        assert row["worker_wall"] >= row["time_wall"] > 0, row
    first = [row for row in rows if row["task"] == "t1"]
    assert first[0]["time_wall"] != first[1]["time_wall"]  # two runs, not one result returned twice
    assert first[0]["makespan"] == first[1]["makespan"]
