"""Map and task files: MovingAI ``.map`` / ``.scen`` (read and write) and the LIAN XML task format.

Orientation: ``blocked[y, x]`` with ``x`` the column and ``y`` the row as written in the file (row 0
is the file's first map line).  The matching workspace has bounds ``(0, 0, W, H)`` and resolution 1,
so cell ``(x, y)`` is the square ``[x, x + 1] x [y, y + 1]`` and its centre ``(x + 0.5, y + 0.5)``.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import cast

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from grid.label import label_cells
from grid.raster import Grid
from grid.workspace import Cell, Obstacle, Workspace

PathLike = str | os.PathLike[str]

# MovingAI terrain: '.', 'G' passable ground, 'S' swamp (passable); '@', 'O' out of bounds,
# 'T' trees, 'W' water (not passable from ground) count as blocked.
_FREE = frozenset(".GS")
_BLOCKED = frozenset("@OTW")
MAP_TYPE = "map"


MAP_TYPES = frozenset({"octile"})  # the only type MovingAI's benchmark maps use


class MapFormatError(ValueError):
    """A map, scenario or task file is malformed: ``path:line:column: error: message``, the form
    of the ``.sign`` diagnostics (1-based line and column).

    Examples
    --------
    >>> str(MapFormatError("a.map", 3, "bad header"))
    'a.map:3:1: error: bad header'
    >>> MapFormatError("a.map", 6, "unknown terrain", column=4).column
    4
    """

    def __init__(self, path: PathLike, line: int, message: str, *, column: int = 1) -> None:
        super().__init__(f"{os.fspath(path)}:{line}:{column}: error: {message}")
        self.path = os.fspath(path)
        self.line = line
        self.column = column
        self.message = message


def _read_lines(path: PathLike) -> list[str]:
    try:
        with open(path, "rb") as handle:
            data = handle.read()
    except IsADirectoryError:
        raise OSError(f"{os.fspath(path)} is a directory") from None
    try:
        return data.decode("utf-8").splitlines()
    except UnicodeDecodeError as error:
        before = data[: error.start]
        line = before.count(b"\n") + 1
        column = len(before) - (before.rfind(b"\n") + 1) + 1
        raise MapFormatError(path, line, f"not UTF-8 text (byte 0x{data[error.start]:02x})", column=column) from None


def parse_map(text: str, path: PathLike = "<string>") -> np.ndarray:
    """Parse MovingAI map text into ``blocked[y, x]`` (see :func:`read_map`).

    Examples
    --------
    >>> parse_map("type octile\\nheight 2\\nwidth 3\\nmap\\n..@\\n@..\\n").astype(int).tolist()
    [[0, 0, 1], [1, 0, 0]]
    """
    lines = text.splitlines()
    header: dict[str, int] = {}
    number = 0
    for number, line in enumerate(lines, start=1):
        words = line.split()
        if not words:
            continue
        key = words[0].lower()
        if key == "map":
            break
        if key == "type":
            if len(words) != 2 or words[1].lower() not in MAP_TYPES:
                raise MapFormatError(
                    path,
                    number,
                    f"unknown map type {' '.join(words[1:])!r} (expected 'type octile')"
                    if len(words) > 1
                    else "the type line names no type (expected 'type octile')",
                    column=line.index(words[1], line.index(words[0]) + len(words[0])) + 1 if len(words) > 1 else 1,
                )
            continue
        if key in ("height", "width"):
            if len(words) != 2 or not words[1].isdigit() or int(words[1]) == 0:
                raise MapFormatError(
                    path, number, f"expected '{key} N' with N a positive integer, got {line.strip()!r}"
                )
            header[key] = int(words[1])
            continue
        raise MapFormatError(path, number, f"unexpected header line {line.strip()!r} (expected type/height/width/map)")
    else:
        raise MapFormatError(path, max(number, 1), "missing 'map' line after the header")
    for key in ("height", "width"):
        if key not in header:
            raise MapFormatError(path, number, f"the header lacks '{key}'")
    height, width = header["height"], header["width"]
    rows = lines[number : number + height]
    if len(rows) < height:
        raise MapFormatError(path, number + len(rows) + 1, f"expected {height} map rows, found {len(rows)}")
    blocked = _map_rows(rows, width, number, path)
    for extra, line in enumerate(lines[number + height :], start=number + height + 1):
        if line.strip():
            raise MapFormatError(path, extra, "unexpected text after the last map row")
    return blocked


def _terrain_table(characters: frozenset[str]) -> np.ndarray:
    table = np.zeros(256, dtype=bool)
    table[[ord(c) for c in characters]] = True
    return table


# byte -> whether it is a terrain character / a blocked one: one look-up for the whole map
_KNOWN_CODE = _terrain_table(_FREE | _BLOCKED)
_BLOCKED_CODE = _terrain_table(_BLOCKED)


def _map_rows(rows: list[str], width: int, number: int, path: PathLike) -> np.ndarray:
    """``blocked[y, x]`` of the map rows (``number`` is the line number of the ``map`` line).

    A well-formed map is decoded in one look-up; otherwise the rows are checked one by one and the
    first malformed row is reported (an unknown character before a wrong length).
    """
    if all(len(row) == width for row in rows) and all(row.isascii() for row in rows):
        codes = np.frombuffer("".join(rows).encode("ascii"), dtype=np.uint8).reshape(len(rows), width)
        if _KNOWN_CODE[codes].all():
            return _BLOCKED_CODE[codes]
    blocked = np.zeros((len(rows), width), dtype=bool)
    allowed = _FREE | _BLOCKED
    for y, row in enumerate(rows):
        line_number = number + 1 + y
        bad = set(row) - allowed
        if bad:
            col = min(row.index(ch) for ch in bad)
            raise MapFormatError(
                path,
                line_number,
                f"unknown terrain character {row[col]!r} (known: {''.join(sorted(allowed))})",
                column=col + 1,
            )
        if len(row) != width:
            raise MapFormatError(
                path,
                line_number,
                f"row {y} has {len(row)} characters, expected {width}",
                column=min(len(row), width) + 1,
            )
        blocked[y] = _BLOCKED_CODE[np.frombuffer(row.encode("ascii"), dtype=np.uint8)]
    return blocked


def read_map(path: PathLike) -> np.ndarray:
    """Read a MovingAI ``.map`` file into a bool array ``blocked[y, x]`` (True = untraversable).

    Raises
    ------
    MapFormatError
        On a malformed file (``path:line: message``).
    OSError
        When the file cannot be read.

    Examples
    --------
    >>> import tempfile, os
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = os.path.join(d, "m.map")
    ...     write_map(p, np.array([[False, True]]))
    ...     read_map(p).tolist()
    [[False, True]]
    """
    return parse_map("\n".join(_read_lines(path)), path)


def format_map(blocked: np.ndarray) -> str:
    """MovingAI text for ``blocked[y, x]`` (``@`` blocked, ``.`` free).

    Examples
    --------
    >>> print(format_map(np.array([[False, True]])), end="")
    type octile
    height 1
    width 2
    map
    .@
    """
    array = np.asarray(blocked, dtype=bool)
    if array.ndim != 2 or 0 in array.shape:
        raise ValueError(f"blocked: expected a non-empty 2-D array, got shape {array.shape}")
    chars = np.where(array, ord("@"), ord(".")).astype(np.uint8)
    rows = [bytes(row).decode("ascii") for row in chars]
    return f"type octile\nheight {array.shape[0]}\nwidth {array.shape[1]}\nmap\n" + "\n".join(rows) + "\n"


def write_map(path: PathLike, blocked: np.ndarray) -> None:
    """Write ``blocked[y, x]`` as a MovingAI ``.map`` file.

    Examples
    --------
    >>> import tempfile, os
    >>> with tempfile.TemporaryDirectory() as d:
    ...     write_map(os.path.join(d, "m.map"), np.zeros((2, 2), dtype=bool))
    """
    text = format_map(blocked)
    Path(path).write_text(text, encoding="ascii")


def label_components(blocked: np.ndarray) -> tuple[np.ndarray, int]:
    """8-connected components of blocked cells: ``(labels[y, x] with -1 for free, count)``.

    Components are numbered in raster order of their first cell (row by row), deterministically.

    Examples
    --------
    >>> labels, n = label_components(np.array([[1, 0, 0], [0, 1, 0], [0, 0, 0], [1, 1, 0]], bool))
    >>> n, labels.tolist()
    (2, [[0, -1, -1], [-1, 0, -1], [-1, -1, -1], [1, 1, -1]])
    """
    labels, count = label_cells(np.asarray(blocked, dtype=bool), diagonal=True)
    return labels.astype(np.int32) - 1, count


def _component_rectangles(labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The blocked cells as rectangles ``(x0, y0, x1, y1)`` (float) and the component of each, in
    order of component, then of the rectangle's first row and column.

    A rectangle is a horizontal run of one label stacked over the rows where the same run repeats
    (same columns, same label): far fewer boxes than runs (a maze's 4-cell wide walls become one
    box per wall), which is what makes the union of a component quick.

    Examples
    --------
    >>> boxes, owner = _component_rectangles(np.array([[0, 0, -1], [0, 0, 1]]))
    >>> boxes.tolist(), owner.tolist()
    ([[0.0, 0.0, 2.0, 2.0], [2.0, 1.0, 3.0, 2.0]], [0, 1])
    """
    height, width = labels.shape
    padded = np.full((height, width + 2), -1, dtype=np.int32)
    padded[:, 1:-1] = labels
    inside = padded[:, 1:-1] >= 0
    # a run starts where the label differs from its left neighbour and ends where it differs from
    # its right one; both in raster order, so the i-th start and the i-th end bound one run
    run_y, run_x0 = np.nonzero(inside & (padded[:, 1:-1] != padded[:, :-2]))
    _, last = np.nonzero(inside & (padded[:, 1:-1] != padded[:, 2:]))
    run_x1 = last + 1
    run_label = labels[run_y, run_x0]
    # runs with the same columns and label, by row: a rectangle goes on while the rows follow on
    order = np.lexsort((run_y, run_label, run_x1, run_x0))
    x0, x1, y, label = run_x0[order], run_x1[order], run_y[order], run_label[order]
    same = (x0[1:] == x0[:-1]) & (x1[1:] == x1[:-1]) & (label[1:] == label[:-1]) & (y[1:] == y[:-1] + 1)
    first = np.flatnonzero(np.r_[True, ~same])
    rows = np.diff(np.r_[first, len(order)])
    boxes = np.stack([x0[first], y[first], x1[first], y[first] + rows], axis=1).astype(float)
    owner = label[first]
    by_component = np.lexsort((boxes[:, 0], boxes[:, 1], owner))
    return boxes[by_component], owner[by_component]


