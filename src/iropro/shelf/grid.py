"""Grid poses for a confirmed arrangement: where every object of the goal goes, in the order the
robot should place them (thesis 6.2.6: the robot completes the task relative to what was placed).

The grid is anchored at the first placed object. Along each axis it grows the way the
demonstration grew (or, with a single row/column shown, towards the side of the board with more
room); stacks grow up from the board. Neighbours are one object size apart when touching; when
apart, by the spacing the user demonstrated (if shown and `use_demonstrated_spacing`) or by the
configured clearance. "As many rows as fit" extends the rows to the board's edge.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

from .arrangement import APART, Arrangement, Bounds, TOUCHING
from .estimate import ShelfBoard, ShelfEstimate


class GridError(ValueError):
    """The arrangement cannot be built on this board from these placements."""


@dataclass(frozen=True)
class GridCell:
    row: int                              # index along depth, 0 = the anchor's row
    column: int                           # index along width, 0 = the anchor's column
    level: int                            # 1 = on the board
    position: Tuple[float, float, float]  # object centre, shelf frame
    yaw: float                            # relative to the board (the anchor's)
    occupied_by: str = ""                 # the placed object already there, if any


@dataclass
class GridPlan:
    arrangement: Arrangement
    rows: int
    columns: int
    stacks: int
    pitch: Tuple[float, float, float]
    object_size: Tuple[float, float, float]
    cells: List[GridCell] = field(default_factory=list)   # execution order
    fits: bool = True
    problems: List[str] = field(default_factory=list)     # why it does not fit (previews only)

    @property
    def to_place(self) -> List[GridCell]:
        return [c for c in self.cells if not c.occupied_by]


class GridPlanner:
    """Arrangement + estimate -> GridPlan on one board."""

    def __init__(self, board: ShelfBoard, clearance: float = 0.03,
                 use_demonstrated_spacing: bool = True, many_stacks: int = 5,
                 bounds: Bounds = Bounds(), edge_tolerance: float = 0.01,
                 align_tolerance: float = 0.02):
        if clearance <= 0:
            raise ValueError(f"clearance must be positive, got {clearance}")
        self.board = board
        self.clearance = clearance
        self.use_demonstrated_spacing = use_demonstrated_spacing
        self.many_stacks = many_stacks
        self.bounds = bounds
        self.edge_tolerance = edge_tolerance
        self.align_tolerance = align_tolerance

    def plan(self, arrangement: Arrangement, estimate: Optional[ShelfEstimate] = None,
             rows: Optional[int] = None, nominal_size=(0.066, 0.066, 0.05),
             check_fit: bool = True) -> GridPlan:
        """rows: an explicit number of rows for n = 2 (None = as many as fit). Without an estimate
        (nothing placed yet) the grid starts in the board's front right corner, for previews.
        check_fit=False returns a plan that may overhang (fits=False, problems say why)."""
        placed = estimate.placements if estimate is not None else []
        if placed:
            anchor = placed[0]
            size = estimate.object_size
            origin = (anchor.position[0], anchor.position[1])
            yaw = anchor.yaw
        else:
            size = tuple(float(v) for v in nominal_size)
            hx, hy = self.board.half
            origin = (-hx + size[0] / 2.0, -hy + size[1] / 2.0)
            yaw = 0.0
        problems: List[str] = []

        axes = []
        for axis, gap, count, noun in ((0, arrangement.row_gap, arrangement.rows, "rows"),
                                       (1, arrangement.column_gap, arrangement.columns, "columns")):
            pitch = self._pitch(axis, gap, size, estimate)
            shown = self._shown_offsets(axis, origin[axis], pitch, estimate)
            if axis == 0 and arrangement.rows == 2:
                want = rows
                if want is not None and want < max(2, len(shown)):
                    raise GridError(f"{want} rows asked for, but the arrangement has at least "
                                    f"{max(2, len(shown))}")
            else:
                want = count
            lo, hi, why = self._span(axis, origin[axis], pitch, size[axis], shown, want, noun)
            if why:
                if check_fit:
                    raise GridError(why)
                problems.append(why)
            axes.append((pitch, lo, hi))
        (px, rlo, rhi), (py, clo, chi) = axes
        stacks = arrangement.stacks
        if arrangement.stacks >= self.bounds.stacks:      # "five or more"
            shown = estimate.observed.stacks if estimate is not None else 0
            stacks = max(self.many_stacks, shown)
        pz = size[2]

        occupied = self._occupancy(estimate, origin, px, py, (rlo, rhi), (clo, chi), stacks,
                                   check_fit, problems)
        cells = []
        for level in range(1, stacks + 1):
            # Far rows first: the gripper then never passes over objects it has just set down.
            for r in sorted(range(rlo, rhi + 1), key=lambda k: -k * px):
                for c in sorted(range(clo, chi + 1), key=lambda k: (abs(k), k)):
                    pos = (origin[0] + r * px, origin[1] + c * py, (level - 0.5) * pz)
                    cells.append(GridCell(r, c, level, pos, yaw, occupied.get((r, c, level), "")))
        return GridPlan(arrangement, rhi - rlo + 1, chi - clo + 1, stacks, (px, py, pz), size,
                        cells, fits=not problems, problems=problems)

    # -- pieces --------------------------------------------------------------------------------
    def _pitch(self, axis, gap, size, estimate) -> float:
        if gap is None or gap == TOUCHING:
            return size[axis]
        if self.use_demonstrated_spacing and estimate is not None:
            obs_gap = estimate.observed.row_gap if axis == 0 else estimate.observed.column_gap
            spacing = estimate.row_spacing if axis == 0 else estimate.column_spacing
            if obs_gap == APART and spacing:
                return spacing
        return size[axis] + self.clearance

    def _shown_offsets(self, axis, origin, pitch, estimate) -> List[int]:
        if estimate is None or not estimate.placements:
            return [0]
        centres = estimate.row_centres if axis == 0 else estimate.column_centres
        return sorted({int(round((c - origin) / pitch)) for c in centres})

    def _span(self, axis, origin, pitch, extent, shown, count, noun):
        """Index range [lo, hi] along an axis and, if it cannot fit, why. count None = as many as
        fit in the direction the demonstration grew."""
        half = self.board.half[axis]
        tol = self.edge_tolerance

        def fits(k):
            c = origin + k * pitch
            return c - extent / 2.0 >= -half - tol and c + extent / 2.0 <= half + tol

        room_plus = half - origin
        room_minus = origin + half
        if min(shown) == 0 and max(shown) > 0:
            directions = [+1, -1]
        elif max(shown) == 0 and min(shown) < 0:
            directions = [-1, +1]
        else:
            directions = [+1, -1] if room_plus >= room_minus else [-1, +1]
        lo0, hi0 = min(shown), max(shown)
        if count is None:
            d = directions[0]
            lo, hi = lo0, hi0
            if d > 0:
                while fits(hi + 1):
                    hi += 1
            else:
                while fits(lo - 1):
                    lo -= 1
            if hi - lo + 1 < 2:
                d = directions[1]
                if d > 0:
                    while fits(hi + 1):
                        hi += 1
                else:
                    while fits(lo - 1):
                        lo -= 1
            if hi - lo + 1 < 2:
                return lo, lo + 1, (f"as many {noun} as fit: not even 2 fit on the board "
                                    f"({_cm(self.board.size[axis])}) at a pitch of {_cm(pitch)}")
            return lo, hi, ""
        if hi0 - lo0 + 1 > count:
            return lo0, hi0, (f"the placed objects span {hi0 - lo0 + 1} {noun} but the "
                              f"arrangement has {count}: fill the empty {noun[:-1]} or specify "
                              f"{hi0 - lo0 + 1}")
        for d in directions:
            lo, hi = (lo0, lo0 + count - 1) if d > 0 else (hi0 - count + 1, hi0)
            if fits(lo) and fits(hi):
                return lo, hi, ""
        d = directions[0]
        lo, hi = (lo0, lo0 + count - 1) if d > 0 else (hi0 - count + 1, hi0)
        need = count * pitch - (pitch - extent)
        return lo, hi, (f"{count} {noun} at a pitch of {_cm(pitch)} need {_cm(need)}, which "
                        f"does not fit on the board ({_cm(self.board.size[axis])}) from the "
                        f"first object")

    def _occupancy(self, estimate, origin, px, py, rows, cols, stacks, check_fit,
                   problems) -> Dict[Tuple[int, int, int], str]:
        out: Dict[Tuple[int, int, int], str] = {}
        if estimate is None:
            return out
        for p in estimate.placements:
            level = estimate.cells[p.name][2]
            r = int(round((p.position[0] - origin[0]) / px))
            c = int(round((p.position[1] - origin[1]) / py))
            off = max(abs(p.position[0] - origin[0] - r * px),
                      abs(p.position[1] - origin[1] - c * py))
            why = ""
            if not (rows[0] <= r <= rows[1] and cols[0] <= c <= cols[1] and level <= stacks):
                why = f"{p.name} is outside the arrangement's grid"
            elif off > self.align_tolerance:
                why = (f"{p.name} is {_cm(off)} from its grid cell: the placed objects are not "
                       f"on one grid at this spacing")
            if why:
                if check_fit:
                    raise GridError(why)
                problems.append(why)
                continue
            out[(r, c, level)] = p.name
        return out


def _cm(metres: float) -> str:
    return f"{metres * 100:.1f} cm"
