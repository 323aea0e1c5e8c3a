"""Keyframes from a continuous recording: the poses a person would have saved by hand.

A recording (iropro.recording) is a joint trajectory with a gripper channel, sampled at about
100 Hz while a person moved the arm. The thesis's users pressed "save pose" at the few poses
that matter; this module finds those poses in the stream:

* the gripper events: where the claw closes (the moment it starts to close) or the suction cup
  takes hold (the cup's lowest point while the vacuum comes on), and where it lets go;
* the approach and the retreat around each event: the last pose before it, and the first after
  it, that are approach_distance from the event's pose (a hand coming in and leaving);
* between those, the pauses (the hand held still for pause_time) and the turning points (the
  vertices of the tool path simplified to within turn_tolerance, Ramer-Douglas-Peucker);
* dropped: what is hand jitter (a candidate within min_separation of a pose already kept), the
  motion from where the arm rested to the approach and back to rest after the retreat
  (execution moves between home and the action by itself), and grasps that were re-done (the
  object let go where it was taken).

The joints are smoothed over smooth_window first (the recorded joints carry sensor noise of
about a milliradian, the hand trembles), forward kinematics gives the tool path.

Each keyframe gets the landmark a person would save it relative to: the grasped object for the
approach and the grasp, the place for the release and the retreat, and for the carry the pick
or the place site, whichever is nearer. The scene the recording was made on is reconstructed
as the replay does (iropro.sim.replay): the table where the gripper says it was (under the
claw's lowest fingertip, or an object's height below the suction cup), the object centred
under the grasp with its narrow side across the jaw.

Bad recordings are refused with a RecordingError whose kind says why: no_grasp, two_arms,
several_moves, truncated (cut off at either end: no approach, no retreat, still holding).

Nothing here needs ROS: kinematics is any object with fk(joints) -> (position, xyzw), lower,
upper (iropro.kinematics.ArmKinematics).
"""
from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..domain import KIND_OBJECT, KIND_POSITION, Landmark
from ..recording import (ARMS, MALFORMED, TRUNCATED, Event, Recording, RecordingError,
                         gripper_events)
from . import geometry

NO_GRASP = "no_grasp"
TWO_ARMS = "two_arms"
SEVERAL_MOVES = "several_moves"
REFUSALS = (MALFORMED, TRUNCATED, NO_GRASP, TWO_ARMS, SEVERAL_MOVES)

# Keyframe kinds, in the words of the report.
APPROACH, GRASP, LIFT, CARRY_TURN, CARRY_PAUSE = "approach", "grasp", "lift", "turn", "pause"
PLACE_APPROACH, RELEASE, RETREAT = "place approach", "release", "retreat"
DESCENT_TURN, DESCENT_PAUSE = "turn", "pause"
CLOSE, OPEN = "close", "open"

OBJECT, PICK, PLACE = "object", "pick", "place"

# The claw's soft tips are centred this far up the fingers from the tool point (the object's
# centre is there); the suction cup's rim radius (the lowest point when the cup is tilted).
PINCH_ABOVE_ENDPOINT = 0.015
CUP_RADIUS = 0.024
CLAW_TABLE_CLEARANCE = 0.001    # m between the lowest fingertip and the table
SUCTION_PRESS = 0.002           # m the cup's lowest rim point reaches into the object's top
CLAW_WINDOW = (-1.5, 0.5)       # s around a claw grasp where its lowest fingertip is sought
SUCTION_WINDOW = (0.0, 1.0)     # s after the vacuum comes on: the cup touches the object
EMPTY_CLAW = 3.0                # % open: a claw this closed holds nothing


@dataclass
class Settings:
    """What counts as a keyframe (metres, seconds, radians). The defaults were set on the
    study's recordings of move-vacuum-base and move-electric-roof."""

    sample_period: float = 0.02       # s: the recording is thinned to about this (50 Hz)
    smooth_window: float = 0.3
    approach_distance: float = 0.08   # m from the event's pose, or ...
    approach_height: float = 0.04     # m above it: the approach / retreat poses
    pause_speed: float = 0.015        # m/s: slower than this is holding still
    pause_time: float = 0.6           # s of holding still to count as a pause
    turn_tolerance: float = 0.025     # m: the path simplified to within this
    min_separation: float = 0.02      # m between kept keyframes (closer: jitter)
    min_rotation: float = 0.25        # rad: ... unless the gripper turned this much
    retry_distance: float = 0.07      # m: a release this close to its grasp re-did the grasp
    idle_travel: float = 0.05         # m: the other arm moving more than this is reported
    square_suction: bool = True       # the suction cup's grasp squared onto the object's top
    square_above: float = 0.001       # m: ... with its face this far into the top


