"""``signworld convert`` and ordered events in ``.sign``: the same world, the same plan."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import signlang
from engine.cli.program import main
from signlang import SignError
from signlang.pddl import load_pddl

DATA = Path(__file__).with_name("data")
TASKS = [
    ("blocks_domain.pddl", "blocks_reverse3.pddl"),
    ("rooms_domain.pddl", "rooms_lamps.pddl"),
]


@pytest.mark.parametrize(("domain", "problem"), TASKS)
def test_converted_world_is_the_same_world_and_plans_the_same(
    domain: str, problem: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "task.sign"
    assert main(["convert", str(DATA / domain), str(DATA / problem), "-o", str(out)]) == 0
    assert main(["check", str(out)]) == 0
    checked = capsys.readouterr()
    assert "warning" not in checked.err and "error" not in checked.err
    original = load_pddl(DATA / domain, DATA / problem)
    converted = signlang.load([out])
    assert converted.goal == original.goal and converted.facts == original.facts
    assert converted.agents == original.agents
    for sign in original.signs:
        again = converted.sign(sign.name)
        assert (again.isa, again.significance, again.meanings) == (sign.isa, sign.significance, ())
    plans = []
    for files in ([str(out)], [str(DATA / domain), str(DATA / problem)]):
        assert main(["plan", *files, "--json", "--search", "complete"]) == 0
        plans.append(json.loads(capsys.readouterr().out)["pddl_plan"])
    assert plans[0] == plans[1] and plans[0]


def test_convert_to_stdout_and_bad_input(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["convert", str(DATA / "blocks_domain.pddl"), str(DATA / "blocks_swap.pddl")]) == 0
    text = capsys.readouterr().out
    assert "on(b, a)" in text and "not clear(?y)" in text and "?x != ?y" in text
    assert main(["convert", str(DATA / "blocks_domain.pddl"), str(tmp_path / "none.pddl")]) == 1
    assert "cannot read the file" in capsys.readouterr().err
    assert (
        main(
            [
                "convert",
                str(DATA / "blocks_domain.pddl"),
                str(DATA / "blocks_swap.pddl"),
                "-o",
                str(tmp_path / "no" / "w.sign"),
            ]
        )
        == 1
    )
    assert "--output: the folder" in capsys.readouterr().err


BASE = """sign block
sign a : block
sign b : block
sign on
sign clear
"""


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("goal { not on(a, b) }", "a goal states events that hold: no `not`, `=` or `!=`"),
        ("sign x { image { on(a, b) } }", "an ordered event stands in a significance"),
        ("sign s { significance (?x: block) { => ?x = a } }", "an effect cannot be an equality"),
        ("sign s { significance (?x: block) { on(?x, ?z) => } }", "undeclared variable ?z"),
        ("goal { on(a, c) }", 'the goal names an undefined sign "c"'),
    ],
)
def test_ordered_columns_are_checked(text: str, message: str) -> None:
    with pytest.raises(SignError) as caught:
        signlang.load_text(BASE + text)
    assert message in caught.value.render()


def test_set_style_significances_keep_pre_minus_add() -> None:
    world = signlang.load_text(BASE + "sign move { significance (?x: block) { ?x, on => ?x, clear } }")
    matrix = world.sign("move").significance[0].matrix
    assert not matrix.ordered and matrix.conditions == ((matrix.conditions[0][0], matrix.conditions[0][1]),)
