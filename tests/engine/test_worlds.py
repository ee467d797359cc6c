"""Every shipped example and every world of tests/engine/worlds plans as its header says (issue 9).

Each ``.sign`` file states in its header (``tests/support/expectations.py``) whether a plan exists,
the exact set of obstacles a correct plan destroys (and, where it matters, by whom), the accepted
requests as a multiset of ``sender -> receiver`` (and, where asking the wrong member is the mistake
to catch, the refused ones), or the texts a failure reason must name. The expectations were worked
out from each world's geometry and capabilities, not from the planner's output: a plan with a
needless destroy or a needless message fails here.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import pytest
from expectations import Expectation, read_expectation

import signlang
from engine.cli.program import main
from engine.coalition import plan_coalition
from engine.result import CoalitionResult

ROOT = Path(__file__).resolve().parents[2]
WORLDS = sorted((ROOT / "examples").glob("*.sign")) + sorted((Path(__file__).parent / "worlds").glob("*.sign"))


def _id(path: Path) -> str:
    return str(path.relative_to(ROOT))


@dataclass(frozen=True)
class Planned:
    path: Path
    expectation: Expectation
    result: CoalitionResult


@pytest.fixture(scope="module", params=WORLDS, ids=_id)
def planned(request: pytest.FixtureRequest) -> Planned:
    """A world, its header's expectation and one coalition run (shared by the checks below)."""
    path: Path = request.param
    expectation = read_expectation(path)
    return Planned(path, expectation, plan_coalition(signlang.load([str(path)])))


def _destroy_steps(result: CoalitionResult) -> list[tuple[str, str]]:
    """(obstacle, agent) for every skill step that names an obstacle sign, repeats kept."""
    obstacles = {obstacle.name for obstacle in result.world.workspace.obstacles if obstacle.name is not None}
    return [
        (value, step.agent)
        for step in result.all_steps()
        if step.kind == "skill"
        for _, value in step.args
        if value in obstacles
    ]


def test_the_suite_is_large_enough() -> None:
    assert len([path for path in WORLDS if path.parent.name == "worlds"]) >= 17


@pytest.mark.parametrize("path", WORLDS, ids=_id)
def test_the_first_line_names_the_file(path: Path) -> None:
    # A world copied to make another keeps its old title unless this catches it.
    first = path.read_text(encoding="utf-8").splitlines()[0]
    assert first.startswith(f"# {path.relative_to(ROOT).as_posix()} - ")


def test_outcome(planned: Planned) -> None:
    result, expectation = planned.result, planned.expectation
    if expectation.solvable:
        assert result.success, f"expected a plan, got: {result.reason}"
        assert result.simulation is not None and result.simulation.ok, result.simulation
    else:
        assert not result.success, "expected no plan, but the planner found one"
        missing = [
            " | ".join(alternatives)
            for alternatives in expectation.reason
            if not any(alternative.lower() in result.reason.lower() for alternative in alternatives)
        ]
        assert not missing, f"the reason {result.reason!r} does not name {missing}"


def test_destroyed(planned: Planned) -> None:
    result, expectation = planned.result, planned.expectation
    if not expectation.solvable:
        pytest.skip("no plan: nothing is destroyed")
    steps = _destroy_steps(result)
    twice = sorted(name for name, count in Counter(name for name, _ in steps).items() if count > 1)
    assert not twice, f"destroyed more than once: {twice}"
    destroyers = dict(steps)
    assert set(result.destroyed) == set(destroyers), "result.destroyed disagrees with the skill steps"
    assert expectation.destroyed_matches(destroyers), f"destroyed (obstacle: by whom): {destroyers}"


def test_messages(planned: Planned) -> None:
    result, expectation = planned.result, planned.expectation
    if not expectation.solvable:
        pytest.skip("no plan: the messages of a failed run are not judged")
    # a merged request asks no work of its receiver (it achieves the effect anyway): the sender
    # only waits for it, so it is not one of the requests a header counts
    accepted = sorted(
        (message.sender, message.receiver) for message in result.messages if message.accepted and not message.merged
    )
    assert expectation.messages_match(accepted), f"accepted requests: {accepted}"
    refused = sorted((message.sender, message.receiver) for message in result.messages if not message.accepted)
    assert expectation.refused_match(refused), f"refused requests: {refused}"


@pytest.mark.parametrize("path", WORLDS, ids=_id)
def test_cli_exit_code(path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["plan", str(path)])
    captured = capsys.readouterr()
    assert code == read_expectation(path).exit_code, captured.err