def _component_polygons(labels: np.ndarray, count: int) -> list[Polygon | MultiPolygon]:
    """Union of the cells of each component, built from rectangles (see :func:`_component_rectangles`).

    Examples
    --------
    >>> [p.area for p in _component_polygons(np.array([[0, 0, -1], [0, -1, 1]]), 2)]
    [3.0, 1.0]
    """
    if count == 0:
        return []
    rectangles, owner = _component_rectangles(labels)
    boxes = shapely.box(rectangles[:, 0], rectangles[:, 1], rectangles[:, 2], rectangles[:, 3])
    groups = np.split(boxes, np.cumsum(np.bincount(owner, minlength=count))[:-1])
    # a union of boxes is polygonal
    return [
        group[0] if len(group) == 1 else cast("Polygon | MultiPolygon", shapely.union_all(group)) for group in groups
    ]


def workspace_from_blocked(blocked: np.ndarray, *, destroyable: bool = False) -> tuple[Workspace, np.ndarray]:
    """Workspace of a grid map: each 8-connected component of blocked cells is one obstacle.

    Parameters
    ----------
    blocked : numpy.ndarray
        bool ``[H, W]``.
    destroyable : bool
        Give every obstacle the type ``"map"`` (destroyable) instead of making it a wall.

    Returns
    -------
    (Workspace, numpy.ndarray)
        The workspace (bounds ``(0, 0, W, H)``, resolution 1) and the label image (obstacle id per
        cell, ``-1`` free) for :meth:`Grid.from_owner`.

    Examples
    --------
    >>> ws, labels = workspace_from_blocked(np.array([[True, False], [False, False]]), destroyable=True)
    >>> len(ws.obstacles), ws.obstacles[0].type, ws.obstacles[0].polygon.area
    (1, 'map', 1.0)
    """
    array = np.asarray(blocked, dtype=bool)
    if array.ndim != 2 or 0 in array.shape:
        raise ValueError(f"blocked: expected a non-empty 2-D array, got shape {array.shape}")
    labels, count = label_components(array)
    polygons = _component_polygons(labels, count)
    kind = MAP_TYPE if destroyable else None
    obstacles = tuple(Obstacle(i, polygon, kind, None) for i, polygon in enumerate(polygons))
    height, width = array.shape
    return Workspace((0.0, 0.0, float(width), float(height)), 1.0, 0.0, obstacles), labels


