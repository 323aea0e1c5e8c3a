"""Simulated scenes: which objects stand where, read from YAML (format: docs/SCENES.md).

A scene is checked completely before anything is placed, so a bad file changes nothing in a
running simulator, and every complaint names the entry, the field and the line.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

from .. import yamlio

ENTRY_FIELDS = {"name", "type", "at", "x", "y", "on", "yaw"}
BOARD_FIELDS = {"name", "center", "size", "thickness", "yaw"}
SUPPLY_FIELDS = {"type", "at", "x", "y", "count", "prefix"}
TOP_FIELDS = {"objects", "boards", "supply"}
# Gaps that placement leaves so that nothing starts in contact-penetration (metres).
DROP_GAP = 0.0005
# Footprints may touch; they overlap when they intersect deeper than this (metres).
OVERLAP_SLACK = 0.001


@dataclass(frozen=True)
class PlacedObject:
    """An object as the scene places it: box centre and yaw in `base`."""
    name: str
    type: str
    position: Tuple[float, float, float]
    yaw: float
    size: Tuple[float, float, float]
    support: str                     # 'table', a position name, or the object below
    line: Optional[int] = None

    def corners(self) -> List[Tuple[float, float]]:
        """The footprint's corners in x-y."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        hx, hy = self.size[0] / 2.0, self.size[1] / 2.0
        x, y = self.position[0], self.position[1]
        return [(x + c * dx - s * dy, y + s * dx + c * dy)
                for dx, dy in ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))]

    @property
    def bottom(self) -> float:
        return self.position[2] - self.size[2] / 2.0

    @property
    def top(self) -> float:
        return self.position[2] + self.size[2] / 2.0


@dataclass(frozen=True)
class Board:
    """A fixed plank lying on the table (a shelf board): objects placed over it rest on it."""
    name: str
    center: Tuple[float, float]
    size: Tuple[float, float]        # x, y extent (in the board's yaw)
    thickness: float
    yaw: float
    bottom: float                    # the table top it lies on

    @property
    def top(self) -> float:
        return self.bottom + self.thickness

    def local(self, x: float, y: float) -> Tuple[float, float]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = x - self.center[0], y - self.center[1]
        return c * dx + s * dy, -s * dx + c * dy

    def covers(self, x: float, y: float, slack: float = 0.0) -> bool:
        u, v = self.local(x, y)
        return abs(u) <= self.size[0] / 2.0 + slack and abs(v) <= self.size[1] / 2.0 + slack


@dataclass(frozen=True)
class Supply:
    """Where objects are fed: while objects are left, a new one appears at the spot as soon as
    the previous one has been taken away (the thesis's "always picked up from the same
    location", 6.2.6). The first one stands there when the scene loads."""
    type: str
    position: Tuple[float, float, float]    # box centre of an object standing at the spot
    size: Tuple[float, float, float]
    count: int                              # objects fed in all, the first included
    prefix: str

    def name(self, k: int) -> str:
        """The k-th object fed (1-based)."""
        return f"{self.prefix}{k}"


class Scene:
    def __init__(self, objects: Sequence[PlacedObject], source="<scene>",
                 boards: Sequence[Board] = (), supply: Optional[Supply] = None):
        self.objects = list(objects)
        self.source = source
        self.boards = list(boards)
        self.supply = supply

    def __iter__(self):
        return iter(self.objects)

    def __len__(self):
        return len(self.objects)

    def names(self):
        return [o.name for o in self.objects]


def load_file(path, cell) -> Scene:
    return parse(yamlio.load_file(path), cell)


def load_text(text, cell, source="<scene>") -> Scene:
    return parse(yamlio.load_text(text, source), cell)


