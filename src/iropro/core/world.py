"""World state from perception: perceived boxes -> typed, stably named landmarks -> symbols.

Three small algorithms, composed by WorldStateBuilder:

* TypeClassifier: a box's type is the reference type whose sorted dimensions are closest (max
  per-dimension error); a box far from every reference is an unknown object, not a guess (the
  original system's nearest-size rule without sorting or cut-off read bases as roofs).
* StackClassifier: a cluster that is no single type but is as tall as two known types over one
  footprint is a stack of two, split into two landmarks with on(top, bottom).
* ObjectTracker: names (obj1, obj2, ...) that stay the same across detections: a detection takes
  the name of the nearest known object of the same perceived type; new objects get the next
  number, never a reused one.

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
        fits.sort()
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
# Stable names
# --------------------------------------------------------------------------------------------
@dataclass
class TrackedObject:
    name: str
    perceived_type: str
    position: Tuple[float, float, float]
    type_override: str = ""          # set by the user ("change type to"), kept across detections


class ObjectTracker:
    """Keeps object names stable across detections (see the module docstring).

    Known objects that are not seen are remembered, so an object taken away and put back gets
    its old name. Unknown-type detections only take a known name within unknown_match_distance,
    because their type says nothing about which object they are.
    """

    def __init__(self, prefix: str = "obj", unknown_match_distance: float = 0.05):
        self.prefix = prefix
        self.unknown_match_distance = unknown_match_distance
        self.known: Dict[str, TrackedObject] = {}
        self.next_index = 1

    def assign(self, detections: Sequence[Tuple[str, Sequence[float]]],
               among: Optional[Iterable[str]] = None) -> List[str]:
        """One name per (perceived type, position) detection, in the same order.

        among: only these known names may be given (the objects known to be on the table, e.g.
        at the start of a demonstration); other remembered objects are left out, so an object
        carried to where a remembered one was last seen keeps its own name."""
        allowed = None if among is None else set(among)
        pairs = []
        for i, (ptype, pos) in enumerate(detections):
            for name, k in self.known.items():
                if k.perceived_type != ptype:
                    continue
                if allowed is not None and name not in allowed:
                    continue
                d = geometry.distance(pos, k.position)
                if ptype == UNKNOWN_TYPE and d > self.unknown_match_distance:
                    continue
                pairs.append((d, i, name))
        pairs.sort()
        names: List[Optional[str]] = [None] * len(detections)
        taken = set()
        for _, i, name in pairs:
            if names[i] is None and name not in taken:
                names[i] = name
                taken.add(name)
        for i, (ptype, pos) in enumerate(detections):
            if names[i] is None:
                names[i] = self._new_name()
                self.known[names[i]] = TrackedObject(names[i], ptype, tuple(pos))
            k = self.known[names[i]]
            k.position = tuple(float(v) for v in pos)
        return names  # type: ignore[return-value]

    def _new_name(self) -> str:
        while f"{self.prefix}{self.next_index}" in self.known:
            self.next_index += 1
        name = f"{self.prefix}{self.next_index}"
        self.next_index += 1
        return name

    def override_type(self, name: str, type_name: str) -> None:
        if name in self.known:
            self.known[name].type_override = type_name

    def merge(self, keep: str, other: str) -> None:
        """`other` was `keep` seen again (told by a source that knows, e.g. where the robot put
        it): keep's name takes other's perceived type and place, other is forgotten."""
        if keep == other or other not in self.known or keep not in self.known:
            return
        seen = self.known.pop(other)
        k = self.known[keep]
        k.perceived_type, k.position = seen.perceived_type, seen.position

    def follow(self, landmarks: Iterable[Landmark]) -> None:
        """Move known objects to where a model (the mental model) says they are now."""
        for lm in landmarks:
            if lm.kind == KIND_OBJECT and lm.name in self.known:
                self.known[lm.name].position = tuple(lm.position)

    def forget(self) -> None:
        self.known.clear()
        self.next_index = 1

    # persistence (names must survive a restart of the node)
    def to_dict(self) -> dict:
        return {"next_index": self.next_index,
                "known": [{"name": k.name, "perceived_type": k.perceived_type,
                           "position": list(k.position), "type_override": k.type_override}
                          for k in self.known.values()]}

    def load_dict(self, data: dict) -> None:
        self.next_index = int(data.get("next_index", 1))
        self.known = {}
        for k in data.get("known", []):
            self.known[k["name"]] = TrackedObject(k["name"], k["perceived_type"],
                                                  tuple(k["position"]), k.get("type_override", ""))


# --------------------------------------------------------------------------------------------
# Symbols
# --------------------------------------------------------------------------------------------
@dataclass
class Perception:
    """A derived world state plus what the GUI shows next to each landmark."""

    state: WorldState
    notes: Dict[str, str] = field(default_factory=dict)      # landmark -> why its type / place
    warnings: List[str] = field(default_factory=list)       # things the user should look at

    def unknown_objects(self) -> List[str]:
        return [n for n, lm in self.state.landmarks.items() if lm.type == UNKNOWN_TYPE]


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
    def build(self, detected: Sequence[Landmark], trust_types: bool = False,
              keep_names: bool = False, among: Optional[Iterable[str]] = None) -> Perception:
        """Landmarks and facts for one detection.

        trust_types: take each landmark's given type when it is a known object type (simulator
        ground truth, a stored problem) instead of classifying its box.
        keep_names: the landmarks are already named (a stored problem): keep their names
        instead of asking the tracker.
        among: the known names the tracker may give (ObjectTracker.assign).
        """
        notes: Dict[str, str] = {}
        warnings: List[str] = []
        pieces: List[Tuple[Landmark, str, str]] = []      # (landmark, perceived type, note)
        stacked: List[Tuple[int, int, str]] = []          # (top piece, bottom piece, reason)
        for lm in detected:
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
            stacked.append((len(pieces) - 1, len(pieces) - 2, s.reason))

        if keep_names and all(lm.name for lm, _, _ in pieces):
            names = [lm.name for lm, _, _ in pieces]
        else:
            names = self.tracker.assign([(t, lm.position) for lm, t, _ in pieces], among)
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
        forced = {(objects[top].name, objects[bottom].name): reason
                  for top, bottom, reason in stacked}
        self._derive_facts(state, objects, forced, notes, warnings)
        return Perception(state, notes, warnings)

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
            out.append(Landmark("", KIND_OBJECT, t, (lm.position[0], lm.position[1],
                                                    z + ref[2] / 2.0),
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
