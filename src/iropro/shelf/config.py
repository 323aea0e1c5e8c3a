"""config/shelf.yaml: the model's bounds and priors, estimation tolerances, the shelf board, and
the strategy-study settings, checked field by field (a bad file is refused with file:line: field).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Optional, Tuple

from iropro import package_path, yamlio

from .arrangement import Arrangement, ArrangementError, Bounds

DEFAULT_PATH = package_path("config", "shelf.yaml")


@dataclass(frozen=True)
class PriorTable:
    """The numbers P(tau) is built from; see ArrangementPrior for how."""
    columns_by_stacks: Tuple[Tuple[float, ...], ...]   # percent, [m-1][s-1]
    zero_cell: float                                   # percent for a printed 0% cell
    rows: Tuple[float, float]                          # P(n=1), P(n=2)
    row_gap: Tuple[float, float]                       # P(touching), P(apart)
    column_gap: Tuple[float, float]


@dataclass(frozen=True)
class EstimationSettings:
    align_tolerance: float = 0.02
    touch_tolerance: float = 0.012
    level_tolerance: float = 0.012
    overlap_tolerance: float = 0.008
    edge_tolerance: float = 0.01


@dataclass(frozen=True)
class BoardSettings:
    center: Tuple[float, float] = (0.68, 0.45)
    yaw: float = 0.0
    size: Tuple[float, float] = (0.38, 0.24)
    thickness: float = 0.02
    top: float = -0.16
    clearance: float = 0.03
    use_demonstrated_spacing: bool = True
    many_stacks: int = 5
    preview_object_size: Tuple[float, float, float] = (0.066, 0.066, 0.05)


@dataclass(frozen=True)
class StudySettings:
    rows_fit: int = 2
    object_size: Tuple[float, float, float] = (0.066, 0.066, 0.05)
    examples: Tuple[Arrangement, ...] = ()


@dataclass(frozen=True)
class ShelfConfig:
    source: str
    bounds: Bounds
    prior: PriorTable
    apart_share: float
    estimation: EstimationSettings
    board: BoardSettings
    study: StudySettings = field(default_factory=StudySettings)

    def with_board(self, **changes) -> "ShelfConfig":
        return replace(self, board=replace(self.board, **changes))


def load(path: Optional[str] = None) -> ShelfConfig:
    return parse(yamlio.load_file(path or DEFAULT_PATH))


def load_text(text: str, source: str = "<shelf config>") -> ShelfConfig:
    return parse(yamlio.load_text(text, source))


# --------------------------------------------------------------------------------------------
def _section(doc, key):
    d = doc.data
    if not isinstance(d, dict):
        raise doc.error("", "the shelf config must be a mapping")
    if key not in d:
        raise doc.error(key, "missing section")
    if not isinstance(d[key], dict):
        raise doc.error(key, f"must be a mapping, got {type(d[key]).__name__}")
    return d[key]


def _value(doc, section, data, key):
    if key not in data:
        raise doc.error(f"{section}.{key}", "missing field")
    return data[key]


def _number(doc, value, field_name, lo=None, hi=None, positive=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise doc.error(field_name, f"must be a number, got {value!r}")
    if positive and value <= 0:
        raise doc.error(field_name, f"must be positive, got {value}")
    if lo is not None and value < lo:
        raise doc.error(field_name, f"must be at least {lo}, got {value}")
    if hi is not None and value > hi:
        raise doc.error(field_name, f"must be at most {hi}, got {value}")
    return float(value)


def _integer(doc, value, field_name, lo, hi):
    if isinstance(value, bool) or not isinstance(value, int):
        raise doc.error(field_name, f"must be a whole number, got {value!r}")
    if not lo <= value <= hi:
        raise doc.error(field_name, f"must be {lo}..{hi}, got {value}")
    return value


def _vector(doc, value, field_name, n, **kw):
    if not isinstance(value, list) or len(value) != n:
        raise doc.error(field_name, f"must be a list of {n} numbers, got {value!r}")
    return tuple(_number(doc, v, f"{field_name}[{i}]", **kw) for i, v in enumerate(value))


def _distribution(doc, value, field_name):
    probs = _vector(doc, value, field_name, 2, lo=0.0)
    if abs(sum(probs) - 1.0) > 1e-6:
        raise doc.error(field_name, f"must add up to 1, got {sum(probs):g}")
    if min(probs) <= 0:
        raise doc.error(field_name, "both values need a positive probability, else one value "
                                    "could never be taught")
    return probs


def parse(doc: yamlio.YamlDoc) -> ShelfConfig:
    b = _section(doc, "bounds")
    bounds = Bounds(rows=int(_integer(doc, _value(doc, "bounds", b, "rows"), "bounds.rows", 2, 2)),
                    columns=_integer(doc, _value(doc, "bounds", b, "columns"), "bounds.columns",
                                     1, 20),
                    stacks=_integer(doc, _value(doc, "bounds", b, "stacks"), "bounds.stacks",
                                    1, 20))

    p = _section(doc, "prior")
    table = _value(doc, "prior", p, "columns_by_stacks")
    f = "prior.columns_by_stacks"
    if not isinstance(table, list) or len(table) != bounds.columns:
        raise doc.error(f, f"needs one line per number of columns (1..{bounds.columns}), got "
                           f"{len(table) if isinstance(table, list) else table!r}")
    rows = tuple(_vector(doc, line, f"{f}[{i}]", bounds.stacks, lo=0.0)
                 for i, line in enumerate(table))
    total = sum(sum(r) for r in rows)
    if total <= 0:
        raise doc.error(f, "the table is all zeros")
    prior = PriorTable(rows,
                       _number(doc, _value(doc, "prior", p, "zero_cell"), "prior.zero_cell",
                               positive=True),
                       _distribution(doc, _value(doc, "prior", p, "rows"), "prior.rows"),
                       _distribution(doc, _value(doc, "prior", p, "row_gap"), "prior.row_gap"),
                       _distribution(doc, _value(doc, "prior", p, "column_gap"),
                                     "prior.column_gap"))

    d = _section(doc, "dataset")
    apart = _number(doc, _value(doc, "dataset", d, "apart_share"), "dataset.apart_share",
                    lo=0.0, hi=1.0)

    e = _section(doc, "estimation")
    est = EstimationSettings(**{
        k: _number(doc, _value(doc, "estimation", e, k), f"estimation.{k}", positive=True)
        for k in ("align_tolerance", "touch_tolerance", "level_tolerance", "overlap_tolerance",
                  "edge_tolerance")})

    g = _section(doc, "board")
    use_demo = _value(doc, "board", g, "use_demonstrated_spacing")
    if not isinstance(use_demo, bool):
        raise doc.error("board.use_demonstrated_spacing",
                        f"must be true or false, got {use_demo!r}")
    board = BoardSettings(
        center=_vector(doc, _value(doc, "board", g, "center"), "board.center", 2),
        yaw=_number(doc, _value(doc, "board", g, "yaw"), "board.yaw", lo=-math.pi, hi=math.pi),
        size=_vector(doc, _value(doc, "board", g, "size"), "board.size", 2, positive=True),
        thickness=_number(doc, _value(doc, "board", g, "thickness"), "board.thickness", lo=0.0),
        top=_number(doc, _value(doc, "board", g, "top"), "board.top"),
        clearance=_number(doc, _value(doc, "board", g, "clearance"), "board.clearance",
                          positive=True),
        use_demonstrated_spacing=use_demo,
        many_stacks=_integer(doc, _value(doc, "board", g, "many_stacks"), "board.many_stacks",
                             bounds.stacks, 50),
        preview_object_size=_vector(doc, _value(doc, "board", g, "preview_object_size"),
                                    "board.preview_object_size", 3, positive=True))

    s = _section(doc, "study")
    examples = _value(doc, "study", s, "examples")
    if not isinstance(examples, list):
        raise doc.error("study.examples", "must be a list of [n, m, s, dn, dm]")
    parsed = []
    for i, ex in enumerate(examples):
        if not isinstance(ex, list) or len(ex) != 5:
            raise doc.error(f"study.examples[{i}]", f"must be [n, m, s, dn, dm], got {ex!r}")
        try:
            parsed.append(Arrangement.of(ex, bounds))
        except (ArrangementError, TypeError, ValueError) as exc:
            raise doc.error(f"study.examples[{i}]", str(exc)) from None
    study = StudySettings(
        rows_fit=_integer(doc, _value(doc, "study", s, "rows_fit"), "study.rows_fit", 2, 50),
        object_size=_vector(doc, _value(doc, "study", s, "object_size"), "study.object_size", 3,
                            positive=True),
        examples=tuple(parsed))
    return ShelfConfig(doc.source, bounds, prior, apart, est, board, study)


class _ParamDoc(yamlio.YamlDoc):
    """A config held on the parameter server: errors name the ~param, there is no line."""

    def line(self, field):
        return None


def from_mapping(data: dict, source: str = "shelf ~params") -> ShelfConfig:
    """Check a config given as a mapping (the node's ~params) with the same rules as the file."""
    return parse(_ParamDoc(data, {}, source))


def merged(base: dict, override: dict) -> dict:
    """base with override's values on top, section by section (override wins, keys kept)."""
    out = dict(base)
    for k, v in (override or {}).items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merged(out[k], v)
        else:
            out[k] = v
    return out
