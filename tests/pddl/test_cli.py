"""``signworld plan DOMAIN.pddl PROBLEM.pddl``: exit codes, --json's pddl_plan, the overrides."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from fresh import fresh_outputs

from engine.cli.program import main

DATA = Path(__file__).with_name("data")
DOMAIN = str(DATA / "blocks_domain.pddl")


def test_plan_json_has_the_pddl_plan(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["plan", DOMAIN, str(DATA / "blocks_swap.pddl"), "--json", "--search", "complete"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["success"] and data["search"] == "complete"
    assert data["pddl_plan"] == ["(unstack b a)", "(put-down b)", "(pick-up a)", "(stack a b)"]


def test_plan_report_and_no_plan_exit_code(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", DOMAIN, str(DATA / "blocks_reverse3.pddl")]) == 0
    assert "plan valid" in capsys.readouterr().out
    rooms = str(DATA / "rooms_domain.pddl")
    assert main(["plan", rooms, str(DATA / "rooms_unsolvable.pddl")]) == 2
    assert "no plan" in capsys.readouterr().err


def test_the_json_output_is_the_same_in_fresh_processes() -> None:
    code = "import sys; from engine.cli.program import main; main(sys.argv[1:])"
    first, second = fresh_outputs(code, "plan", DOMAIN, str(DATA / "blocks_reverse3.pddl"), "--json")
    assert first == second and json.loads(first)["success"]


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--timeout", "-2"], "--timeout: expected a number of seconds >= 0"),
        (["--search", "sideways"], "invalid choice"),
    ],
)
def test_bad_options_exit_1(arguments: list[str], message: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) if "sideways" in arguments else _nothing():
        code = main(["plan", DOMAIN, str(DATA / "blocks_swap.pddl"), *arguments])
        assert code == 1
    assert message in capsys.readouterr().err


def test_a_lone_pddl_file_or_a_bad_task_is_bad_input(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["plan", DOMAIN]) == 1
    assert "DOMAIN.pddl PROBLEM.pddl" in capsys.readouterr().err
    broken = tmp_path / "p.pddl"
    broken.write_text("(define (problem p) (:domain blocks) (:init (clear z)) (:goal (clear z)))")
    assert main(["plan", DOMAIN, str(broken)]) == 1
    assert f"{broken}:1:52: error: undeclared object z" in capsys.readouterr().err


def test_search_and_timeout_override_the_cognitive_parameters() -> None:
    from engine.symbolic import with_parameters
    from kb.params import parameters_of
    from signlang.pddl import load_pddl

    world = load_pddl(DOMAIN, DATA / "blocks_swap.pddl")
    params = parameters_of(with_parameters(world, search="greedy", timeout=5.0).agents[0])
    assert (params.search, params.timeout) == ("greedy", 5.0)
    assert parameters_of(world.agents[0]).search == "satisficing"


class _nothing:
    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> bool:
        return False