def grid_from_blocked(blocked: np.ndarray, *, destroyable: bool = False) -> Grid:
    """The :class:`Grid` of a grid map, obstacles = 8-connected components (no re-rasterising).

    Examples
    --------
    >>> g = grid_from_blocked(np.array([[True, False, True]]))
    >>> g.owner.tolist(), len(g.workspace.obstacles)
    ([[0, -1, 1]], 2)
    """
    workspace, labels = workspace_from_blocked(blocked, destroyable=destroyable)
    return Grid.from_owner(workspace, labels)


def read_map_workspace(path: PathLike, *, destroyable: bool = False) -> Workspace:
    """Read a ``.map`` as a :class:`Workspace` (see :func:`workspace_from_blocked`).

    Examples
    --------
    >>> import tempfile, os
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = os.path.join(d, "m.map")
    ...     write_map(p, np.array([[True, True], [False, False]]))
    ...     read_map_workspace(p).obstacles[0].polygon.bounds
    (0.0, 0.0, 2.0, 1.0)
    """
    return workspace_from_blocked(read_map(path), destroyable=destroyable)[0]


def read_map_grid(path: PathLike, *, destroyable: bool = False) -> Grid:
    """Read a ``.map`` straight into a :class:`Grid` (obstacles = 8-connected components).

    Examples
    --------
    >>> import tempfile, os
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = os.path.join(d, "m.map")
    ...     write_map(p, np.array([[True, False]]))
    ...     read_map_grid(p).blocked.tolist()
    [[True, False]]
    """
    return grid_from_blocked(read_map(path), destroyable=destroyable)


