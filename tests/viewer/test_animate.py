"""The animated replay: frames on the common timeline, deterministic GIF and HTML, clear errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from engine.result import PlanStep
from engine.ui.animate import (
    HOLD_FRAMES,
    MAX_FRAMES,
    MIN_FRAMES,
    Replay,
    Track,
    destruction_times,
    frame_times,
    message_times,
    save_plan_animation,
    track_of,
)
from engine.ui.picture import _figure


def test_frame_times_cover_the_timeline_within_limits() -> None:
    assert len(frame_times(0.0)) == MIN_FRAMES + HOLD_FRAMES
    assert len(frame_times(10_000.0)) == MAX_FRAMES + HOLD_FRAMES
    times = frame_times(90.0)
    assert times[0] == 0.0 and times[-1] == 90.0 and list(times) == sorted(times)


def test_a_robot_moves_at_the_times_of_its_points_and_waits_between_moves() -> None:
    steps = (
        PlanStep("A1.1", "A1", "move", (), "move", "path", path=((0.0, 0.0), (4.0, 0.0)), start=0.0, end=2.0),
        PlanStep("A1.2", "A1", "wait", (), "wait", "wait", start=2.0, end=6.0),
        PlanStep("A1.3", "A1", "move", (), "move", "path", path=((4.0, 0.0), (4.0, 8.0)), start=6.0, end=7.0),
    )
    track = track_of(steps, (0.0, 0.0))
    assert track.at(1.0) == (2.0, 0.0)
    assert track.at(4.0) == (4.0, 0.0)  # waiting
    assert track.at(6.5) == (4.0, 4.0)  # the second move is four times faster
    assert track.at(100.0) == (4.0, 8.0)
    assert track.trail(1.0).tolist() == [[0.0, 0.0], [2.0, 0.0]]


def test_track_never_goes_back_in_time() -> None:
    track = Track(np.array([0.0, 1.0, 1.0, 2.0]), np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0]]))
    assert track.at(1.5) == (1.0, 0.5)


def test_obstacles_vanish_when_destroyed_and_messages_flash(result) -> None:
    gone = destruction_times(result)
    assert set(gone) == set(result.destroyed)
    shown = message_times(result, 100.0)
    assert set(shown) == {m.id for m in result.messages}
    with _figure(result.world.workspace.bounds) as (figure, axes):
        replay = Replay(result, figure, axes)
        first = min(gone.values())
        replay.show(0.0)
        assert all(patch.get_visible() for patch, _ in replay.obstacles)
        replay.show(first + 1e-6)
        assert sum(not patch.get_visible() for patch, _ in replay.obstacles) >= 1
        begin, end = next(iter(shown.values()))
        replay.show((begin + end) / 2)
        assert any(arrow.get_visible() for arrow, *_ in replay.messages)
        assert replay.clock.get_text().startswith("t =")


@pytest.mark.parametrize("suffix", [".gif", ".html"])
def test_same_plan_same_bytes(result, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, suffix: str) -> None:
    import engine.ui.animate

    # fewer frames: the property does not depend on their number, the test's time does
    monkeypatch.setattr(engine.ui.animate, "MIN_FRAMES", 6)
    monkeypatch.setattr(engine.ui.animate, "MAX_FRAMES", 12)
    monkeypatch.setattr(engine.ui.animate, "HOLD_FRAMES", 2)
    first, second = tmp_path / f"a{suffix}", tmp_path / f"b{suffix}"
    save_plan_animation(result, first, dpi=40)
    save_plan_animation(result, second, dpi=40)
    assert first.read_bytes() == second.read_bytes()
    if suffix == ".gif":
        from PIL import Image

        with Image.open(first) as image:
            assert image.n_frames >= 6  # Pillow merges identical consecutive frames (the hold)
    else:
        text = first.read_text()
        assert text.count("data:image/png;base64,") == len(engine.ui.animate.frame_times(result.makespan)) == 14


def test_mp4_without_ffmpeg_is_a_clear_error(result, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from matplotlib import animation

    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    with pytest.raises(ValueError, match="writing .mp4 needs ffmpeg"):
        save_plan_animation(result, tmp_path / "a.mp4")
    assert list(tmp_path.iterdir()) == []


def test_other_suffixes_are_refused(result, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="use .gif, .mp4 or .html"):
        save_plan_animation(result, tmp_path / "a.avi")
