"""Facts in a scenario: English over the scene's names, and whether they hold in the simulator.

A scenario says "c2 is on c1" with the names of its scene file, because that is what its author
sees on the table; the robot calls the same cube obj4. FactReader reads and type-checks the
English against the work cell's vocabulary (the same templates the GUI shows), and
GroundTruthJudge decides a fact from the simulator's object poses, with tolerances, so the
report can say whether the task was really done and not only whether the robot believes it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Iterable, Mapping, Optional, Sequence, Tuple

import numpy as np

from ..domain import DomainError, KIND_OBJECT, Landmark, Predicate, Vocabulary


class FactReader:
    """English (or PDDL) fact text -> a ground Predicate over known names, type-checked."""

    def __init__(self, vocabulary: Vocabulary):
        self.vocabulary = vocabulary

    def read(self, text: str, types: Mapping[str, str]) -> Predicate:
        """types: every name the fact may use -> its type. Raises DomainError saying why."""
        if not isinstance(text, str) or not text.strip():
            raise DomainError("a fact must be a sentence such as 'c2 is on c1'")
        words = text.strip()
        if words.startswith("("):
            fact = Predicate.parse(words)
            self.vocabulary.definition(fact.name)
        else:
            fact = self.vocabulary.parse_english(words)
        unknown = [a for a in fact.args if a not in types]
        if unknown:
            known = ", ".join(sorted(types)) or "none"
            raise DomainError(f"'{unknown[0]}' is not an object of the scene or a table position "
                              f"(known: {known})")
        self.vocabulary.check(fact, types)
        return fact

    def read_condition(self, text: str) -> Predicate:
        """A condition of an action ('obj is clear'): predicate and arity are checked here; the
        parameter names only exist once the core has generated the action, so it checks them."""
        if not isinstance(text, str) or not text.strip():
            raise DomainError("a condition must be a sentence such as 'obj is clear'")
        words = text.strip()
        fact = Predicate.parse(words) if words.startswith("(") else \
            self.vocabulary.parse_english(words)
        d = self.vocabulary.definition(fact.name)
        if len(fact.args) != d.arity:
            raise DomainError(f"'{fact.name}' takes {d.arity} argument(s), got {len(fact.args)}")
        return fact


@dataclass(frozen=True)
class Tolerance:
    """How close the simulator's poses must be for a fact to count as true."""

    xy: float = 0.025          # centre to centre in x-y (m)
    z: float = 0.012           # a bottom to the top it stands on (m)
    tilt_deg: float = 12.0     # an object tilted more than this is not standing on anything


@dataclass(frozen=True)
class Verdict:
    holds: bool
    reason: str


def _tilt_deg(orientation: Sequence[float]) -> float:
    x, y, z, w = orientation
    # z axis of the rotation matrix, its z component: 1 - 2(x^2 + y^2)
    zz = 1.0 - 2.0 * (x * x + y * y)
    return math.degrees(math.acos(max(-1.0, min(1.0, zz))))