def parse(doc: yamlio.YamlDoc, cell) -> Scene:
    data = doc.data
    if data == {} or data is None:
        return Scene([], doc.source)
    if not isinstance(data, dict):
        raise doc.error("", "a scene file must be a mapping with an 'objects' list")
    for key in data:
        if key not in TOP_FIELDS:
            raise doc.error(str(key),
                            f"unknown field (a scene has: {', '.join(sorted(TOP_FIELDS))})")
    raw = data.get("objects") or []
    if not isinstance(raw, list):
        raise doc.error("objects", "must be a list of objects (each '- name: ...')")
    boards = _boards(doc, data.get("boards") or [], cell)

    entries: Dict[str, Tuple[int, dict]] = {}
    for i, entry in enumerate(raw):
        f = f"objects[{i}]"
        if not isinstance(entry, dict):
            raise doc.error(f, f"must be a mapping with name and type, got {entry!r}")
        name = entry.get("name")
        label = f"{f} ({name})" if isinstance(name, str) else f
        for key in entry:
            if key not in ENTRY_FIELDS:
                raise doc.error(f"{f}.{key}", f"object '{name}': unknown field '{key}' "
                                              f"(known: {', '.join(sorted(ENTRY_FIELDS))})")
        if not isinstance(name, str) or not name.strip():
            raise doc.error(f"{f}.name", f"{label}: every object needs a name (a string)")
        if name in entries:
            first = doc.line(f"objects[{entries[name][0]}]")
            raise doc.error(f"{f}.name", f"object '{name}': the name is used twice "
                                         f"(first at line {first})")
        if name in cell.positions:
            raise doc.error(f"{f}.name", f"object '{name}': the name is a table position")
        kind = entry.get("type")
        if kind not in cell.object_types:
            raise doc.error(f"{f}.type", f"object '{name}': unknown type {kind!r} "
                                         f"(known: {', '.join(cell.object_types)})")
        where = [k for k in ("at", "on") if k in entry]
        if "x" in entry or "y" in entry:
            where.append("x/y")
        if len(where) != 1:
            raise doc.error(f, f"object '{name}': give exactly one of 'at: <position>', "
                               "'on: <object>' or 'x:' and 'y:' "
                               f"(got {', '.join(where) or 'none'})")
        entries[name] = (i, entry)

    placed: Dict[str, PlacedObject] = {}

    def place(name, chain=()):
        if name in placed:
            return placed[name]
        i, entry = entries[name]
        f = f"objects[{i}]"
        line = doc.line(f)
        kind = entry["type"]
        size = cell.object_types[kind].size
        yaw = _number(doc, entry.get("yaw", 0.0), f"{f}.yaw", name)
        if "on" in entry:
            support_name = entry["on"]
            if support_name not in entries:
                raise doc.error(f"{f}.on", f"object '{name}' is on a missing support "
                                           f"{support_name!r} "
                                           "(no object of that name in the scene)")
            if support_name == name or support_name in chain:
                raise doc.error(f"{f}.on", f"object '{name}': the 'on' chain loops back "
                                           f"({' -> '.join(chain + (name, support_name))})")
            below = place(support_name, chain + (name,))
            # Physics, not a task's rules: anything stands on a flat top, nothing on a gable.
            if "flat" not in cell.object_types[below.type].properties:
                raise doc.error(f"{f}.on", f"object '{name}' cannot stand on '{support_name}': "
                                           f"a {below.type} has no flat top")
            if "yaw" not in entry:
                yaw = below.yaw
            position = (below.position[0], below.position[1], below.top + DROP_GAP + size[2] / 2.0)
            support = support_name
        else:
            if "at" in entry:
                pos_name = entry["at"]
                if pos_name not in cell.positions:
                    raise doc.error(f"{f}.at", f"object '{name}': unknown table position "
                                               f"{pos_name!r} (known: {', '.join(cell.positions)})")
                x, y = cell.positions[pos_name]
                support = pos_name
            else:
                for k in ("x", "y"):
                    if k not in entry:
                        raise doc.error(f, f"object '{name}': '{k}' is missing "
                                           "(x and y go together)")
                x = _number(doc, entry["x"], f"{f}.x", name)
                y = _number(doc, entry["y"], f"{f}.y", name)
                support = "table"
            floor = cell.table.height
            board = _board_under(doc, f, name, x, y, yaw, size, boards)
            if board is not None:
                if "at" in entry:
                    raise doc.error(f"{f}.at", f"object '{name}': table position {pos_name} is "
                                               f"under board '{board.name}'")
                floor, support = board.top, board.name
            position = (x, y, floor + DROP_GAP + size[2] / 2.0)
        obj = PlacedObject(name, kind, position, yaw, size, support, line)
        if "on" not in entry:
            _check_on_table(doc, f, obj, cell)
        placed[name] = obj
        return obj

    for name in entries:
        place(name)

    objects = [placed[n] for n in entries]      # file order
    supply = _supply(doc, data.get("supply"), cell, boards, objects, set(entries))
    for a_i, a in enumerate(objects):
        for b in objects[a_i + 1:]:
            if _overlap(a, b):
                first, second = (a, b) if (a.line or 0) <= (b.line or 0) else (b, a)
                i = entries[second.name][0]
                raise doc.error(f"objects[{i}]", f"object '{second.name}' overlaps object "
                                                 f"'{first.name}' (line {first.line})")
    return Scene(objects, doc.source, boards, supply)


