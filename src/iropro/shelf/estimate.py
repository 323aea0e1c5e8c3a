"""tau_M from placed objects (thesis 6.2.3), in the shelf board's own frame.

Rows are groups of aligned x (depth) values, columns groups of aligned y (width) values, the
stack count is the highest level any object reaches, and a gap is touching or apart by the
majority of neighbouring pairs, judged against the objects' own size. Placements that are not
a shelf arrangement at all (off the board, interpenetrating, floating) are refused with the
object's name: guessing a grid around them would teach the wrong goal.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

from .arrangement import APART, TOUCHING, ObservedArrangement
from .config import BoardSettings, EstimationSettings


class PlacementError(ValueError):
    """A placement that is not part of a shelf arrangement; `objects` names the culprits."""

    def __init__(self, objects: Sequence[str], message: str):
        self.objects = tuple(objects)
        super().__init__(message)


@dataclass(frozen=True)
class Placement:
    """An object on the shelf: box centre and extents along the shelf axes (x depth, y width,
    z up, origin at the centre of the board's top), yaw relative to the board."""
    name: str
    position: Tuple[float, float, float]
    size: Tuple[float, float, float]
    yaw: float = 0.0

    @property
    def bottom(self) -> float:
        return self.position[2] - self.size[2] / 2.0

    @property
    def top(self) -> float:
        return self.position[2] + self.size[2] / 2.0

    def interval(self, axis: int) -> Tuple[float, float]:
        return (self.position[axis] - self.size[axis] / 2.0,
                self.position[axis] + self.size[axis] / 2.0)


class ShelfBoard:
    """The board's rectangle and its frame: origin at the top centre, x away from the robot
    (depth), y to its left (width), z up; `yaw` turns it about base z."""

    def __init__(self, center=(0.68, 0.45), size=(0.38, 0.24), top=-0.16, yaw=0.0,
                 thickness=0.02, frame="base"):
        self.center = (float(center[0]), float(center[1]))
        self.size = (float(size[0]), float(size[1]))
        self.top = float(top)
        self.yaw = float(yaw)
        self.thickness = float(thickness)
        self.frame = frame
        self._c, self._s = math.cos(self.yaw), math.sin(self.yaw)

    @classmethod
    def from_settings(cls, b: BoardSettings) -> "ShelfBoard":
        return cls(b.center, b.size, b.top, b.yaw, b.thickness)

    @property
    def half(self) -> Tuple[float, float]:
        return self.size[0] / 2.0, self.size[1] / 2.0

    def to_shelf(self, point) -> Tuple[float, float, float]:
        dx, dy = point[0] - self.center[0], point[1] - self.center[1]
        return (self._c * dx + self._s * dy, -self._s * dx + self._c * dy, point[2] - self.top)

    def to_base(self, point) -> Tuple[float, float, float]:
        x, y, z = point
        return (self.center[0] + self._c * x - self._s * y,
                self.center[1] + self._s * x + self._c * y, z + self.top)

    def placement(self, name: str, position, yaw: float, size) -> Placement:
        """A base-frame box (centre, yaw about z, extents along its own axes) in shelf terms.
        The footprint is taken as the box's extent along the shelf axes, so a cube turned by 90
        degrees still measures its size along the row."""
        rel = _wrap(yaw - self.yaw)
        c, s = abs(math.cos(rel)), abs(math.sin(rel))
        ex = c * size[0] + s * size[1]
        ey = s * size[0] + c * size[1]
        return Placement(name, self.to_shelf(position), (ex, ey, float(size[2])), rel)

    def overhang(self, p: Placement) -> Tuple[float, str]:
        """How far the footprint reaches past the board's edges, and which edge."""
        hx, hy = self.half
        worst, edge = 0.0, ""
        for amount, name in ((p.interval(0)[1] - hx, "back"), (-hx - p.interval(0)[0], "front"),
                             (p.interval(1)[1] - hy, "left"), (-hy - p.interval(1)[0], "right")):
            if amount > worst:
                worst, edge = amount, name
        return worst, edge

    def footprint_overlap(self, p: Placement) -> float:
        """Area of the object's footprint that lies over the board (m^2)."""
        hx, hy = self.half
        ox = min(p.interval(0)[1], hx) - max(p.interval(0)[0], -hx)
        oy = min(p.interval(1)[1], hy) - max(p.interval(1)[0], -hy)
        return max(ox, 0.0) * max(oy, 0.0)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@dataclass
class ShelfEstimate:
    """The result of one estimation: tau_M plus what the grid planner needs."""
    observed: ObservedArrangement
    placements: List[Placement]                      # in placement order (first = anchor)
    cells: Dict[str, Tuple[int, int, int]]           # name -> (row group, column group, level)
    row_centres: List[float] = field(default_factory=list)      # x of each row group, ascending
    column_centres: List[float] = field(default_factory=list)   # y of each column group
    row_votes: Tuple[int, int] = (0, 0)              # (touching, apart) neighbour pairs
    column_votes: Tuple[int, int] = (0, 0)
    row_spacing: Optional[float] = None              # mean centre distance of neighbour rows
    column_spacing: Optional[float] = None
    notes: List[str] = field(default_factory=list)   # e.g. a tied gap vote

    @property
    def anchor(self) -> Optional[Placement]:
        return self.placements[0] if self.placements else None

    @property
    def object_size(self) -> Optional[Tuple[float, float, float]]:
        if not self.placements:
            return None
        return tuple(_median([p.size[i] for p in self.placements]) for i in range(3))


def _median(values):
    v = sorted(values)
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


class ArrangementEstimator:
    """Placements -> ShelfEstimate. Tolerances are the ctor's; the board bounds "off the shelf"."""

    def __init__(self, board: ShelfBoard, settings: EstimationSettings = EstimationSettings()):
        self.board = board
        self.settings = settings

    def estimate(self, placements: Sequence[Placement]) -> ShelfEstimate:
        placements = list(placements)
        if not placements:
            return ShelfEstimate(ObservedArrangement(), [], {})
        self._check_each(placements)
        self._check_overlaps(placements)
        levels = self._levels(placements)
        rows, row_of = self._groups(placements, 0)
        cols, col_of = self._groups(placements, 1)
        cells = {p.name: (row_of[p.name], col_of[p.name], levels[p.name]) for p in placements}
        est = ShelfEstimate(ObservedArrangement(), placements, cells, rows, cols)
        row_gap, est.row_votes, est.row_spacing = self._gap(placements, cells, 0, rows, est)
        col_gap, est.column_votes, est.column_spacing = self._gap(placements, cells, 1, cols, est)
        est.observed = ObservedArrangement(len(rows), len(cols), max(levels.values()),
                                           row_gap if len(rows) >= 2 else None,
                                           col_gap if len(cols) >= 2 else None)
        return est

    # -- bad placements -----------------------------------------------------------------------
    def _check_each(self, placements):
        seen = set()
        tol = self.settings
        for p in placements:
            if p.name in seen:
                raise PlacementError([p.name], f"two placements are named '{p.name}'")
            seen.add(p.name)
            if not all(math.isfinite(v) for v in p.position + p.size):
                raise PlacementError([p.name], f"{p.name}: its pose or size is not a number")
            if min(p.size) <= 0:
                raise PlacementError([p.name], f"{p.name}: its size {p.size} is not positive")
            if self.board.footprint_overlap(p) <= 0:
                raise PlacementError([p.name], f"{p.name} is off the shelf board: its centre "
                                               f"(x {_cm(p.position[0])}, y {_cm(p.position[1])} "
                                               f"from the board's centre) is outside the "
                                               f"{_cm(self.board.size[0])} x "
                                               f"{_cm(self.board.size[1])} board")
            amount, edge = self.board.overhang(p)
            if amount > tol.edge_tolerance:
                raise PlacementError([p.name], f"{p.name} is off the shelf board: it hangs "
                                               f"{_cm(amount)} over the {edge} edge")
            if p.bottom < -tol.level_tolerance:
                raise PlacementError([p.name], f"{p.name} is {_cm(-p.bottom)} below the board's "
                                               f"top: it cannot stand on the shelf")

    def _check_overlaps(self, placements):
        tol = self.settings.overlap_tolerance
        for i, a in enumerate(placements):
            for b in placements[i + 1:]:
                depth = min(min(a.interval(k)[1], b.interval(k)[1]) -
                            max(a.interval(k)[0], b.interval(k)[0]) for k in range(3))
                if depth > tol:
                    raise PlacementError([a.name, b.name],
                                         f"{a.name} and {b.name} overlap by {_cm(depth)}: two "
                                         f"objects cannot share that space")

    def _levels(self, placements) -> Dict[str, int]:
        """Stack level of each object: 1 on the board, k+1 squarely on a level-k object."""
        tol = self.settings
        levels: Dict[str, int] = {}
        done: List[Placement] = []
        for p in sorted(placements, key=lambda q: q.bottom):
            if abs(p.bottom) <= tol.level_tolerance:
                levels[p.name] = 1
            else:
                # Touching neighbours may overlap by perception noise; a support overlaps more.
                under = [q for q in done if abs(q.top - p.bottom) <= tol.level_tolerance and
                         _overlap_1d(q.interval(0), p.interval(0)) > tol.overlap_tolerance and
                         _overlap_1d(q.interval(1), p.interval(1)) > tol.overlap_tolerance]
                if not under:
                    below = [q for q in done if q.top < p.bottom and
                             _overlap_1d(q.interval(0), p.interval(0)) > tol.overlap_tolerance and
                             _overlap_1d(q.interval(1), p.interval(1)) > tol.overlap_tolerance]
                    if below:
                        q = max(below, key=lambda o: o.top)
                        what = f"{_cm(p.bottom - q.top)} above {q.name}'s top"
                    else:
                        what = f"{_cm(p.bottom)} above the board with nothing under it"
                    raise PlacementError([p.name], f"{p.name} floats between levels: its bottom "
                                                   f"is {what}")
                support = max(under, key=lambda q: levels[q.name])
                off = math.hypot(p.position[0] - support.position[0],
                                 p.position[1] - support.position[1])
                if len(under) > 1 or off > tol.align_tolerance:
                    names = ", ".join(q.name for q in under)
                    raise PlacementError([p.name] + [q.name for q in under],
                                         f"{p.name} is not stacked squarely on one object "
                                         f"(it rests on {names}, {_cm(off)} off centre): a stack "
                                         f"is one object right on top of another")
                levels[p.name] = levels[support.name] + 1
            done.append(p)
        return levels

    # -- tau_M ---------------------------------------------------------------------------------
    def _groups(self, placements, axis) -> Tuple[List[float], Dict[str, int]]:
        """Aligned values along one axis: a new group starts where the next centre is further
        than align_tolerance from the current group's mean."""
        tol = self.settings.align_tolerance
        ordered = sorted(placements, key=lambda p: p.position[axis])
        groups: List[List[Placement]] = []
        for p in ordered:
            if (groups and abs(p.position[axis] - _mean(g.position[axis] for g in groups[-1]))
                    <= tol):
                groups[-1].append(p)
            else:
                groups.append([p])
        centres = [_mean(p.position[axis] for p in g) for g in groups]
        index = {p.name: i for i, g in enumerate(groups) for p in g}
        return centres, index

    def _gap(self, placements, cells, axis, centres, est):
        """Touching or apart along an axis, by majority over neighbouring pairs: objects in the
        same cross-row and level whose groups are next to each other. With no such pairs (an L
        or a diagonal), neighbouring group centres vote instead."""
        if len(centres) < 2:
            return None, (0, 0), None
        by_line: Dict[Tuple[int, int, int], Placement] = {}
        for p in placements:
            by_line[cells[p.name]] = p
        pairs = []
        for (r, c, l), p in by_line.items():
            nxt = (r + 1, c, l) if axis == 0 else (r, c + 1, l)
            if nxt in by_line:
                pairs.append((p, by_line[nxt]))
        touch = apart = 0
        distances = []
        if pairs:
            for a, b in pairs:
                d = abs(b.position[axis] - a.position[axis])
                distances.append(d)
                clearance = d - (a.size[axis] + b.size[axis]) / 2.0
                if clearance <= self.settings.touch_tolerance:
                    touch += 1
                else:
                    apart += 1
        else:
            size = _median([p.size[axis] for p in placements])
            for lo, hi in zip(centres, centres[1:]):
                distances.append(hi - lo)
                if hi - lo - size <= self.settings.touch_tolerance:
                    touch += 1
                else:
                    apart += 1
        spacing = _mean(distances)
        what = "rows" if axis == 0 else "columns"
        if touch == apart:
            est.notes.append(f"{what}: {touch} neighbouring pairs touch and {apart} do not; "
                             f"no majority, so both gaps stay possible")
            return None, (touch, apart), spacing
        return (TOUCHING if touch > apart else APART), (touch, apart), spacing


def _overlap_1d(a, b) -> float:
    return min(a[1], b[1]) - max(a[0], b[0])


def _mean(values) -> float:
    v = list(values)
    return sum(v) / len(v)


def _cm(metres: float) -> str:
    return f"{metres * 100:.1f} cm"
