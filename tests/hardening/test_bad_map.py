"""Bad MovingAI ``.map`` input and bad ``path`` queries on it: ``FILE:LINE:COL: error: ...``."""

from __future__ import annotations

from pathlib import Path

import pytest

GOOD = "type octile\nheight 4\nwidth 6\nmap\n......\n.@@...\n......\n......\n"

# (name, map text, line:col, fragment)
MAPS = [
    ("unknown type", GOOD.replace("octile", "hexagonal"), "1:6", "unknown map type 'hexagonal'"),
    ("type without a name", GOOD.replace("type octile", "type"), "1:1", "the type line names no type"),
    ("height not a number", GOOD.replace("height 4", "height four"), "2:1", "expected 'height N'"),
    ("no width", GOOD.replace("width 6\n", ""), "3:1", "the header lacks 'width'"),
    ("unknown header line", GOOD.replace("map\n", "colour blue\nmap\n"), "4:1", "unexpected header line"),
    ("no map line", "type octile\nheight 4\nwidth 6\n", "3:1", "missing 'map' line"),
    ("short row", GOOD.replace(".@@...", ".@@.."), "6:6", "row 1 has 5 characters, expected 6"),
    ("unknown character", GOOD.replace(".@@...", ".@x..."), "6:3", "unknown terrain character 'x'"),
    ("missing rows", GOOD.rsplit("......\n", 2)[0], "7:1", "expected 4 map rows, found 2"),
    ("text after the rows", GOOD + "@@@@@@\n", "9:1", "unexpected text after the last map row"),
]


@pytest.mark.parametrize(("name", "text", "where", "fragment"), MAPS, ids=[m[0] for m in MAPS])
def test_bad_map_is_located(tmp_path: Path, run, expect, name: str, text: str, where: str, fragment: str) -> None:
    path = tmp_path / "m.map"
    path.write_text(text)
    code, out, err = run(["path", str(path), "--start", "0,0", "--goal", "5,3"])
    expect(code, err, 1, f"{path}:{where}: error: {fragment}")
    assert out == "" and len(err.splitlines()) == 1


def test_not_utf8(tmp_path: Path, run, expect) -> None:
    path = tmp_path / "m.map"
    path.write_bytes(GOOD.replace(".@@...", ".@\xff...").encode("latin-1"))
    code, _, err = run(["path", str(path), "--start", "0,0", "--goal", "5,3"])
    expect(code, err, 1, f"{path}:6:3: error: not UTF-8 text (byte 0xff)")


@pytest.fixture()
def good_map(tmp_path: Path) -> Path:
    path = tmp_path / "m.map"
    path.write_text(GOOD)
    return path


@pytest.mark.parametrize(
    ("option", "value", "fragment"),
    [
        ("--start", "1,1", "--start: 1,1 is inside an obstacle"),
        ("--goal", "2,1", "--goal: 2,1 is inside an obstacle"),
        ("--start", "6,0", "--start: 6,0 lies outside the 6x4 map"),
        ("--start", "-1,0", "--start: -1,0 lies outside the 6x4 map"),
        ("--goal", "0.5,1", "--goal: a .map takes integer cell coordinates"),
    ],
)
def test_bad_points_are_bad_input(good_map: Path, run, expect, option: str, value: str, fragment: str) -> None:
    points = {"--start": "0,0", "--goal": "5,3", option: value}
    code, out, err = run(["path", str(good_map), "--start", points["--start"], "--goal", points["--goal"]])
    expect(code, err, 1, fragment)
    assert out == ""


def test_goal_area_wholly_inside_obstacles(good_map: Path, run, expect) -> None:
    # a goal area with a radius may overlap an obstacle; one with no free cell is a wrong query
    code, _, err = run(["path", str(good_map), "--start", "0,0", "--goal", "1,1", "--goal-radius", "0.3"])
    expect(code, err, 1, "--goal: ")


def test_delta_longer_than_the_grid(good_map: Path, run, expect) -> None:
    code, _, err = run(
        ["path", str(good_map), "--start", "0,0", "--goal", "5,3", "--algo", "lian", "--delta", "100000"]
    )
    expect(code, err, 1, "--delta: 100000 is longer than the grid's diagonal (7.2 cells)")


def test_a_device_is_not_a_map(run, expect) -> None:
    code, _, err = run(["path", "/dev/zero", "--start", "0,0", "--goal", "1,1"])
    expect(code, err, 1, "MAP: not a regular file: /dev/zero")