@dataclass
class Candidate:
    """A pose the recording suggests, kept as a keyframe or dropped (why says why)."""

    kind: str
    index: int
    time: float
    line: int
    role: str                          # object | pick | place: the landmark it is relative to
    tool: geometry.Pose
    joints: Tuple[float, ...]
    kept: bool = True
    why: str = ""
    priority: int = 0                  # 0 anchors (events, approach, retreat), 1 pauses, 2 turns


@dataclass
class Step:
    """One keyframe of the learned action, in order: a pose (candidate) or a gripper step."""

    kind: str                          # a pose kind, or close / open
    candidate: Optional[Candidate] = None
    gripper_command: str = ""
    gripper_position: float = 0.0
    time: float = 0.0
    line: int = 0
    tool: Optional[geometry.Pose] = None  # where the hand is (gripper steps: at the event)


@dataclass
class Extraction:
    source: str
    arm: str
    gripper: str                       # claw | suction
    object_type: str
    steps: List[Step]
    dropped: List[Candidate]
    grasp: Event
    release: Event
    table_z: float                     # the table top the recording was made on
    object_pose: Tuple[float, float, float, float]   # x, y, z (centre), yaw: where it was
    release_point: Tuple[float, float, float]        # the tool point at the release
    notes: List[str] = field(default_factory=list)
    duration: float = 0.0
    samples: int = 0

    @property
    def poses(self) -> List[Candidate]:
        return [s.candidate for s in self.steps if s.candidate is not None]

    def scene(self, cell, object_name: str = "obj") -> List[Landmark]:
        """The landmarks as they were when the recording was made: the table positions on the
        fitted table, the object where it was grasped."""
        dz = self.table_z - cell.table.height
        out = []
        for lm in cell.position_landmarks():
            x, y, z = lm.position
            out.append(Landmark(lm.name, KIND_POSITION, lm.type, (x, y, z + dz), lm.orientation,
                                lm.size, lm.color, lm.frame))
        x, y, z, yaw = self.object_pose
        size = cell.object_types[self.object_type].size
        out.append(Landmark(object_name, KIND_OBJECT, self.object_type, (x, y, z),
                            geometry.yaw_quaternion(yaw), size,
                            tuple(cell.object_types[self.object_type].color)))
        return out

    def report(self) -> List[str]:
        """What was found, kept and dropped, in English (one line each, in time order)."""
        lines = [f"{os.path.basename(self.source)}: {self.samples} samples over "
                 f"{self.duration:.1f} s; the {self.arm} arm's {self.gripper} acts: grasp at "
                 f"t={self.grasp.time:.1f} s, release at t={self.release.time:.1f} s"]
        lines.append(f"table fitted at z={self.table_z:.3f}; the {self.object_type} was at "
                     f"({self.object_pose[0]:.3f}, {self.object_pose[1]:.3f}), yaw "
                     f"{math.degrees(self.object_pose[3]):.0f} deg")
        dropped = sorted(self.dropped, key=lambda c: c.time)
        k = 0
        for step in self.steps:
            while dropped and dropped[0].time < step.time:
                lines.append(_dropped_line(dropped.pop(0)))
            k += 1
            if step.candidate is None:
                lines.append(f"keyframe {k}: {step.kind} the {self.gripper} at t={step.time:.2f} "
                             f"s (line {step.line})")
            else:
                c = step.candidate
                p = c.tool[0]
                lines.append(f"keyframe {k}: {c.kind} at t={c.time:.2f} s (line {c.line}), "
                             f"tool at ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}), relative to "
                             f"the {c.role}{': ' + c.why if c.why else ''}")
        lines += [_dropped_line(c) for c in dropped]
        return lines + self.notes


def _dropped_line(c: Candidate) -> str:
    return f"dropped: {c.kind} at t={c.time:.2f} s (line {c.line}): {c.why}"


