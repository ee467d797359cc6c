"""Pictures: valid PNG/SVG files of the expected size, byte-identical for the same input."""

from __future__ import annotations

import struct
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import pytest

from engine.ui.picture import goal_places, picture_size, save_path_picture, save_plan_picture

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
    assert png_size(out) == picture_size(result.world.workspace.bounds) == (1040, 533)
    data = out.read_bytes()
    assert b"Matplotlib" not in data and b"Software" not in data


def test_plan_svg_is_valid_and_shows_agents_obstacles_and_messages(result, tmp_path: Path) -> None:
    out = tmp_path / "plan.svg"
    save_plan_picture(result, out)
    root = svg_root(out)
    assert root.get("width") == "748.8pt" and root.get("height") == "383.76pt"
    text = " ".join(t.text or "" for t in root.iter(f"{SVG}text"))
    for label in (
        "A1 start",
        "A2 start",
        "obstacle 1",
        "obstacle 2",
        "goal: place X1",
        "m1: A1 asks A2: destroy(obstacle 1",
        "plan found for 2 agents",
        "x (workspace units)",
        "y (workspace units)",
    ):
        assert label in text
    for entry in (
        "wall",
        "obstacle of type ot1",
        "destroyed obstacle",
        "goal area",
        "A1's path",
        "start",
        "end",
        "message sent",
        "step number",
    ):
        assert entry in text, entry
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
    assert picture_size((0, 0, 100, 50)) == (1040, 400)
    assert picture_size((0, 0, 1000, 1)) == (1040, 200)
    assert picture_size((0, 0, 1, 1000)) == (1040, 1600)
    assert picture_size((0, 0, 100, 50), dpi=300) == (3120, 1200)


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
    assert png_size(png) == (1040, 533)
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


def test_dpi_scales_the_png_and_is_checked(result, tmp_path: Path) -> None:
    out = tmp_path / "plan.png"
    save_plan_picture(result, out, dpi=200)
    assert png_size(out) == picture_size(result.world.workspace.bounds, dpi=200) == (2080, 1066)
    with pytest.raises(ValueError, match="dpi must be an integer in"):
        save_plan_picture(result, out, dpi=5)


def test_picture_files_get_the_umask_mode(result, tmp_path: Path) -> None:
    import os

    old = os.umask(0o027)
    try:
        save_plan_picture(result, tmp_path / "plan.svg")
    finally:
        os.umask(old)
    assert (tmp_path / "plan.svg").stat().st_mode & 0o777 == 0o640


def test_labels_never_cover_a_path(result) -> None:
    import numpy as np

    from engine.ui.labels import segments_hit
    from engine.ui.picture import _figure, draw_plan

    with _figure(result.world.workspace.bounds) as (figure, axes):
        draw_plan(figure, axes, result)
        renderer = figure.canvas.get_renderer()
        segments = []
        for line in axes.get_lines():
            xy = line.get_xydata()
            if line.get_linestyle() != "None" and len(xy) > 1:
                display = axes.transData.transform(xy)
                segments.append(np.hstack([display[:-1], display[1:]]))
        paths = np.vstack(segments)
        labels = [t for t in axes.texts if t.get_text()]
        assert len(labels) >= 6
        for text in labels:
            assert not segments_hit(paths, text.get_window_extent(renderer)), text.get_text()


def test_segment_box_test() -> None:
    import numpy as np
    from matplotlib.transforms import Bbox

    from engine.ui.labels import segments_hit

    box = Bbox.from_extents(0, 0, 10, 10)
    assert segments_hit(np.array([[-5.0, 5, 15, 5]]), box)  # crosses
    assert segments_hit(np.array([[2.0, 2, 3, 3]]), box)  # inside
    assert not segments_hit(np.array([[-5.0, 11, 15, 11]]), box)  # above
    assert not segments_hit(np.array([[11.0, -5, 20, 5]]), box)  # beside, diagonal
    assert not segments_hit(np.empty((0, 4)), box)


def test_a_map_is_drawn_with_row_zero_on_top_and_cell_axes(tmp_path: Path) -> None:
    import numpy as np
    from matplotlib.image import imread

    import engine.cli.program as cli
    from grid.mapio import write_map

    blocked = np.zeros((40, 60), dtype=bool)
    blocked[0:4, :] = True  # the first four map lines are a wall
    write_map(tmp_path / "m.map", blocked)
    out = tmp_path / "m.png"
    code = cli.main(["path", str(tmp_path / "m.map"), "--start", "1,10", "--goal", "50,30", "--picture", str(out)])
    assert code == 0
    pixels = imread(out)[..., :3].mean(axis=2)
    # the grey of blocked cells (0.75) fills the top of the drawing area, not its bottom
    column = pixels[:, pixels.shape[1] // 3]
    grey = np.flatnonzero(np.abs(column - 0.75) < 0.02)
    assert len(grey) and grey.max() < pixels.shape[0] / 2
    svg = tmp_path / "m.svg"
    assert cli.main(["path", str(tmp_path / "m.map"), "--start", "1,10", "--goal", "50,30", "--picture", str(svg)]) == 0
    text = svg.read_text()
    assert "x = column (cells)" in text and "row 0 at the top" in text and "m.map: " in text


def test_title_says_what_happened(result) -> None:
    from dataclasses import replace

    from engine.ui.picture import plan_title

    head, figures = plan_title(result)
    assert head == "plan found for 2 agents"
    assert figures.startswith(f"{sum(1 for s in result.all_steps() if s.kind in ('move', 'skill'))} steps, ")
    assert "1 message" in figures and "1 obstacle destroyed" in figures and "makespan" in figures
    failed = replace(result, success=False, reason="A1 cannot reach place X1")
    assert plan_title(failed) == ("no plan for 2 agents", "A1 cannot reach place X1")
