"""Recorded demonstrations as files: the CSV format of the real cell's recordings.

The study's recordings (shared/data/demos, a copy in test/data/demos) are one row per joint
state message, about 100 Hz:

    time, left_s0 .. left_w2, left_gripper, right_s0 .. right_w2, right_gripper

time in seconds, joints in radians, the claw's column in percent open (0 closed .. 100 open; it
shows where the fingers are, so it stalls at 9 .. 21 % on a roof), the suction cup's column 100
while the vacuum is off and lower (0 or 50) while it is on. A demonstration made in our
simulator or on a robot is saved in the same format (write_csv), so recordings can be exchanged
and learned from (iropro.core.keyframe_extraction) whoever made them.

read_csv never crashes on a bad file: every problem is an InputError naming the file, the line
and the column. Its `kind` says what a caller may want to tell apart: MALFORMED (not a
recording) or TRUNCATED (a recording that was cut off: a half-written last row, or samples
missing in the middle).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence

import numpy as np

from .kinematics import JOINT_SUFFIXES
from .yamlio import InputError

ARMS = ("left", "right")
COLUMNS = (["time"] + [f"left_{s}" for s in JOINT_SUFFIXES] + ["left_gripper"] +
           [f"right_{s}" for s in JOINT_SUFFIXES] + ["right_gripper"])

# What the gripper columns mean, by the kind of gripper on the arm (config/workcell.yaml arms).
CLAW_CLOSED_BELOW = 50.0        # % open: the claw column says "closed" below this
SUCTION_OFF_AT = 99.5           # the suction column is 100 when off, below when on
SUCTION_ON_VALUE = 0.0          # what write_csv puts in the column while the vacuum is on
MIN_EVENT_GAP = 0.2             # s: a gripper state must last this long to count (flicker)
MAX_SAMPLE_GAP = 0.5            # s without a sample: part of the recording is missing

MALFORMED = "malformed"
TRUNCATED = "truncated"


class RecordingError(InputError):
    """A recording that cannot be used, located (file, line, column), with a kind: malformed,
    truncated, or (iropro.core.keyframe_extraction) no_grasp, two_arms, several_moves."""

    def __init__(self, kind, source, line, field_, message):
        super().__init__(source, line, field_, message)
        self.kind = kind


@dataclass
class Recording:
    """A continuous demonstration: samples of both arms' joints and grippers."""

    source: str
    times: np.ndarray                   # (N,) seconds from the first sample
    joints: Dict[str, np.ndarray]       # arm -> (N, 7) s0 .. w2
    gripper: Dict[str, np.ndarray]      # arm -> (N,) the gripper column
    lines: np.ndarray = field(default=None)   # (N,) the file line of each sample (1-based)
    start_time: float = 0.0             # the first sample's time as written

    def __post_init__(self):
        if self.lines is None:
            self.lines = np.arange(2, len(self.times) + 2)

    def __len__(self):
        return len(self.times)

    @property
    def duration(self) -> float:
        return float(self.times[-1]) if len(self.times) else 0.0

    def line(self, index: int) -> int:
        return int(self.lines[min(max(index, 0), len(self.lines) - 1)])

    def every(self, stride: int) -> "Recording":
        """Every stride-th sample (the last one always kept): the same motion, lighter."""
        if stride <= 1:
            return self
        idx = np.unique(np.append(np.arange(0, len(self.times), stride), len(self.times) - 1))
        return Recording(self.source, self.times[idx], {a: v[idx] for a, v in self.joints.items()},
                         {a: v[idx] for a, v in self.gripper.items()}, self.lines[idx],
                         self.start_time)


@dataclass
class Event:
    kind: str                           # grasp | release
    index: int                          # the first sample of the new state
    time: float