# --------------------------------------------------------------------------------------------
# Small signal helpers
# --------------------------------------------------------------------------------------------
def smooth(values: np.ndarray, width: int) -> np.ndarray:
    """Centred moving average over `width` samples (edges held), per column."""
    if width <= 1:
        return values.copy()
    pad = width // 2
    padded = np.concatenate([np.repeat(values[:1], pad, axis=0), values,
                             np.repeat(values[-1:], width - 1 - pad, axis=0)])
    kernel = np.ones(width) / width
    if values.ndim == 1:
        return np.convolve(padded, kernel, mode="valid")
    return np.stack([np.convolve(padded[:, j], kernel, mode="valid")
                     for j in range(values.shape[1])], axis=1)


def speeds(points: np.ndarray, times: np.ndarray, half: int = 5) -> np.ndarray:
    """Tool speed per sample: a central difference over +-half samples."""
    n = len(points)
    lo = np.clip(np.arange(n) - half, 0, n - 1)
    hi = np.clip(np.arange(n) + half, 0, n - 1)
    dt = times[hi] - times[lo]
    d = np.linalg.norm(points[hi] - points[lo], axis=1)
    return np.where(dt > 1e-6, d / np.maximum(dt, 1e-6), 0.0)


def simplify(points: np.ndarray, tolerance: float) -> List[int]:
    """Ramer-Douglas-Peucker: indices of the vertices of a polyline within `tolerance` of the
    path (the ends included)."""
    n = len(points)
    if n < 3:
        return list(range(n))
    keep = {0, n - 1}
    todo = [(0, n - 1)]
    while todo:
        a, b = todo.pop()
        if b - a < 2:
            continue
        seg = points[b] - points[a]
        rel = points[a + 1:b] - points[a]
        L = float(np.linalg.norm(seg))
        if L < 1e-9:
            d = np.linalg.norm(rel, axis=1)
        else:
            d = np.linalg.norm(np.cross(rel, seg / L), axis=1)
        k = int(np.argmax(d))
        if d[k] > tolerance:
            m = a + 1 + k
            keep.add(m)
            todo += [(a, m), (m, b)]
    return sorted(keep)


def pauses(speed: np.ndarray, times: np.ndarray, lo: int, hi: int, max_speed: float,
           min_time: float) -> List[Tuple[int, int]]:
    """(first, last) sample of each stretch within [lo, hi] slower than max_speed for min_time."""
    out = []
    k = lo
    while k <= hi:
        if speed[k] < max_speed:
            j = k
            while j + 1 <= hi and speed[j + 1] < max_speed:
                j += 1
            if times[j] - times[k] >= min_time:
                out.append((k, j))
            k = j + 1
        else:
            k += 1
    return out


# --------------------------------------------------------------------------------------------
# The extraction
# --------------------------------------------------------------------------------------------
def object_type_for(source: str, gripper: str, cell) -> str:
    """The object type a recording's file name names (the study's move-vacuum-base), else the
    one the gripper suits in the thesis cell (the claw takes roofs, the cup bases)."""
    stem = os.path.basename(source).lower()
    named = [t for t in cell.object_types if re.search(rf"(^|[^a-z]){re.escape(t)}([^a-z]|$)",
                                                       stem)]
    if len(named) == 1:
        return named[0]
    want = "thin" if gripper == "claw" else "flat"
    fitting = [t for t, ot in cell.object_types.items() if want in ot.properties]
    preferred = "roof" if gripper == "claw" else "base"
    return preferred if preferred in fitting or not fitting else fitting[0]


def action_name_for(source: str) -> str:
    """An action name from a file name: the study's 'Participant10-interop-traj-move-vacuum-
    base-<id>-<date>-<time>.csv' gives move-vacuum-base; other names their stem."""
    stem = os.path.splitext(os.path.basename(source))[0]
    m = re.search(r"traj-(.+?)-[0-9a-f]{24}(-|$)", stem)
    if m:
        stem = m.group(1)
    stem = re.sub(r"-\d{8}-\d{6}$", "", stem)      # the core's own: <action>-<date>-<time>
    name = re.sub(r"[^A-Za-z0-9_\-]+", "-", stem).strip("-_")
    if not name or not name[0].isalpha():
        name = "learned-" + name if name else "learned"
    return name[:60]