@dataclass(frozen=True)
class ScenarioEntry:
    """One line of a MovingAI ``.scen`` file.

    Examples
    --------
    >>> ScenarioEntry(0, "a.map", 8, 8, (0, 0), (3, 4), 5.0).goal
    (3, 4)
    """

    bucket: int
    map: str
    width: int
    height: int
    start: Cell
    goal: Cell
    optimal: float


def read_scen(path: PathLike) -> tuple[ScenarioEntry, ...]:
    """Read a MovingAI scenario (``version 1`` then ``bucket map w h sx sy gx gy optimal`` rows).

    Raises
    ------
    MapFormatError
        On a malformed line.

    Examples
    --------
    >>> import tempfile, os
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = os.path.join(d, "a.scen")
    ...     write_scen(p, [ScenarioEntry(1, "a.map", 4, 4, (0, 1), (2, 3), 2.828)])
    ...     read_scen(p)[0].start
    (0, 1)
    """
    entries: list[ScenarioEntry] = []
    for number, line in enumerate(_read_lines(path), start=1):
        if not line.strip():
            continue
        if number == 1 and line.split()[0].lower() == "version":
            continue
        words = line.split("\t") if "\t" in line else line.split()
        words = [w.strip() for w in words]
        if len(words) != 9:
            raise MapFormatError(
                path, number, f"expected 9 fields (bucket map w h sx sy gx gy optimal), got {len(words)}"
            )
        try:
            bucket, width, height, sx, sy, gx, gy = (int(words[i]) for i in (0, 2, 3, 4, 5, 6, 7))
            optimal = float(words[8])
        except ValueError:
            raise MapFormatError(path, number, f"non-numeric field in {line.strip()!r}") from None
        entries.append(ScenarioEntry(bucket, words[1], width, height, (sx, sy), (gx, gy), optimal))
    return tuple(entries)


def write_scen(path: PathLike, entries: Iterable[ScenarioEntry]) -> None:
    """Write a MovingAI scenario file (tab-separated, ``version 1`` header).

    Examples
    --------
    >>> import tempfile, os
    >>> with tempfile.TemporaryDirectory() as d:
    ...     write_scen(os.path.join(d, "a.scen"), [])
    """
    lines = ["version 1"]
    for e in entries:
        fields = (e.bucket, e.map, e.width, e.height, *e.start, *e.goal, f"{e.optimal:.8f}")
        lines.append("\t".join(str(f) for f in fields))
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")


@dataclass(frozen=True)
class LianTask:
    """A task in the LIAN XML format (the reference implementation's input).

    Attributes
    ----------
    blocked : numpy.ndarray
        bool ``[H, W]`` (``1`` in a ``<row>`` = blocked).
    start, goal : (x, y)
        From ``startx/starty`` and ``finishx/finishy``.
    alpha, delta, hweight : float, int, float or None
        ``anglelimit``, ``distance``, ``weight`` of ``<algorithm>`` when given.
    algorithm : Mapping[str, str]
        Every tag of ``<algorithm>`` as raw text.

    Examples
    --------
    >>> LianTask(np.zeros((1, 2), bool), (0, 0), (1, 0)).goal
    (1, 0)
    """

    blocked: np.ndarray
    start: Cell
    goal: Cell
    alpha: float | None = None
    delta: int | None = None
    hweight: float | None = None
    algorithm: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))


