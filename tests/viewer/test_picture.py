"""Pictures: valid PNG/SVG files of the expected size, byte-identical for the same input."""

from __future__ import annotations

import struct
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import pytest

from engine.picture import goal_places, picture_size, save_path_picture, save_plan_picture

SVG = "{http://www.w3.org/2000/svg}"


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def svg_root(path: Path) -> ET.Element:
    root = ET.parse(path).getroot()
    assert root.tag == f"{SVG}svg"
    return root


def test_plan_png_has_the_expected_size_and_no_version_metadata(result, tmp_path: Path) -> None:
    out = tmp_path / "plan.png"
    save_plan_picture(result, out)
    assert png_size(out) == picture_size(result.world.workspace.bounds) == (800, 533)
    data = out.read_bytes()
    assert b"Matplotlib" not in data and b"Software" not in data


def test_plan_svg_is_valid_and_shows_agents_obstacles_and_messages(result, tmp_path: Path) -> None:
    out = tmp_path / "plan.svg"
    save_plan_picture(result, out)
    root = svg_root(out)
    assert root.get("width") == "576pt" and root.get("height") == "383.76pt"
    text = " ".join(t.text or "" for t in root.iter(f"{SVG}text"))
    for label in ("A1", "A2", "obstacle 1 (destroyed)", "obstacle 2", "goal: place X1", "m1: A1→A2 destroy",
                  "plan found"):
        assert label in text
    # The destroyed obstacle is dashed, the other one not.
    assert "stroke-dasharray" in out.read_text()


def test_same_input_gives_byte_identical_svg(result, tmp_path: Path) -> None:
    first, second = tmp_path / "a.svg", tmp_path / "b.svg"
    save_plan_picture(result, first)
    save_plan_picture(result, second)
    assert first.read_bytes() == second.read_bytes()
    assert b"<dc:date>" not in first.read_bytes()


def test_different_plans_give_different_pictures(result, tmp_path: Path) -> None:
    first, second = tmp_path / "a.svg", tmp_path / "b.svg"
    save_plan_picture(result, first)
    save_plan_picture(replace(result, destroyed=()), second)
    assert first.read_bytes() != second.read_bytes()


def test_unsupported_suffix_writes_nothing(result, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="use .png or .svg"):
        save_plan_picture(result, tmp_path / "plan.jpg")
    assert list(tmp_path.iterdir()) == []


def test_world_without_workspace_is_refused(result, tmp_path: Path) -> None:
    world = replace(result.world, workspace=None)
    with pytest.raises(ValueError, match="no workspace"):
        save_plan_picture(replace(result, world=world), tmp_path / "plan.png")
    assert list(tmp_path.iterdir()) == []


def test_goal_places_are_the_goal_signs_with_geometry(world) -> None:
    assert goal_places(world) == ("place X1",)


def test_picture_size_follows_the_aspect_ratio_within_limits() -> None:
    assert picture_size((0, 0, 100, 50)) == (800, 400)
    assert picture_size((0, 0, 1000, 1)) == (800, 200)
    assert picture_size((0, 0, 1, 1000)) == (800, 1600)


def test_path_picture_of_a_blocked_query(world, tmp_path: Path) -> None:
    from engine.worldgrid import workspace_of
    from grid.plan import plan_path
    from grid.raster import rasterize

    grid = rasterize(workspace_of(world))
    blocked = plan_path(grid, (5.0, 8.0), (52.0, 20.0), goal_radius=3.0)
    assert not blocked.result.found
    svg, png = tmp_path / "path.svg", tmp_path / "path.png"
    save_path_picture(grid, blocked, svg, start=(5.0, 8.0), goal=(52.0, 20.0), goal_radius=3.0)
    save_path_picture(grid, blocked, png, start=(5.0, 8.0), goal=(52.0, 20.0), goal_radius=3.0)
    assert png_size(png) == (800, 533)
    text = " ".join(t.text or "" for t in svg_root(svg).iter(f"{SVG}text"))
    assert "blocked by obstacle 1" in text and "blocked" in text
    again = tmp_path / "again.svg"
    save_path_picture(grid, blocked, again, start=(5.0, 8.0), goal=(52.0, 20.0), goal_radius=3.0)
    assert again.read_bytes() == svg.read_bytes()


def test_path_picture_of_a_found_path(world, tmp_path: Path) -> None:
    from engine.worldgrid import workspace_of
    from grid.plan import plan_path
    from grid.raster import rasterize

    grid = rasterize(workspace_of(world)).without([5, 6])  # both ot1 obstacles gone
    found = plan_path(grid, (5.0, 8.0), (52.0, 20.0), goal_radius=3.0)
    assert found.result.found
    out = tmp_path / "path.svg"
    save_path_picture(grid, found, out, start=(5.0, 8.0), goal=(52.0, 20.0), goal_radius=3.0)
    text = " ".join(t.text or "" for t in svg_root(out).iter(f"{SVG}text"))
    assert "length" in text and "path" in text


def test_path_picture_can_put_row_zero_on_top(world, tmp_path: Path) -> None:
    from engine.worldgrid import workspace_of
    from grid.plan import plan_path
    from grid.raster import rasterize

    grid = rasterize(workspace_of(world)).without([5, 6])
    found = plan_path(grid, (5.0, 8.0), (52.0, 20.0), goal_radius=3.0)
    up, down = tmp_path / "up.png", tmp_path / "down.png"
    save_path_picture(grid, found, up, start=(5.0, 8.0), goal=(52.0, 20.0))
    save_path_picture(grid, found, down, start=(5.0, 8.0), goal=(52.0, 20.0), y_down=True)
    assert png_size(up) == png_size(down) and up.read_bytes() != down.read_bytes()
