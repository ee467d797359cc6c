"""Explanations of plan steps and messages, from hand-made coalition results."""

from __future__ import annotations

from dataclasses import replace

import pytest

from engine.ui.explain import UnknownStep, describe_action, explain_step, valid_ids


def test_requested_step_names_the_asker_the_obstacle_and_its_cells(result) -> None:
    text = explain_step(result, "A2.2")
    first = text.splitlines()[0]
    assert first.startswith("A2.2: A2 destroys obstacle 1 at place X6 (skill destroy) because A1 asked (message 1)")
    assert "A1's path to place X1 was blocked by obstacle 1, recognised from cells (16,5)–(16,10)" in first
    assert "It serves the goal event obstacle 1, empty." in text
    assert (
        "A2's PMA (round 1, iteration 1) chose it regressing the goal through destroy(A2, obstacle 1, place X6)" in text
    )


def test_message_step_says_whom_it_asks_why_and_the_answer(result) -> None:
    text = explain_step(result, "A1.1")
    assert text.startswith("A1.1: A1 asks A2 (message 1) to destroy obstacle 1 at place X6")
    assert "A2 accepted: A2 can reach obstacle 1." in text
    assert "iteration 2" in text


def test_wait_step_names_the_awaited_event_and_the_message(result) -> None:
    text = explain_step(result, "A1.2")
    assert text.startswith("A1.2: A1 waits until obstacle 1, empty.")
    assert "It waits for A2, whom it asked in message 1" in text


def test_move_step_names_its_goal_and_path(result) -> None:
    text = explain_step(result, "A1.3")
    assert text.startswith("A1.3: A1 moves from place X4 to place X1 (path lian(alpha=30, delta=4)).")
    assert "It serves the goal event A1, place X1." in text
    assert "length 46.90, sharpest turn 27.0°" in text


def test_a_move_the_turn_limit_makes_a_loop_ends_with_the_detour(result) -> None:
    # signworld plan printed "detour: …" under such a move; its explanation did not say it
    from grid.result import Detour

    steps = dict(result.steps)
    steps["A1"] = tuple(
        replace(step, detour=Detour(30.0, 46.9, 20.0, True)) if step.id == "A1.3" else step for step in steps["A1"]
    )
    text = explain_step(replace(result, steps=steps), "A1.3")
    assert text.endswith("sharpest turn 27.0°.\nDetour: turn limit 30°, 46.9 vs 20.0 straight.")
    assert "Detour" not in explain_step(result, "A1.3")


def test_a_preparing_step_says_what_it_makes_true(result) -> None:
    assert "It makes A2, place X6 true, a condition of a later step." in explain_step(result, "A2.1")


@pytest.mark.parametrize("name", ["m1", "M1", "message 1"])
def test_message_explanation_links_the_steps(result, name: str) -> None:
    text = explain_step(result, name)
    assert text.startswith("Message 1: A1 asked A2 to destroy obstacle 1 at place X6, so that obstacle 1, empty.")
    assert "It is sent in step A1.1." in text
    assert "A1 waits for it in step A1.2." in text
    assert "A2 answers it in step A2.2." in text


def test_refused_message_says_so(result) -> None:
    refused = replace(result.messages[0], accepted=False, answer="A2 cannot reach obstacle 1")
    text = explain_step(replace(result, messages=(refused,)), "m1")
    assert "A2 refused: A2 cannot reach obstacle 1." in text


def test_a_merged_request_is_not_called_the_cause(result) -> None:
    merged = replace(result.messages[0], answer='merged: A2 already plans {empty, "obstacle 1"}')
    text = explain_step(replace(result, messages=(merged,)), "A2.2")
    assert text.startswith("A2.2: A2 destroys obstacle 1 at place X6 (skill destroy); A1 asked for it too (message 1)")
    assert "because" not in text.splitlines()[0]


def test_sign_names_lose_their_quotes_in_sentences(result) -> None:
    quoted = replace(result.messages[0], reason='A1\'s path to "place X1" is blocked by "obstacle 1"')
    text = explain_step(replace(result, messages=(quoted,)), "m1")
    assert "Why: A1's path to place X1 is blocked by obstacle 1, recognised from cells (16,5)–(16,10)." in text


def test_unknown_step_lists_the_valid_ids(result) -> None:
    with pytest.raises(UnknownStep) as caught:
        explain_step(result, "A9.9")
    assert str(caught.value) == "no step 'A9.9' in the plan; valid ids: A1.1, A1.2, A1.3, A2.1, A2.2, A2.3, m1"
    assert valid_ids(result) == ["A1.1", "A1.2", "A1.3", "A2.1", "A2.2", "A2.3", "m1"]


def test_recognition_record_is_used_when_the_operator_has_no_cells(result) -> None:
    from engine.trace import Trace

    trace = Trace()
    trace.add(
        "operator",
        "blocked",
        agent="A1",
        operator="path theta",
        status="blocked",
        length=0.0,
        max_turn_deg=0.0,
        expansions=0,
        blocking=["obstacle 1"],
        cells=[],
        reason="",
        alphas=[],
    )
    trace.add(
        "recognition",
        "recognised",
        agent="A1",
        features=["point(16.5, 7.5)", "ot1"],
        actualised=[{"sign": "obstacle 1", "value": 0.75}],
    )
    text = explain_step(replace(result, trace=trace), "A2.2")
    assert "recognised from point(16.5, 7.5), ot1 (activation 0.75)" in text


def test_describe_action_conjugates_and_places_prepositions() -> None:
    assert describe_action("A1", "move", [("a", "A1"), ("from", "X"), ("to", "Y")]) == "A1 moves from X to Y"
    assert describe_action("A1", "push", [("a", "A1"), ("o", "box")]) == "A1 pushes box"
    assert describe_action("A1", "carry", [("a", "A1")]) == "A1 carries"
    assert describe_action("A1", "move 1", [("a", "A1"), ("to", "Y")]) == 'A1 performs "move 1" to Y'
    assert describe_action("A1", "move 1", [], infinitive=True) == 'perform "move 1"'