def _boards(doc, raw, cell) -> List[Board]:
    if not isinstance(raw, list):
        raise doc.error("boards", "must be a list of boards (each '- name: ...')")
    out: List[Board] = []
    for i, b in enumerate(raw):
        f = f"boards[{i}]"
        if not isinstance(b, dict):
            raise doc.error(f, f"must be a mapping with name, center, size, thickness, got {b!r}")
        name = b.get("name")
        for key in b:
            if key not in BOARD_FIELDS:
                raise doc.error(f"{f}.{key}", f"board '{name}': unknown field '{key}' "
                                              f"(known: {', '.join(sorted(BOARD_FIELDS))})")
        if not isinstance(name, str) or not name.strip():
            raise doc.error(f"{f}.name", "every board needs a name (a string)")
        if name in cell.positions or any(o.name == name for o in out):
            raise doc.error(f"{f}.name", f"board '{name}': the name is taken")
        for key in ("center", "size", "thickness"):
            if key not in b:
                raise doc.error(f"{f}.{key}" if key != "center" else f, f"board '{name}': "
                                                                        f"'{key}' is missing")
        center = _pair(doc, b["center"], f"{f}.center", name)
        size = _pair(doc, b["size"], f"{f}.size", name)
        if min(size) <= 0:
            raise doc.error(f"{f}.size", f"board '{name}': sizes must be positive, got {size}")
        thickness = _number(doc, b["thickness"], f"{f}.thickness", name)
        if thickness <= 0:
            raise doc.error(f"{f}.thickness", f"board '{name}': must be positive, got {thickness}")
        yaw = _number(doc, b.get("yaw", 0.0), f"{f}.yaw", name)
        board = Board(name, center, size, thickness, yaw, cell.table.height)
        corners = PlacedObject(name, "board", (center[0], center[1], 0.0), yaw,
                               (size[0], size[1], thickness), "table")
        _check_on_table(doc, f, corners, cell, what="board")
        out.append(board)
    return out


def _pair(doc, value, field, name):
    if not isinstance(value, list) or len(value) != 2:
        raise doc.error(field, f"board '{name}': must be a list of 2 numbers, got {value!r}")
    return tuple(_number(doc, v, f"{field}[{k}]", name) for k, v in enumerate(value))


def _board_under(doc, field, name, x, y, yaw, size, boards) -> Optional[Board]:
    """The board an object at x, y stands on (None: the table); one across an edge is refused."""
    probe = PlacedObject(name, "", (x, y, 0.0), yaw, size, "")
    for b in boards:
        inside = [b.covers(cx, cy, 1e-6) for cx, cy in probe.corners()]
        if all(inside):
            return b
        if any(inside) or b.covers(x, y):
            raise doc.error(field, f"object '{name}' stands across the edge of board "
                                   f"'{b.name}': put it wholly on the board or wholly off it")
    return None