# --------------------------------------------------------------------------------------------
# Reading
# --------------------------------------------------------------------------------------------
def read_csv(path: str) -> Recording:
    """A recording from a CSV file; every problem is a RecordingError with file:line: column."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as exc:
        raise RecordingError(MALFORMED, path, None, "", f"cannot read: {exc.strerror}") from None
    return parse_csv(data, path)


def parse_csv(data: bytes, source: str = "<recording>") -> Recording:
    nul = data.find(b"\x00")
    if nul >= 0:
        raise RecordingError(MALFORMED, source, data.count(b"\n", 0, nul) + 1, "",
                             "binary data (a NUL byte): not a CSV text file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise RecordingError(MALFORMED, source, data.count(b"\n", 0, exc.start) + 1, "",
                             f"not UTF-8 text (byte 0x{data[exc.start]:02x}): not a CSV text "
                             f"file") from None
    if text.startswith("\ufeff"):
        text = text[1:]
    raw_lines = text.splitlines()
    if not any(line.strip() for line in raw_lines):
        raise RecordingError(MALFORMED, source, 1, "", "the file is empty")
    header_no = next(i for i, line in enumerate(raw_lines) if line.strip())
    header = [h.strip() for h in raw_lines[header_no].split(",")]
    hline = header_no + 1
    if all(_is_number(h) for h in header if h):
        raise RecordingError(MALFORMED, source, hline, "",
                             f"no header line: the first line must name the columns "
                             f"({', '.join(COLUMNS[:3])}, ...)")
    dup = sorted({h for h in header if header.count(h) > 1 and h})
    if dup:
        raise RecordingError(MALFORMED, source, hline, dup[0], "column given twice")
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise RecordingError(MALFORMED, source, hline, missing[0],
                             f"missing column(s) {', '.join(missing)} (a recording has "
                             f"{len(COLUMNS)}: {', '.join(COLUMNS)})")
    col = [header.index(c) for c in COLUMNS]
    body = [(i + 1, line) for i, line in enumerate(raw_lines) if i > header_no and line.strip()]
    ends_cleanly = text.endswith("\n") or text.endswith("\r")
    rows, lines = [], []
    for k, (n, line) in enumerate(body):
        cells = line.split(",")
        if len(cells) != len(header):
            if k == len(body) - 1 and len(cells) < len(header) and not ends_cleanly:
                raise RecordingError(TRUNCATED, source, n, "",
                                     f"the file is cut off: its last row has {len(cells)} of "
                                     f"{len(header)} values")
            raise RecordingError(MALFORMED, source, n, "",
                                 f"{len(cells)} values for {len(header)} columns")
        values = []
        for name, c in zip(COLUMNS, col):
            cell = cells[c].strip()
            try:
                v = float(cell)
            except ValueError:
                raise RecordingError(MALFORMED, source, n, name,
                                     f"not a number: {cell!r}") from None
            if not math.isfinite(v):
                raise RecordingError(MALFORMED, source, n, name, f"not a finite number: {cell!r}")
            values.append(v)
        if rows:
            dt = values[0] - rows[-1][0]
            if dt < 0:
                raise RecordingError(MALFORMED, source, n, "time",
                                     f"time goes backwards ({values[0]} after {rows[-1][0]})")
            if dt > MAX_SAMPLE_GAP:
                raise RecordingError(TRUNCATED, source, n, "time",
                                     f"{dt:.2f} s without a sample before this line (samples "
                                     f"are about {_median_gap(rows):.2f} s apart): part of the "
                                     f"recording is missing")
        for arm in ARMS:
            g = values[COLUMNS.index(f"{arm}_gripper")]
            if not 0.0 <= g <= 100.0:
                raise RecordingError(MALFORMED, source, n, f"{arm}_gripper",
                                     f"{g} is outside 0 .. 100")
        rows.append(values)
        lines.append(n)
    if len(rows) < 2:
        raise RecordingError(MALFORMED, source, body[-1][0] if body else hline, "",
                             "fewer than two samples: nothing was recorded")
    d = np.array(rows)
    joints = {a: d[:, [COLUMNS.index(f"{a}_{s}") for s in JOINT_SUFFIXES]] for a in ARMS}
    gripper = {a: d[:, COLUMNS.index(f"{a}_gripper")] for a in ARMS}
    return Recording(source, d[:, 0] - d[0, 0], joints, gripper, np.array(lines),
                     float(d[0, 0]))


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _median_gap(rows) -> float:
    t = [r[0] for r in rows[-200:]]
    return float(np.median(np.diff(t))) if len(t) > 1 else 0.0


# --------------------------------------------------------------------------------------------
# Writing
# --------------------------------------------------------------------------------------------
def write_csv(path: str, rec: Recording) -> str:
    """Write a recording in the study's format (atomically: a reader never sees half a file)."""
    tmp = f"{path}.part"
    with open(tmp, "w", encoding="utf-8", newline="\n") as f:
        f.write(",".join(COLUMNS) + "\n")
        for k in range(len(rec.times)):
            row = [f"{rec.start_time + rec.times[k]:.6f}"]
            for arm in ARMS:
                row += [f"{v:.12g}" for v in rec.joints[arm][k]]
                row.append(f"{rec.gripper[arm][k]:.12g}")
            f.write(",".join(row) + "\n")
    os.replace(tmp, path)
    return path


