"""Bad input that once ended in a traceback instead of a diagnostic."""

from __future__ import annotations

from pathlib import Path

import pytest

import signlang


def test_an_ordered_event_in_an_image_is_a_diagnostic(tmp_path: Path) -> None:
    # the image-link walk that finds obstacles iterated the ordered event: TypeError
    path = tmp_path / "w.sign"
    path.write_text(
        "workspace { bounds (0, 0) (40, 30) }\nsign place\nsign obstacle\n"
        'sign "place X4" : place { image { placepoint(5, 5) } }\n'
    )
    with pytest.raises(signlang.SignError) as raised:
        signlang.load([str(path)])
    messages = [d.message for d in raised.value.diagnostics]
    assert "an ordered event stands in a significance, a meaning, a fact or a goal, not in an image" in messages