def _tag_lines(text: str, tag: str) -> list[int]:
    """1-based line numbers of every ``<tag`` opening in the text (ElementTree keeps none)."""
    return [text.count("\n", 0, m.start()) + 1 for m in re.finditer(rf"<{tag}[\s>/]", text)]


def read_lian_xml(path: PathLike) -> LianTask:
    """Read a LIAN XML task: ``<map>`` with ``width``, ``height``, ``startx``, ``starty``,
    ``finishx``, ``finishy`` and ``<grid>`` of ``<row>0 1 ...</row>``; optional ``<algorithm>``.

    Raises
    ------
    MapFormatError
        On malformed XML or missing / inconsistent fields (``path:line: message``).

    Examples
    --------
    >>> import tempfile, os
    >>> xml = ("<root><map><width>3</width><height>1</height><startx>0</startx><starty>0</starty>"
    ...        "<finishx>2</finishx><finishy>0</finishy><grid><row>0 1 0</row></grid></map>"
    ...        "<algorithm><anglelimit>30</anglelimit></algorithm></root>")
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = os.path.join(d, "t.xml")
    ...     _ = open(p, "w").write(xml)
    ...     t = read_lian_xml(p)
    >>> t.blocked.tolist(), t.start, t.goal, t.alpha
    ([[False, True, False]], (0, 0), (2, 0), 30.0)
    """
    # imported here: the XML parser costs ~10 ms to import, and only this reader needs it
    import xml.etree.ElementTree as ElementTree

    text = "\n".join(_read_lines(path))
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as error:
        raise MapFormatError(path, error.position[0], f"malformed XML: {error}") from None
    map_element = root if root.tag == "map" else root.find("map")
    map_line = (_tag_lines(text, "map") or [1])[0]
    if map_element is None:
        raise MapFormatError(path, 1, "no <map> element")

    def integer(tag: str) -> int:
        node = map_element.find(tag)
        if node is None or node.text is None:
            raise MapFormatError(path, map_line, f"<map> lacks <{tag}>")
        try:
            return int(node.text.strip())
        except ValueError:
            line = (_tag_lines(text, tag) or [map_line])[0]
            raise MapFormatError(path, line, f"<{tag}> must be an integer, got {node.text.strip()!r}") from None

    width, height = integer("width"), integer("height")
    if width <= 0 or height <= 0:
        raise MapFormatError(path, map_line, f"width and height must be positive, got {width}x{height}")
    start = (integer("startx"), integer("starty"))
    goal = (integer("finishx"), integer("finishy"))
    grid_element = map_element.find("grid")
    if grid_element is None:
        raise MapFormatError(path, map_line, "<map> lacks <grid>")
    rows = grid_element.findall("row")
    row_lines = _tag_lines(text, "row")
    if len(rows) != height:
        raise MapFormatError(
            path, (_tag_lines(text, "grid") or [map_line])[0], f"expected {height} <row> elements, found {len(rows)}"
        )
    blocked = np.zeros((height, width), dtype=bool)
    for y, row in enumerate(rows):
        line = row_lines[y] if y < len(row_lines) else map_line
        raw = (row.text or "").strip()
        values = raw.split() if any(ch.isspace() for ch in raw) else list(raw)
        if len(values) != width or any(v not in ("0", "1") for v in values):
            raise MapFormatError(path, line, f"row {y}: expected {width} values 0/1, got {raw[:40]!r}")
        blocked[y] = np.array(values) == "1"
    for name, (x, y) in (("start", start), ("finish", goal)):
        if not (0 <= x < width and 0 <= y < height):
            raise MapFormatError(path, map_line, f"{name} ({x}, {y}) lies outside the {width}x{height} grid")
    algorithm_element = root.find("algorithm")
    algorithm = {}
    if algorithm_element is not None:
        algorithm = {child.tag: (child.text or "").strip() for child in algorithm_element}

    def number(tag: str, kind: type) -> float | int | None:
        if tag not in algorithm:
            return None
        try:
            return kind(float(algorithm[tag])) if kind is int else kind(algorithm[tag])
        except ValueError:
            line = (_tag_lines(text, tag) or [map_line])[0]
            raise MapFormatError(path, line, f"<{tag}> must be a number, got {algorithm[tag]!r}") from None

    alpha = number("anglelimit", float)
    delta = number("distance", int)
    hweight = number("weight", float)
    return LianTask(
        blocked=blocked,
        start=start,
        goal=goal,
        alpha=None if alpha is None else float(alpha),
        delta=None if delta is None else int(delta),
        hweight=None if hweight is None else float(hweight),
        algorithm=MappingProxyType(algorithm),
    )