def _supply(doc, raw, cell, boards, objects, names) -> Optional[Supply]:
    if raw is None:
        return None
    f = "supply"
    if not isinstance(raw, dict):
        raise doc.error(f, f"must be a mapping with type, at (or x, y) and count, got {raw!r}")
    for key in raw:
        if key not in SUPPLY_FIELDS:
            raise doc.error(f"{f}.{key}", f"unknown field '{key}' "
                                          f"(known: {', '.join(sorted(SUPPLY_FIELDS))})")
    kind = raw.get("type")
    if kind not in cell.object_types:
        raise doc.error(f"{f}.type", f"unknown type {kind!r} "
                                     f"(known: {', '.join(cell.object_types)})")
    where = [k for k in ("at",) if k in raw] + (["x/y"] if ("x" in raw or "y" in raw) else [])
    if len(where) != 1:
        raise doc.error(f, "give exactly one of 'at: <position>' or 'x:' and 'y:'")
    if "at" in raw:
        if raw["at"] not in cell.positions:
            raise doc.error(f"{f}.at", f"unknown table position {raw['at']!r} "
                                       f"(known: {', '.join(cell.positions)})")
        x, y = cell.positions[raw["at"]]
    else:
        if "x" not in raw or "y" not in raw:
            raise doc.error(f, "x and y go together")
        x = _number(doc, raw["x"], f"{f}.x", "supply")
        y = _number(doc, raw["y"], f"{f}.y", "supply")
    count = raw.get("count", 1)
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise doc.error(f"{f}.count", f"count must be a whole number >= 1, got {count!r}")
    prefix = raw.get("prefix", kind)
    if not isinstance(prefix, str) or not prefix.strip() or not prefix[0].isalpha():
        raise doc.error(f"{f}.prefix", f"prefix must be a word, got {prefix!r}")
    size = tuple(cell.object_types[kind].size)
    probe = PlacedObject(f"{prefix}1", kind, (x, y, cell.table.height + DROP_GAP + size[2] / 2.0),
                         0.0, size, "table")
    _check_on_table(doc, f, probe, cell)
    for b in boards:
        if any(b.covers(cx, cy) for cx, cy in probe.corners()):
            raise doc.error(f, f"the spot is on board '{b.name}'; feed objects from "
                               f"the table")
    for k in range(1, count + 1):
        if f"{prefix}{k}" in names:
            raise doc.error(f"{f}.prefix", f"'{prefix}{k}' (the name of fed object "
                                           f"{k}) is already an object of the scene")
    for o in objects:
        if _overlap(o, probe):
            raise doc.error(f, f"object '{o.name}' (line {o.line}) stands on the "
                               f"supply spot")
    return Supply(kind, probe.position, size, count, prefix)


def _number(doc, value, field, name):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise doc.error(field, f"object '{name}': must be a number, got {value!r}")
    return float(value)


def _check_on_table(doc, field, obj: PlacedObject, cell, what="object"):
    t = cell.table
    x0, x1 = t.center[0] - t.size[0] / 2.0, t.center[0] + t.size[0] / 2.0
    y0, y1 = t.center[1] - t.size[1] / 2.0, t.center[1] + t.size[1] / 2.0
    for cx, cy in obj.corners():
        if not (x0 <= cx <= x1 and y0 <= cy <= y1):
            raise doc.error(field, f"{what} '{obj.name}' is off the table: its corner "
                                   f"({cx:.3f}, {cy:.3f}) lies outside x {x0:.2f}..{x1:.2f}, "
                                   f"y {y0:.2f}..{y1:.2f}")


def _overlap(a: PlacedObject, b: PlacedObject) -> bool:
    """Do two boxes share volume? z intervals, then the footprints (separating axes)."""
    if min(a.top, b.top) - max(a.bottom, b.bottom) <= OVERLAP_SLACK:
        return False
    pa, pb = a.corners(), b.corners()
    for poly in (pa, pb):
        for k in range(4):
            (x1, y1), (x2, y2) = poly[k], poly[(k + 1) % 4]
            nx, ny = y2 - y1, x1 - x2
            norm = math.hypot(nx, ny)
            nx, ny = nx / norm, ny / norm
            da = [nx * x + ny * y for x, y in pa]
            db = [nx * x + ny * y for x, y in pb]
            if min(max(da), max(db)) - max(min(da), min(db)) <= OVERLAP_SLACK:
                return False
    return True