def suction_column(on: bool) -> float:
    return SUCTION_ON_VALUE if on else 100.0


# --------------------------------------------------------------------------------------------
# Samples as they arrive (a robot or the simulator), to a Recording
# --------------------------------------------------------------------------------------------
class SampleLog:
    """Collects joint samples of both arms with the latest gripper columns, as a robot streams
    them (the core feeds it from /robot/joint_states and the gripper states while a
    demonstration runs)."""

    def __init__(self, source: str = "<live>"):
        self.source = source
        self._t: List[float] = []
        self._q: Dict[str, List[Sequence[float]]] = {a: [] for a in ARMS}
        self._g: Dict[str, List[float]] = {a: [] for a in ARMS}
        self.gripper_now: Dict[str, float] = {"left": 100.0, "right": 100.0}

    def __len__(self):
        return len(self._t)

    def set_gripper(self, arm: str, column_value: float) -> None:
        self.gripper_now[arm] = float(min(100.0, max(0.0, column_value)))

    def add(self, t: float, joints: Dict[str, Sequence[float]]) -> None:
        """One sample: t in seconds (any origin, not decreasing), joints of both arms."""
        if self._t and t < self._t[-1]:
            return                      # a late message: the recording keeps time order
        self._t.append(float(t))
        for a in ARMS:
            self._q[a].append(tuple(float(v) for v in joints[a]))
            self._g[a].append(self.gripper_now[a])

    def recording(self) -> Optional[Recording]:
        if len(self._t) < 2:
            return None
        t = np.array(self._t)
        return Recording(self.source, t - t[0], {a: np.array(self._q[a]) for a in ARMS},
                         {a: np.array(self._g[a]) for a in ARMS}, None, float(t[0]))


# --------------------------------------------------------------------------------------------
# Gripper channel
# --------------------------------------------------------------------------------------------
def closed(kind: str, column) -> np.ndarray:
    """Per sample: the gripper is closed (claw) or on (suction)."""
    column = np.asarray(column, float)
    return column < CLAW_CLOSED_BELOW if kind == "claw" else column < SUCTION_OFF_AT


def gripper_events(rec: Recording, arm: str, kind: str,
                   min_gap: float = MIN_EVENT_GAP) -> List[Event]:
    """Grasps (closing, or suction on) and releases of one arm's gripper column, ignoring
    flickers shorter than min_gap."""
    c = closed(kind, rec.gripper[arm])
    t = rec.times
    events, state, k = [], bool(c[0]), 0
    n = len(c)
    while k < n:
        if c[k] != state:
            j = k
            while j < n and c[j] != state and t[j] - t[k] < min_gap:
                j += 1
            if j == n or c[j] != state:        # the change lasted
                state = bool(c[k])
                events.append(Event("grasp" if state else "release", k, float(t[k])))
                k = j
                continue
        k += 1
    return events