class GroundTruthJudge:
    """Decides facts on the simulator's object poses (iropro.sim ground truth) and the cell."""

    def __init__(self, cell, objects: Iterable[Landmark], tolerance: Tolerance = Tolerance()):
        self.cell = cell
        self.tol = tolerance
        self.objects: Dict[str, Landmark] = {o.name: o for o in objects if o.kind == KIND_OBJECT}
        self.table_top = cell.table.height

    # ---- geometry -----------------------------------------------------------------------------
    def _bottom(self, o: Landmark) -> float:
        return o.position[2] - o.size[2] / 2.0

    def _top(self, o: Landmark) -> float:
        return o.position[2] + o.size[2] / 2.0

    def _xy(self, name: str) -> Optional[Tuple[float, float]]:
        if name in self.cell.positions:
            return tuple(self.cell.positions[name])
        o = self.objects.get(name)
        return None if o is None else (o.position[0], o.position[1])

    def type_of(self, name: str) -> str:
        if name in self.cell.positions:
            return "position"
        o = self.objects.get(name)
        return o.type if o is not None else ""

    def _on(self, a: str, b: str) -> Verdict:
        o = self.objects.get(a)
        if o is None:
            return Verdict(False, f"{a} is not in the simulator")
        if b not in self.cell.positions and b not in self.objects:
            return Verdict(False, f"{b} is neither a table position nor in the simulator")
        tilt = _tilt_deg(o.orientation)
        if tilt > self.tol.tilt_deg:
            return Verdict(False, f"{a} is tilted {tilt:.0f} deg (fallen over?)")
        bx, by = self._xy(b)
        d = math.hypot(o.position[0] - bx, o.position[1] - by)
        if b in self.cell.positions:
            support_top, what = self.table_top, f"the table at {b}"
        else:
            s = self.objects[b]
            s_tilt = _tilt_deg(s.orientation)
            if s_tilt > self.tol.tilt_deg:
                return Verdict(False, f"{b} is tilted {s_tilt:.0f} deg")
            support_top, what = self._top(s), f"{b}'s top"
        gap = self._bottom(o) - support_top
        where = f"{a} is {d * 100:.1f} cm from {b}'s centre, its bottom {gap * 100:+.1f} cm " \
                f"from {what}"
        ok = d <= self.tol.xy and abs(gap) <= self.tol.z
        return Verdict(ok, where)

    def _clear(self, e: str) -> Verdict:
        if e not in self.cell.positions and e not in self.objects:
            return Verdict(False, f"{e} is neither a table position nor in the simulator")
        if e in self.cell.positions:
            top, radius = self.table_top, float(self.cell.perception["on_position_threshold"])
        else:
            top = self._top(self.objects[e])
            s = self.objects[e].size
            radius = 0.5 * max(s[0], s[1])
        ex, ey = self._xy(e)
        for n, o in self.objects.items():
            if n == e:
                continue
            d = math.hypot(o.position[0] - ex, o.position[1] - ey)
            if d <= radius and abs(self._bottom(o) - top) <= 2 * self.tol.z:
                return Verdict(False, f"{n} stands on {e} ({d * 100:.1f} cm from its centre)")
        return Verdict(True, f"nothing stands on {e}")

    # ---- facts --------------------------------------------------------------------------------
    def judge(self, fact: Predicate) -> Verdict:
        if fact.name == "on" and len(fact.args) == 2:
            v = self._on(*fact.args)
        elif fact.name == "clear" and len(fact.args) == 1:
            v = self._clear(fact.args[0])
        elif fact.name in ("thin", "flat") and len(fact.args) == 1:
            t = self.type_of(fact.args[0])
            props = self.cell.position_properties if t == "position" else \
                (self.cell.object_types[t].properties if t in self.cell.object_types else ())
            v = Verdict(fact.name in props, f"{fact.args[0]} is a {t or 'missing object'}")
        elif fact.name == "stackable" and len(fact.args) == 2:
            ta, tb = (self.type_of(x) for x in fact.args)
            ok = bool(ta and tb) and self.cell.may_stack(ta, tb)
            v = Verdict(ok, f"the stacking rules for a {ta or '?'} on a {tb or '?'}")
        else:
            raise DomainError(f"cannot check '{fact.pddl()}' in the simulator")
        if fact.negated:
            return Verdict(not v.holds, v.reason)
        return v

    def judge_all(self, facts: Iterable[Predicate]):
        return [(f, self.judge(f)) for f in facts]


def nearest_names(truth: Iterable[Landmark], seen: Iterable[Landmark],
                  max_distance: float = 0.04) -> Dict[str, str]:
    """Scene name -> the robot's name for the same object: each simulated object takes the
    robot's landmark nearest to it in 3D (centres), one to one, within max_distance.

    This is what a person does looking at the GUI next to the table: 'obj4 is the cube on top'.
    """
    truth = [t for t in truth if t.kind == KIND_OBJECT]
    seen = [s for s in seen if s.kind == KIND_OBJECT]
    pairs = sorted((float(np.linalg.norm(np.subtract(t.position, s.position))), t.name, s.name)
                   for t in truth for s in seen)
    out: Dict[str, str] = {}
    used = set()
    for d, t, s in pairs:
        if d > max_distance or t in out or s in used:
            continue
        out[t] = s
        used.add(s)
    return out
