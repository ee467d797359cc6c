"""``signworld path``: plan one path on a MovingAI map or in a ``.sign`` world's workspace.

For a ``.map`` coordinates are cells, ``x`` = column and ``y`` = row as in the file (row 0 is the
first map line), and the output uses the same cell coordinates.  For a ``.sign`` world coordinates
are workspace units and the grid is the workspace rasterised at its resolution, inflated by the
agents' radius.  Exit codes: 0 a path was found, 1 bad input, 2 no path.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from engine.cli.program import EXIT_BAD_INPUT, EXIT_NO_PLAN, EXIT_OK, UsageError
from kb.pathvocab import PATH_PLANNERS, PLANNER_ARGUMENTS

if TYPE_CHECKING:  # the grid stack (numba) is imported by run() only, to keep other commands quick
    from grid.plan import WorldPath
    from grid.protocol import Detour
    from grid.raster import Grid

ALGORITHMS = ("auto", "astar", "theta", "lian")
PICTURE_SUFFIXES = (".png", ".svg")
# the options of kb.pathvocab's planner arguments: their metavar and help text (the default and the
# valid values come from the table)
_PLANNER_OPTIONS = {
    "alpha": ("DEG", "LIAN turn limit in degrees, in (0, 180]"),
    "delta": ("N", "LIAN section length in cells, >= 1"),
    "hweight": ("W", "LIAN heuristic weight, >= 1"),
}


def register(subparsers: Any) -> None:
    """Add the ``path`` sub-command.

    Examples
    --------
    >>> from engine.cli.program import build_parser
    >>> build_parser().parse_args(["path", "m.map", "--start", "0,0", "--goal", "3,4"]).algo
    'auto'
    """
    parser = subparsers.add_parser(
        "path",
        help="plan one path on a .map or a .sign world (Theta*, LIAN, the paper's protocol)",
        description=(
            "Plan a path from --start to the goal area (--goal, --goal-radius). For a MovingAI .map, "
            "coordinates are cells: x = column, y = row (row 0 = first map line). For a .sign world, "
            "coordinates are workspace units. Exit 0: found, 1: bad input, 2: no path."
        ),
    )
    parser.add_argument("map", metavar="MAP", help="a MovingAI .map file or a .sign world")
    parser.add_argument("--start", required=True, metavar="X,Y", help="start point")
    parser.add_argument("--goal", required=True, metavar="X,Y", help="centre of the goal area")
    parser.add_argument(
        "--goal-radius",
        type=float,
        default=0.0,
        metavar="R",
        help="radius of the goal area (default 0: the goal cell itself)",
    )
    parser.add_argument(
        "--algo",
        choices=ALGORITHMS,
        default="auto",
        help="planner; auto = the paper's protocol: Theta* first, then LIAN (default); lian "
        "classifies its failures the same way (angle when only the turn limit fails)",
    )
    for name, (metavar, meaning) in _PLANNER_OPTIONS.items():
        argument = PLANNER_ARGUMENTS[name]
        parser.add_argument(
            f"--{name}",
            type=int if argument.integer else float,
            default=int(argument.default) if argument.integer else float(argument.default),
            metavar=metavar,
            help=f"{meaning} (default {argument.default:g})",
        )
    parser.add_argument(
        "--smoothing",
        action=argparse.BooleanOptionalAction,
        default=bool(PLANNER_ARGUMENTS["smoothing"].default),
        help="LIAN post-smoothing, kept only where every turn, section and line of sight still "
        "holds (default on; Theta* and A* ignore it)",
    )
    parser.add_argument(
        "--start-heading",
        type=float,
        default=None,
        metavar="DEG",
        help="LIAN: the direction faced at the start, degrees from the +x axis towards +y in "
        "MAP's coordinates (a .map's y grows downwards); the first section turns at most "
        "--alpha from it (default: any first direction)",
    )
    parser.add_argument(
        "--destroyable",
        action="store_true",
        help="a .map's obstacles (8-connected components) count as destroyable for the "
        "blocking report (a .sign world's obstacles have their own types)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--picture", metavar="OUT", help="also draw the query into OUT (.png or .svg)")
    parser.add_argument(
        "--dpi", type=int, default=100, metavar="N", help="resolution of a PNG picture, 30..600 (default 100)"
    )
    parser.set_defaults(func=run)


def grid_algorithm(algo: str) -> str:
    """The ``algorithm`` of :func:`grid.plan.plan_path` that ``--algo`` (or a batch's ``algo``) runs.

    LIAN alone cannot tell an obstacle from a too tight turn: ``lian`` and ``auto`` run the paper's
    protocol (:data:`grid.protocol.PROTOCOL`: LIAN, then Theta* only when it fails, to tell the two
    apart), so they answer ``angle`` rather than ``blocked``; ``theta`` and ``astar`` run alone.

    Examples
    --------
    >>> grid_algorithm("lian"), grid_algorithm("theta")
    ('auto', 'theta')
    """
    from grid.protocol import PROTOCOL

    return PROTOCOL if PATH_PLANNERS[algo].runs_protocol else algo


def _point(text: str, option: str, integer: bool) -> tuple[float, float]:
    parts = text.split(",")
    if len(parts) != 2:
        raise UsageError(f"{option}: expected X,Y, got {text!r}")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise UsageError(f"{option}: expected two numbers X,Y, got {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise UsageError(f"{option}: coordinates must be finite, got {text!r}")
    if integer and not all(v.is_integer() for v in values):
        raise UsageError(f"{option}: a .map takes integer cell coordinates X,Y, got {text!r}")
    return values[0], values[1]


def _check_numbers(args: argparse.Namespace) -> None:
    if not (math.isfinite(args.goal_radius) and args.goal_radius >= 0):
        raise UsageError(f"--goal-radius: expected a number >= 0, got {args.goal_radius:g}")
    for name, argument in PLANNER_ARGUMENTS.items():
        value = getattr(args, name)
        if not argument.accepts(value):
            shown = value if isinstance(value, int) else f"{value:g}"
            raise UsageError(f"--{name}: expected {argument.expected}, got {shown}")
    if args.start_heading is not None and not math.isfinite(args.start_heading):
        raise UsageError(f"--start-heading: expected a finite number of degrees, got {args.start_heading:g}")
    if args.start_heading is not None and not PATH_PLANNERS[args.algo].runs_protocol:
        raise UsageError(f"--start-heading: only LIAN turns under a limit (--algo lian or auto), not {args.algo}")
    if not 30 <= args.dpi <= 600:
        raise UsageError(f"--dpi: expected an integer in 30..600, got {args.dpi}")
    if args.picture is not None and Path(args.picture).suffix.lower() not in PICTURE_SUFFIXES:
        raise UsageError(f"--picture: {args.picture}: use a .png or .svg file name")


class _Reported(Exception):
    """A bad input file whose message (``file:line...``) is printed as is."""


def _load_grid(path: Path, destroyable: bool) -> Grid:
    """The grid of MAP."""
    from grid.mapio import MapFormatError, read_map_grid
    from grid.raster import rasterize

    if not path.is_file():
        raise UsageError(f"MAP: {'not a regular file' if path.exists() else 'no such file'}: {path}")
    suffix = path.suffix.lower()
    try:
        if suffix == ".map":
            return read_map_grid(path, destroyable=destroyable)
    except MapFormatError as error:
        raise _Reported(str(error)) from None
    except OSError as error:
        raise UsageError(f"MAP: cannot read {path}: {error.strerror or error}") from None
    if suffix == ".sign":
        # imported lazily: .map queries need neither the language nor the knowledge base
        import signlang
        from engine.worldgrid import workspace_of
        from signlang.diagnostics import SignError

        try:
            world = signlang.load([str(path)])
        except SignError as error:
            raise _Reported(error.render()) from None
        except OSError as error:
            raise UsageError(f"MAP: cannot read {path}: {error.strerror or error}") from None
        try:
            workspace = workspace_of(world)
        except ValueError as error:
            raise UsageError(f"MAP: {path}: {error}") from None
        return rasterize(workspace)
    raise UsageError(f"MAP: {path}: expected a .map or .sign file")


def _check_point(
    grid: Grid, point: tuple[float, float], option: str, shown: str, where: str, must_be_free: bool
) -> None:
    """``shown`` is the point as the user wrote it (a map's cell, not the centre planned from)."""
    workspace = grid.workspace
    if not workspace.contains_point(*point):
        raise UsageError(f"{option}: {shown} lies outside {where}")
    if must_be_free:
        cell = workspace.cell_of(*point)
        if grid.blocked[cell[1], cell[0]]:
            names = ", ".join(workspace.obstacles[i].label for i in grid.obstacles_at(cell))
            if not names:  # blocked only by the agent's radius around an obstacle or a wall
                raise UsageError(f"{option}: {shown} is closer to an obstacle than the agent's radius")
            raise UsageError(f"{option}: {shown} is inside an obstacle ({names})")


def _output(world_path: WorldPath, is_map: bool) -> dict[str, Any]:
    data = world_path.to_dict()
    if is_map:
        # a map's user speaks in cells: path, length and centroids in cell coordinates
        data["path"] = data.pop("cells")
        data["length"] = data.pop("length_cells")
        if "blocking" in data:
            for obstacle in data["blocking"]["obstacles"]:
                obstacle["centroid"] = [c - 0.5 for c in obstacle["centroid"]]
    return data


def _summary(data: dict[str, Any], detour: Detour | None = None) -> str:
    from kb.situations import counted

    lines = []
    if data["found"]:
        lines.append(
            f"found: {data['algorithm']} path, length {data['length']:.3f}, {counted(data['sections'], 'section')}, "
            f"max turn {data['max_turn_deg']:.1f} deg, total turn {data['total_turn_deg']:.1f} deg"
        )
        if detour is not None:
            lines.append(detour.text())
        lines.append(f"search: {counted(data['expansions'], 'expansion')}, {data['time_s']:.4f} s")
        points = data["path"]
        shown = " ".join(f"({x:g},{y:g})" for x, y in points[:12])
        lines.append(f"path: {shown}{' ...' if len(points) > 12 else ''}")
    else:
        lines.append(f"no path ({data['status']}): {data['reason']}")
    blocking = data.get("blocking")
    if blocking is not None:
        if not blocking["obstacles"]:
            lines.append(f"blocking: {blocking['summary']}")
        for obstacle in blocking["obstacles"]:
            label = obstacle["name"] or f"obstacle #{obstacle['id']}"
            kind = f" ({obstacle['type']})" if obstacle["type"] else ""
            cx, cy = obstacle["centroid"]
            lines.append(f"blocked by {label}{kind} at ({cx:.1f}, {cy:.1f}), {counted(len(obstacle['cells']), 'cell')}")
        if blocking["obstacles"] and blocking["path_length"] is not None:
            lines.append(f"path length once removed: {blocking['path_length']:.3f}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Run ``signworld path``; returns the exit code.

    Examples
    --------
    ``signworld path maze.map --start 10,10 --goal 500,480 --algo theta --json``
    """
    _check_numbers(args)
    path = Path(args.map)
    is_map = path.suffix.lower() == ".map"
    start = _point(args.start, "--start", is_map)
    goal = _point(args.goal, "--goal", is_map)
    try:
        grid = _load_grid(path, args.destroyable)
    except _Reported as error:
        print(str(error), file=sys.stderr)  # FILE:LINE:COL: error: ..., for .map and .sign alike
        return EXIT_BAD_INPUT
    if is_map:
        # cell (x, y) of a map is the unit square [x, x + 1] x [y, y + 1]: plan between centres
        start = (start[0] + 0.5, start[1] + 0.5)
        goal = (goal[0] + 0.5, goal[1] + 0.5)
    workspace = grid.workspace
    if is_map:
        where = f"the {workspace.width}x{workspace.height} map (x in 0..{workspace.width - 1}, y in 0..{workspace.height - 1})"
    else:
        where = f"the workspace bounds {workspace.bounds!r}"
    diagonal = math.hypot(*grid.shape)
    if PATH_PLANNERS[args.algo].runs_protocol and args.delta > diagonal:
        # checked before the search: LIAN's circle of radius delta would cost time and memory
        # for cells that all lie outside the grid
        raise UsageError(f"--delta: {args.delta} is longer than the grid's diagonal ({diagonal:.1f} cells)")
    _check_point(grid, start, "--start", args.start, where, must_be_free=True)
    # a goal cell inside an obstacle is a wrong query, as a start there is; a goal area only
    # needs one free cell (plan_path says when it has none)
    _check_point(grid, goal, "--goal", args.goal, where, must_be_free=args.goal_radius == 0)
    from grid.plan import plan_path
    from grid.protocol import find_detour
    from grid.query import GridPlanner

    planner = GridPlanner(grid.blocked)  # also answers the detour's Theta* query
    try:
        world_path = plan_path(
            grid,
            start,
            goal,
            goal_radius=args.goal_radius,
            algorithm=grid_algorithm(args.algo),
            alpha=args.alpha,
            delta=args.delta,
            hweight=args.hweight,
            smoothing=args.smoothing,
            start_heading=args.start_heading,
            planner=planner,
        )
    except ValueError as error:
        raise UsageError(str(error)) from None
    if world_path.status == "no_free_goal_cell":
        raise UsageError(f"--goal: {world_path.result.reason}")
    data = _output(world_path, is_map)
    detour = find_detour(planner, world_path.result, args.alpha, unit=1.0 if is_map else workspace.resolution)
    if detour is not None:
        data["detour"] = detour.to_dict()
    if args.picture is not None:
        from engine.ui.picture import save_path_picture

        try:
            save_path_picture(
                grid,
                world_path,
                args.picture,
                start=start,
                goal=goal,
                goal_radius=args.goal_radius,
                y_down=is_map,
                dpi=args.dpi,
                source=path.name,
            )
        except OSError as error:
            raise UsageError(f"--picture: cannot write {args.picture}: {error.strerror or error}") from None
    if args.json:
        print(json.dumps(data, sort_keys=True))
    else:
        print(_summary(data, detour))
    return EXIT_OK if world_path.found else EXIT_NO_PLAN
