"""``signworld path`` through ``engine.cli.program`` (and once as a subprocess)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import engine.cli.program as cli
from grid.mapio import write_map

# the shared benchmark maps lie beside the project (../shared/bench), as the benches find them
BENCH = Path(__file__).resolve().parents[3] / "shared" / "bench"


@pytest.fixture(autouse=True)
def only_path_command(monkeypatch: pytest.MonkeyPatch) -> None:
    # the dispatcher imports every sub-command; this file tests `path` alone
    monkeypatch.setattr(cli, "COMMAND_MODULES", ("engine.cli.path",))


@pytest.fixture()
def walled_map(tmp_path: Path) -> Path:
    blocked = np.zeros((8, 12), dtype=bool)
    blocked[:, 5] = True  # one wall splitting the map: component 1
    blocked[0, 0] = True  # a lone rock: component 0
    path = tmp_path / "walled.map"
    write_map(path, blocked)
    return path


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = cli.main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_found_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "open.map"
    write_map(path, np.zeros((10, 10), dtype=bool))
    code, out, err = run(["path", str(path), "--start", "1,2", "--goal", "8,7", "--algo", "theta", "--json"], capsys)
    assert code == 0 and err == ""
    data = json.loads(out)
    assert data["found"] and data["status"] == "ok" and data["algorithm"] == "theta"
    assert data["path"] == [[1, 2], [8, 7]]
    assert data["length"] == pytest.approx(np.hypot(7, 5))
    assert "blocking" not in data
    for key in ("sections", "max_turn_deg", "total_turn_deg", "expansions", "generated", "time_s"):
        assert key in data


def test_blocked_reports_obstacles(walled_map: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["path", str(walled_map), "--start", "1,3", "--goal", "10,3", "--json"]
    code, out, _ = run(argv, capsys)
    data = json.loads(out)
    assert code == 2 and data["status"] == "blocked"
    assert data["blocking"]["reachable_without"] is False  # map obstacles are walls by default
    code, out, _ = run(argv + ["--destroyable"], capsys)
    data = json.loads(out)
    assert code == 2
    (wall,) = data["blocking"]["obstacles"]
    assert wall["id"] == 1 and wall["type"] == "map"
    assert wall["cells"] == [[5, y] for y in range(8)]
    assert wall["centroid"] == [5.0, 3.5]  # cell coordinates, like the path
    assert data["blocking"]["path_length"] == pytest.approx(9.0)


def test_human_summary(walled_map: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(["path", str(walled_map), "--start", "1,3", "--goal", "3,6"], capsys)
    assert code == 0 and out.startswith("found: lian path")
    code, out, _ = run(["path", str(walled_map), "--start", "1,3", "--goal", "10,3", "--destroyable"], capsys)
    assert code == 2 and "no path (blocked)" in out and "blocked by obstacle #1 (map)" in out


@pytest.fixture()
def gap_map(tmp_path: Path) -> Path:
    """A wall with a one-cell gap at the bottom: a path exists, but not with tight turns."""
    blocked = np.zeros((9, 9), dtype=bool)
    blocked[:8, 4] = True
    path = tmp_path / "gap.map"
    write_map(path, blocked)
    return path


def test_lian_says_angle_when_only_the_turn_limit_fails(gap_map: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["path", str(gap_map), "--start", "0,0", "--goal", "8,8", "--delta", "2", "--json"]
    for algo in ("lian", "auto"):
        code, out, _ = run([*argv, "--algo", algo, "--alpha", "10"], capsys)
        data = json.loads(out)
        assert code == 2 and data["status"] == "angle" and "blocking" not in data
    code, out, _ = run([*argv, "--algo", "lian", "--alpha", "90"], capsys)
    assert code == 0 and json.loads(out)["algorithm"] == "lian"


def test_start_heading(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    corridor = np.ones((5, 30), dtype=bool)
    corridor[1:4, :] = False
    path = tmp_path / "corridor.map"
    write_map(path, corridor)
    argv = ["path", str(path), "--start", "2,2", "--goal", "27,2", "--algo", "lian", "--delta", "3", "--json"]
    code, out, _ = run([*argv, "--start-heading", "0"], capsys)
    assert code == 0 and json.loads(out)["max_turn_deg"] <= 30
    code, out, _ = run([*argv, "--start-heading", "180"], capsys)  # facing the wall behind it
    assert code == 2 and json.loads(out)["status"] == "angle"


@pytest.mark.parametrize(
    ("extra", "fragment"),
    [
        (["--start", "1;3", "--goal", "3,6"], "--start: expected X,Y"),
        (["--start", "1,x", "--goal", "3,6"], "--start: expected two numbers"),
        (["--start", "1.5,3", "--goal", "3,6"], "--start: a .map takes integer"),
        (["--start", "40,3", "--goal", "3,6"], "--start: 40,3 lies outside the 12x8 map (x in 0..11, y in 0..7)"),
        (["--start", "5,3", "--goal", "3,6"], "--start: 5,3 is inside an obstacle (obstacle #1)"),
        (["--start", "1,3", "--goal", "3,-6"], "--goal: 3,-6 lies outside"),
        (["--start", "1,3", "--goal", "3,6", "--goal-radius", "-1"], "--goal-radius"),
        (["--start", "1,3", "--goal", "3,6", "--alpha", "200"], "--alpha"),
        (["--start", "1,3", "--goal", "3,6", "--delta", "0"], "--delta"),
        (["--start", "1,3", "--goal", "3,6", "--hweight", "0.5"], "--hweight"),
        (["--start", "1,3", "--goal", "3,6", "--picture", "x.gif"], "--picture"),
        (["--start", "1,3", "--goal", "3,6", "--algo", "bfs"], "--algo"),
        (["--start", "1,3"], "--goal"),
        (["--start", "1,3", "--goal", "3,6", "--start-heading", "nan"], "--start-heading"),
        (["--start", "1,3", "--goal", "3,6", "--start-heading", "90", "--algo", "theta"], "--start-heading"),
    ],
)
def test_bad_arguments(walled_map: Path, capsys: pytest.CaptureFixture[str], extra: list[str], fragment: str) -> None:
    try:
        code = cli.main(["path", str(walled_map), *extra])
    except SystemExit as stop:  # argparse's own errors (choices, missing options) exit too
        code = stop.code
    out, err = capsys.readouterr()
    assert code == 1 and out == ""
    assert fragment in err and "Traceback" not in err


def test_bad_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(["path", str(tmp_path / "none.map"), "--start", "0,0", "--goal", "1,1"], capsys)
    assert code == 1 and "MAP: no such file" in err
    bad = tmp_path / "bad.map"
    bad.write_text("type octile\nheight 2\nwidth 2\nmap\n..\n.?\n")
    code, _, err = run(["path", str(bad), "--start", "0,0", "--goal", "1,1"], capsys)
    assert code == 1 and f"{bad}:6:2: error: unknown terrain" in err
    other = tmp_path / "grid.txt"
    other.write_text("..")
    code, _, err = run(["path", str(other), "--start", "0,0", "--goal", "1,1"], capsys)
    assert code == 1 and "expected a .map or .sign file" in err


def test_picture(walled_map: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("engine.ui.picture")
    out_file = tmp_path / "query.png"
    code, _, _ = run(["path", str(walled_map), "--start", "1,3", "--goal", "3,6", "--picture", str(out_file)], capsys)
    assert code == 0 and out_file.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_subprocess_on_the_benchmark_map() -> None:
    program = (
        "import sys, engine.cli.program as c; c.COMMAND_MODULES = ('engine.cli.path',); sys.exit(c.main(sys.argv[1:]))"
    )
    argv = [
        sys.executable,
        "-c",
        program,
        "path",
        str(BENCH / "random512_blocks25.map"),
        "--start",
        "42,123",
        "--goal",
        "378,119",
        "--algo",
        "theta",
        "--json",
    ]
    done = subprocess.run(argv, capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert data["found"] and data["path"][0] == [42, 123] and data["path"][-1] == [378, 119]


EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "relocation.sign"


def test_sign_world_case_study(capsys: pytest.CaptureFixture[str]) -> None:
    # the paper's case: A1 (at X4) is shut in by obstacle 1, and obstacle 2 closes the barrier
    code, out, _ = run(
        ["path", str(EXAMPLE), "--start", "5,8", "--goal", "52,20", "--goal-radius", "3", "--json"], capsys
    )
    data = json.loads(out)
    assert code == 2 and data["status"] == "blocked"
    assert [o["name"] for o in data["blocking"]["obstacles"]] == ["obstacle 1", "obstacle 2"]
    code, out, _ = run(
        ["path", str(EXAMPLE), "--start", "5,32", "--goal", "52,20", "--goal-radius", "3", "--json"], capsys
    )
    assert code == 2 and [o["name"] for o in json.loads(out)["blocking"]["obstacles"]] == ["obstacle 2"]
    code, out, _ = run(["path", str(EXAMPLE), "--start", "5,8", "--goal", "10,12.5", "--json"], capsys)
    data = json.loads(out)
    assert code == 0 and data["path"][0] == [5.5, 8.5]  # world points: centres of the cells
    assert data["cells"][0] == [5, 8]


def test_bad_sign_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.sign"
    bad.write_text("workspace {\n  bounds (0, 0) (10, 10)\n  resolution -1\n}\n")
    code, out, err = run(["path", str(bad), "--start", "1,1", "--goal", "2,2"], capsys)
    assert code == 1 and out == ""
    assert f"{bad}:" in err and "Traceback" not in err


def test_a_loop_the_turn_limit_forces_is_reported_as_a_detour(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # facing +x with the goal 8 cells behind: a 30-degree robot drives a loop of about 74 cells
    path = tmp_path / "open.map"
    write_map(path, np.zeros((60, 60), dtype=bool))
    argv = ["path", str(path), "--start", "30,30", "--goal", "22,30", "--start-heading", "0"]
    code, out, _ = run(argv, capsys)
    assert code == 0 and "\ndetour: turn limit 30°, 74.4 vs 8.0 straight\n" in out
    code, out, _ = run(argv + ["--json"], capsys)
    detour = json.loads(out)["detour"]
    assert detour["alpha"] == 30.0 and detour["any_angle"] == 8.0 and detour["straight"] is True
    assert detour["length"] == pytest.approx(json.loads(out)["length"]) and detour["ratio"] > 9
    code, out, _ = run(argv[:-2] + ["--json"], capsys)  # free to start towards the goal: no detour
    assert code == 0 and "detour" not in json.loads(out)


def test_smoothing_is_on_by_default_and_can_be_turned_off(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "walled.map"
    blocked = np.zeros((20, 20), dtype=bool)
    blocked[0:14, 9:11] = True
    write_map(path, blocked)
    argv = ["path", str(path), "--start", "1,1", "--goal", "18,1", "--delta", "3", "--json"]
    smooth = json.loads(run(argv, capsys)[1])
    raw = json.loads(run(argv + ["--no-smoothing"], capsys)[1])
    assert smooth["found"] and raw["found"]
    assert smooth["length"] < raw["length"] and smooth["sections"] < raw["sections"]
    assert smooth["max_turn_deg"] <= 30 + 1e-9
    assert json.loads(run(argv + ["--smoothing"], capsys)[1])["path"] == smooth["path"]


def test_the_summary_counts_one_section_and_one_cell_in_the_singular(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # it printed "1 sections" for every straight path and "1 cells" for a one-cell obstacle
    corridor = np.zeros((1, 5), dtype=bool)
    path = tmp_path / "corridor.map"
    write_map(path, corridor)
    code, out, _ = run(["path", str(path), "--start", "0,0", "--goal", "4,0", "--algo", "theta"], capsys)
    assert code == 0 and ", 1 section, " in out
    corridor[0, 2] = True  # a rock across the corridor
    write_map(path, corridor)
    code, out, _ = run(["path", str(path), "--start", "0,0", "--goal", "4,0", "--destroyable"], capsys)
    assert code == 2 and "blocked by obstacle #0 (map) at (2.0, 0.0), 1 cell\n" in out
