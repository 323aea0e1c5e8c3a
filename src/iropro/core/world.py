"""World state from perception: perceived boxes -> typed, stably named landmarks -> symbols.

Perception with the work cell's object models (src/perception, PileInterpreter) types each
object itself, says why, and says what it rests on; those Detections are taken as they come.
For a source that only gives boxes, two small algorithms stand in:

* TypeClassifier: a box's type is the reference type whose sorted dimensions are closest (max
  per-dimension error); a box far from every reference is an unknown object, not a guess (the
  original system's nearest-size rule without sorting or cut-off read bases as roofs).
* StackClassifier: a cluster that is no single type but is as tall as two known types over one
  footprint is a stack of two, split into two landmarks with on(top, bottom).

Names come from tracking.ObjectTracker (detections matched to the objects already known).

Facts: on(o, p) when o stands at table level within perception.on_position_threshold of position
p's centre; on(o, s) when o's bottom rests on s's top; clear(e) when nothing stands on e; thin,
flat and stackable from the workcell's type rules. Every fact keeps the reason it was derived.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

from ..domain import KIND_OBJECT, KIND_POSITION, UNKNOWN_TYPE, Landmark, Predicate, WorldState
from . import geometry
from .tracking import Matching, ObjectTracker, Observation, TrackedObject  # noqa: F401


@dataclass
class Detected:
    """One perceived object: its box (type set when perception read it with a model), why
    perception says so, and the index of the detection it rests on (-1: the table)."""
    landmark: Landmark
    note: str = ""
    supported_by: int = -1


# --------------------------------------------------------------------------------------------
# Types from boxes
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TypeMatch:
    type: str                 # a reference type, or UNKNOWN_TYPE
    error: float              # max per-dimension error to the chosen reference (metres)
    reason: str


def _fmt_size(size: Sequence[float]) -> str:
    return " x ".join(f"{v:.3f}" for v in size)


class TypeClassifier:
    """Object type from a bounding box: nearest reference by sorted dimensions, with a cut-off."""

    def __init__(self, object_types, tolerance: float):
        self.references = {name: tuple(sorted(t.size)) for name, t in object_types.items()}
        self.tolerance = float(tolerance)

    def ranked(self, size: Sequence[float]) -> List[Tuple[float, str]]:
        box = sorted(float(v) for v in size)
        return sorted((max(abs(a - b) for a, b in zip(box, ref)), name)
                      for name, ref in self.references.items())

    def match(self, size: Sequence[float]) -> TypeMatch:
        ranked = self.ranked(size)
        if not ranked:
            return TypeMatch(UNKNOWN_TYPE, math.inf, "the workcell defines no object types")
        err, best = ranked[0]
        box = _fmt_size(sorted(size))
        if err > self.tolerance:
            return TypeMatch(UNKNOWN_TYPE, err,
                             f"box {box} m (sorted) is {err:.3f} m from the nearest type, {best} "
                             f"({_fmt_size(self.references[best])}); tolerance "
                             f"{self.tolerance:.3f} m: unknown object")
        return TypeMatch(best, err, f"box {box} m (sorted) is within {err:.3f} m of a {best} "
                                    f"(tolerance {self.tolerance:.3f} m)")


@dataclass(frozen=True)
class StackMatch:
    bottom: str
    top: str
    error: float
    reason: str


class StackClassifier:
    """A cluster as tall as two known objects over one footprint: which two, bottom first.

    Upright references only (a stack is built, not tumbled): the footprint is compared as
    (shorter side, longer side). Seen from the torso camera, the top object hides much of the
    one below, so the cluster's footprint lies anywhere between the top object's footprint and
    the larger of the two side by side; the height must be the sum. Candidates the workcell's
    stacking rules forbid are only chosen when nothing allowed fits.
    """

    def __init__(self, object_types, tolerance: float, may_stack=None):
        self.refs = {name: (geometry.canonical_footprint(t.size[0], t.size[1]), t.size[2])
                     for name, t in object_types.items()}
        self.tolerance = float(tolerance)
        self.may_stack = may_stack

    def match(self, size: Sequence[float]) -> Optional[StackMatch]:
        fp = geometry.canonical_footprint(size[0], size[1])
        height = float(size[2])
        fits = []
        for bottom, (fb, hb) in self.refs.items():
            for top, (ft, ht) in self.refs.items():
                widest = (max(fb[0], ft[0]), max(fb[1], ft[1]))
                off = [max(0.0, ft[i] - fp[i], fp[i] - widest[i]) for i in (0, 1)]
                err = max(off[0], off[1], abs(height - (hb + ht)))
                if err <= self.tolerance:
                    allowed = self.may_stack(top, bottom) if self.may_stack else True
                    fits.append((not allowed, err, bottom, top))
        if not fits:
            return None
        # The heights and footprints decide; the stacking rules only choose among fits within
        # a few millimetres (a roof on a cube and a cube on a cube are the same box).
        best = min(f[1] for f in fits)
        fits.sort(key=lambda f: (f[1] > best + 0.004, f[0], f[1]))
        forbidden, err, bottom, top = fits[0]
        others = [f"{t} on {b}" for _, _, b, t in fits[1:]]
        reason = (f"one cluster {_fmt_size(size)} m is as tall as a {top} on a {bottom} "
                  f"({err:.3f} m off): a stack of two")
        if forbidden:
            reason += " (the stacking rules forbid it, but nothing else fits)"
        if others:
            reason += f"; it would also fit {', '.join(others)}"
        return StackMatch(bottom, top, err, reason)


# --------------------------------------------------------------------------------------------
# Symbols
# --------------------------------------------------------------------------------------------
@dataclass
class Perception:
    """A derived world state plus what the GUI shows next to each landmark."""

    state: WorldState
    notes: Dict[str, str] = field(default_factory=dict)      # landmark -> why its type / place
    warnings: List[str] = field(default_factory=list)       # things the user should look at
    new: Dict[str, str] = field(default_factory=dict)       # name -> where a new object is
    missing: Dict[str, str] = field(default_factory=dict)   # name -> where it was last

    def unknown_objects(self) -> List[str]:
        return [n for n, lm in self.state.landmarks.items() if lm.type == UNKNOWN_TYPE]


def _xy(p) -> str:
    return f"({p[0]:.3f}, {p[1]:.3f})"


class WorldStateBuilder:
    """Perceived object boxes (in base) -> Perception (landmarks, facts with reasons, notes)."""

    def __init__(self, cell, tracker: Optional[ObjectTracker] = None,
                 type_tolerance: Optional[float] = None, on_threshold: Optional[float] = None,
                 support_tolerance: float = 0.025):
        self.cell = cell
        self.tracker = tracker if tracker is not None else ObjectTracker()
        tol = cell.perception["type_match_tolerance"] if type_tolerance is None else type_tolerance
        self.types = TypeClassifier(cell.object_types, tol)
        self.stacks = StackClassifier(cell.object_types, tol, cell.may_stack)
        self.on_threshold = float(cell.perception["on_position_threshold"]
                                  if on_threshold is None else on_threshold)
        self.support_tolerance = float(support_tolerance)

    # ---- landmarks ---------------------------------------------------------------------------
    def build(self, detected: Sequence, trust_types: bool = False,
              keep_names: bool = False, among: Optional[Iterable[str]] = None) -> Perception:
        """Landmarks and facts for one detection.

        detected: Landmarks, or Detected (a landmark with perception's note and support).
        trust_types: take each landmark's given type when it is a known object type (simulator
        ground truth, a stored problem) instead of classifying its box. A Detected with a note
        is always taken as perception typed it (it read the object with the cell's models).
        keep_names: the landmarks are already named (a stored problem): keep their names
        instead of asking the tracker.
        among: the known names the tracker may give (ObjectTracker.match).
        """
        notes: Dict[str, str] = {}
        warnings: List[str] = []
        pieces: List[Tuple[Landmark, str, str]] = []      # (landmark, perceived type, note)
        stacked: List[Tuple[int, int, str]] = []          # (top piece, bottom piece, reason)
        index_of: List[int] = []                          # detection -> its (first) piece
        supports: List[int] = []                          # detection -> detection it rests on
        for d in detected:
            det = d if isinstance(d, Detected) else Detected(d)
            lm = det.landmark
            index_of.append(len(pieces))
            supports.append(det.supported_by)
            if det.note and (lm.type in self.cell.object_types or lm.type == UNKNOWN_TYPE):
                pieces.append((lm, lm.type, f"perception: {det.note}"))
                continue
            if trust_types and lm.type in self.cell.object_types:
                pieces.append((lm, lm.type, f"a {lm.type} (type given by the source)"))
                continue
            m = self.types.match(lm.size)
            if m.type != UNKNOWN_TYPE:
                pieces.append((lm, m.type, m.reason))
                continue
            s = self.stacks.match(lm.size)
            if s is None:
                pieces.append((lm, UNKNOWN_TYPE, m.reason))
                continue
            bottom, top = self._split(lm, s)
            pieces.append((bottom, s.bottom, f"bottom of a stack: {s.reason}"))
            pieces.append((top, s.top, f"top of a stack: {s.reason}"))
            stacked.append((len(pieces) - 1, len(pieces) - 2, "perception: " + s.reason))
        for k, below in enumerate(supports):
            if 0 <= below < len(index_of) and below != k:
                top, bottom = index_of[k], index_of[below]
                if bottom + 1 < len(pieces) and any(b == bottom for _, b, _ in stacked):
                    bottom += 1             # rests on the top half of a split stack
                stacked.append((top, bottom, "perception: its foot rests on the other's top"))

        matching = None
        if keep_names and all(lm.name for lm, _, _ in pieces):
            names = [lm.name for lm, _, _ in pieces]
        else:
            levels = self._levels(len(pieces), stacked)
            matching = self.tracker.match(
                [Observation(t, tuple(lm.position), tuple(lm.size), levels[i])
                 for i, (lm, t, _) in enumerate(pieces)], among)
            names = matching.names
        landmarks = list(self.cell.position_landmarks())
        objects: List[Landmark] = []
        for (lm, ptype, note), name in zip(pieces, names):
            tracked = self.tracker.known.get(name)
            t = ptype
            if tracked and tracked.type_override and tracked.type_override != ptype:
                note = f"a {tracked.type_override} (type set by the user; perception: {note})"
                t = tracked.type_override
            obj = Landmark(name, KIND_OBJECT, t, lm.position, lm.orientation, lm.size, lm.color,
                           lm.frame or "base", lm.point_count)
            objects.append(obj)
            notes[name] = note
            if t == UNKNOWN_TYPE:
                warnings.append(f"{name} is an unknown object: {note}. Set its type, or take it "
                                f"off the table")
        landmarks += objects
        state = WorldState(landmarks)
        forced = {}
        for top, bottom, reason in stacked:
            if objects[top].name not in {a for a, _ in forced}:
                forced[(objects[top].name, objects[bottom].name)] = reason
        self._derive_facts(state, objects, forced, notes, warnings)
        perception = Perception(state, notes, warnings)
        if matching is not None:
            self._report(perception, matching, objects)
        return perception

    @staticmethod
    def _levels(n: int, stacked: Sequence[Tuple[int, int, str]]) -> List[int]:
        """How many pieces are under each piece."""
        below = {top: bottom for top, bottom, _ in stacked}
        out = []
        for i in range(n):
            level, j, seen = 0, i, {i}
            while j in below and below[j] not in seen:
                j = below[j]
                seen.add(j)
                level += 1
            out.append(level)
        return out

    def _report(self, perception: Perception, matching: Matching,
                objects: List[Landmark]) -> None:
        """New and missing objects, with where, as warnings and in Perception.new / missing."""
        state = perception.state
        on = {f.args[0]: f.args[1] for f in state.facts if f.name == "on"}
        for i in matching.new:
            o = objects[i]
            where = f"at {_xy(o.position)}" + (f" on {on[o.name]}" if o.name in on else "")
            perception.new[o.name] = where
            perception.notes[o.name] = perception.notes.get(o.name, "") + \
                "; a new object (it matches no object seen before)"
        for name in matching.missing:
            k = self.tracker.known[name]
            where = f"last at {_xy(k.position)}" + (f" on {k.support}" if k.support else "")
            perception.missing[name] = where
            perception.warnings.append(f"{name} ({k.type_override or k.perceived_type}) is not "
                                       f"seen any more: it was {where}")
        for name, d in matching.moved.items():
            perception.notes[name] = perception.notes.get(name, "") + \
                f"; {d * 100:.0f} cm from where it was last seen or put: taken to be moved"
        # remember what each object stands on, for the next matching's report
        for o in objects:
            k = self.tracker.known.get(o.name)
            if k is not None:
                k.support = on.get(o.name, "")

    def _split(self, lm: Landmark, s: StackMatch) -> Tuple[Landmark, Landmark]:
        """Two landmarks for one stacked cluster: reference boxes, one above the other."""
        yaw = geometry.canonical_yaw(geometry.yaw_of(lm.orientation), lm.size[0], lm.size[1])
        q = geometry.yaw_quaternion(yaw)
        floor = lm.position[2] - lm.size[2] / 2.0
        out = []
        z = floor
        for t in (s.bottom, s.top):
            ref = self.cell.object_types[t].size
            fp = geometry.canonical_footprint(ref[0], ref[1])
            size = (fp[0], fp[1], ref[2])
            centre = (lm.position[0], lm.position[1], z + ref[2] / 2.0)
            out.append(Landmark("", KIND_OBJECT, t, centre,
                                q, size, lm.color, lm.frame or "base", lm.point_count // 2))
            z += ref[2]
        return out[0], out[1]

    # ---- facts -------------------------------------------------------------------------------
    def _derive_facts(self, state: WorldState, objects: List[Landmark],
                      forced: Dict[Tuple[str, str], str], notes: Dict[str, str],
                      warnings: List[str]) -> None:
        positions = [lm for lm in state.landmarks.values() if lm.kind == KIND_POSITION]
        pad_top = self.cell.table.height + self.cell.pad_size[2]
        support: Dict[str, str] = {}          # object -> what it stands on
        reason: Dict[str, str] = {}
        occupied_by: Dict[str, str] = {}      # element -> object on it
        for top, bottom in forced:
            support[top] = bottom
            occupied_by[bottom] = top
            reason[top] = forced[(top, bottom)]

        def bottom_z(o):
            return o.position[2] - o.size[2] / 2.0

        for o in sorted(objects, key=bottom_z):
            if o.name in support:
                continue
            b = bottom_z(o)
            if abs(b - pad_top) <= self.support_tolerance:
                cands = sorted((geometry.xy_distance(o.position, p.position), p.name)
                               for p in positions)
                free = [(d, p) for d, p in cands if d <= self.on_threshold and p not in occupied_by]
                if free:
                    d, p = free[0]
                    support[o.name], occupied_by[p] = p, o.name
                    reason[o.name] = (f"{o.name}'s centre is {d:.3f} m from {p}'s centre "
                                      f"(threshold {self.on_threshold:.3f} m)")
                else:
                    d, p = cands[0] if cands else (math.inf, "-")
                    why = f"{p} is taken by {occupied_by[p]}" if p in occupied_by and \
                        d <= self.on_threshold else \
                        f"the nearest position, {p}, is {d:.3f} m away (threshold " \
                        f"{self.on_threshold:.3f} m)"
                    notes[o.name] = notes.get(o.name, "") + f"; stands on the table but on no " \
                                                            f"position: {why}"
                    warnings.append(f"{o.name} stands on the table but not on a position ({why})")
                continue
            cands = sorted((geometry.xy_distance(o.position, s.position), s.name, s)
                           for s in objects if s is not o
                           and abs((s.position[2] + s.size[2] / 2.0) - b) <= self.support_tolerance)
            free = [(d, n) for d, n, _ in cands if d <= self.on_threshold and n not in occupied_by]
            if free:
                d, n = free[0]
                support[o.name], occupied_by[n] = n, o.name
                reason[o.name] = (f"{o.name}'s bottom (z {b:.3f} m) rests on {n}'s top, centres "
                                  f"{d:.3f} m apart")
            else:
                notes[o.name] = notes.get(o.name, "") + \
                    f"; its bottom (z {b:.3f} m) is neither at the table nor on another object"
                warnings.append(f"{o.name} is neither on the table nor on another object "
                                f"(bottom at z {b:.3f} m): is it held?")

        types = state.type_of()
        for o, s in support.items():
            if types[o] == UNKNOWN_TYPE or types[s] == UNKNOWN_TYPE:
                continue
            state.add(Predicate("on", (o, s)), reason[o])
        for name, lm in state.landmarks.items():
            if lm.type == UNKNOWN_TYPE:
                continue
            if name in occupied_by:
                continue
            what = "position" if lm.kind == KIND_POSITION else "object"
            state.add(Predicate("clear", (name,)),
                      f"nothing stands on {what} {name}" +
                      (f" (no object within {self.on_threshold:.3f} m of its centre)"
                       if lm.kind == KIND_POSITION else ""))
        known = [lm for lm in state.landmarks.values() if lm.type != UNKNOWN_TYPE]
        for fact, why in self.cell.static_facts(known):
            state.add(fact, why)
