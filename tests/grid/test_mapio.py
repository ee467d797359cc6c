"""MovingAI maps and scenarios, LIAN XML tasks, map components as obstacles."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from grid.mapio import (
    MapFormatError,
    ScenarioEntry,
    grid_from_blocked,
    label_components,
    parse_map,
    read_lian_xml,
    read_map,
    read_map_grid,
    read_map_workspace,
    read_scen,
    write_map,
    write_scen,
)
from grid.raster import rasterize

# the shared benchmark maps lie beside the project (../shared/bench), as the benches find them
BENCH = Path(__file__).resolve().parents[3] / "shared" / "bench"


def test_parse_orientation_and_terrain() -> None:
    text = "type octile\nheight 3\nwidth 4\nmap\n.@..\nGTSW\n..O.\n"
    blocked = parse_map(text)
    assert blocked.shape == (3, 4)
    assert blocked[0].tolist() == [False, True, False, False]  # row 0 is the first map line
    assert blocked[1].tolist() == [False, True, False, True]
    assert blocked[2, 2]


@pytest.mark.parametrize(
    ("text", "line", "fragment"),
    [
        ("type octile\nheight 2\nwidth 2\n..\n..\n", 4, "unexpected header"),
        ("type octile\nheight x\nwidth 2\nmap\n..\n..\n", 2, "height"),
        ("type octile\nheight 2\nmap\n..\n..\n", 3, "width"),
        ("type octile\nheight 2\nwidth 2\nmap\n..\n.\n", 6, "1 characters"),
        ("type octile\nheight 2\nwidth 2\nmap\n..\n.x\n", 6, "unknown terrain"),
        ("type octile\nheight 3\nwidth 2\nmap\n..\n..\n", 7, "expected 3 map rows"),
        ("type octile\nheight 1\nwidth 2\nmap\n..\n@@\n", 6, "after the last"),
        ("type octile\nheight 1\nwidth 2\n", 3, "missing 'map'"),
        # the first malformed row is named, also when text follows the map
        ("type octile\nheight 2\nwidth 2\nmap\n.é\n.\n@@\n", 5, "unknown terrain character 'é'"),
        ("type octile\nheight 2\nwidth 2\nmap\n...\n.x\n@@\n", 5, "3 characters"),
    ],
)
def test_errors_carry_path_and_line(text: str, line: int, fragment: str) -> None:
    with pytest.raises(MapFormatError, match=fragment) as info:
        parse_map(text, "bad.map")
    assert re.match(rf"bad\.map:{line}:\d+: error: ", str(info.value))
    assert info.value.line == line


@settings(max_examples=30, deadline=None)
@given(arrays(bool, st.tuples(st.integers(1, 12), st.integers(1, 12))))
def test_map_round_trip_and_components(tmp_path_factory: pytest.TempPathFactory, blocked: np.ndarray) -> None:
    path = tmp_path_factory.mktemp("maps") / "m.map"
    write_map(path, blocked)
    assert (read_map(path) == blocked).all()
    grid = read_map_grid(path, destroyable=True)
    assert (grid.blocked == blocked).all()
    ws = grid.workspace
    labels, count = label_components(blocked)
    assert len(ws.obstacles) == count
    # the polygons are exactly the unions of the cells, and rasterising them gives the same grid
    for obstacle in ws.obstacles:
        assert obstacle.type == "map"
        ys, xs = np.nonzero(labels == obstacle.id)
        cells = shapely.union_all(shapely.box(xs, ys, xs + 1, ys + 1))
        assert obstacle.polygon.is_valid and obstacle.polygon.equals(cells)
        assert obstacle.polygon.area == len(xs)
    again = rasterize(ws)
    assert (again.blocked == blocked).all()
    assert (again.owner == labels).all()


def test_components_are_8_connected() -> None:
    blocked = np.array([[1, 0, 1], [0, 1, 0], [0, 0, 0], [1, 0, 0]], dtype=bool)
    grid = grid_from_blocked(blocked)
    assert len(grid.workspace.obstacles) == 2
    assert grid.owner.tolist() == [[0, -1, 0], [-1, 0, -1], [-1, -1, -1], [1, -1, -1]]
    assert all(o.is_wall for o in grid.workspace.obstacles)
    assert isinstance(grid.workspace.obstacles[0].polygon, shapely.MultiPolygon)


def test_bench_map_is_fast_enough_to_load_and_consistent() -> None:
    ws = read_map_workspace(BENCH / "random512_blocks25.map")
    blocked = read_map(BENCH / "random512_blocks25.map")
    assert (ws.width, ws.height) == (512, 512)
    assert sum(o.polygon.area for o in ws.obstacles) == blocked.sum()


def test_scen_round_trip(tmp_path: Path) -> None:
    entries = [
        ScenarioEntry(0, "a.map", 8, 9, (0, 1), (7, 8), 9.899),
        ScenarioEntry(3, "a.map", 8, 9, (2, 2), (3, 3), 1.414),
    ]
    path = tmp_path / "a.scen"
    write_scen(path, entries)
    assert path.read_text().splitlines()[0] == "version 1"
    back = read_scen(path)
    assert [(e.bucket, e.start, e.goal) for e in back] == [(0, (0, 1), (7, 8)), (3, (2, 2), (3, 3))]
    assert back[0].optimal == pytest.approx(9.899)
    path.write_text("version 1\n0\ta.map\t8\t9\t0\t1\t7\n")
    with pytest.raises(MapFormatError, match=r"a\.scen:2:1: error: expected 9 fields"):
        read_scen(path)


LIAN = """<?xml version="1.0" encoding="UTF-8" ?>
<root>
    <map>
        <width>4</width>
        <height>3</height>
        <startx>0</startx>
        <starty>2</starty>
        <finishx>3</finishx>
        <finishy>0</finishy>
        <grid>
            <row>0 0 1 0</row>
            <row>0 1 1 0</row>
            <row>0 0 0 0</row>
        </grid>
    </map>
    <algorithm>
        <anglelimit>45</anglelimit>
        <distance>3</distance>
        <weight>2</weight>
        <postsmoothing>false</postsmoothing>
    </algorithm>
</root>
"""


def test_lian_xml(tmp_path: Path) -> None:
    path = tmp_path / "task.xml"
    path.write_text(LIAN)
    task = read_lian_xml(path)
    assert task.blocked.astype(int).tolist() == [[0, 0, 1, 0], [0, 1, 1, 0], [0, 0, 0, 0]]
    assert (task.start, task.goal) == ((0, 2), (3, 0))
    assert (task.alpha, task.delta, task.hweight) == (45.0, 3, 2.0)
    assert task.algorithm["postsmoothing"] == "false"


@pytest.mark.parametrize(
    ("old", "new", "line", "fragment"),
    [
        ("<row>0 1 1 0</row>", "<row>0 1 1</row>", 12, "row 1"),
        ("<width>4</width>", "<width>four</width>", 4, "integer"),
        ("<startx>0</startx>", "", 3, "startx"),
        ("<finishx>3</finishx>", "<finishx>9</finishx>", 3, "outside"),
        ("</grid>", "", 15, "malformed XML"),
    ],
)
def test_lian_xml_errors(tmp_path: Path, old: str, new: str, line: int, fragment: str) -> None:
    path = tmp_path / "task.xml"
    path.write_text(LIAN.replace(old, new))
    with pytest.raises(MapFormatError, match=fragment) as info:
        read_lian_xml(path)
    assert str(info.value).startswith(f"{path}:{line}:1: error: ")
