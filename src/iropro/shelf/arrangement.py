"""Shelf arrangements tau = (n, m, s, d^n, d^m) and the finite set the inference ranks (thesis
6.2.2).

The set is bounded as in thesis 6.2.3: n in {1, 2} where 2 means "as many rows as fit", m in
1..7, s in 1..5 where 5 is the ">4" column of table 6.2 ("five or more"), gaps touching (0) or
apart (1). A gap only means something when there are two rows (columns) to have a gap between, so
an arrangement with one row carries no row gap (None): (1, 3, 1, None, 0) is one arrangement, not
two that differ in an invisible value. That keeps equal-looking proposals out of the top four.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator, Optional, Tuple

ROWS, COLUMNS, STACKS, ROW_GAP, COLUMN_GAP = "rows", "columns", "stacks", "row_gap", "column_gap"
PARAMETERS = (ROWS, COLUMNS, STACKS, ROW_GAP, COLUMN_GAP)
SYMBOLS = {ROWS: "n", COLUMNS: "m", STACKS: "s", ROW_GAP: "d^n", COLUMN_GAP: "d^m"}
ALIASES = {"n": ROWS, "m": COLUMNS, "s": STACKS, "dn": ROW_GAP, "d^n": ROW_GAP,
           "dm": COLUMN_GAP, "d^m": COLUMN_GAP, "row": ROWS, "column": COLUMNS, "stack": STACKS}

TOUCHING, APART = 0, 1
MANY_ROWS = 2          # n = 2: as many rows as fit on the board
MANY_STACKS = 5        # s = 5: five or more (table 6.2's ">4")


class ArrangementError(ValueError):
    """A parameter name or value outside the model (m = 9, a gap of 2, ...)."""


@dataclass(frozen=True)
class Bounds:
    """Upper bounds of n, m, s (lower bounds are 1); gaps are always 0 or 1."""
    rows: int = MANY_ROWS
    columns: int = 7
    stacks: int = MANY_STACKS

    def limit(self, parameter: str) -> Tuple[int, int]:
        if parameter == ROWS:
            return 1, self.rows
        if parameter == COLUMNS:
            return 1, self.columns
        if parameter == STACKS:
            return 1, self.stacks
        return TOUCHING, APART


def parameter_name(name: str) -> str:
    """The canonical parameter name for what a user or a service typed (n, columns, dm, ...)."""
    key = str(name).strip().lower()
    key = ALIASES.get(key, key)
    if key not in PARAMETERS:
        raise ArrangementError(f"unknown shelf parameter '{name}' (one of: "
                               f"{', '.join(PARAMETERS)}, or n, m, s, dn, dm)")
    return key


def check_value(parameter: str, value, bounds: Bounds = Bounds()) -> int:
    """The value as an int if the model allows it, else an ArrangementError saying the range."""
    parameter = parameter_name(parameter)
    if isinstance(value, bool) or not float(value).is_integer():
        raise ArrangementError(f"{parameter} must be a whole number, got {value!r}")
    value = int(value)
    lo, hi = bounds.limit(parameter)
    if not lo <= value <= hi:
        what = {ROWS: " (2 = as many rows as fit)", STACKS: " (5 = five or more)",
                ROW_GAP: " (0 = touching, 1 = apart)", COLUMN_GAP: " (0 = touching, 1 = apart)"}
        raise ArrangementError(f"{parameter} ({SYMBOLS[parameter]}) must be {lo}..{hi}"
                               f"{what.get(parameter, '')}, got {value}")
    return value


@dataclass(frozen=True, order=True)
class Arrangement:
    """One grid goal. Ordering is the tie-break of the ranking: smaller values first (n, m, s,
    then gaps, touching before apart), as thesis 6.2.3 asks for equal posteriors."""
    rows: int
    columns: int
    stacks: int
    row_gap: Optional[int] = None
    column_gap: Optional[int] = None

    def __post_init__(self):
        # Gaps without a partner row/column are dropped, so equal goals compare equal.
        if self.rows == 1:
            object.__setattr__(self, "row_gap", None)
        if self.columns == 1:
            object.__setattr__(self, "column_gap", None)

    def key(self) -> Tuple[int, int, int, int, int]:
        return (self.rows, self.columns, self.stacks,
                -1 if self.row_gap is None else self.row_gap,
                -1 if self.column_gap is None else self.column_gap)

    def value(self, parameter: str) -> Optional[int]:
        return getattr(self, parameter_name(parameter))

    def as_tuple(self):
        return (self.rows, self.columns, self.stacks, self.row_gap, self.column_gap)

    @classmethod
    def of(cls, values, bounds: Bounds = Bounds()) -> "Arrangement":
        """From (n, m, s, dn, dm); gaps may be None/omitted where irrelevant. Checked."""
        values = list(values) + [None] * (5 - len(values))
        if len(values) != 5:
            raise ArrangementError(f"an arrangement has 5 values (n, m, s, dn, dm), got {values}")
        n, m, s = (check_value(p, v, bounds) for p, v in zip(PARAMETERS[:3], values[:3]))
        gaps = []
        for p, v, count in ((ROW_GAP, values[3], n), (COLUMN_GAP, values[4], m)):
            if v is None or count == 1:
                if v is None and count > 1:
                    raise ArrangementError(f"{p} is needed when there are {count} "
                                           f"{'rows' if p == ROW_GAP else 'columns'}")
                gaps.append(None)
            else:
                gaps.append(check_value(p, v, bounds))
        return cls(n, m, s, gaps[0], gaps[1])

    def describe(self, bounds: Bounds = Bounds()) -> str:
        """Plain words for a panel: 'as many rows as fit x 3 columns x 1 stack, rows touching,
        columns apart'. The top stack value reads "or more" (table 6.2's ">4")."""
        rows = "1 row" if self.rows == 1 else "as many rows as fit"
        cols = f"{self.columns} column" + ("s" if self.columns > 1 else "")
        stacks = f"{self.stacks}+ stacks" if self.stacks >= bounds.stacks > 1 else \
            f"{self.stacks} stack" + ("s" if self.stacks > 1 else "")
        parts = [f"{rows} x {cols} x {stacks}"]
        if self.row_gap is not None:
            parts.append("rows " + ("touching" if self.row_gap == TOUCHING else "apart"))
        if self.column_gap is not None:
            parts.append("columns " + ("touching" if self.column_gap == TOUCHING else "apart"))
        return ", ".join(parts)

    def short(self) -> str:
        """Compact form for tables and plots: (2,3,1,0,-)."""
        return "(" + ",".join("-" if v is None else str(v) for v in self.as_tuple()) + ")"


def enumerate_arrangements(bounds: Bounds = Bounds()) -> Iterator[Arrangement]:
    """Every arrangement of the bounded model, in tie-break order (smallest first)."""
    for n in range(1, bounds.rows + 1):
        for m in range(1, bounds.columns + 1):
            for s in range(1, bounds.stacks + 1):
                for dn in ((None,) if n == 1 else (TOUCHING, APART)):
                    for dm in ((None,) if m == 1 else (TOUCHING, APART)):
                        yield Arrangement(n, m, s, dn, dm)


@dataclass(frozen=True)
class ObservedArrangement:
    """tau_M: what the placed objects show so far (thesis 6.2.3).

    rows, columns, stacks are counts as seen (columns may exceed the model's bound, which the
    posterior then reports); a gap is None when there is nothing to compare (fewer than two rows or
    columns) or when the votes tie. Empty shelf: (0, 0, 0, None, None)."""
    rows: int = 0
    columns: int = 0
    stacks: int = 0
    row_gap: Optional[int] = None
    column_gap: Optional[int] = None

    def capped(self, bounds: Bounds = Bounds()) -> "ObservedArrangement":
        """Rows beyond 2 are "as many as fit" (n = 2); stacks beyond the bound are "or more".
        Columns are not capped: eight columns exceed every arrangement of the model."""
        return ObservedArrangement(min(self.rows, bounds.rows), self.columns,
                                   min(self.stacks, bounds.stacks), self.row_gap, self.column_gap)

    def short(self) -> str:
        return "(" + ",".join("-" if v is None else str(v) for v in
                              (self.rows, self.columns, self.stacks, self.row_gap,
                               self.column_gap)) + ")"