class KeyframeExtractor:
    """Finds the keyframes of one recording (see the module docstring).

    kinematics: arm -> FK model; cell: the workcell (gripper kinds, object sizes, positions)."""

    def __init__(self, cell, kinematics: Dict[str, object], settings: Optional[Settings] = None):
        self.cell = cell
        self.kinematics = kinematics
        self.settings = settings or Settings()

    # ---- public -------------------------------------------------------------------------------
    def extract(self, rec: Recording, object_type: str = "") -> Extraction:
        s = self.settings
        full = len(rec)
        dt = float(np.median(np.diff(rec.times))) if len(rec) > 1 else s.sample_period
        rec = rec.every(max(1, int(round(s.sample_period / max(dt, 1e-4)))))
        kinds = {a: self.cell.arms[a].gripper for a in ARMS}
        events = {a: gripper_events(rec, a, kinds[a]) for a in ARMS}
        arm = self._acting_arm(rec, events, kinds)
        kind = kinds[arm]
        kin = self.kinematics[arm]
        self._check_limits(rec, arm, kin)
        cycles, notes = self._cycles(rec, arm, kind, events[arm])
        object_type = object_type or object_type_for(rec.source, kind, self.cell)
        if object_type not in self.cell.object_types:
            raise RecordingError(MALFORMED, rec.source, None, "",
                                 f"unknown object type '{object_type}' (known: "
                                 f"{', '.join(self.cell.object_types)})")

        dt = float(np.median(np.diff(rec.times))) if len(rec) > 1 else s.sample_period
        width = max(1, int(round(s.smooth_window / max(dt, 1e-4))))
        q = smooth(rec.joints[arm], width)
        tools = [kin.fk(list(v)) for v in q]
        P = np.array([np.asarray(p, float) for p, _ in tools])
        Q = np.array([np.asarray(o, float) for _, o in tools])
        speed = speeds(P, rec.times)

        # the retried grasps are dropped; positions of the cycle that moved the object count
        grasp_ev, release_ev = cycles[-1]
        g = self._grasp_index(rec, arm, kind, grasp_ev, P, Q)
        r = self._release_index(rec, arm, kind, release_ev)
        dist_g = np.linalg.norm(P - P[g], axis=1)
        dist_r = np.linalg.norm(P - P[r], axis=1)
        far = s.approach_distance

        def pose(i):
            return (tuple(float(v) for v in P[i]), tuple(float(v) for v in Q[i]))

        def cand(kind_, i, role, priority=0, why=""):
            return Candidate(kind_, int(i), float(rec.times[i]), rec.line(i), role, pose(i),
                             tuple(float(v) for v in q[i]), True, why, priority)

        up = s.approach_height
        rise_g, rise_r = P[:, 2] - P[g][2], P[:, 2] - P[r][2]
        away_g = (dist_g >= far) | (rise_g >= up)
        away_r = (dist_r >= far) | (rise_r >= up)
        before = np.flatnonzero(away_g[:g])
        a = int(before[-1]) if len(before) else None
        after = np.flatnonzero(away_r[release_ev.index:])
        z = release_ev.index + int(after[0]) if len(after) else None
        lifted = np.flatnonzero(away_g[grasp_ev.index:r])
        lift = grasp_ev.index + int(lifted[0]) if len(lifted) else None
        coming = np.flatnonzero(away_r[:r])
        place_in = int(coming[-1]) if len(coming) and (lift is None or coming[-1] > lift) \
            else None

        table_z = self._table_height(rec, arm, kind, cycles, object_type, P, Q, kin)
        ox, oy, yaw = self._object_xy_yaw(kind, P[g], Q[g])
        h = self.cell.object_types[object_type].size[2]
        object_pose = (ox, oy, table_z + h / 2.0, yaw)
        pick_xy, place_xy = P[g][:2], P[r][:2]

        def carry_role(i):
            return PICK if np.linalg.norm(P[i][:2] - pick_xy) <= \
                np.linalg.norm(P[i][:2] - place_xy) else PLACE

        def away(i, ref, word):
            d, h = float(np.linalg.norm(P[i] - P[ref])), float(P[i][2] - P[ref][2])
            return f"{d * 100:.0f} cm ({h * 100:.0f} cm higher) {word}"

        def above(kind_, i, role, word):
            """An approach or retreat the recording does not have: straight above the event."""
            c = cand(kind_, i, role)
            (x, y, zz), o = c.tool
            c.tool = ((x, y, zz + up), o)
            c.why = (f"not in the recording (it {word} at the object): {up * 100:.0f} cm straight "
                     f"above the {'grasp' if kind_ == APPROACH else 'release'}")
            return c
        anchors = [cand(APPROACH, a, OBJECT, why=away(a, g, "before the grasp")) if a is not None
                   else above(APPROACH, g, OBJECT, "starts"),
                   cand(GRASP, g, OBJECT)]
        if a is None:
            notes.append("the recording starts at the object: the approach is made up straight "
                         "above the grasp")
            a = g
        if lift is not None:
            anchors.append(cand(LIFT, lift, PICK, why=away(lift, g, "after the grasp")))
        if place_in is not None:
            anchors.append(cand(PLACE_APPROACH, place_in, PLACE,
                                why=away(place_in, r, "before the release")))
        anchors.append(cand(RELEASE, r, PLACE))
        if z is None:
            anchors.append(above(RETREAT, len(rec) - 1, PLACE, "ends"))
            anchors[-1].tool = ((float(P[r][0]), float(P[r][1]), float(P[r][2] + up)),
                                anchors[-1].tool[1])
            notes.append(f"the recording ends {rec.duration - release_ev.time:.1f} s after the "
                         f"release with the hand still at the object: the retreat is made up "
                         f"straight above the release")
            z = len(rec) - 1
        else:
            anchors.append(cand(RETREAT, z, PLACE, why=away(z, r, "after the release")))
        # pauses and turning points between the anchors (descent, carry, place descent)
        spans = [(a, g, lambda i: OBJECT)]
        carry_from = lift if lift is not None else grasp_ev.index
        carry_to = place_in if place_in is not None else r
        if lift is not None:
            spans.append((grasp_ev.index, lift, lambda i: PICK))
        spans.append((carry_from, carry_to, carry_role))
        if place_in is not None:
            spans.append((place_in, r, lambda i: PLACE))
        spans.append((release_ev.index, z, lambda i: PLACE))
        inner: List[Candidate] = []
        for lo, hi, role in spans:
            inner += self._pauses_and_turns(rec, P, speed, lo, hi, role, cand)
        dropped: List[Candidate] = []
        # outside the action: the way from rest to the approach and back after the retreat
        for lo, hi, why in ((0, a, "on the way from where the arm rested to the approach: "
                                   "execution moves there by itself"),
                            (z, len(rec) - 1, "after the retreat, the arm going back to rest: "
                                              "execution returns home by itself")):
            for c in self._pauses_and_turns(rec, P, speed, lo, hi, lambda i: "", cand):
                c.kept, c.why = False, why
                dropped.append(c)
        # retried cycles: report their events as dropped
        for ge, re_ in cycles[:-1]:
            for e in (ge, re_):
                c = cand(GRASP if e.kind == "grasp" else RELEASE, e.index, "")
                c.kept = False
                c.why = (f"a grasp that was re-done: the {object_type} was let go within "
                         f"{s.retry_distance * 100:.0f} cm of where it was taken")
                dropped.append(c)

        kept = self._drop_jitter(anchors, inner, Q, dropped)
        if kind == "suction" and s.square_suction:
            note = self._square_cup(kept, table_z + h)
            if note:
                notes.append(note)
        steps = self._steps(kept, grasp_ev, release_ev, rec, arm, kind)
        notes += self._idle_arm_notes(rec, arm)
        return Extraction(rec.source, arm, kind, object_type, steps, dropped, grasp_ev,
                          release_ev, table_z, object_pose,
                          tuple(float(v) for v in P[r]), notes, rec.duration, full)

    # ---- validation ---------------------------------------------------------------------------
    def _acting_arm(self, rec, events, kinds) -> str:
        acting = [a for a in ARMS if events[a]]
        grasping = [a for a in ARMS if any(e.kind == "grasp" for e in events[a]) or
                    (events[a] and events[a][0].kind == "release")]
        if len(acting) > 1:
            a0, a1 = acting
            raise RecordingError(TWO_ARMS, rec.source, rec.line(events[a1][0].index),
                                 f"{a1}_gripper",
                                 f"two arms act: the {a0} {kinds[a0]} at t="
                                 f"{events[a0][0].time:.1f} s and the {a1} {kinds[a1]} at t="
                                 f"{events[a1][0].time:.1f} s. An action is taught with one arm: "
                                 f"record each arm's action on its own")
        if not grasping:
            says = "; ".join(f"the {a} {kinds[a]} stays "
                             f"{'closed' if self._closed_throughout(rec, a, kinds[a]) else 'open'}"
                             if kinds[a] == "claw" else
                             f"the {a} suction cup stays "
                             f"{'on' if self._closed_throughout(rec, a, kinds[a]) else 'off'}"
                             for a in ARMS)
            raise RecordingError(NO_GRASP, rec.source, None, "",
                                 f"no grasp: neither gripper takes anything ({says}), so there "
                                 f"is no object to learn about")
        return grasping[0]

    @staticmethod
    def _closed_throughout(rec, arm, kind) -> bool:
        from ..recording import closed
        return bool(closed(kind, rec.gripper[arm]).all())

    def _check_limits(self, rec, arm, kin, margin=0.1):
        lower = getattr(kin, "lower", None)
        upper = getattr(kin, "upper", None)
        if lower is None or upper is None:
            return
        names = getattr(kin, "joint_names", [f"{arm}_{j}" for j in range(7)])
        q = rec.joints[arm]
        for j in range(q.shape[1]):
            bad = np.flatnonzero((q[:, j] < lower[j] - margin) | (q[:, j] > upper[j] + margin))
            if len(bad):
                k = int(bad[0])
                raise RecordingError(MALFORMED, rec.source, rec.line(k), names[j],
                                     f"{q[k, j]:.3f} rad is outside the joint's range "
                                     f"[{lower[j]:.2f}, {upper[j]:.2f}]: not radians of a Baxter "
                                     f"arm?")

    def _cycles(self, rec, arm, kind, events) -> Tuple[List[Tuple[Event, Event]], List[str]]:
        """The grasp-release pairs; the last one that moved the object is learned."""
        notes: List[str] = []
        ev = list(events)
        if ev and ev[0].kind == "release":
            first = ev[0]
            if kind == "claw" and float(np.median(rec.gripper[arm][:max(1, first.index)])) < \
                    EMPTY_CLAW:
                notes.append(f"the claw was closed on nothing at the start and opened at "
                             f"t={first.time:.1f} s (before the approach): not a release")
                ev = ev[1:]
            else:
                raise RecordingError(TRUNCATED, rec.source, rec.line(0), f"{arm}_gripper",
                                     f"the recording starts with the {arm} {kind} already "
                                     f"holding (it lets go at t={first.time:.1f} s): the grasp "
                                     f"is cut off")
        if not ev:
            raise RecordingError(NO_GRASP, rec.source, None, f"{arm}_gripper",
                                 f"no grasp: the {arm} {kind} never closes on anything")
        if ev[-1].kind == "grasp":
            raise RecordingError(TRUNCATED, rec.source, rec.line(len(rec) - 1), f"{arm}_gripper",
                                 f"the recording ends with the {arm} {kind} still holding (it "
                                 f"took hold at t={ev[-1].time:.1f} s and never let go): the "
                                 f"release is cut off")
        pairs = [(ev[i], ev[i + 1]) for i in range(0, len(ev) - 1, 2)]
        kin = self.kinematics[arm]
        moved = []
        for ge, re_ in pairs:
            pg, _ = kin.fk(list(rec.joints[arm][ge.index]))
            pr, _ = kin.fk(list(rec.joints[arm][re_.index]))
            d = float(np.hypot(pr[0] - pg[0], pr[1] - pg[1]))
            if d > self.settings.retry_distance:
                moved.append((ge, re_, d))
        if len(moved) > 1:
            says = "; ".join(f"t={ge.time:.1f} .. {re_.time:.1f} s ({d * 100:.0f} cm)"
                             for ge, re_, d in moved)
            raise RecordingError(SEVERAL_MOVES, rec.source, rec.line(moved[1][0].index),
                                 f"{arm}_gripper",
                                 f"the object is moved {len(moved)} times ({says}): an action "
                                 f"is one move; cut the recording into one file per move")
        if moved:
            ge, re_, _ = moved[0]
            last = (ge, re_)
        else:
            last = pairs[-1]
        cycles = [p for p in pairs if p != last] + [last]
        return cycles, notes

    # ---- events -------------------------------------------------------------------------------
    def _grasp_index(self, rec, arm, kind, ev, P, Q) -> int:
        t = rec.times
        if kind == "suction":
            w = np.flatnonzero((t >= ev.time + SUCTION_WINDOW[0]) & (t <= ev.time +
                                                                     SUCTION_WINDOW[1]))
            lows = [self._cup_low(P[k], Q[k]) for k in w]
            return int(w[int(np.argmin(lows))])
        return self._change_start(rec.gripper[arm], t, ev.index, falling=True)

    def _release_index(self, rec, arm, kind, ev) -> int:
        if kind == "suction":
            return ev.index
        return self._change_start(rec.gripper[arm], rec.times, ev.index, falling=False)

    @staticmethod
    def _change_start(column, t, k, falling: bool, settle=1.0, slack=1.0) -> int:
        """The first sample of the claw's motion that crossed the threshold at k: walking back
        while the column is still changing (the person pressed close/open there)."""
        lo = int(np.searchsorted(t, t[k] - settle))
        ref = float(np.median(column[lo:k])) if k > lo else float(column[k])
        j = k
        while j > lo and ((column[j - 1] < ref - slack) if falling else
                          (column[j - 1] > ref + slack)):
            j -= 1
        return j

    # ---- the scene ----------------------------------------------------------------------------
    @staticmethod
    def _cup_low(p, q) -> float:
        from ..kinematics import rotation_matrix
        axis_z = rotation_matrix(q)[2, 2]
        return float(p[2] - CUP_RADIUS * math.sqrt(max(0.0, 1.0 - axis_z * axis_z)))

    @staticmethod
    def _claw_low(p, q, percent) -> float:
        from ..kinematics import rotation_matrix
        from ..sim.model import box_corners, claw_finger_boxes
        R = rotation_matrix(q)
        pts = np.array([c for centre, size in claw_finger_boxes(percent)
                        for c in box_corners(centre, size)])
        return float(np.min(p[2] + pts @ R[2, :]))

    def _table_height(self, rec, arm, kind, cycles, object_type, P, Q, kin) -> float:
        """The table under the recording: the claw's lowest fingertip around its grasps sits
        on it; the suction cup's lowest rim point touched the object's top."""
        t = rec.times
        if kind == "suction":
            ev = cycles[0][0]
            w = np.flatnonzero((t >= ev.time + SUCTION_WINDOW[0]) & (t <= ev.time +
                                                                     SUCTION_WINDOW[1]))
            low = min(self._cup_low(P[k], Q[k]) for k in w)
            h = self.cell.object_types[object_type].size[2]
            return float(low + SUCTION_PRESS - h)
        lows = []
        raw = rec.joints[arm]
        for ge, _ in cycles:
            w = np.flatnonzero((t >= ge.time + CLAW_WINDOW[0]) & (t <= ge.time + CLAW_WINDOW[1]))
            for k in w:
                p, o = kin.fk(list(raw[k]))
                lows.append(self._claw_low(np.asarray(p, float), o,
                                           float(np.clip(rec.gripper[arm][k], 0, 100))))
        return float(min(lows) - CLAW_TABLE_CLEARANCE)

    @staticmethod
    def _object_xy_yaw(kind, p, q) -> Tuple[float, float, float]:
        """Where the object's centre was: under the claw's pinch point or the cup; its narrow
        side (x) across the jaw."""
        from ..kinematics import rotation_matrix
        R = rotation_matrix(q)
        if kind == "claw":
            p = np.asarray(p, float) - PINCH_ABOVE_ENDPOINT * R[:, 2]
        jaw = R[:, 1]
        return float(p[0]), float(p[1]), float(math.atan2(jaw[1], jaw[0]))

    # ---- candidates ---------------------------------------------------------------------------
    def _pauses_and_turns(self, rec, P, speed, lo, hi, role, cand) -> List[Candidate]:
        s = self.settings
        out = []
        if hi - lo < 2:
            return out
        for a, b in pauses(speed, rec.times, lo + 1, hi - 1, s.pause_speed, s.pause_time):
            m = (a + b) // 2
            out.append(cand(DESCENT_PAUSE if role(m) == OBJECT else CARRY_PAUSE, m, role(m), 1,
                            f"held still for {rec.times[b] - rec.times[a]:.1f} s"))
        for v in simplify(P[lo:hi + 1], s.turn_tolerance)[1:-1]:
            i = lo + v
            out.append(cand(CARRY_TURN, i, role(i), 2, "a turning point of the path"))
        return out

    def _square_cup(self, kept: List[Candidate], top: float) -> str:
        """The suction grasp with the cup square on the object's top, and every pose while
        holding moved with it (right-multiplied by the same correction, so the carried object
        goes where the recording carried it). People press the cup on 8 .. 20 deg tilted, which
        the real cup's soft lip forgives on that one object; replayed on another, square is
        what seals."""
        from tf import transformations as tft
        grasp = next(c for c in kept if c.kind == GRASP)
        (x, y, _), q = grasp.tool
        R = tft.quaternion_matrix(q)
        z, want = R[:3, 2], np.array([0.0, 0.0, -1.0])
        axis = np.cross(z, want)
        tilt = math.atan2(float(np.linalg.norm(axis)), float(np.dot(z, want)))
        if tilt > math.pi / 2:                                   # not a grasp from above
            return ""
        n = float(np.linalg.norm(axis))
        corr = tft.identity_matrix() if n < 1e-9 else tft.rotation_matrix(tilt, axis / n)
        squared = corr @ R
        squared[:3, 3] = (x, y, top - self.settings.square_above)
        before = geometry.matrix(*grasp.tool)
        fix = np.linalg.inv(before) @ squared                   # tool-frame correction
        holding = False
        for c in kept:
            if c is grasp:
                holding = True
            if holding:
                c.tool = geometry.pose_of(geometry.matrix(*c.tool) @ fix)
                c.tool = (tuple(float(v) for v in c.tool[0]), tuple(float(v) for v in c.tool[1]))
            if c.kind == RELEASE:
                break
        return (f"the suction cup was pressed on {math.degrees(tilt):.0f} deg tilted: the grasp "
                f"is squared onto the top (the real cup's lip forgives a tilt on the object it "
                f"was taught on, not reliably elsewhere), and the carry moved with it")

    def _drop_jitter(self, anchors, inner, Q, dropped) -> List[Candidate]:
        """Anchors first, then pauses, then turns: a candidate within min_separation (and
        min_rotation) of a kept neighbour in time is jitter."""
        s = self.settings
        kept = list(anchors)
        for c in sorted(inner, key=lambda c: (c.priority, c.index)):
            near = None
            for k in kept:
                d = geometry.distance(c.tool[0], k.tool[0])
                rot = geometry.angle_between(c.tool[1], k.tool[1])
                if d < s.min_separation and rot < s.min_rotation:
                    near = (k, d)
                    break
            if near is None:
                kept.append(c)
            else:
                c.kept = False
                k, d = near
                c.why = (f"hand jitter: {d * 100:.1f} cm from the {k.kind} "
                         f"(t={k.time:.2f} s) that is kept")
                dropped.append(c)
        return sorted(kept, key=lambda c: c.index)

    def _steps(self, kept, grasp_ev, release_ev, rec, arm, kind) -> List[Step]:
        """Poses in time order, the gripper steps right after the grasp and release poses."""
        steps: List[Step] = []
        for c in kept:
            steps.append(Step(c.kind, c, time=c.time, line=c.line))
            if c.kind == GRASP:
                steps.append(Step(CLOSE, None, "close", 0.0, float(rec.times[grasp_ev.index]),
                                  rec.line(grasp_ev.index), c.tool))
            elif c.kind == RELEASE:
                opening = 100.0
                if kind == "claw":
                    t = rec.times
                    w = np.flatnonzero((t >= release_ev.time) & (t <= release_ev.time + 1.5))
                    col = rec.gripper[arm]
                    opening = float(np.clip(round(float(np.max(col[w])) if len(w) else 100.0),
                                            0, 100))
                steps.append(Step(OPEN, None, "open", opening, float(rec.times[release_ev.index]),
                                  rec.line(release_ev.index), c.tool))
        return steps

    def _idle_arm_notes(self, rec, arm) -> List[str]:
        other = "right" if arm == "left" else "left"
        kin = self.kinematics.get(other)
        if kin is None:
            return []
        q = rec.joints[other]
        idx = np.linspace(0, len(q) - 1, min(len(q), 200)).astype(int)
        pts = np.array([np.asarray(kin.fk(list(q[i]))[0], float) for i in idx])
        travel = float(np.max(np.linalg.norm(pts - pts[0], axis=1)))
        if travel > self.settings.idle_travel:
            return [f"the {other} arm moved up to {travel * 100:.0f} cm from where it started, "
                    f"but its gripper did nothing: not part of the action"]
        return []
