"""The bulk geometry of the checks (signlang.geometry_checks): polygons read in batches give the
boxes, shapes and diagnostics of polygons read one at a time."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

import signlang.geometry_checks as geometry
from signlang import SignError, load_text

# Polygons of 3, 4 and 5 vertices, interleaved (one batch per size would hide a mix-up).
POLYGONS = [
    [(float(i), 0.0), (i + 1.0, 0.0), (i + 1.0, 2.0)][:3]
    if i % 3 == 0
    else [(float(i), 0.0), (i + 2.0, 0.0), (i + 2.0, 1.0), (float(i), 1.0 + i % 2)]
    if i % 3 == 1
    else [(float(i), 0.0), (i + 1.0, 0.0), (i + 1.0, 1.0), (i + 0.5, 3.0), (float(i), 1.0)]
    for i in range(40)
]


@pytest.mark.parametrize("batch", [1, 2, 5, 1 << 14])
def test_boxes_and_shapes_in_batches(monkeypatch: pytest.MonkeyPatch, batch: int) -> None:
    monkeypatch.setattr(geometry, "_BATCH", batch)
    boxes = geometry._boxes(POLYGONS)
    expected = np.array(
        [[min(x for x, _ in p), min(y for _, y in p), max(x for x, _ in p), max(y for _, y in p)] for p in POLYGONS]
    )
    assert np.array_equal(boxes, expected)
    shapes = geometry._shapes(POLYGONS)
    assert all(shapely.equals(shape, shapely.Polygon(p)) for shape, p in zip(shapes, POLYGONS))


def test_starts_and_goals_against_many_obstacles_in_batches(monkeypatch: pytest.MonkeyPatch) -> None:
    """An agent inside the last obstacle of many, and a goal inside another, are found whatever
    the batch (the boxes of the obstacles are made once for both checks)."""
    monkeypatch.setattr(geometry, "_BATCH", 3)
    lines = ["workspace { bounds (0, 0) (100, 100) }", "sign place", "sign obstacle", "sign ot", "sign t : ot"]
    for i in range(20):
        lines.append(
            f'sign "door {i}" : place {{ image {{ polygon(({4 * i}, 10), ({4 * i + 3}, 10), ({4 * i + 3}, 13), ({4 * i}, 13)) }} }}'
        )
        lines.append(f'sign "o {i}" : obstacle {{ image {{ "door {i}" | t }} }}')
    lines.append('sign "goal place" : place { image { point(5, 11) } }')
    lines.append("agent A1 { at point(77.5, 11.5) }")
    lines.append('goal { A1, "goal place" }')
    with pytest.raises(SignError) as raised:
        load_text("\n".join(lines) + "\n", "w.sign")
    messages = [d.message for d in raised.value.diagnostics]
    assert messages == [
        'agent "A1" starts inside obstacle "o 19" at (77.5, 11.5)',
        'the goal place "goal place" lies inside obstacle "o 1": no agent can reach it',
    ]
